"""Built-in plugin: log readers (registered through the lfcs hooks)."""

from __future__ import annotations

from lfcs.hookspecs import hookimpl


def _scans_text(params):
    """One scan a line: stamp angle_min angle_increment range_min range_max n r..."""
    from lfcs.io.scantext import ScanTextReader

    return ScanTextReader()


@hookimpl
def lfcs_register_log_readers(registry):
    from lfcs.io.scantext import SUFFIXES

    registry.register("scans-text", _scans_text, suffixes=SUFFIXES)
