"""Built-in plugin: matchers (registered through the lfcs hooks)."""

from __future__ import annotations

from lfcs.hookspecs import hookimpl


def make_mahalanobis_nn(params):
    """Mahalanobis nearest neighbour with facing-side, overlap and chi-square checks."""
    from lfcs.matching import MahalanobisMatcher

    return MahalanobisMatcher(params)


def make_jcbb(params):
    """Joint compatibility branch and bound: a scan's pairings accepted only together."""
    from lfcs.localization.jcbb import JcbbMatcher

    return JcbbMatcher(params)


@hookimpl
def lfcs_register_matchers(registry):
    from lfcs.localization.jcbb import JcbbParams
    from lfcs.matching import MatcherParams

    registry.register("mahalanobis-nn", make_mahalanobis_nn, params=MatcherParams)
    registry.register("jcbb", make_jcbb, params=JcbbParams)
