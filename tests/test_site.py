"""The documentation site, as a reader's browser sees it: built by ``python -m sphinx -W
docs docs/_build/html`` (``.ci/run`` builds it before running this file), opened in headless
Chromium. Without a built site (or Chromium) the checks are skipped.

Checked: the front page and every tutorial load without a console error; the API reference
has a page for every public name with its parameters; a gallery page shows its figure and
the output its script printed; the search finds a function.
"""

from __future__ import annotations

import functools
import http.server
import shutil
import threading
from collections.abc import Iterator

import pytest
from conftest import ROOT

import spinbeam

SITE = ROOT / "docs" / "_build" / "html"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not (SITE / "index.html").is_file(), reason="the site is not built"),
]


def test_every_public_name_has_an_api_page():
    pages = {p.stem for p in (SITE / "api" / "generated").glob("*.html")}
    missing = [n for n in spinbeam.__all__ if n != "__version__" and f"spinbeam.{n}" not in pages]
    assert not missing
    sweep = (SITE / "api" / "generated" / "spinbeam.sweep.html").read_text(encoding="utf-8")
    for parameter in ("workers", "scheduler", "task_size", "max_cases"):
        assert f"<strong>{parameter}</strong>" in sweep, parameter


@pytest.fixture
def served() -> Iterator[str]:
    """The built site over HTTP on the loopback address (as a reader's browser gets it: a
    site's scripts fetch their data, which browsers refuse from file:// pages)."""
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(SITE))

    class Quiet(handler.func):  # type: ignore[misc, name-defined]
        def log_message(self, *args: object) -> None:
            pass

    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(Quiet, directory=str(SITE))
    )
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (apt install chromium)")
def test_the_site_in_headless_chromium(served: str):
    playwright = pytest.importorskip("playwright.sync_api")
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM,
            # every host but the loopback address is unreachable
            args=["--no-sandbox", "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1"],
        )
        try:
            tab = browser.new_page(viewport={"width": 1200, "height": 900})
            errors: list[str] = []
            tab.on("pageerror", lambda e: errors.append(str(e)))
            tab.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            tab.on(
                "response",
                lambda r: errors.append(f"{r.status} {r.url}") if r.status >= 400 else None,
            )
            for page in ("index", "tutorials/researcher", "tutorials/control-engineer",
                         "tutorials/cluster", "maneuver-design", "api/index"):  # fmt: skip
                tab.goto(f"{served}/{page}.html")
                assert tab.title(), page
            # a gallery page: its figure is shown, and what the script printed
            tab.goto(f"{served}/auto_examples/campbell.html")
            image = tab.locator("img.sphx-glr-single-img").first
            assert image.evaluate("img => img.complete && img.naturalWidth > 100")
            assert "first bending frequency" in tab.locator(".sphx-glr-script-out").inner_text()
            # the search finds a function by name
            tab.goto(f"{served}/search.html?q=open_sweep")
            tab.wait_for_selector("#search-results li", timeout=20_000)
            found = tab.locator("#search-results").inner_text()
            assert "open_sweep" in found
        finally:
            browser.close()
    # network requests are refused (host resolver), so fonts or scripts a theme would fetch
    # from elsewhere show as console errors: there must be none
    assert errors == [], errors
