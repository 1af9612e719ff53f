"""The docs run as written: every shell command and Python snippet of README.md and
docs/*.md, in the order of its page, from an empty folder.

* ```` ```bash ```` blocks run line by line in bash (a line ending in ``\\`` continues); each
  command must exit with 0;
* ```` ```python ```` blocks run in one namespace per page, in the same folder;
* a ```` ```toml ```` block whose first line is a comment naming a file (``# study.toml``) is
  that file: it is written to the folder when the page reaches it;
* ```` ```text ```` blocks are illustrative and not run (cluster set-ups, output shown).

Two commands are not run here because CI runs them, on a fresh clone, exactly as the README
writes them (``.ci/run``): installing the package (``python -m pip install ...``) and the
test suite itself (``python -m pytest``).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT

PAGES = [
    ROOT / "README.md",
    *sorted((ROOT / "docs").glob("*.md")),
    *sorted((ROOT / "docs" / "tutorials").glob("*.md")),
    *sorted((ROOT / "docs" / "api").glob("*.md")),
]
#: MyST directives (```{toctree}, ```{eval-rst}): read by the site's build, not run here
DIRECTIVE = re.compile(r"\{[\w-]+\}")
FENCE = re.compile(r"^```(\{[\w-]+\}|\w*)\n(.*?)^```", re.S | re.M)
#: Run by CI itself (see the module docstring).
CI_RUNS = (
    re.compile(r"^python -m pip install [^&;]*(&&\s*)?"),
    re.compile(r"^python -m pytest.*$"),
)
#: Languages of blocks that are not code to run.
SHOWN = ("text", "", "console-output")


def blocks(page: Path) -> list[tuple[str, str, int]]:
    """(language, body, line) of every fenced block of ``page``, in order."""
    text = page.read_text(encoding="utf-8")
    out = []
    for match in FENCE.finditer(text):
        line = text.count("\n", 0, match.start()) + 1
        out.append((match.group(1), match.group(2), line))
    return out


def commands(body: str) -> list[str]:
    """The shell commands of a bash block: continuation lines joined, CI's own removed."""
    joined = re.sub(r"\\\n\s*", " ", body)
    out = []
    for line in joined.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        for pattern in CI_RUNS:
            line = pattern.sub("", line).strip()
        if line:
            out.append(line)
    return out


def _environment() -> dict[str, str]:
    env = dict(os.environ)
    bin_dir = str(Path(sys.executable).parent)  # the `spinbeam` entry point of this env
    env["PATH"] = bin_dir + os.pathsep + env.get("PATH", "")
    env.setdefault("MPLBACKEND", "Agg")
    return env


def _runnable(page: Path) -> bool:
    return any(
        (lang not in SHOWN and lang != "toml" and not DIRECTIVE.fullmatch(lang))
        or _file_block(lang, body)
        for lang, body, _ in blocks(page)
    )


def _file_block(lang: str, body: str) -> str | None:
    """The file a toml block is, if its first line names one (``# study.toml``)."""
    if lang != "toml":
        return None
    first = body.splitlines()[0] if body.strip() else ""
    match = re.fullmatch(r"#\s*([\w.-]+\.toml)\s*", first)
    return match.group(1) if match else None


@pytest.mark.slow
@pytest.mark.parametrize("page", [p for p in PAGES if _runnable(p)], ids=lambda p: p.name)
def test_every_command_and_snippet_of_the_page_runs(page, tmp_path, monkeypatch):
    env = _environment()
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__docs__"}
    for lang, body, line in blocks(page):
        where = f"{page.relative_to(ROOT)}:{line}"
        name = _file_block(lang, body)
        if name is not None:
            (tmp_path / name).write_text(body, encoding="utf-8")
        elif lang == "bash":
            for command in commands(body):
                r = subprocess.run(
                    ["bash", "-e", "-o", "pipefail", "-c", command],
                    cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600,
                )  # fmt: skip
                assert r.returncode == 0, f"{where}: {command}\n{r.stdout}\n{r.stderr}"
        elif lang == "python":
            import matplotlib

            matplotlib.use("Agg")
            code = compile(body, where, "exec")
            exec(code, namespace)
        elif lang not in SHOWN and lang != "toml" and not DIRECTIVE.fullmatch(lang):
            raise AssertionError(f"{where}: a ```{lang} block: fence it as bash, python or text")


def test_every_block_is_of_a_known_kind():
    for page in PAGES:
        for lang, body, line in blocks(page):
            known = lang in ("bash", "python", "toml", *SHOWN) or DIRECTIVE.fullmatch(lang)
            assert known, f"{page.name}:{line}: ```{lang}"
            if lang == "bash":
                for command in commands(body):
                    # a command that cannot run here belongs in a text block
                    assert "HOST" not in command and "10.1.2.3" not in command, (
                        f"{page.name}:{line}: {command}"
                    )
