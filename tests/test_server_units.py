"""Plain functions behind the tools: edits, selectors, anchors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from adsl_mcp.app import UserError, apply_edits
from adsl_mcp.summaries import anchors, glob_match

text = st.text(alphabet="abc \n()=", min_size=0, max_size=60)


@given(prefix=text, suffix=text, new=text)
def test_an_edit_that_matches_once_round_trips(prefix, suffix, new):
    marker = "<<edit-me>>"
    source = prefix + marker + suffix
    edited = apply_edits(source, [{"old": marker, "new": new}])
    assert edited == prefix + new + suffix
    if new and sum(edited.startswith(new, i) for i in range(len(edited))) == 1:
        assert apply_edits(edited, [{"old": new, "new": marker}]) == source


@given(source=text, old=st.text(alphabet="abc", min_size=1, max_size=3))
def test_an_edit_that_does_not_match_once_is_refused_with_its_count(source, old):
    count = sum(source.startswith(old, i) for i in range(len(source)))  # overlapping matches count
    if count == 1:
        return
    with pytest.raises(UserError, match=f"edits\\[0\\].old .*match count {count}"):
        apply_edits(source, [{"old": old, "new": "x"}])


def test_overlapping_matches_are_ambiguous():
    with pytest.raises(UserError, match="match count 2"):
        apply_edits("x = a === b", [{"old": "==", "new": "!="}])


def test_an_ambiguous_edit_names_the_lines_it_matches():
    source = "a = Cube(1)\nb = 2\nc = Cube(1)\n"
    with pytest.raises(UserError, match=r"matches at lines 1, 3 of the program \(match count 2\)"):
        apply_edits(source, [{"old": "Cube(1)", "new": "Cube(2)"}])


def test_edits_apply_in_order():
    assert apply_edits("a b c", [{"old": "a", "new": "b b"}, {"old": "b b b", "new": "z"}]) == "z c"


@pytest.mark.parametrize(
    "path, selector, expected",
    [
        ("table/leg_1", "table/leg_*", True),
        ("table/leg_1", "table/*", True),
        ("table/leg_1", "*", False),
        ("table/leg_1", "**", True),
        ("a/b/c/handle", "**/handle", True),
        ("a/b/c/handle", "a/**/handle", True),
        ("a/handle", "a/**/handle", True),
        ("a/b/knob", "**/handle", False),
        ("drawer_1/front", "drawer_?/front", True),
    ],
)
def test_selectors(path, selector, expected):
    assert glob_match(path, selector) is expected


@given(lo=st.tuples(*[st.floats(-10, 10)] * 3), size=st.tuples(*[st.floats(0, 5)] * 3))
def test_anchors_lie_on_the_box_faces(lo, size):
    lo = np.array(lo)
    hi = lo + np.array(size)
    a = anchors(lo, hi)
    for name, axis, value in [
        ("bottom", 2, lo[2]),
        ("top", 2, hi[2]),
        ("left", 0, lo[0]),
        ("right", 0, hi[0]),
        ("front", 1, lo[1]),
        ("back", 1, hi[1]),
    ]:
        point = np.array(getattr(a, name))
        assert point[axis] == pytest.approx(value, abs=1e-4)
        others = [i for i in range(3) if i != axis]
        assert np.allclose(point[others], ((lo + hi) / 2)[others], atol=1e-4)


def test_scene_cache_respects_its_byte_budget(tmp_path, monkeypatch):
    import trimesh

    from adsl.scene import Scene
    from adsl_mcp.scene_memory import SceneMemory

    memory = SceneMemory(scene_bytes=1000)
    box = Scene.from_meshes({"box": trimesh.creation.box()})  # 8 vertices + 12 triangles: 480 bytes
    for v in range(1, 5):
        memory.remember(("a", v), box)
    assert memory.scenes() == [("a", 3), ("a", 4)]  # 960 bytes fit, 1440 would not
    memory.remember(("big", 1), Scene.from_meshes({"s": trimesh.creation.icosphere(3)}))
    assert memory.scenes() == [("big", 1)]  # the newest always stays
