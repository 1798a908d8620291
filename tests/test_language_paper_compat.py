"""Compatibility with the paper's DSL: the code of its modelling reference and its
in-context example run *unchanged* against ``from adsl.core import *``, its
signatures are accepted as written, and the geometry its prose promises holds.

The snippets below are our transcription of the paper's appendix "DSL
Definition"; they are the spec under test, so keep them verbatim. Where the
paper's reference implementation is weak (boxes of boxes, rebasing, silent
replacement) we assert our documented behaviour instead (reference.md,
"Differences from the paper's reference implementation").
"""

from __future__ import annotations

import ast
import inspect
import math

import numpy as np
import pytest

import adsl.core
from adsl.core import *
from adsl.evaluate import evaluate

PRELUDE = "from adsl.core import *\n"

DESK = """
desk = Asset("desk")
desk.attach_part("desktop", Cube((1.4, 0.7, 0.06), center=(0, 0, 0.73)))
legs = Asset("legs")
for index, position in enumerate(((-0.6, -0.25), (-0.6, 0.25), (0.6, -0.25), (0.6, 0.25)), 1):
    legs.attach_part(
        f"leg_{index}",
        Cube((0.06, 0.06, 0.7), center=(position[0], position[1], 0.35)),
    )
desk.attach_part("legs", legs)
scene = desk
"""

SPOKES = """
spokes = radial_shapes(
    [Cube((0.45, 0.015, 0.015)) for _ in range(12)],
    radius=0.225,
    axis="+z",
    rotate_with_layout=True,
)
"""

# The paper leaves `laptop`, `lid_in_closed_parent_coordinates` and `hinge_point`
# to the reader; LAPTOP_SETUP supplies them (the reference-semantics §11.4 case).
LAPTOP_SETUP = """
laptop = Asset("laptop")
laptop.attach_part("base", Cube((0.3, 0.2, 0.02), center=(0, -0.1, 0.01)))
lid_in_closed_parent_coordinates = Cube((0.3, 0.2, 0.01), center=(0, -0.1, 0.025))
hinge_point = (0, 0, 0.02)
"""
LAPTOP = """
laptop.attach_part("lid", lid_in_closed_parent_coordinates)
laptop.revolute(
    "lid", axis="-x", origin=hinge_point,
    limit=(0.0, 2.18), initial=1.83,
)
"""

EXAMPLE = """
from adsl.core import *
import numpy as np


class Book(Asset):
    def __init__(self, scale: P):
        super().__init__(label="Book")
        self.body = self.attach_part(
            "body",
            cube(scale, color=(0.6, 0.3, 0.1), alpha=0.8),
        )


class Books(Asset):
    def __init__(self, width: float, length: float, book_height: float, num_books: int):
        super().__init__(label="Books")
        rng = np.random.default_rng(7)

        def make_book() -> Asset:
            book = Book(scale=(width, length, book_height))
            book = translate_shape(
                book,
                (
                    rng.uniform(-0.05, 0.05),
                    rng.uniform(-0.05, 0.05),
                    0,
                ),
            )
            angle_degrees = rng.uniform(-15.0, 15.0)
            return rotate_shape(book, axis="+z", angle=angle_degrees)

        self.stack = self.attach_part(
            "stack",
            stack_shapes([make_book() for _ in range(num_books)], axis="z"),
        )


class Table(Asset):
    def __init__(self, top_scale: P, leg_scale: P):
        super().__init__(label="Table")

        # Put the feet on z=0 and support the tabletop at the tops of the legs.
        tabletop_center_z = leg_scale[2] + top_scale[2] / 2.0
        tabletop = cube(
            top_scale,
            center=(0.0, 0.0, tabletop_center_z),
            color=(0.4, 0.2, 0.1),
        )
        self.tabletop = self.attach_part("tabletop", tabletop)

        leg_alignments = (
            ("left_front_top", "left_front_bottom"),
            ("right_front_top", "right_front_bottom"),
            ("right_back_top", "right_back_bottom"),
            ("left_back_top", "left_back_bottom"),
        )
        for index, (leg_anchor, tabletop_anchor) in enumerate(leg_alignments, 1):
            leg = cube(leg_scale, color=(0.3, 0.15, 0.07))
            leg = align_anchors(
                leg,
                tabletop,
                anchor=leg_anchor,
                target_anchor=tabletop_anchor,
            )
            self.attach_part(f"leg_{index}", leg)


class TableWithBooks(Asset):
    def __init__(self):
        super().__init__(label="TableWithBooks")
        table = Table(top_scale=(1.0, 0.6, 0.05), leg_scale=(0.08, 0.08, 0.70))
        self.table = self.attach_part("table", table)

        books = Books(width=0.21, length=0.29, book_height=0.05, num_books=3)
        books = align_anchors(
            books,
            table.tabletop,
            anchor="bottom",
            target_anchor="top",
        )
        self.books = self.attach_part("books", books)


scene = TableWithBooks()
"""

# Every signature block of the reference, as stubs (bodies elided).
SIGNATURES = """
def Asset(label: str = "Asset"): ...
def attach_part(self, name: str, shape: Asset): ...
def detach_part(self, name: str): ...
def copy(self): ...
def concat_shapes(shapes, *, label=None): ...
def Cube(scale, center=(0, 0, 0), color=(1, 1, 1), alpha=None): ...
def Sphere(radius, center=(0, 0, 0), color=(1, 1, 1), alpha=None): ...
def Cylinder(radius, p0=None, p1=None, *, height=None, center=(0, 0, 0), axis="z",
             color=(1, 1, 1), alpha=None): ...
def boolean_union(*shapes): ...
def boolean_intersection(*shapes): ...
def boolean_difference(base, *subtractors): ...
def boolean_xor(*shapes): ...
def translation_matrix(offset): ...
def scaling_matrix(scale, center=(0, 0, 0)): ...
def rotation_matrix(axis, angle, center=(0, 0, 0)): ...
def transform_shape(shape, matrix): ...
def translate_shape(shape, offset): ...
def scale_shape(shape, scale, center=None): ...
def rotate_shape(shape, axis, angle, center=None, *, euler): ...
def shape_aabb(shape): ...
def shape_min(shape): ...
def shape_max(shape): ...
def shape_size(shape): ...
def shape_center(shape): ...
def shape_anchor(shape, anchor: str = "center"): ...
def shape_support(shape, direction): ...
def shape_bounds_along(shape, direction): ...
def shape_extent_along(shape, direction): ...
def align_centers(shape, target, axes=("x", "y", "z")): ...
def align_anchors(shape, target, anchor="center", target_anchor=None, offset=(0, 0, 0)): ...
def place_on_axis(shape, target, axis="+z", gap=0.0): ...
def offset_from(shape, reference, offset): ...
def distribute_along_axis(shapes, axis="+x", spacing=1.0): ...
def stack_shapes(shapes, axis="+z", gap=0.0): ...
def grid_shapes(shapes, rows=None, cols=None, spacing=(1.0, 1.0), plane="xy",
                center=(0, 0, 0), order="row-major"): ...
def radial_shapes(shapes, radius, axis="+z", center=(0, 0, 0), start_angle=0.0, sweep=360.0,
                  *, rotate_with_layout=False, rotation_offset=0.0): ...
def revolute(self, child, *, axis=(0, 0, 1), limit=(-pi, pi), origin=(0, 0, 0), initial=0.0,
             joint_name=None, effort=None, velocity=None): ...
def prismatic(self, child, *, axis=(0, 0, 1), limit=(0, 1), origin=None, initial=0.0,
              towards=None, joint_name=None, effort=None, velocity=None): ...
def fixed(self, child, *, joint_name=None, origin=None): ...
def attach_joint(self, joint_name, child_link, *, joint_type="revolute", axis=(0, 0, 1),
                 origin=None, limit=None, initial=0.0, effort=None, velocity=None): ...
"""
METHODS = {"attach_part", "detach_part", "copy", "revolute", "prismatic", "fixed", "attach_joint"}
# defaults the paper prints that we deliberately do not share (none today)
DEFAULT_EXCEPTIONS: set[tuple[str, str]] = set()


def run(*snippets: str) -> dict:
    namespace: dict = {"__name__": "paper_snippet"}
    for code in snippets:
        exec(compile(code, "paper", "exec"), namespace)
    return namespace


def close(a, b, tol=1e-9):
    np.testing.assert_allclose(np.asarray(a, float), np.asarray(b, float), atol=tol)


def _ours(name: str):
    if name in METHODS:
        return getattr(adsl.core.Asset, name)
    return getattr(adsl.core, name)


def _stub_params():
    for node in ast.parse(SIGNATURES).body:
        a = node.args
        positional = [p.arg for p in a.args]
        defaults = dict(zip(positional[len(positional) - len(a.defaults) :], a.defaults, strict=False))
        defaults.update({p.arg: d for p, d in zip(a.kwonlyargs, a.kw_defaults, strict=False) if d is not None})
        yield node.name, positional, [p.arg for p in a.kwonlyargs], a.vararg, defaults


@pytest.mark.parametrize(
    "name, positional, kwonly, vararg, defaults", list(_stub_params()), ids=[n for n, *_ in _stub_params()]
)
def test_paper_signatures_are_accepted_as_written(name, positional, kwonly, vararg, defaults):
    ours = inspect.signature(_ours(name)).parameters
    kinds = inspect.Parameter
    names = list(ours)
    if vararg is not None:
        assert any(p.kind is kinds.VAR_POSITIONAL for p in ours.values()), name
    for index, arg in enumerate(positional):
        assert arg in ours, f"{name}: no parameter {arg!r}"
        assert ours[arg].kind is kinds.POSITIONAL_OR_KEYWORD, f"{name}({arg}) must be positional"
        assert names.index(arg) == index, f"{name}: {arg!r} is not positional #{index}"
    for arg in kwonly:
        assert arg in ours and ours[arg].kind in (kinds.KEYWORD_ONLY, kinds.POSITIONAL_OR_KEYWORD), name
    namespace = {"pi": math.pi}
    for arg, node in defaults.items():
        if (name, arg) in DEFAULT_EXCEPTIONS:
            continue
        want = eval(compile(ast.Expression(node), "sig", "eval"), namespace)
        got = ours[arg].default
        assert got is not inspect.Parameter.empty, f"{name}({arg}) has no default, paper: {want!r}"
        if isinstance(want, tuple) and not isinstance(want[0], str):
            close(got, want, 0)
        else:
            assert got == want or (isinstance(want, str) and got == "+" + want), (name, arg, got, want)


def test_paper_public_names_cover_the_reference_all():
    # section 1 of the reference semantics: the reference implementation's __all__
    reference_all = """Asset Joint concat_shapes P T Cube Sphere Cylinder RoundedCube sphere cube
    cylinder rounded_cube set_link_color get_link_rgba as_vec3 parse_axis unsigned_axis_name
    axis_index boolean_union boolean_difference boolean_intersection boolean_xor export_manifest
    transform_shape translation_matrix translate_shape scaling_matrix scale_shape rotation_matrix
    rotate_shape shape_aabb shape_center shape_min shape_max shape_size shape_support
    shape_bounds_along shape_extent_along align_centers align_anchors place_on_axis
    distribute_along_axis grid_shapes radial_shapes stack_shapes offset_from shape_anchor
    export_glb to_urdf export_urdf""".split()
    assert len(reference_all) == 51
    namespace = run(PRELUDE)
    missing = [n for n in reference_all if n not in namespace]
    assert not missing, f"from adsl.core import * lacks {missing}"
    for hidden in ("np", "numpy", "math", "pi", "ensure_asset"):
        assert hidden not in namespace


# -- the reference's own snippets, unchanged ---------------------------------------------
def test_paper_desk_snippet_legs_stand_under_the_desktop_corners():
    scene = run(PRELUDE, DESK)["scene"]
    top = scene.desktop
    close(shape_aabb(top), [[-0.7, -0.35, 0.70], [0.7, 0.35, 0.76]])
    assert list(scene.parts) == ["desktop", "legs"] and list(scene.legs.parts) == ["leg_1", "leg_2", "leg_3", "leg_4"]
    for leg, (sx, sy) in zip(scene.legs.parts.values(), ((-1, -1), (-1, 1), (1, -1), (1, 1)), strict=False):
        lo, hi = shape_aabb(leg)
        assert lo[2] == pytest.approx(0.0) and hi[2] == pytest.approx(shape_min(top)[2])
        # inside the footprint, in the corner named by the signs
        assert np.all(lo[:2] >= shape_min(top)[:2]) and np.all(hi[:2] <= shape_max(top)[:2])
        close(np.sign(shape_center(leg)[:2]), [sx, sy])
    assert evaluate(scene).paths == ["desktop", "legs/leg_1", "legs/leg_2", "legs/leg_3", "legs/leg_4"]


def test_paper_spokes_snippet_runs_from_hub_to_rim():
    spokes = run(PRELUDE, SPOKES)["spokes"]
    assert len(spokes.parts) == 12
    radii = []
    for i, spoke in enumerate(spokes.parts.values()):
        u = (math.cos(math.radians(30 * i)), math.sin(math.radians(30 * i)), 0)
        lo, hi = shape_bounds_along(spoke, u)
        radii.append((lo, hi))
    close(radii, [(0.0, 0.45)] * 12)
    close(shape_aabb(spokes), [[-0.45, -0.45, -0.0075], [0.45, 0.45, 0.0075]], 1e-9)


def test_paper_laptop_snippet_opens_the_lid_upward():
    ns = run(PRELUDE, LAPTOP_SETUP, LAPTOP)
    s = evaluate(ns["laptop"])
    close(s.part("lid").bounds, [[-0.15, 0, 0.0174], [0.15, 0.0609, 0.2133]], 1e-3)
    close(s.posed({"lid": 0.0}).part("lid").bounds, [[-0.15, -0.2, 0.02], [0.15, 0, 0.03]])
    close(s.posed({"lid": 2.18}).part("lid").bounds[1][2], 0.02 + 0.2 * math.sin(2.18), 1e-9)
    # "+x" needs the mirrored limits and -1.83 for the same pose
    mirrored = LAPTOP.replace('"-x"', '"+x"').replace("(0.0, 2.18)", "(-2.18, 0.0)").replace("1.83", "-1.83")
    other = evaluate(run(PRELUDE, LAPTOP_SETUP, mirrored)["laptop"])
    close(other.part("lid").bounds, s.part("lid").bounds, 1e-12)


def test_paper_example_program_table_with_books():
    namespace = run(EXAMPLE)
    scene = namespace["scene"]
    table = scene.table
    top = table.tabletop
    close(shape_aabb(top), [[-0.5, -0.3, 0.70], [0.5, 0.3, 0.75]])
    corners = {"leg_1": (-1, -1), "leg_2": (1, -1), "leg_3": (1, 1), "leg_4": (-1, 1)}
    for name, (sx, sy) in corners.items():
        lo, hi = shape_aabb(table[name])
        close([lo[2], hi[2]], [0.0, 0.70])
        close(hi[:2] - lo[:2], [0.08, 0.08])
        # flush with the tabletop's corner: outer faces on the top's edges
        close([lo[0] if sx < 0 else hi[0], lo[1] if sy < 0 else hi[1]], [0.5 * sx, 0.3 * sy])
    # books sit on the top, each on the previous one (exact boxes of rotated books)
    books = scene.books.stack
    assert list(books.parts) == ["part_0", "part_1", "part_2"]
    close([shape_min(b)[2] for b in books.parts.values()], [0.75, 0.80, 0.85])
    close([shape_max(b)[2] for b in books.parts.values()], [0.80, 0.85, 0.90])
    assert shape_max(scene)[2] == pytest.approx(0.90)
    assert isinstance(scene.books.stack.part_0, namespace["Book"])
    s = evaluate(scene)
    body = s.part("books/stack/part_1/body")
    assert body.alpha == pytest.approx(0.8) and body.color == pytest.approx((0.6, 0.3, 0.1))
    assert s.part("table/leg_3").color == pytest.approx((0.3, 0.15, 0.07))
    assert len(s.parts) == 8 and {p.link for p in s.parts} == {"base"}


# -- the prose of the reference ----------------------------------------------------------
def test_paper_rotation_sign_checks_and_negated_axes():
    cases = [("+x", (0, 1, 0), (0, 0, 1)), ("+y", (0, 0, 1), (1, 0, 0)), ("+z", (1, 0, 0), (0, 1, 0))]
    for axis, source, target in cases:
        close(rotation_matrix(axis, 90)[:3, :3] @ source, target, 1e-12)
        close(rotation_matrix(axis.replace("+", "-"), 90)[:3, :3] @ source, -np.array(target), 1e-12)
        close(rotation_matrix(axis[1], 90), rotation_matrix(axis, 90), 0)  # bare letter = positive
        bar = Cube(0.1, center=source)
        close(shape_center(rotate_shape(bar, axis, 90, center=(0, 0, 0))), target, 1e-12)
    # center= conjugates: rotating about (1, 0, 0) keeps that point fixed
    close(rotation_matrix("+z", 90, center=(1, 0, 0)) @ [1, 0, 0, 1], [1, 0, 0, 1], 1e-12)
    close(scaling_matrix(2, center=(1, 0, 0)) @ [2, 0, 0, 1], [3, 0, 0, 1], 1e-12)


def test_paper_euler_order_is_rz_ry_rx():
    ax, ay, az = 30.0, -50.0, 70.0
    want = rotation_matrix("z", az) @ rotation_matrix("y", ay) @ rotation_matrix("x", ax)
    rod = Cube((0.01, 0.01, 1.0), center=(0.3, -0.2, 0.5))
    turned = rotate_shape(rod, euler=(ax, ay, az), center=(0, 0, 0))
    tip = evaluate(turned).parts[0].vertices
    close(tip, (want[:3, :3] @ evaluate(rod).parts[0].vertices.T).T, 1e-9)
    # the default centre is the current box centre (T45)
    unit = Cube(1, center=(1, 1, 1))
    close(shape_aabb(scale_shape(unit, 2)), [[0, 0, 0], [2, 2, 2]])
    close(shape_aabb(scale_shape(unit, 2, center=(0, 0, 0))), [[1, 1, 1], [3, 3, 3]])
    close(shape_center(rotate_shape(unit, euler=(0, 0, 45))), [1, 1, 1], 1e-12)


def test_paper_cube_scalar_and_cylinder_forms():
    close(shape_size(Cube(0.4)), [0.4, 0.4, 0.4])
    a = Cylinder(0.1, height=2.0, center=(1, 0, 0), axis="+x")
    b = Cylinder(0.1, height=2.0, center=(1, 0, 0), axis="-x")
    pa, pb = a._primitive.params, b._primitive.params
    close([pa["p0"], pa["p1"]], [[0, 0, 0], [2, 0, 0]])
    close([pb["p0"], pb["p1"]], [[2, 0, 0], [0, 0, 0]])  # only the ends swap
    close(shape_aabb(a), shape_aabb(b))
    close(shape_aabb(a), [[0, -0.1, -0.1], [2, 0.1, 0.1]])
    ends = Cylinder(0.1, (0, 0, 0), (2, 0, 0))  # endpoints are cap centres, positional too
    close(evaluate(ends).parts[0].bounds, evaluate(a).parts[0].bounds, 1e-12)
    assert evaluate(ends).parts[0].volume() == pytest.approx(math.pi * 0.01 * 2, rel=1e-2)  # a meshed circle
    assert lowercase_is_same()


def lowercase_is_same() -> bool:
    ns = run(PRELUDE)
    return ns["cube"] is ns["Cube"] and ns["sphere"] is ns["Sphere"] and ns["cylinder"] is ns["Cylinder"]


def test_paper_place_on_axis_signs_and_numeric_target():
    base = Cube((2, 2, 1), center=(0, 0, 0.5))
    item = Cube((0.4, 0.4, 0.2), center=(0.3, 0.2, 5.0))
    below = place_on_axis(item, base, axis="-z", gap=0.1)
    close(shape_aabb(below), [[0.1, 0.0, -0.3], [0.5, 0.4, -0.1]])  # top 0.1 below base bottom
    above = place_on_axis(item, base, gap=0.05)
    close(shape_min(above), [0.1, 0.0, 1.05])
    close(shape_max(place_on_axis(item, 3.0, "-y")), [0.5, 3.0, 5.1])


def test_paper_offset_from_with_none_entries():
    item = Cube(0.2, center=(4, 5, 6))
    close(shape_center(offset_from(item, Cube(1, center=(1, 2, 3)), (None, 0.5, None))), [4, 2.5, 6])
    close(shape_center(offset_from(item, (None, None, 1.0), (0.3, 0.3, 0.3))), [4, 5, 1.3])
    close(shape_center(offset_from(item, None, (0.1, None, 0.2))), [0.1, 5, 0.2])


def test_paper_align_anchors_defaults_and_point_target():
    table = Cube((1, 0.6, 0.05), center=(0, 0, 0.7))
    cup = Cube(0.1, center=(3, 3, 3))
    close(
        shape_anchor(align_anchors(cup, table, "left_front_top"), "left_front_top"),
        shape_anchor(table, "left_front_top"),
    )
    close(shape_center(align_anchors(cup, (1, 2, 3))), [1, 2, 3])
    close(shape_min(align_anchors(cup, table, "bottom", "top", offset=(0.2, 0, 0))), [0.15, -0.05, 0.725])


def test_paper_linear_layouts_keep_the_first_shape_fixed():
    shapes = [Cube((0.2, 0.2, 0.2 * (i + 1)), center=(7, i, 3 + i)) for i in range(3)]
    for layout in (distribute_along_axis(shapes, axis="-z", spacing=0.5), stack_shapes(shapes, axis="-z", gap=0.1)):
        close(shape_center(layout.part_0), [7, 0, 3])
        close([shape_center(p)[:2] for p in layout.parts.values()], [[7, 0], [7, 1], [7, 2]])
    spread = distribute_along_axis(shapes, axis="-z", spacing=0.5)
    close([shape_center(p)[2] for p in spread.parts.values()], [3, 2.5, 2])
    pile = stack_shapes(shapes, axis="-z", gap=0.1)
    close([shape_max(p)[2] for p in pile.parts.values()][1:], [2.8, 2.8 - 0.4 - 0.1])


def test_paper_grid_rows_start_on_positive_second_axis():
    cells = grid_shapes(
        [Cube(0.1, center=(0, 0, 9)) for _ in range(6)], rows=2, cols=3, spacing=(0.5, 0.4), center=(1, 1, 0.2)
    )
    want = [[0.5, 1.2], [1.0, 1.2], [1.5, 1.2], [0.5, 0.8], [1.0, 0.8], [1.5, 0.8]]
    close([shape_center(p)[:2] for p in cells.parts.values()], want)
    close([shape_center(p)[2] for p in cells.parts.values()], [0.2] * 6)  # lifted onto center
    yz = grid_shapes([Cube(0.1) for _ in range(2)], rows=2, cols=1, spacing=1, plane="yz")
    close([shape_center(p) for p in yz.parts.values()], [[0, 0, 0.5], [0, 0, -0.5]])


def test_paper_radial_zero_directions_and_reversed_axes():
    def first_two(axis):
        ring = radial_shapes([Cube(0.1, center=(5, 5, 5)) for _ in range(4)], radius=2.0, axis=axis)
        return [shape_center(p) for p in list(ring.parts.values())[:2]]

    close(first_two("+z"), [[2, 0, 0], [0, 2, 0]])
    close(first_two("-z"), [[2, 0, 0], [0, -2, 0]])
    close(first_two("+x"), [[0, 2, 0], [0, 0, 2]])
    close(first_two("-x"), [[0, 2, 0], [0, 0, -2]])
    close(first_two("+y"), [[0, 0, 2], [2, 0, 0]])
    close(first_two("-y"), [[0, 0, 2], [-2, 0, 0]])
    arc = radial_shapes([Cube(0.1) for _ in range(3)], 1.0, sweep=90, start_angle=90)
    close([shape_center(p) for p in arc.parts.values()], [[0, 1, 0], [-math.sqrt(0.5), math.sqrt(0.5), 0], [-1, 0, 0]])
    # rotate_with_layout turns each copy by its slot angle plus the offset
    rods = radial_shapes([Cube((0.4, 0.02, 0.02)) for _ in range(4)], 1.0, rotate_with_layout=True, rotation_offset=90)
    close(shape_size(rods.part_0), [0.02, 0.4, 0.02])
    close(shape_size(rods.part_1), [0.4, 0.02, 0.02])


# -- articulation ------------------------------------------------------------------------
def _arm_frame(method: str):
    """An arm along +y from a pivot whose joint frame is turned 90 degrees about +z."""
    origin = translation_matrix((1, 0, 0)) @ rotation_matrix("+z", 90)
    robot = Asset("robot")
    robot.attach_part("base", Cube(0.2))
    arm = Cube((0.05, 0.6, 0.05), center=(1, 0.3, 0))
    if method == "ergonomic":
        robot.attach_part("arm", arm)
        robot.revolute("arm", axis="+x", origin=origin, limit=(-2, 2))  # joint-frame x = parent +y
    else:
        robot.attach_joint("arm", arm, axis=(0, 1, 0), origin=origin, limit=(-2, 2))  # parent +y
    return robot


@pytest.mark.parametrize("method", ["ergonomic", "low-level"])
def test_paper_joint_axis_frames_with_a_rotated_origin(method):
    robot = _arm_frame(method)
    close(robot.joints["arm"].axis, [0, 1, 0], 1e-12)  # stored in the parent frame
    s = evaluate(robot)
    close(s.part("arm").bounds, [[0.975, 0, -0.025], [1.025, 0.6, 0.025]], 1e-12)  # zero pose: as built
    # turning about the arm's own direction (+y) leaves it along +y
    posed = s.posed({"arm": math.pi / 2}).part("arm").bounds
    close(posed, [[0.975, 0, -0.025], [1.025, 0.6, 0.025]], 1e-9)


def test_paper_prismatic_towards_flips_the_axis_not_the_limits():
    cabinet = Asset("cabinet")
    cabinet.attach_part("body", Cube((0.8, 0.5, 1.0), center=(0, 0, 0.5)))
    cabinet.attach_part("handle", Cube(0.05, center=(0, -0.4, 0.8)))
    cabinet.attach_part("drawer", Cube((0.7, 0.45, 0.2), center=(0, 0, 0.8)))
    cabinet.prismatic("drawer", axis="+y", limit=(0, 0.3), initial=0.1, towards="handle")
    close(cabinet.joints["drawer"].axis, [0, -1, 0])
    assert cabinet.joints["drawer"].limit == (0.0, 0.3)
    s = evaluate(cabinet)
    close(s.part("drawer").bounds[0][1], -0.225 - 0.1, 1e-12)
    close(s.posed({"drawer": 0.3}).part("drawer").bounds[0][1], -0.525, 1e-12)
    # a target already on the positive side keeps the axis; "origin" is the parent origin
    other = Asset("o")
    other.attach_part("slide", Cube(0.1, center=(0, 0, 1)))
    other.prismatic("slide", axis="+z", origin=(0, 0, 1), towards="origin", limit=(0, 0.5))
    close(other.joints["slide"].axis, [0, 0, -1])
    cabinet.attach_part("lid", Cube(0.1))
    with pytest.raises(KeyError):
        cabinet.prismatic("lid", towards="nothing_here")


def test_paper_free_revolute_and_initial_checks():
    a = Asset("wheel")
    a.attach_part("rim", Cylinder(0.3, height=0.05, axis="y"))
    a.revolute("rim", axis="+y", limit=(-float("inf"), float("inf")), initial=7.0)
    assert a.joints["rim"].limit is None
    assert evaluate(a).joint("rim").joint_type == "continuous"
    b = Asset("door")
    b.attach_part("leaf", Cube(0.1))
    with pytest.raises(ValueError):
        b.revolute("leaf", limit=(0, 1), initial=1.5)
    with pytest.raises(ValueError):
        b.revolute("leaf", initial=float("nan"))


def test_paper_link_color_and_rgba_defaults():
    plain = Asset("p")
    plain.attach_part("box", Cube(1))
    assert get_link_rgba(plain) == (1.0, 1.0, 1.0, 1.0)  # white, opaque by default
    tinted = Asset("t")
    tinted.attach_part("glass", Sphere(1, color=(0.2, 0.4, 0.6), alpha=0.25))
    assert tinted.get_link_rgba() == pytest.approx((0.2, 0.4, 0.6, 0.25))
    assert tinted.set_link_color((1, 0, 0)) is tinted
    assert get_link_rgba(tinted) == (1.0, 0.0, 0.0, 1.0)  # alpha defaults to 1
    assert set_link_color(tinted, (0, 1, 0), alpha=0.5).get_link_rgba() == (0.0, 1.0, 0.0, 0.5)
    assert Asset("empty").get_link_rgba() == (0.7, 0.7, 0.7, 1.0)
    # a jointed child is another link: its colour is not the parent link's
    hinged = Asset("h")
    hinged.attach_part("door", Cube(1, color=(0, 0, 1)))
    hinged.revolute("door")
    assert get_link_rgba(hinged) == (0.7, 0.7, 0.7, 1.0)
    assert get_link_rgba(hinged.door) == (0.0, 0.0, 1.0, 1.0)
    hinged.attach_part("frame", Cube(2, color=(0, 1, 0)))
    assert get_link_rgba(hinged) == (0.0, 1.0, 0.0, 1.0)


def test_paper_mutating_vs_pure_operations():
    box = Cube(1)
    for moved in (
        translate_shape(box, (1, 0, 0)),
        rotate_shape(box, "z", 10),
        align_centers(box, Cube(1, center=(2, 0, 0))),
        boolean_union(box, Sphere(0.6)),
    ):
        assert moved is not box
    close(shape_center(box), [0, 0, 0])
    parent = Asset("parent")
    assert parent.set_link_color((1, 1, 1)) is parent
    assert isinstance(parent.attach_part("child", Cube(1)), Asset)
    assert isinstance(parent.revolute("child"), Asset)


# -- numbered cases of the reference semantics ------------------------------------------
def test_paper_case_t50_tilted_cylinder_box_is_exact():
    rod = Cylinder(0.1, (0, 0, 0), (1, 1, 0))
    h = 0.1 * math.sqrt(0.5)
    close(shape_aabb(rod), [[-h, -h, -0.1], [1 + h, 1 + h, 0.1]], 1e-12)
    # and stays exact when the tilt comes from a rotation about two axes (ours, not T50's boxes)
    turned = rotate_shape(Cylinder(0.1, height=1.0, axis="x"), euler=(0, 30, 45), center=(0, 0, 0))
    u = rotation_matrix("z", 45)[:3, :3] @ rotation_matrix("y", 30)[:3, :3] @ [1, 0, 0]
    half = 0.5 * np.abs(u) + 0.1 * np.sqrt(1 - u**2)
    close(shape_aabb(turned), [-half, half], 1e-12)


def test_paper_cases_t65_t66_rejointing_and_passing_a_part():
    box = Asset("box")
    box.attach_part("body", Cube((1, 1, 0.5), center=(0, 0, 0.25)))
    lid = box.attach_part("lid", Cube((1, 1, 0.02), center=(0, 0, 0.51)))
    hinge = dict(axis="-x", origin=(0, 0.5, 0.5), limit=(0, 2), initial=1.0)
    box.revolute("lid", **hinge)
    first = evaluate(box).posed({"lid": 0.0}).part("lid").bounds
    box.revolute("lid", **hinge)  # T65: a second call replaces the joint, no second rebase
    close(evaluate(box).posed({"lid": 0.0}).part("lid").bounds, first, 0)
    assert list(box.joints) == ["lid"]
    other = Asset("other")
    other.attach_part("body", Cube((1, 1, 0.5), center=(0, 0, 0.25)))
    part = other.attach_part("lid", Cube((1, 1, 0.02), center=(0, 0, 0.51)))
    got = other.revolute(part, joint_name="hinge", **hinge)  # T66: the part moves to the joint
    assert got is part and list(other.parts) == ["body"] and list(other.joints) == ["hinge"]
    assert len(evaluate(other).parts) == 2  # not also drawn as a rigid part
    close(evaluate(other).part("hinge").bounds, evaluate(box).part("lid").bounds, 1e-12)
    assert lid is box.lid


@pytest.mark.parametrize(
    "matrix",
    [
        scaling_matrix(2.0, center=(1, 0, 0)),
        rotation_matrix("+z", 30) @ translation_matrix((1, 2, 3)),
        rotation_matrix((1, 1, 0), 70, center=(0, 1, 0)) @ scaling_matrix(0.5),
    ],
    ids=["scale", "rigid", "similarity"],
)
def test_paper_case_t78_transforming_an_articulated_asset_moves_every_pose(matrix):
    ns = run(PRELUDE, LAPTOP_SETUP, LAPTOP)
    laptop = ns["laptop"]
    moved = evaluate(transform_shape(laptop, matrix))
    for q in (0.0, 1.0, 1.83):
        want = evaluate(laptop).posed({"lid": q}).part("lid").vertices
        want = want @ matrix[:3, :3].T + matrix[:3, 3]
        close(moved.posed({"lid": q}).part("lid").vertices, want, 1e-12)
