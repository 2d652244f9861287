"""Built-in plugin: extractors (registered through the lfcs hooks)."""

from __future__ import annotations

from lfcs.hookspecs import hookimpl


def make_split_and_merge(params):
    """Split-and-merge lines with ML (rho, alpha) covariances (paper §4.2, §5)."""
    from lfcs.extract import SplitMergeExtractor

    return SplitMergeExtractor(params)


@hookimpl
def lfcs_register_extractors(registry):
    from lfcs.extract import SplitMergeParams

    registry.register("split-and-merge", make_split_and_merge, params=SplitMergeParams)
