"""Open an HTML file in headless Chromium with no network: screenshot, requests, PDF.

Used by the tests of ``lfcs report`` and by ``scripts/report_screenshot.py``
(the picture in ``docs/report.md``).  Drives the system's Chromium (Debian:
``apt-get install chromium``, or ``LFCS_CHROMIUM=/path/to/chrome``) with the
Python ``playwright`` package; it never downloads a browser.  Every request
the page makes is recorded, and any that is not the page itself, ``data:``
or ``about:`` is aborted before it leaves.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["CHROMIUM_ARGS", "find_chromium", "PageRender", "render_page", "pixel_variance"]

#: Flags for a quiet, offline, sandbox-less (root, containers) headless Chromium.
CHROMIUM_ARGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run")

_NAMES = ("chromium", "chromium-browser", "google-chrome", "chrome")


def find_chromium() -> str | None:
    """The Chromium executable: ``$LFCS_CHROMIUM``, else the first of chromium, ... on PATH."""
    given = os.environ.get("LFCS_CHROMIUM")
    if given:
        return given if Path(given).is_file() else None
    for name in _NAMES:
        found = shutil.which(name)
        if found:
            return found
    return None


@dataclass
class PageRender:
    """What the page did: every request URL, the screenshots (PNG bytes), the PDF print."""

    requests: list = field(default_factory=list)
    blocked: list = field(default_factory=list)
    screenshot: bytes = b""
    elements: dict = field(default_factory=dict)
    pdf: bytes = b""
    console_errors: list = field(default_factory=list)


def _local(url: str, page_url: str) -> bool:
    return url == page_url or url.startswith(("data:", "about:"))


def render_page(path, *, width: int = 1100, height: int = 900, full_page: bool = False,
                pdf: bool = False, elements=(), executable: str | None = None) -> PageRender:
    """Load ``path`` (an HTML file) and take a screenshot (and, with ``pdf``, print it).

    Parameters
    ----------
    path : path-like
    width, height : int
        Viewport, CSS pixels.
    full_page : bool
        Screenshot the whole page instead of the viewport.
    pdf : bool
        Also print the page to PDF (A4, print CSS).
    elements : sequence of str
        CSS selectors of elements to screenshot too (``PageRender.elements``).
    executable : str, optional
        Chromium to run (default :func:`find_chromium`).

    Returns
    -------
    PageRender
    """
    from playwright.sync_api import sync_playwright

    url = Path(path).resolve().as_uri()
    out = PageRender()
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=executable or find_chromium(),
                                     args=list(CHROMIUM_ARGS))
        try:
            page = browser.new_page(viewport={"width": width, "height": height})
            page.on("request", lambda r: out.requests.append(r.url))
            page.on("console", lambda m: m.type == "error" and out.console_errors.append(m.text))

            def guard(route):
                if _local(route.request.url, url):
                    route.continue_()
                else:
                    out.blocked.append(route.request.url)
                    route.abort()

            page.route("**/*", guard)
            page.goto(url, wait_until="load")
            out.screenshot = page.screenshot(full_page=full_page)
            for selector in elements:
                out.elements[selector] = page.locator(selector).screenshot()
            if pdf:
                out.pdf = page.pdf(format="A4", print_background=True)
        finally:
            browser.close()
    return out


def pixel_variance(png: bytes) -> float:
    """Variance of the grey levels (0-255) of a PNG: about 0 for a blank page."""
    import io

    import numpy as np
    from PIL import Image

    grey = np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)
    return float(grey.var())
