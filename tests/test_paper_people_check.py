"""lfcs.paper.people_check: known answers on a synthetic still laser (a wall and one pair of
legs), and the simulated people against the real leg-tracker scans."""

import numpy as np
import pytest

from lfcs.paper import people_check as pc
from lfcs.paper.experiments import LEG_LASER, people_scans_task

BEARINGS = np.linspace(-np.pi / 2, np.pi / 2, 181)       # 1 degree apart
#: Two 3-beam legs at 2 m, centres 9 beams apart: the centroid of 3 points on the circle
#: lies at 2 (1 + 2 cos 1 deg) / 3 m, so the centroids are 2 rc sin(4.5 deg) apart.
SPACING = 2 * (2.0 * (1 + 2 * np.cos(np.radians(1.0))) / 3) * np.sin(np.radians(4.5))


def _scans(t=20):
    r = np.full((t, BEARINGS.size), 4.0)                   # a circular wall at 4 m
    r[:, :10] = 0.0                                         # no return
    r[:5, 90:93] = 2.0                                      # leg 1 in the first 5 scans
    r[:5, 99:102] = 2.0                                     # leg 2
    return r


def test_background_and_people_mask():
    r = _scans()
    bg = pc.background(r, 5.6)
    assert bg[0] == 5.6 and np.allclose(bg[10:], 4.0)
    mask = pc.people_mask(r, 5.6)
    assert mask[:5].sum() == 30 and not mask[5:].any()


def test_clusters_widths_and_centroids():
    pts = np.stack([2.0 * np.cos(BEARINGS), 2.0 * np.sin(BEARINGS)], -1)
    mask = np.zeros(BEARINGS.size, bool)
    mask[90:93] = mask[99:102] = True
    widths, cents = pc.clusters(mask, pts)
    assert widths == pytest.approx([2 * 2.0 * np.sin(np.radians(1.0))] * 2)
    assert np.hypot(*(cents[1] - cents[0])) == pytest.approx(SPACING)


def test_people_statistics_known_answers():
    s = pc.people_statistics(_scans(), BEARINGS, 5.6, window=10)
    assert s["leg_spacing_m"]["median"] == pytest.approx(SPACING, abs=1e-5)
    assert s["leg_width_m"]["n"] == 10                      # 2 legs x 5 scans
    assert s["discontinuities_per_scan"]["p90"] == 4.0      # 4 jumps with legs, 0 without
    assert s["discontinuities_over_background"]["median"] == 0.0
    frac = s["people_beam_fraction"]
    assert frac["p90"] == pytest.approx(6 / 171, abs=1e-4) and frac["median"] == 0.0
    assert s["u_time_variance"]["n"] == 2


def test_compare_inside_the_real_band():
    band = {"median": 1.0, "p10": 0.5, "p90": 2.0, "n": 3}
    real = {name: band for name in pc.STATISTICS}
    sim = dict(real, leg_width_m={"median": 2.5, "p10": 2, "p90": 3, "n": 3})
    got = pc.compare(real, sim)
    assert got["leg_width_m"] is False and got["leg_spacing_m"] is True


@pytest.mark.realdata
def test_simulated_people_inside_real_scans(shared):
    """Tolerance: each simulated median inside the real scans' 10th-90th percentiles (the
    real scene's own spread over time); the people fraction depends on how many walk
    past (5 here, a scene parameter), the leg model on nothing fitted to this log."""
    from lfcs.io.logs.scantext import read_scans_text

    events = list(read_scans_text(shared("scans/leg-tracker-people.scans.txt.gz")))
    ranges = np.array([e.scan.ranges for e in events])
    real = pc.people_statistics(ranges, events[0].scan.bearings, events[0].scan.range_max)
    assert ranges.shape[1] == LEG_LASER.beams and events[0].scan.range_max == LEG_LASER.range_max
    sims = [pc.people_statistics(**_sim(seed)) for seed in (7000, 7001)]
    got = [pc.compare(real, s) for s in sims]
    for name in ("leg_width_m", "leg_spacing_m", "discontinuities_over_background",
                 "u_time_variance"):
        assert all(g[name] for g in got), (name, real[name], [s[name] for s in sims])
    fractions = [s["people_beam_fraction"]["median"] for s in sims]
    assert 0.5 * real["people_beam_fraction"]["p10"] <= min(fractions)
    assert max(fractions) <= real["people_beam_fraction"]["p90"]


def _sim(seed):
    r = people_scans_task(seed, 400, 5)
    return {"ranges": r["ranges"], "bearings": r["bearings"], "range_max": LEG_LASER.range_max}
