"""Tests of lfcs-ransac, as a plugin author writes them: the lfcs conformance
kit plus known answers.  Run after installing the plugin:
``pip install -e plugins/lfcs-ransac && pytest plugins/lfcs-ransac/tests``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from lfcs_ransac import RansacExtractor, RansacParams
from pydantic import ValidationError

from lfcs.geometry import angle_diff
from lfcs.plugins.manager import load_registries
from lfcs.testing import check_line_extractor, synthetic_scans


def test_conforms_to_the_extractor_contract():
    counts = check_line_extractor(RansacExtractor(RansacParams()))
    assert counts["single-wall"] == 1 and counts["no-returns"] == 0


@pytest.mark.parametrize("seed", [0, 1, 7])
def test_conforms_with_any_seed(seed):
    check_line_extractor(RansacExtractor(RansacParams(seed=seed)))


def test_finds_the_room_walls():
    # synthetic_scans()["room"] is taken at (3, 2.5, 0.3) in a 10 x 8 m room
    lines = RansacExtractor(RansacParams()).extract(synthetic_scans()["room"])
    theta = 0.3
    walls = {"y=0": (2.5, -math.pi / 2 - theta), "x=10": (7.0, -theta),
             "y=8": (5.5, math.pi / 2 - theta)}
    for name, (rho, alpha) in walls.items():
        hit = (np.abs(lines.rho - rho) < 0.03) & (np.abs(angle_diff(lines.alpha, alpha)) < 0.01)
        assert hit.sum() == 1, name
    sd = np.sqrt(lines.covariance[:, 0, 0])
    assert np.all((sd > 1e-4) & (sd < 0.02))  # mm-level rho uncertainty for metres-long walls


def test_registered_through_the_entry_point():
    registry = load_registries().extractors
    spec = registry.get("ransac")
    assert spec.plugin == "ransac" and spec.params is RansacParams
    extractor = registry.create("ransac", {"seed": 3, "threshold": 0.05})
    assert isinstance(extractor, RansacExtractor) and extractor.params.seed == 3


def test_params_are_validated():
    with pytest.raises(ValidationError):
        RansacParams(threshold=-1.0)
    with pytest.raises(ValidationError):
        RansacParams(tolerance=0.1)  # extra="forbid": typos are errors
