"""Built-in plugin ``lfcs-extractors``: ``split-and-merge``."""

from __future__ import annotations

from lfcs.plugins.hookspecs import hookimpl


@hookimpl
def lfcs_register_extractors(registry):
    from lfcs.scans.extract import SplitMergeExtractor, SplitMergeParams

    registry.register("split-and-merge", SplitMergeExtractor, params=SplitMergeParams,
                      description="Split-and-merge lines with ML (rho, alpha) covariances "
                                  "(paper §4.2, §5).")
