"""Path selectors: per-segment globs, ``**``, innermost matches, suggestions."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from adsl.checks.select import PathIndex, SelectorError, match_path

PATHS = [
    "room/floor",
    "room/table/top",
    "room/table/legs/leg_1",
    "room/table/legs/leg_2",
    "room/chair/leg_1",
    "lamp",
]


@pytest.fixture
def index():
    return PathIndex(PATHS, label="Scene")


@pytest.mark.parametrize(
    "selector, expected",
    [
        ("room/floor", ["room/floor"]),
        ("room/table/legs/leg_*", ["room/table/legs/leg_1", "room/table/legs/leg_2"]),
        ("**/leg_1", ["room/table/legs/leg_1", "room/chair/leg_1"]),
        ("room/*/leg_1", ["room/chair/leg_1"]),
        ("room/**/leg_?", ["room/table/legs/leg_1", "room/table/legs/leg_2", "room/chair/leg_1"]),
        ("room/table", ["room/table"]),
        ("room/*", ["room/floor", "room/table", "room/chair"]),
        ("lamp", ["lamp"]),
        ("**", PATHS),  # innermost only: every leaf
        ("room/**", PATHS[:5]),
        ("room/table/**", ["room/table/top", "room/table/legs/leg_1", "room/table/legs/leg_2"]),
        ("room/table/legs/leg_[2]", ["room/table/legs/leg_2"]),
        ("/room//floor/", ["room/floor"]),
        ("scene/room/floor", ["room/floor"]),  # the root's label may prefix paths
    ],
)
def test_selection(index, selector, expected):
    assert [n.path for n in index.select(selector)] == expected


def test_container_nodes_carry_their_leaves(index):
    (table,) = index.select("room/table")
    assert [PATHS[i] for i in table.leaves] == PATHS[1:4]


def test_no_match_lists_closest_paths(index):
    with pytest.raises(SelectorError) as exc:
        index.select("room/tabel/top")
    assert "room/table/top" in exc.value.closest
    assert "closest paths: room/table/top" in str(exc.value)
    with pytest.raises(SelectorError) as exc:
        index.select("legg_2")
    assert "room/table/legs/leg_2" in exc.value.closest


def test_glob_is_case_sensitive_and_per_segment(index):
    with pytest.raises(SelectorError):
        index.select("ROOM/floor")
    assert [n.path for n in index.select("room*")] == ["room"]  # '*' never crosses '/'
    assert not match_path("room/*", "room/table/top")


def test_empty_selector_is_an_error(index):
    with pytest.raises(SelectorError, match="empty selector"):
        index.select("/")


names = st.text(alphabet="abc_1", min_size=1, max_size=4)
paths = st.lists(names, min_size=1, max_size=4).map("/".join)


@pytest.mark.slow
@given(paths)
def test_a_path_matches_itself_and_double_star(path):
    assert match_path(path, path)
    assert match_path("**", path)
    assert match_path("**/" + path.rsplit("/", 1)[-1], path)
    assert match_path(path.split("/")[0] + "/**", path)


@given(paths, paths)
def test_star_matches_exactly_one_segment(a, b):
    segs = b.split("/")
    pattern = "/".join("*" for _ in segs)
    assert match_path(pattern, b)
    assert match_path(pattern, a) == (a.count("/") == b.count("/"))


@pytest.mark.slow
@given(st.lists(paths, min_size=1, max_size=8, unique=True))
def test_double_star_selects_disjoint_innermost_nodes(path_list):
    leaves = [p for p in path_list if not any(q.startswith(p + "/") for q in path_list)]
    index = PathIndex(leaves)
    nodes = index.select("**")
    seen = [i for n in nodes for i in n.leaves]
    assert sorted(seen) == list(range(len(leaves)))  # each leaf exactly once


def test_dot_and_the_root_label_select_the_whole_asset(index):
    for selector in (".", "Scene", "scene", "./"):
        (node,) = index.select(selector)
        assert node.path == "Scene" and node.leaves == tuple(range(len(PATHS)))
    assert [n.path for n in index.select("./lamp")] == ["lamp"]
    (node,) = PathIndex(["a", "b"]).select(".")  # an unlabelled root is named '.'
    assert node.path == "." and node.leaves == (0, 1)
    # a part that really has the label's name wins over the whole asset
    assert [n.path for n in PathIndex(["scene", "b"], label="Scene").select("scene")] == ["scene"]
