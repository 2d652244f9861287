"""Compiled sequential line updates of the pose EKF (the kernel of :mod:`lfcs.localization.ekf`).

:func:`sequential_kernel` runs, pair after pair, the Joseph-form update of
:func:`lfcs.localization.ekf.update` with the line model of
:func:`lfcs.localization.ekf.line_predictions` (Eqs. 7-8), written out in scalars for the
3-state pose; ``tests/test_ekf.py`` checks it against the numpy functions.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lfcs.kernels.angles import wrap_angle

__all__ = ["sequential_kernel"]


@njit(cache=True)
def sequential_kernel(x, P, o_rho, o_alpha, o_cov, oi, table, mi, settings):
    """Sequential Joseph-form updates of matched line pairs, 3-state pose.

    The scalar form of :func:`lfcs.localization.ekf.update` with
    :func:`lfcs.localization.ekf.line_predictions`; see :func:`lfcs.localization.ekf.update_indexed`
    for the arguments (``settings`` = offset x, y, theta, gate threshold,
    precise-first flag).

    Returns
    -------
    x_new : ndarray, shape (3,)
    P_new : ndarray, shape (3, 3)
    accepted : ndarray of bool, shape (K,)
    d2 : ndarray, shape (K,)
    nis : float
    """
    ox, oy, ot, thr = settings[0], settings[1], settings[2], settings[3]
    px, py, pt = x[0], x[1], x[2]
    p00, p01, p02, p11, p12, p22 = P[0, 0], P[0, 1], P[0, 2], P[1, 1], P[1, 2], P[2, 2]
    k_n = oi.shape[0]
    accepted = np.zeros(k_n, np.bool_)
    d2s = np.zeros(k_n)
    order = np.arange(k_n)
    if settings[4] > 0 and k_n > 1:
        dets = np.empty(k_n)
        for q in range(k_n):
            i = oi[q]
            dets[q] = o_cov[i, 0, 0] * o_cov[i, 1, 1] - o_cov[i, 0, 1] * o_cov[i, 1, 0]
        order = np.argsort(dets, kind="mergesort")
    for q in order:
        i, m = oi[q], mi[q]
        c, s = math.cos(pt), math.sin(pt)
        sx, sy = px + c * ox - s * oy, py + s * ox + c * oy
        m_rho, m_alpha = table[m, 0], table[m, 1]
        m00, m01, m11 = table[m, 2], table[m, 3], table[m, 4]
        ca, sa = math.cos(m_alpha), math.sin(m_alpha)
        # Eq. 8 at the sensor, chained through the mount: H = [[h0, h1, h2], [0, 0, -1]]
        h0, h1 = -ca, -sa
        h2 = -ca * (-s * ox - c * oy) - sa * (c * ox - s * oy)
        j = sx * sa - sy * ca                                  # d rho_f / d alpha_map
        # total measurement noise T = R_obs + J Sigma_map J^T
        t00 = o_cov[i, 0, 0] + m00 + 2.0 * j * m01 + j * j * m11
        t01 = o_cov[i, 0, 1] + m01 + j * m11
        t11 = o_cov[i, 1, 1] + m11
        # rows of H P: a = h^T P and b = -P[2]
        a0 = h0 * p00 + h1 * p01 + h2 * p02
        a1 = h0 * p01 + h1 * p11 + h2 * p12
        a2 = h0 * p02 + h1 * p12 + h2 * p22
        s00 = a0 * h0 + a1 * h1 + a2 * h2 + t00
        s01 = -a2 + t01
        s11 = p22 + t11
        det = s00 * s11 - s01 * s01
        nu0 = o_rho[i] - (m_rho - sx * ca - sy * sa)
        nu1 = wrap_angle(o_alpha[i] - (m_alpha - pt - ot))
        d2 = (s11 * nu0 * nu0 - 2.0 * s01 * nu0 * nu1 + s00 * nu1 * nu1) / det if det > 0 else np.inf
        d2s[q] = d2
        if not d2 <= thr:
            continue
        accepted[q] = True
        # K = P H^T S^-1; the columns of P H^T are a and -P[:, 2]
        k00, k10, k20 = ((a0 * s11 + p02 * s01) / det, (a1 * s11 + p12 * s01) / det,
                         (a2 * s11 + p22 * s01) / det)
        k01, k11, k21 = ((-p02 * s00 - a0 * s01) / det, (-p12 * s00 - a1 * s01) / det,
                         (-p22 * s00 - a2 * s01) / det)
        px += k00 * nu0 + k01 * nu1
        py += k10 * nu0 + k11 * nu1
        pt = wrap_angle(pt + k20 * nu0 + k21 * nu1)
        # Joseph form (I - K H) P (I - K H)^T + K T K^T, A = I - K0 h^T + K1 e_theta^T:
        # symmetric PSD for any gain
        a00, a01, a02 = 1.0 - k00 * h0, -k00 * h1, -k00 * h2 + k01
        a10, a11, a12 = -k10 * h0, 1.0 - k10 * h1, -k10 * h2 + k11
        a20, a21, a22 = -k20 * h0, -k20 * h1, 1.0 - k20 * h2 + k21
        b00 = a00 * p00 + a01 * p01 + a02 * p02
        b01 = a00 * p01 + a01 * p11 + a02 * p12
        b02 = a00 * p02 + a01 * p12 + a02 * p22
        b10 = a10 * p00 + a11 * p01 + a12 * p02
        b11 = a10 * p01 + a11 * p11 + a12 * p12
        b12 = a10 * p02 + a11 * p12 + a12 * p22
        b20 = a20 * p00 + a21 * p01 + a22 * p02
        b21 = a20 * p01 + a21 * p11 + a22 * p12
        b22 = a20 * p02 + a21 * p12 + a22 * p22
        u0, v0 = t00 * k00 + t01 * k01, t01 * k00 + t11 * k01
        u1, v1 = t00 * k10 + t01 * k11, t01 * k10 + t11 * k11
        u2, v2 = t00 * k20 + t01 * k21, t01 * k20 + t11 * k21
        p00 = b00 * a00 + b01 * a01 + b02 * a02 + u0 * k00 + v0 * k01
        p01 = b00 * a10 + b01 * a11 + b02 * a12 + u0 * k10 + v0 * k11
        p02 = b00 * a20 + b01 * a21 + b02 * a22 + u0 * k20 + v0 * k21
        p11 = b10 * a10 + b11 * a11 + b12 * a12 + u1 * k10 + v1 * k11
        p12 = b10 * a20 + b11 * a21 + b12 * a22 + u1 * k20 + v1 * k21
        p22 = b20 * a20 + b21 * a21 + b22 * a22 + u2 * k20 + v2 * k21
    x_new = np.array([px, py, pt])
    P_new = np.array([[p00, p01, p02], [p01, p11, p12], [p02, p12, p22]])
    return x_new, P_new, accepted, d2s, d2s.sum()
