"""Every picture lfcs draws (matplotlib, imported at call time), in one place.

:mod:`.maps` draws a :class:`~lfcs.linemap.LineMap` on an axes and writes
``lfcs render``'s picture; :mod:`.scans` the scans and lines of ``lfcs
extract`` and the U time series of ``lfcs unevenness``; :mod:`.runs` the
trajectory of ``lfcs run``; :mod:`.audit` the observability heatmap of
``lfcs audit``.  Writers go through :func:`save_figure` (atomic, no
timestamps in the file, the figure closed).
"""

from __future__ import annotations

__all__ = ["pyplot", "save_figure", "png_bytes"]


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "lfcs"  # reproducible SVG element ids
    import matplotlib.pyplot as plt

    return plt


#: No timestamps in the file, so pictures are reproducible.
_METADATA = {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}


def save_figure(fig, path, fmt: str = "png", *, metadata: bool = False, **savefig) -> None:
    """Write ``fig`` to ``path`` atomically and close it (also on error).

    ``metadata=True`` strips the timestamps matplotlib would embed.
    """
    from lfcs.io.files.atomic import atomic_outputs

    try:
        if metadata:
            savefig["metadata"] = _METADATA[fmt]
        with atomic_outputs(path) as (tmp,):
            fig.savefig(tmp, format=fmt, **savefig)
    finally:
        pyplot().close(fig)


def png_bytes(fig, **savefig) -> bytes:
    """The PNG of ``fig`` in memory (the figure is closed)."""
    import io

    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", **savefig)
    finally:
        pyplot().close(fig)
    return buf.getvalue()
