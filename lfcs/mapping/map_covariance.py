"""Covariance of map lines from the as-built uncertainty of their endpoints.

A plan's wall is where the builder put it only to within ``sigma`` (metres,
per layer; default 2 cm).  With both endpoints ``p1``, ``p2`` of a face
independent and isotropic, ``cov(p_k) = sigma^2 I``, first-order propagation
through the oriented-line parameters gives

.. math::

    \\Sigma_{\\rho\\alpha} = \\sigma^2 \\sum_k J_k J_k^T,\\qquad
    J_k = \\partial(\\rho, \\alpha) / \\partial p_k .

With ``d = p2 - p1``, ``L = |d|`` and ``m`` the midpoint,
``d alpha / d p2 = -d alpha / d p1 = (-d_y, d_x) / L^2`` and
``rho = m . u(alpha)``, so ``d rho / d p_k = u / 2 + c d alpha / d p_k`` with
``c = m . (-sin alpha, cos alpha)`` the midpoint's coordinate along the line.
Closed forms: ``var(alpha) = 2 sigma^2 / L^2`` (a long wall is better known
in angle than a short one), ``var(rho) = sigma^2 / 2 + c^2 var(alpha)``,
``cov(rho, alpha) = c var(alpha)``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["endpoint_jacobians", "face_covariances", "DEFAULT_SIGMA"]

#: Default as-built endpoint standard deviation, metres.
DEFAULT_SIGMA = 0.02


def endpoint_jacobians(start, end, normal):
    """Jacobians of ``(rho, alpha)`` with respect to ``(p1, p2)``.

    Parameters
    ----------
    start, end : array_like, shape (N, 2)
        Face endpoints, metres (non-degenerate).
    normal : array_like, shape (N, 2)
        Unit normals towards free space (either side of ``start -> end``).

    Returns
    -------
    ndarray, shape (N, 2, 4)
        Rows ``(rho, alpha)``, columns ``(x1, y1, x2, y2)``; ``rho`` in
        metres, ``alpha`` in radians.
    """
    p1 = np.asarray(start, float).reshape(-1, 2)
    p2 = np.asarray(end, float).reshape(-1, 2)
    u = -np.asarray(normal, float).reshape(-1, 2)
    d = p2 - p1
    length2 = np.einsum("ij,ij->i", d, d)
    dalpha = np.stack([-d[:, 1], d[:, 0]], 1) / length2[:, None]  # d alpha / d p2
    along = np.stack([-u[:, 1], u[:, 0]], 1)  # d u / d alpha
    c = np.einsum("ij,ij->i", 0.5 * (p1 + p2), along)
    jac = np.empty((len(p1), 2, 4))
    jac[:, 0, 0:2] = 0.5 * u - c[:, None] * dalpha
    jac[:, 0, 2:4] = 0.5 * u + c[:, None] * dalpha
    jac[:, 1, 0:2] = -dalpha
    jac[:, 1, 2:4] = dalpha
    return jac


def face_covariances(start, end, normal, sigma=DEFAULT_SIGMA):
    """Covariance of each face's ``(rho, alpha)`` from endpoint uncertainty.

    Parameters
    ----------
    start, end, normal : array_like, shape (N, 2)
        As in :func:`endpoint_jacobians`.
    sigma : float or array_like, shape (N,)
        Isotropic standard deviation of each endpoint, metres.

    Returns
    -------
    ndarray, shape (N, 2, 2)
        ``[[var rho, cov], [cov, var alpha]]`` in m^2, m rad, rad^2.
    """
    jac = endpoint_jacobians(start, end, normal)
    var = np.broadcast_to(np.asarray(sigma, float) ** 2, (len(jac),))
    j_rho, j_alpha = jac[:, 0], jac[:, 1]
    # var * J J^T entry by entry (two-operand row dots: no batched tiny matmul)
    cov = np.empty((len(jac), 2, 2))
    cov[:, 0, 0] = var * np.einsum("nk,nk->n", j_rho, j_rho)
    cov[:, 0, 1] = cov[:, 1, 0] = var * np.einsum("nk,nk->n", j_rho, j_alpha)
    cov[:, 1, 1] = var * np.einsum("nk,nk->n", j_alpha, j_alpha)
    return cov
