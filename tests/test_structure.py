"""The shape of the code base: layering, import cycles, module size, the documented tool list."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MAX_LINES = 600


def _modules(package: str) -> dict[str, Path]:
    out = {}
    for path in sorted((ROOT / package).rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imports(name: str, path: Path, known: dict[str, Path]) -> set[str]:
    """Every module of ``known`` that ``name`` imports, at module level or inside
    a function (only ``if TYPE_CHECKING:`` blocks are left out: they never run)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skipped = {id(n) for node in ast.walk(tree)
               if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
               for n in ast.walk(node)}  # fmt: skip
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([node.module] if node.module else [])])
            for alias in node.names:  # `from adsl import derived` imports the module adsl.derived
                sub = f"{base}.{alias.name}"
                found.add(sub if sub in known else base)
    return {m for m in found if m in known and m != name}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _all_imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names.add(node.module)
    return names


@pytest.mark.slow
def test_adsl_never_imports_mcp_or_adsl_mcp():
    bad = {
        name: sorted(m for m in _all_imports(path) if m.split(".")[0] in ("mcp", "adsl_mcp"))
        for name, path in _modules("adsl").items()
    }
    assert {k: v for k, v in bad.items() if v} == {}


@pytest.mark.slow
def test_no_import_cycles_among_adsl_modules_counting_function_local_imports():
    known = _modules("adsl")
    graph = {name: _imports(name, path, known) for name, path in known.items()}
    assert _cycles(graph) == []


def test_the_cycle_finder_sees_a_function_local_back_edge(tmp_path):
    a = tmp_path / "a.py"
    b = tmp_path / "b.py"
    a.write_text("import pkg.b\n")
    b.write_text("def f():\n    from pkg import a\n")
    known = {"pkg.a": a, "pkg.b": b}
    graph = {name: _imports(name, path, known) for name, path in known.items()}
    assert _cycles(graph) == [["pkg.a", "pkg.b"]]


@pytest.mark.parametrize("package", ["adsl", "adsl_mcp"])
def test_no_module_is_over_600_lines(package):
    long = {
        name: n
        for name, path in _modules(package).items()
        if (n := len(path.read_text(encoding="utf-8").splitlines())) > MAX_LINES
    }
    assert long == {}


# Inside adsl_mcp, geometry code on program data runs only in post-processing workers: only
# the worker side imports the checks, exporters and renderer. Everyone else may import the
# pieces that touch no geometry: the constraint schema, and the image and selector helpers.
WORKER_SIDE = {"adsl_mcp.postwork"}
GEOMETRY_PACKAGES = ("adsl.checks", "adsl.export", "adsl.render")
NO_GEOMETRY = {
    "adsl.checks.schema",
    "adsl.checks.constraint_fields",
    "adsl.checks.relation_kinds",
    "adsl.checks.joint_kinds",
    "adsl.checks.physics_kinds",
    "adsl.checks.verdicts",
    "adsl.render.grid",
    "adsl.render.legend",
    "adsl.render.camera",
    "adsl.render.colors",
    "adsl.render.selection",
}


def _geometry_imports(path: Path) -> set[str]:
    """The checks, exporter and renderer modules ``path`` imports (``from adsl import render`` too)."""
    found = set(_all_imports(path))
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module == "adsl" and not node.level:
            found.update(f"adsl.{alias.name}" for alias in node.names)
    return {
        m for m in found if m not in NO_GEOMETRY and any(m == p or m.startswith(p + ".") for p in GEOMETRY_PACKAGES)
    }


def test_only_the_worker_side_of_adsl_mcp_imports_checks_exporters_and_the_renderer():
    bad = {
        name: sorted(found)
        for name, path in _modules("adsl_mcp").items()
        if name not in WORKER_SIDE and (found := _geometry_imports(path))
    }
    assert bad == {}
    assert _geometry_imports(_modules("adsl_mcp")["adsl_mcp.postwork"])  # the rule sees real imports


def test_the_geometry_import_rule_sees_a_function_local_import(tmp_path):
    module = tmp_path / "m.py"
    module.write_text(
        "def f():\n    from adsl.render import to_png\n    from adsl.render.grid import to_png\n"
        "    from adsl import export, Cube\n"
    )
    assert _geometry_imports(module) == {"adsl.render", "adsl.export"}


def test_adsl_all_is_adsl_core_all_and_names_the_real_objects():
    import adsl
    import adsl.core

    assert adsl.__all__ == adsl.core.__all__
    assert len(set(adsl.core.__all__)) == len(adsl.core.__all__)
    from adsl.export import export_glb, export_mesh, export_urdf, to_urdf

    assert (adsl.core.export_glb, adsl.core.export_mesh, adsl.core.export_urdf, adsl.core.to_urdf) == (
        export_glb,
        export_mesh,
        export_urdf,
        to_urdf,
    )
    for name in adsl.core.__all__:
        assert getattr(adsl, name) is getattr(adsl.core, name), name


def test_the_front_door_is_plain_imports_of_every_name():
    """adsl/__init__.py imports each API name from adsl.core at module level, as type
    checkers, IDEs and readers expect: no ``__getattr__``, no ``TYPE_CHECKING`` block."""
    import adsl

    tree = ast.parse((ROOT / "adsl" / "__init__.py").read_text(encoding="utf-8"))
    imported = {alias.name for node in tree.body if isinstance(node, ast.ImportFrom)
                and node.module == "adsl.core" for alias in node.names}  # fmt: skip
    assert imported == set(adsl.__all__)
    defined = {node.name for node in tree.body if isinstance(node, ast.FunctionDef)}
    assert not defined & {"__getattr__", "__dir__"}
    assert "TYPE_CHECKING" not in ast.unparse(tree)


def _documented_tools() -> set[str]:
    """Tool names in the README's tools table (first column, backticked)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("### Tools", 1)[1].split("\n\n", 2)[1]
    names: set[str] = set()
    for row in section.splitlines():
        if row.startswith("| `"):
            first = row.split("|")[1]
            names.update(re.findall(r"`([a-z_]+)", first))
    return names


@pytest.mark.slow
async def test_the_mcp_tool_list_is_exactly_the_documented_list(tmp_path):
    from mcp import Client

    from adsl_mcp.config import ServerConfig
    from adsl_mcp.server import build_server

    server = build_server(ServerConfig(workspace=tmp_path))
    try:
        async with Client(server) as c:
            listed = {t.name for t in (await c.list_tools()).tools}
    finally:
        server.adsl_app.close()
    assert listed == _documented_tools()
