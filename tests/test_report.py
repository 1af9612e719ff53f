"""The HTML report: self-contained, complete, and loaded cleanly by a real browser."""

import html
import json
import re
import shutil

import numpy as np
import pytest

import spinbeam
from spinbeam import load_config
from spinbeam.analyses.report import report_html

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    case = load_config({"preset": "paper-hL0.10", "model": {"drive": "torque", "terms": 6}})
    text = report_html(case)
    path = tmp_path_factory.mktemp("report") / "report.html"
    path.write_text(text, encoding="utf-8")
    return case, text, path


def test_the_report_needs_no_network(page):
    _case, text, _path = page
    assert not re.search(r"(src|href)\s*=\s*[\"'](?!data:)", text)  # only inline images
    assert "<script" not in text and "<link" not in text and "@import" not in text
    assert "http://" not in text and "https://" not in text
    assert text.count('src="data:image/png;base64,') >= 1


def test_the_report_has_every_part(page):
    case, text, _path = page
    for heading in ("Inputs", "Derived quantities", "Time histories", "Summary",
                    "Validity checks", "Version and configuration"):  # fmt: skip
        assert f"<h2>{heading}</h2>" in text
    for item in ("first frequencies, hub clamped", "rigid inertia μ", "critical spin rate",
                 "θ̇_max / ω₁", "small-deflection bound", "convergence (1.5 n terms",
                 "energy balance", "residual mode 1"):  # fmt: skip
        assert html.escape(item) in text, item
    meta = re.search(r'name="spinbeam-provenance" content="([^"]*)"', text)
    info = json.loads(html.unescape(meta.group(1)))
    assert info["spinbeam_version"] == spinbeam.__version__
    assert load_config(info["config"]).model.drive == "torque"
    # the TOML shown reproduces the case
    import tomllib

    toml_text = html.unescape(re.search(r"<pre>(.*?)</pre>", text, re.S).group(1))
    assert spinbeam.case_to_dict(load_config(tomllib.loads(toml_text))) == spinbeam.case_to_dict(
        case
    )


def test_report_command(tmp_path, cli):
    out = tmp_path / "r.html"
    r = cli("report", "--preset", "paper-hL0.10", "--terms", "6", "--out", out)
    assert r.returncode == 0, r.stderr
    assert out.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    r = cli("report", "--preset", "paper-hL0.10", "--out", tmp_path / "r.txt")
    assert r.returncode == 2 and "--out" in r.stderr


@pytest.mark.browser
@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (apt install chromium)")
def test_the_report_in_headless_chromium(page, tmp_path):
    playwright = pytest.importorskip("playwright.sync_api")
    _case, _text, path = page
    bad = tmp_path / "bad.html"  # the detector must see what a broken page does
    bad.write_text('<!DOCTYPE html><p>x</p><script>console.error("broken")</script>')
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM,
            args=["--no-sandbox", "--host-resolver-rules=MAP * ~NOTFOUND"],
        )
        try:
            results = {}
            for name, target in (("report", path), ("bad", bad)):
                tab = browser.new_page(viewport={"width": 1000, "height": 1400})
                messages = []
                tab.on("console", lambda m, out=messages: out.append((m.type, m.text)))
                tab.on("pageerror", lambda e, out=messages: out.append(("pageerror", str(e))))
                tab.goto(target.as_uri())
                shot = tmp_path / f"{name}.png"
                tab.screenshot(path=str(shot), full_page=True)
                results[name] = (messages, shot, tab.title())
        finally:
            browser.close()
    messages, shot, title = results["report"]
    assert [m for m in messages if m[0] in ("error", "pageerror", "warning")] == []
    assert title.startswith("spinbeam report")
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("L"), dtype=float)
    assert pixels.shape[0] > 2000  # the whole page, figures included
    assert pixels.std() > 10.0  # not blank
    assert any(m[0] == "error" for m in results["bad"][0])


def test_the_gallery_page_shows_what_its_commands_make():
    from conftest import ROOT

    from spinbeam.cli import build_parser

    text = (ROOT / "docs" / "gallery.md").read_text(encoding="utf-8")
    commands = re.findall(r"```bash\n(spinbeam [^\n]+)\n```", text)
    images = re.findall(r"!\[[^\]]*\]\((gallery/[^)]+)\)", text)
    assert len(commands) >= 8 and len(images) >= 7
    parser = build_parser()
    for command in commands:  # every command parses as the spinbeam command would
        import shlex

        parser.parse_args(shlex.split(command)[1:])
    for image in images:
        assert (ROOT / "docs" / image).is_file(), image
