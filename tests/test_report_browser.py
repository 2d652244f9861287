"""The HTML report of the bundled office and of a shared real plan, in headless Chromium.

Screenshot non-blank (pixel variance), no request leaves the page (only the
page itself, ``data:`` and ``about:``), printable to PDF, size under 5 MB.
Skips with the reason when Chromium or playwright is missing; ``.ci/run`` installs
Debian's chromium and sets ``LFCS_REQUIRE_BROWSER=1``, which makes a skip a failure.
"""

from __future__ import annotations

import io
import os
import time

import numpy as np
import pytest
from conftest import ROOT

from lfcs.testing.browser import find_chromium, pixel_variance, render_page
from lfcs.testing.contract import check_contract, run_inprocess

REQUIRED = os.environ.get("LFCS_REQUIRE_BROWSER") == "1"  # set by .ci/run: skip = failure


def _skip(reason: str) -> None:
    if REQUIRED:
        pytest.fail(f"LFCS_REQUIRE_BROWSER=1 but {reason}")
    pytest.skip(reason, allow_module_level=True)


try:
    import playwright  # noqa: F401
except ImportError:
    _skip("the browser tests need the playwright package (pip install -e '.[test]')")

MAPS = ROOT / "maps"
LIMIT = 5_000_000


@pytest.fixture(scope="module")
def chromium():
    path = find_chromium()
    if path is None:
        _skip("no Chromium found (apt-get install chromium, or set LFCS_CHROMIUM)")
    return path


def _ok(*args):
    res = run_inprocess(*args)
    assert res.code == 0, res
    return res


@pytest.fixture(scope="module")
def office(tmp_path_factory):
    """The README tour: convert, audit at 0.3 and 2 m, run and evaluate the walk, a short
    sign-off (two heights, three crowds, one 20 s walk), report."""
    d = tmp_path_factory.mktemp("office")
    m, audit, traj, ev, so, out = (d / n for n in ("map.json", "audit.json", "walk.csv",
                                                   "eval.json", "signoff.json", "office.html"))
    _ok("convert", MAPS / "office.dxf", "--layer-config", MAPS / "office-layers.toml", "-o", m)
    _ok("audit", m, "--compare-heights", "0.3", "2.0", "--json", audit, "-q")
    _ok("run", "--map", m, "--log", MAPS / "office-walk.jsonl.gz", "--height", "2.0",
        "--config", MAPS / "pipeline.toml", "--out", traj)
    _ok("evaluate", traj, "--truth", MAPS / "office-walk-truth.csv", "--json", ev)
    _ok("signoff", m, "--heights", "0.3,2.0", "--people", "0,10,30", "--seconds", "20",
        "--runs", "1", "--clutter", "4", "--json", so, "-q")
    check_contract(["report", "--audit", audit, "--evaluation", ev, "--trajectory", traj,
                    "--signoff", so, "-o", out], [d], [out], expect=0)
    return out


def _check_rendered(path, chromium):
    t0 = time.perf_counter()
    page = render_page(path, full_page=True, pdf=True, executable=chromium)
    seconds = time.perf_counter() - t0
    assert page.requests == [path.resolve().as_uri()], page.requests  # nothing else asked for
    assert page.blocked == [] and page.console_errors == []
    from PIL import Image

    shot = Image.open(io.BytesIO(page.screenshot))
    assert shot.size[0] == 1100 and shot.size[1] > 3000  # the whole page, long
    assert pixel_variance(page.screenshot) > 300
    grey = np.asarray(shot.convert("L"))
    assert np.mean(grey < 200) > 0.05  # not a white page with a title
    assert page.pdf.startswith(b"%PDF") and page.pdf.count(b"/Type /Page") >= 3
    return seconds


def test_office_report_size_is_what_the_docs_say(office):
    assert office.stat().st_size < 500_000
    assert "the office's report is under 0.5 MB" in " ".join(
        (ROOT / "docs" / "report.md").read_text().split())


def test_office_report_renders_offline(chromium, office):
    size = office.stat().st_size
    assert size < LIMIT
    text = office.read_text()
    import re

    # two per height, the rooms (derived from the plan's text), the walk's error, route and
    # track, the sign-off
    assert re.findall(r'<figure id="([^"]+)"', text) == [
        "heatmap-0_3", "zones-0_3", "heatmap-2", "zones-2", "rooms", "error-1", "route-1",
        "track-1", "signoff-1"]
    signoff = text[text.index('<section id="signoff">'):text.index('<section id="provenance">')]
    assert '<figure id="signoff-1">' in signoff and signoff.count("<tr><td>0.3 m</td>") == 3
    seconds = _check_rendered(office, chromium)
    print(f"office report {size / 1e6:.2f} MB, rendered in {seconds:.1f} s")


@pytest.mark.realdata
def test_real_plan_report_with_rooms_renders_offline(chromium, shared, tmp_path):
    pytest.importorskip("ifcopenshell", reason="IFC needs the optional extra lfcs[ifc]")
    plan = shared("ifc/AC20-FZK-Haus.ifc")
    audit, out = tmp_path / "haus.json", tmp_path / "haus.html"
    _ok("audit", plan, "--storey", "Erdgeschoss", "--compare-heights", "0.3", "2.0",
        "--json", audit, "-q")
    check_contract(["report", "--audit", audit, "-o", out], [tmp_path], [out], expect=0)
    text = out.read_text()
    assert out.stat().st_size < LIMIT and '<section id="rooms">' in text
    assert "K&#xfc;che" in text or "Küche" in text  # a room of the model, as text
    _check_rendered(out, chromium)


def test_the_request_check_catches_a_remote_load(chromium, tmp_path):
    page = tmp_path / "leak.html"
    page.write_text('<html><body><p>x</p><img src="http://127.0.0.1:9/x.png"></body></html>')
    seen = render_page(page, executable=chromium)
    assert "http://127.0.0.1:9/x.png" in seen.requests and seen.blocked == [
        "http://127.0.0.1:9/x.png"]
