"""Every ```python block of the DSL reference and the worked example runs on
its own, so the documentation cannot drift from the language."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "adsl" / "docs"
FENCE = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def _blocks():
    for name in ("reference.md", "example.md", "shapes.md"):
        text = (DOCS / name).read_text()
        for _i, match in enumerate(FENCE.finditer(text)):
            line = text[: match.start()].count("\n") + 2
            yield pytest.param(name, line, match.group(1), id=f"{name}:{line}")


@pytest.mark.parametrize("doc, line, code", list(_blocks()))
def test_reference_doc_block_runs(doc, line, code):
    namespace: dict = {"__name__": f"doc_{doc}_{line}"}
    exec(compile(code, f"{doc}:{line}", "exec"), namespace)  # a fresh namespace per block


def test_reference_doc_is_compact_and_complete():
    import adsl.core

    text = (DOCS / "reference.md").read_text()
    assert len(text) < 25_000  # ~6,200 tokens
    missing = [n for n in adsl.core.__all__ if n not in text and n not in ("export_glb", "export_urdf")]
    assert not missing, f"reference.md does not mention {missing}"
    assert len(list(_blocks())) >= 10


def test_shapes_doc_covers_the_profile_vocabulary():
    text = (DOCS / "shapes.md").read_text()
    for name in (
        "Polygon",
        "Circle",
        "Rectangle",
        "offset_profile",
        "profile_union",
        "profile_difference",
        "profile_intersection",
        "spline_points",
        "extrude",
        "revolve",
        "loft",
        "sweep",
        "hull",
        "wall=",
    ):
        assert f"{name}" in text, name
    assert len([b for b in _blocks() if b.values[0] == "shapes.md"]) >= 8
