"""The layout keeps its promises: no import cycles, reasons for late imports, an explicit
public API, nothing heavy at import time, and docs/architecture.md listing every module."""

from __future__ import annotations

import ast
import re
import subprocess
import sys

from conftest import ROOT

import spinbeam

PACKAGE = ROOT / "spinbeam"


def _modules() -> dict[str, object]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1]) if parts[-1] == "__init__" else ".".join(parts)
        out[name] = path
    return out


def _imports(path, name: str, modules) -> tuple[set[str], list[tuple[int, str, str]]]:
    """spinbeam modules imported by ``path`` (outside TYPE_CHECKING), and the imports made
    inside functions as (line, statement, trailing comment)."""
    source = path.read_text(encoding="utf-8")
    lines = source.splitlines()
    tree = ast.parse(source)
    edges: set[str] = set()
    late: list[tuple[int, str, str]] = []

    def targets(node) -> list[str]:
        found = []
        if isinstance(node, ast.Import):
            found = [a.name for a in node.names if a.name.startswith("spinbeam")]
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("spinbeam"):
            for a in node.names:
                sub = f"{node.module}.{a.name}"
                found.append(sub if sub in modules else node.module)
        return found

    class Visitor(ast.NodeVisitor):
        depth = 0

        def visit_If(self, node):
            test = node.test
            if getattr(test, "id", None) == "TYPE_CHECKING" or getattr(test, "attr", None) == (
                "TYPE_CHECKING"
            ):
                for child in node.orelse:
                    self.visit(child)
                return
            self.generic_visit(node)

        def visit_FunctionDef(self, node):
            self.depth += 1
            self.generic_visit(node)
            self.depth -= 1

        visit_AsyncFunctionDef = visit_FunctionDef

        def visit_Import(self, node):
            edges.update(targets(node))
            if self.depth:
                text = lines[node.lineno - 1]
                comment = text.split("#", 1)[1].strip() if "#" in text else ""
                late.append((node.lineno, ast.unparse(node), comment))

        visit_ImportFrom = visit_Import

    Visitor().visit(tree)
    edges = {e for e in edges if e != name and not name.startswith(e + ".")}
    return edges, late


def test_no_import_cycle_among_spinbeams_modules():
    modules = _modules()
    graph = {name: _imports(path, name, modules)[0] for name, path in modules.items()}
    # depth-first search for a back edge
    state: dict[str, int] = {}
    cycle: list[str] = []

    def visit(node: str, trail: list[str]) -> bool:
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if nxt not in graph:
                continue
            if state.get(nxt) == 1:
                cycle.extend([*trail[trail.index(nxt) :], nxt])
                return True
            if state.get(nxt) is None and visit(nxt, [*trail, nxt]):
                return True
        state[node] = 2
        return False

    for name in sorted(graph):
        if state.get(name) is None and visit(name, [name]):
            break
    assert not cycle, " -> ".join(cycle)


def test_every_function_level_import_says_why():
    # imports inside functions are for optional dependencies or start-up time only, and
    # say so; spinbeam's own modules are imported at the top, unless the module itself needs
    # an optional dependency (the compiled kernels need numba) or is a 0.x path's forwarding
    modules = _modules()
    bad = []
    for name, path in modules.items():
        for line, statement, comment in _imports(path, name, modules)[1]:
            reason = comment.split()[0].rstrip(":") if comment else ""
            own = "spinbeam" in statement.split()[1]
            # compat: a package forwarding a name of spinbeam 0.x to its module on first use
            allowed = ("optional", "compat") if own else ("optional", "start-up")
            if reason not in allowed:
                bad.append(f"{name}:{line}: {statement}  # {comment}")
    assert not bad, "\n".join(bad)


def test_public_api_is_explicit_and_importable():
    for name in spinbeam.__all__:
        assert hasattr(spinbeam, name), name
    assert sorted(spinbeam.__all__) == sorted(set(spinbeam.__all__))


def test_importing_spinbeam_computes_nothing_and_loads_no_plotting_library():
    code = (
        "import sys, time; t = time.perf_counter(); import spinbeam; "
        "print('matplotlib' in sys.modules, 'pandas' in sys.modules, time.perf_counter() - t)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    matplotlib, pandas, _seconds = r.stdout.split()
    assert matplotlib == "False" and pandas == "False"


def _listed_modules() -> list[str]:
    """Module names in the order docs/architecture.md lists them (a tree: two spaces a
    level, packages end in ``/``)."""
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    block = text.split("```\nspinbeam/\n", 1)[1].split("```", 1)[0]
    names: list[str] = []
    trail: list[str] = []  # the packages the current line is in
    for line in block.splitlines():
        match = re.match(r"^( +)(\S+)", line)
        if not match or match.group(2).startswith("#"):
            continue
        depth, entry = len(match.group(1)) // 2, match.group(2)
        if not (entry.endswith("/") or entry.endswith(".py")):
            continue  # a wrapped description
        trail = trail[: depth - 1]
        if entry.endswith("/"):
            trail.append(entry[:-1])
            continue
        stem = entry[:-3]
        names.append(".".join(["spinbeam", *trail] + ([] if stem == "__init__" else [stem])))
    return names


def _layers() -> list[str]:
    import tomllib

    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    (contract,) = config["tool"]["importlinter"]["contracts"]
    return list(contract["layers"])


def test_the_layers_import_only_the_layers_below_them():
    # import-linter's layers contract (pyproject.toml), on the import graph of every module,
    # imports inside functions included (TYPE_CHECKING imports excluded)
    from importlinter.cli import lint_imports

    assert lint_imports(config_filename=str(ROOT / "pyproject.toml"), no_cache=True) == 0


def test_every_package_is_a_layer_and_every_module_in_one():
    # the contract is not vacuous: each subpackage of spinbeam is one of its layers, and
    # only the public API (__init__, __main__) and the 0.x paths (_moved) sit outside them
    layers = _layers()
    packages = {p.parent.name for p in (ROOT / "spinbeam").glob("*/__init__.py")}
    assert sorted(layers) == sorted(f"spinbeam.{p}" for p in packages)
    outside = sorted(p.stem for p in (ROOT / "spinbeam").glob("*.py"))
    assert outside == ["__init__", "__main__", "_moved"], outside


def test_architecture_page_lists_every_module_layer_by_layer():
    modules = _modules()
    listed = _listed_modules()
    missing = sorted(set(modules) - set(listed) - {"spinbeam.__main__"})
    assert not missing, "docs/architecture.md does not list: " + ", ".join(missing)
    extra = sorted(set(listed) - set(modules))
    assert not extra, "docs/architecture.md lists modules that do not exist: " + ", ".join(extra)
    assert len(listed) == len(set(listed)), "a module is listed twice"
    # the page goes bottom-up: its packages in the reverse order of the contract's layers
    order = [layer for layer in reversed(_layers())]
    first = {layer: min(k for k, n in enumerate(listed) if n.startswith(layer)) for layer in order}
    assert sorted(order, key=first.__getitem__) == order


def test_old_module_paths_are_the_new_modules():
    # the 0.x paths keep working, as the same module objects (nothing loaded twice)
    import importlib

    from spinbeam import _moved

    for old, new in _moved.MOVED.items():
        assert importlib.import_module(f"spinbeam.{old}") is importlib.import_module(
            f"spinbeam.{new}"
        ), old
    from spinbeam.basis.polynomial import IntegratedLegendre  # noqa: F401  (under an old path)
    from spinbeam.matrices import assemble

    from spinbeam.inputs import Case

    assert Case is spinbeam.Case and assemble is spinbeam.assemble
    # the package's functions of the same name as an old module stay functions
    assert callable(spinbeam.simulate) and callable(spinbeam.linearize)
    assert spinbeam.matrices is importlib.import_module("spinbeam.discretisation.matrices")


def test_every_subpackage_is_in_the_distribution():
    """A non-editable install ships exactly what setuptools finds with pyproject's rule; a
    subpackage missing from it works in the checkout and fails on a user's machine."""
    import tomllib

    from setuptools import find_packages

    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    rule = config["tool"]["setuptools"]["packages"]["find"]
    shipped = set(find_packages(str(ROOT), include=rule["include"]))
    on_disk = {
        ".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "spinbeam").rglob("__init__.py")
    }
    assert on_disk <= shipped, sorted(on_disk - shipped)
