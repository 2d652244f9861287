"""Built-in plugin ``lfcs-matchers``: ``jcbb`` (the default) and ``mahalanobis-nn``."""

from __future__ import annotations

from lfcs.plugins.hookspecs import hookimpl


@hookimpl
def lfcs_register_matchers(registry):
    from lfcs.localization.matching.nearest import MahalanobisMatcher, MatcherParams

    from lfcs.localization.matching.jcbb import JcbbMatcher, JcbbParams

    registry.register("mahalanobis-nn", MahalanobisMatcher, params=MatcherParams,
                      description="Mahalanobis nearest neighbour with facing-side, overlap and "
                                  "chi-square checks.")
    registry.register("jcbb", JcbbMatcher, params=JcbbParams,
                      description="Joint compatibility branch and bound: a scan's pairings "
                                  "accepted only together.")
