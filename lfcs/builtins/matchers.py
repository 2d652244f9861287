"""Built-in plugin ``lfcs-matchers``: ``mahalanobis-nn``."""

from __future__ import annotations

from lfcs.hookspecs import hookimpl


@hookimpl
def lfcs_register_matchers(registry):
    from lfcs.localization.matching import MahalanobisMatcher, MatcherParams

    registry.register("mahalanobis-nn", MahalanobisMatcher, params=MatcherParams,
                      description="Mahalanobis nearest neighbour with facing-side, overlap and "
                                  "chi-square checks.")
