"""Bounds, anchors, support, placement and repeated layouts, with their errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adsl import *
from adsl.evaluate import evaluate


def close(a, b, tol=1e-9):
    np.testing.assert_allclose(np.asarray(a, float), np.asarray(b, float), atol=tol)


# -- axes helpers -------------------------------------------------------------------
def test_language_axis_helpers():
    close(parse_axis("-y"), [0, -1, 0])
    close(parse_axis((0, 0, 5)), [0, 0, 1])
    assert unsigned_axis_name("-z") == "z" and unsigned_axis_name("X") == "x"
    assert axis_index("+y") == 1 and axis_index("z") == 2
    close(as_vec3([1, 2, 3]), [1, 2, 3])
    close(P(1, 2, 3), [1, 2, 3])
    close(P((1, 2, 3)), [1, 2, 3])
    close(T(), np.eye(4))
    with pytest.raises(ValueError, match="did you mean"):
        parse_axis("+zz")
    with pytest.raises(ValueError, match="non-zero"):
        parse_axis((0, 0, 0))
    with pytest.raises(ValueError, match="3 numbers"):
        as_vec3([1, 2])
    with pytest.raises(ValueError, match="finite"):
        as_vec3([1, 2, float("inf")])
    with pytest.raises(ValueError, match="one of"):
        unsigned_axis_name("--x")


# -- bounds and anchors -----------------------------------------------------------------
def test_language_anchor_grammar():
    box = Cube((2, 4, 6))
    close(shape_anchor(box), [0, 0, 0])
    close(shape_anchor(box, "top"), [0, 0, 3])
    close(shape_anchor(box, "top_left_front"), [-1, -2, 3])
    close(shape_anchor(box, "left front top"), [-1, -2, 3])
    close(shape_anchor(box, "Right-Back"), [1, 2, 0])
    close(shape_anchor(box, "centre"), [0, 0, 0])
    with pytest.raises(ValueError, match="unknown token 'up'"):
        shape_anchor(box, "up")
    with pytest.raises(ValueError, match="names both 'left' and 'right'"):
        shape_anchor(box, "left_right")
    with pytest.raises(TypeError, match="must be a string"):
        shape_anchor(box, 3)
    with pytest.raises(ValueError, match="did you mean 'bottom'"):
        shape_anchor(box, "botom")


def test_language_bounds_queries_and_empty():
    shape = Cube((2, 1, 1), center=(1, 0, 0))
    close(shape_min(shape), [0, -0.5, -0.5])
    close(shape_max(shape), [2, 0.5, 0.5])
    close(shape_size(shape), [2, 1, 1])
    close(shape_center(shape), [1, 0, 0])
    lo, _hi = shape_aabb(shape)
    lo[0] = 99  # results are fresh arrays
    assert shape_min(shape)[0] == 0
    with pytest.raises(ValueError, match="has no geometry"):
        shape_aabb(Asset("empty"))
    with pytest.raises(ValueError, match="has no geometry"):
        shape_support(Asset("empty"), "+z")
    with pytest.raises(TypeError, match="must be an Asset"):
        shape_center((1, 2, 3))
    assert evaluate(boolean_difference(Cube(1), Cube(2))).parts == ()


def test_language_support_ties_and_directions():
    box = Cube((2, 2, 2))
    close(shape_support(box, "+z"), [0, 0, 1])  # centre of the top face
    close(shape_support(box, (1, 1, 0)), [1, 1, 0])  # middle of the vertical edge
    rod = Cylinder(0.5, (0, 0, 0), (0, 0, 2))
    close(shape_support(rod, "+x"), [0.5, 0, 1])  # mid-height, not the p1 rim
    close(shape_support(rod, "+z"), [0, 0, 2])
    lo, hi = shape_bounds_along(Sphere(1, center=(1, 0, 0)), (1, 0, 0))
    assert (lo, hi) == pytest.approx((0, 2))
    assert shape_extent_along(box, (1, 1, 1)) == pytest.approx(2 * math.sqrt(3))
    pair = concat_shapes([Cube(1, center=(-2, 0, 0)), Cube(1, center=(2, 0, 0))])
    close(shape_support(pair, "+z"), [0, 0, 0.5])  # both tops touch the plane: their middle
    ring = boolean_difference(Cylinder(1, height=1), Cylinder(0.5, height=2))
    assert shape_bounds_along(ring, "+x")[1] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="direction must be a non-zero"):
        shape_support(box, (0, 0, 0))


def test_language_articulated_parts_count_for_bounds_and_layout():
    box = Asset("box")
    box.attach_part("body", Cube((1, 1, 0.5), center=(0, 0, 0.25)))
    box.attach_part("lid", Cube((1, 1, 0.02), center=(0, 0, 0.51)))
    box.revolute("lid", axis="-x", origin=(0, 0.5, 0.5), limit=(0, 2), initial=math.pi / 2)
    assert shape_max(box)[2] == pytest.approx(1.5)  # open lid stands up on its hinge
    placed = place_on_axis(box, 2.0, "-z")
    assert shape_max(placed)[2] == pytest.approx(2.0)
    assert evaluate(placed).part("lid").bounds[1][2] == pytest.approx(2.0)


# -- placement ----------------------------------------------------------------------
def test_language_align_centers():
    a, b = Cube(1, center=(5, 5, 5)), Cube(2, center=(1, 2, 3))
    close(shape_center(align_centers(a, b)), [1, 2, 3])
    close(shape_center(align_centers(a, b, axes="xz")), [1, 5, 3])
    close(shape_center(align_centers(a, b, axes=("-y",))), [5, 2, 5])
    close(shape_center(align_centers(a, (0, 0, 0), axes="z")), [5, 5, 0])
    with pytest.raises(ValueError, match="axes"):
        align_centers(a, b, axes="xw")


def test_language_align_anchors():
    a, b = Cube(1), Cube((2, 2, 2), center=(0, 0, 1))
    moved = align_anchors(a, b, "bottom", "top")
    close(shape_min(moved), [-0.5, -0.5, 2])
    close(shape_min(align_anchors(a, b, "bottom")), [-0.5, -0.5, -0.5 + 0.5])  # same token on b
    close(shape_anchor(align_anchors(a, (1, 2, 3), "left_front_bottom"), "left_front_bottom"), [1, 2, 3])
    close(shape_center(align_anchors(a, b, "center", offset=(0, 0, 3))), [0, 0, 4])
    with pytest.raises(TypeError, match="target_anchor applies to an Asset"):
        align_anchors(a, (0, 0, 0), "top", "bottom")
    with pytest.raises(ValueError, match="target_anchor 'tpo'"):
        align_anchors(a, b, "bottom", "tpo")
    with pytest.raises(TypeError, match="3 numbers"):
        align_anchors(a, "table", "bottom")


def test_language_place_on_axis():
    base = Cube((2, 2, 1), center=(0, 0, 0.5))
    item = Cube(0.5, center=(3, 4, 0))
    on_top = place_on_axis(item, base, "+z", gap=0.1)
    close(shape_min(on_top), [2.75, 3.75, 1.1])  # x and y untouched
    left = place_on_axis(item, base, "-x")
    assert shape_max(left)[0] == pytest.approx(-1.0)
    close(shape_min(place_on_axis(item, 5, "z")), [2.75, 3.75, 5])
    close(shape_max(place_on_axis(item, np.float32(2.0), "-y")), [3.25, 2.0, 0.25])
    with pytest.raises(ValueError, match="gap must be >= 0"):
        place_on_axis(item, base, "+z", gap=-1)
    with pytest.raises(ValueError, match="axis must be one of"):
        place_on_axis(item, base, "up")
    with pytest.raises(TypeError, match="target must be an Asset or a coordinate"):
        place_on_axis(item, "floor")


def test_language_offset_from():
    ref = Cube(1, center=(1, 1, 1))
    item = Cube(0.2, center=(9, 9, 9))
    close(shape_center(offset_from(item, ref, (0.5, None, 0))), [1.5, 9, 1])
    close(shape_center(offset_from(item, None, (1, 2, 3))), [1, 2, 3])
    close(shape_center(offset_from(item, (None, 0, 0), (1, 1, 1))), [9, 1, 1])
    with pytest.raises(ValueError, match="offset must have 3 entries"):
        offset_from(item, ref, (1, 2))


# -- repeated layouts --------------------------------------------------------------------
def test_language_distribute_and_stack():
    shapes = [Cube(0.2, center=(0, i, 0)) for i in range(3)]
    row = distribute_along_axis(shapes, "+x", 0.5)
    assert list(row.parts) == ["part_0", "part_1", "part_2"] and row.label == "Axis Layout"
    close([shape_center(p) for p in row.parts.values()], [[0, 0, 0], [0.5, 1, 0], [1.0, 2, 0]])
    back = distribute_along_axis(shapes, "-x", 1)
    assert shape_center(back.part_2)[0] == pytest.approx(-2)
    pile = stack_shapes([Cube((1, 1, 0.1)), Sphere(0.2, center=(3, 0, 0)), Cube(0.3)], "+z", gap=0.05)
    z = [shape_aabb(p) for p in pile.parts.values()]
    assert z[1][0][2] == pytest.approx(0.1) and z[2][0][2] == pytest.approx(0.1 + 0.4 + 0.05)
    assert shape_center(pile.part_1)[0] == pytest.approx(3)  # only the stacking axis moves
    down = stack_shapes([Cube(1), Cube(1)], "-z")
    assert shape_max(down.part_1)[2] == pytest.approx(-0.5)
    assert len(stack_shapes([]).parts) == 0
    with pytest.raises(ValueError, match="spacing must be >= 0"):
        distribute_along_axis(shapes, "+x", -1)
    with pytest.raises(ValueError, match="gap must be >= 0"):
        stack_shapes(shapes, gap=-0.1)
    with pytest.raises(TypeError, match="list of Assets"):
        stack_shapes(Cube(1))
    for shape in shapes:  # inputs never move
        assert shape_center(shape)[0] == 0


def test_language_rotated_sphere_stacked_on_slab_touches():
    slab = Cube((1, 1, 0.1))
    egg = rotate_shape(scale_shape(Sphere(0.2), (1, 1, 2)), "+x", 45)
    pile = stack_shapes([slab, egg])
    assert shape_min(pile.part_1)[2] == pytest.approx(0.05)
    mesh = evaluate(pile).part("part_1")
    assert mesh.vertices[:, 2].min() - 0.05 <= mesh.deviation + 1e-12


def test_language_grid_shapes():
    cells = grid_shapes([Cube(0.1) for _ in range(6)], rows=2, cols=3, spacing=(1, 2))
    centers = [shape_center(p) for p in cells.parts.values()]
    close(centers, [[-1, 1, 0], [0, 1, 0], [1, 1, 0], [-1, -1, 0], [0, -1, 0], [1, -1, 0]])
    col = grid_shapes([Cube(0.1) for _ in range(4)], rows=2, cols=2, order="column-major")
    close(shape_center(col.part_1), [-0.5, -0.5, 0])
    xz = grid_shapes([Cube(0.1, center=(0, 5, 0)) for _ in range(2)], spacing=1, plane="xz", center=(0, 1, 2))
    close(shape_center(xz.part_0), [-0.5, 1, 2])  # third coordinate comes from center
    auto = grid_shapes([Cube(0.1) for _ in range(5)], cols=2)
    assert shape_center(auto.part_4)[1] == pytest.approx(-1)  # 3 rows, the last one partial
    with pytest.raises(ValueError, match="hold 4 shapes"):
        grid_shapes([Cube(0.1) for _ in range(5)], rows=2, cols=2)
    with pytest.raises(ValueError, match="plane must name two different axes"):
        grid_shapes([Cube(0.1)], plane="xx")
    with pytest.raises(ValueError, match="order must be"):
        grid_shapes([Cube(0.1)], order="diagonal")
    with pytest.raises(ValueError, match="rows must be a positive whole number"):
        grid_shapes([Cube(0.1)], rows=0)


def test_language_radial_shapes_conventions():
    def centers(axis, n=4, **kw):
        ring = radial_shapes([Cube(0.1) for _ in range(n)], 1.0, axis, **kw)
        return [shape_center(p) for p in ring.parts.values()]

    close(centers("+z"), [[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]])
    close(centers("-z")[1], [0, -1, 0])  # a negated axis reverses the sweep
    close(centers("+x")[:2], [[0, 1, 0], [0, 0, 1]])
    close(centers("+y")[:2], [[0, 0, 1], [1, 0, 0]])
    close(centers("+z", n=3, sweep=180), [[1, 0, 0], [0, 1, 0], [-1, 0, 0]])  # both ends
    close(centers("+z", n=1, start_angle=90), [[0, 1, 0]])
    rods = [Cube((0.4, 0.02, 0.02)) for _ in range(2)]
    plain = radial_shapes(rods, 0.5, sweep=90, rotation_offset=45)
    close(shape_size(plain.part_1), [0.4, 0.02, 0.02])  # offset ignored without rotation
    turned = radial_shapes(rods, 0.5, sweep=90, rotate_with_layout=True)
    close(shape_size(turned.part_1), [0.02, 0.4, 0.02])
    with pytest.raises(ValueError, match="radius must be >= 0"):
        radial_shapes(rods, -1)
    with pytest.raises(ValueError, match="axis must be a cardinal"):
        radial_shapes(rods, 1, axis=(1, 1, 0))


def test_language_link_color():
    a = Asset("a")
    a.attach_part("s", Sphere(1, color=(1, 0, 0), alpha=0.5))
    assert get_link_rgba(a) == (1, 0, 0, 0.5)
    assert set_link_color(a, (0, 0, 1)) is a
    assert a.get_link_rgba() == (0, 0, 1, 1.0)
    assert Asset("e").get_link_rgba() == (0.7, 0.7, 0.7, 1.0)
    with pytest.raises(TypeError, match="alpha"):
        a.set_link_color((1, 1, 1), alpha=None)
    with pytest.raises(ValueError, match="channels"):
        a.set_link_color((2, 0, 0))
