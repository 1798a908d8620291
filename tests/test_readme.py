"""The README's program runs and is what it claims: a desk that passes the default checks."""

import re
from pathlib import Path

import pytest

from adsl.checks import default_checks
from adsl.evaluate import evaluate

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_program_builds_a_clean_desk():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README shows at least one program"
    for block in blocks:
        namespace: dict = {}
        exec(compile(block, "README.md", "exec"), namespace)  # our own file, not untrusted input
        scene = evaluate(namespace["scene"])
        report = default_checks(scene)
        assert report.passed, report.summary
        assert sorted(p.path for p in scene.parts) == ["leg_1", "leg_2", "leg_3", "leg_4", "top"]


# -- the README in step with the code --------------------------------------------------
def _tools_table() -> list[str]:
    """The first cells of the README's tools table."""
    section = README.read_text(encoding="utf-8").split("### Tools", 1)[1].split("\n\n", 2)[1]
    return [row.split("|")[1] for row in section.splitlines() if row.startswith("| `")]


@pytest.mark.slow
async def test_every_signature_in_the_tools_table_is_the_tools_own(tmp_path):
    from mcp import Client

    from adsl_mcp.config import ServerConfig
    from adsl_mcp.server import build_server

    server = build_server(ServerConfig(workspace=tmp_path))
    try:
        async with Client(server) as c:
            tools = {t.name: t.input_schema for t in (await c.list_tools()).tools}
    finally:
        server.adsl_app.close()
    signatures = [m for cell in _tools_table() for m in re.findall(r"`([a-z_]+)\(([^)]*)\)`", cell)]
    assert len(signatures) >= 9, signatures
    for name, args in signatures:
        schema = tools[name]
        actual = [p if p in schema.get("required", []) else f"{p}?" for p in schema.get("properties", {})]
        written = [a.strip() for a in args.split(",") if a.strip()]
        assert written == actual, f"README writes {name}({args}); the tool takes {name}({', '.join(actual)})"


def test_the_export_formats_are_the_ones_export_asset_takes():
    from adsl_mcp.app import EXPORT_FORMATS

    row = next(cell for cell in README.read_text(encoding="utf-8").splitlines() if cell.startswith("| `export_asset("))
    listed = re.findall(r"`([a-z]+)`", row.split("|")[2])
    assert listed == list(EXPORT_FORMATS)
    intro = README.read_text(encoding="utf-8").split("\n\n", 2)[1]  # the opening paragraph
    named = {f.lower() for f in re.findall(r"\b(GLB|OBJ|STL|PLY|URDF|MJCF|USD)\b", intro)}
    assert named == set(EXPORT_FORMATS), named


def test_the_examples_sentence_names_every_bundled_example():
    from adsl_mcp import docs

    text = " ".join(README.read_text(encoding="utf-8").split())
    listed = re.search(r"`adsl examples` lists the bundled examples \(([^)]*)\)", text)
    assert listed, "the README says which examples `adsl examples` lists"
    named = [n.strip().replace(" ", "_") for n in listed.group(1).split(",")]
    assert sorted(named) == sorted(docs.example_names())
