"""The derived-value cache (adsl.derived): every mutation invalidates, copies never share."""

from __future__ import annotations

import numpy as np
import pytest

from adsl import derived
from adsl.core import (
    Asset,
    Cube,
    Sphere,
    boolean_difference,
    rotate_shape,
    scale_shape,
    set_density,
    shape_aabb,
    transform_shape,
    translate_shape,
)
from adsl.csg import boolean_solid
from adsl.evaluate import evaluate
from adsl.tessellation import DEFAULT_TOLERANCE
from adsl.walks import iter_nodes


def _tree() -> Asset:
    """root / holder / b (a boolean) whose base operand has a part and a joint."""
    base = Cube(1.0)
    base.attach_part("extra", Cube(0.2, center=(0.6, 0, 0)))
    base.attach_joint("j", Cube(0.2, center=(0, 0.6, 0)), joint_type="revolute", axis=(0, 0, 1), limit=(-1, 1))
    root = Asset("root")
    holder = root.attach_part("holder", Asset("holder"))
    holder.attach_part("b", boolean_difference(base, Sphere(0.3)))
    return root


def _base(root: Asset) -> Asset:
    return root.holder.b.base


# Every public way to edit a tree in place, applied to a boolean's operand deep in the tree.
MUTATORS = {
    "attach_part": lambda r: _base(r).attach_part("more", Cube(0.2, center=(0, 0, 0.8))),
    "detach_part": lambda r: _base(r).detach_part("extra"),
    "detach_joint": lambda r: _base(r).detach_joint("j"),
    "revolute": lambda r: _base(r).revolute("extra", axis="z", origin=(0, 0, 0), initial=0.5),
    "prismatic": lambda r: _base(r).prismatic("extra", axis="x", limit=(0, 1), initial=0.3),
    "fixed": lambda r: r.fixed("holder"),
    "attach_joint": lambda r: _base(r).attach_joint(
        "k", Cube(0.2, center=(0, -0.7, 0)), joint_type="prismatic", axis=(0, 0, 1), limit=(0, 1), initial=0.2
    ),
    "joint_field": lambda r: setattr(_base(r).joints["j"], "initial", 0.7),
    "label": lambda r: setattr(r.holder.b, "label", "renamed"),
    "set_link_color": lambda r: _base(r).set_link_color((1, 0, 0)),
    "root_attach": lambda r: r.attach_part("far", Cube(0.1, center=(5, 5, 5))),
}


def _warm(root: Asset) -> None:
    shape_aabb(root)
    boolean_solid(root.holder.b, DEFAULT_TOLERANCE)
    evaluate(root)


def _summary(root: Asset):
    scene = evaluate(root)
    return (
        shape_aabb(root),
        [(p.path, p.color, p.vertices) for p in scene.parts],
        [(j.name, j.initial) for j in scene.joints],
        dict(scene.labels),
        boolean_solid(root.holder.b, DEFAULT_TOLERANCE).bounds(),
    )


def _same(a, b) -> None:
    box_a, parts_a, joints_a, labels_a, solid_a = a
    box_b, parts_b, joints_b, labels_b, solid_b = b
    np.testing.assert_array_equal(box_a[0], box_b[0])
    np.testing.assert_array_equal(box_a[1], box_b[1])
    assert [(p, c) for p, c, _ in parts_a] == [(p, c) for p, c, _ in parts_b]
    for (_, _, va), (_, _, vb) in zip(parts_a, parts_b, strict=True):
        np.testing.assert_array_equal(va, vb)
    assert joints_a == joints_b and labels_a == labels_b
    np.testing.assert_array_equal(solid_a, solid_b)


@pytest.mark.parametrize("name", list(MUTATORS))
def test_every_public_mutator_invalidates_bounds_solid_and_scene(name):
    mutate = MUTATORS[name]
    warmed = _tree()
    _warm(warmed)
    before = _summary(warmed)
    mutate(warmed)
    ancestors = [warmed] if name in ("fixed", "root_attach") else [warmed, warmed.holder, warmed.holder.b]
    assert all(derived.entries(n) == {} for n in ancestors)  # nothing stale can be read
    fresh = _tree()  # the same edit on a tree that never computed anything
    mutate(fresh)
    after = _summary(warmed)
    _same(after, _summary(fresh))
    changed = [
        not np.array_equal(x, y) if isinstance(x, np.ndarray) else x != y
        for x, y in zip(before[2:4], after[2:4], strict=True)
    ]
    moved = not (np.array_equal(before[0][0], after[0][0]) and np.array_equal(before[0][1], after[0][1]))
    colours = [c for _, c, _ in before[1]] != [c for _, c, _ in after[1]]
    shapes = len(before[1]) != len(after[1]) or any(
        not np.array_equal(a[2], b[2]) for a, b in zip(before[1], after[1], strict=False)
    )
    if name != "set_link_color":  # a link colour shows in exports only
        assert moved or shapes or colours or any(changed)  # the edit is visible, not just re-derived


COPIES = {
    "copy": lambda s: s.copy(),
    "translate_shape": lambda s: translate_shape(s, (1, 2, 3)),
    "rotate_shape": lambda s: rotate_shape(s, axis="z", angle=30),
    "scale_shape": lambda s: scale_shape(s, 2.0),
    "transform_shape": lambda s: transform_shape(s, np.diag([1.0, 2.0, 1.0, 1.0])),
    "set_density": lambda s: set_density(s, 700),
    "adopted": lambda s: Asset("other").attach_part("again", s),  # already parented: copied
}


@pytest.mark.parametrize("make_copy", COPIES.values(), ids=list(COPIES))
def test_a_copy_never_shares_a_cache_entry_with_its_source(make_copy):
    source = _tree()
    _warm(source)
    box_before = shape_aabb(source)
    copied = make_copy(source.holder)
    for a, b in zip(iter_nodes(source.holder), iter_nodes(copied), strict=True):
        ours, theirs = derived.entries(a), derived.entries(b)
        assert not any(v is w for v in ours.values() for w in theirs.values()), (a, sorted(theirs, key=str))
    # editing the copy leaves the source's derived values alone
    copied.attach_part("far", Cube(0.1, center=(9, 9, 9)))
    shape_aabb(copied)
    np.testing.assert_array_equal(shape_aabb(source)[1], box_before[1])
    assert derived.entries(source)  # still warm


def test_carried_entries_equal_recomputed_ones():
    source = _tree()
    _warm(source)
    for make_copy in COPIES.values():
        copied = make_copy(source.holder)
        carried = boolean_solid(copied.b, DEFAULT_TOLERANCE).bounds()
        fresh = make_copy(_tree().holder)
        recomputed = boolean_solid(fresh.b, DEFAULT_TOLERANCE).bounds()
        np.testing.assert_allclose(carried, recomputed, atol=1e-12)
        np.testing.assert_allclose(shape_aabb(copied)[0], shape_aabb(fresh)[0], atol=1e-12)
