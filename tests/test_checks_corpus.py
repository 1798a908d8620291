"""A labelled corpus of aDSL programs, defective and clean.

Every case builds an asset with the DSL, lists constraints with the verdict
each must get, and names the default checks expected to fail (every other
default check must pass: no false alarms on clean assets).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from adsl.checks import check_constraints
from adsl.core import (
    Asset,
    Cube,
    Cylinder,
    Sphere,
    align_anchors,
    boolean_difference,
    distribute_along_axis,
    place_on_axis,
    rotate_shape,
    stack_shapes,
    translate_shape,
)

CASES: dict[str, callable] = {}
JOINTED = {"lid_opens_up", "lid_opens_into_base", "drawer_slides_out", "drawer_into_back_wall",
           "detached_drawer", "hinged_door_free", "laptop_resting_open"}  # fmt: skip


def case(fn):
    CASES[fn.__name__] = fn
    return fn


# -- builders ---------------------------------------------------------------
def table(legs=4, leg_h=0.7, lift=0.0, leg_overrides=None, label="Table"):
    t = Asset(label)
    t.attach_part("top", Cube((1.0, 0.6, 0.05), center=(0, 0, leg_h + 0.025 + lift)))
    corners = [(-1, -1), (1, -1), (-1, 1), (1, 1)][:legs]
    for i, (sx, sy) in enumerate(corners):
        leg = Cylinder(0.03, height=leg_h, center=(sx * 0.45, sy * 0.25, leg_h / 2 + lift))
        if leg_overrides and i in leg_overrides:
            leg = leg_overrides[i](leg)
        t.attach_part(f"leg_{i}", leg)
    return t


def chair(shift_leg=0.0):
    c = Asset("Chair")
    c.attach_part("seat", Cube((0.45, 0.45, 0.04), center=(0, 0, 0.47)))
    c.attach_part("back", Cube((0.45, 0.04, 0.5), center=(0, 0.205, 0.74)))
    for i, (sx, sy) in enumerate([(-1, -1), (1, -1), (-1, 1), (1, 1)]):
        x = sx * 0.2 + (shift_leg if i == 1 else 0.0)
        c.attach_part(f"leg_{i}", Cube((0.04, 0.04, 0.45), center=(x, sy * 0.2, 0.225)))
    return c


def bookcase(shelf_z=(0.3, 0.6, 0.9)):
    b = Asset("Bookcase")
    b.attach_part("bottom", Cube((0.8, 0.3, 0.02), center=(0, 0, 0.01)))
    b.attach_part("side_l", Cube((0.02, 0.3, 1.2), center=(-0.41, 0, 0.6)))
    b.attach_part("side_r", Cube((0.02, 0.3, 1.2), center=(0.41, 0, 0.6)))
    for i, z in enumerate(shelf_z):
        b.attach_part(f"shelf_{i}", Cube((0.8, 0.3, 0.02), center=(0, 0, z)))
    return b


def lamp(shade_z=0.55):
    lamp = Asset("Lamp")
    lamp.attach_part("base", Cylinder(0.12, height=0.04, center=(0, 0, 0.02)))
    lamp.attach_part("pole", Cylinder(0.015, height=0.51, center=(0, 0, 0.295)))
    lamp.attach_part("shade", Cylinder(0.15, height=0.2, center=(0, 0, shade_z + 0.1)))
    return lamp


def lidded_box(axis="-x"):
    b = Asset("Box")
    b.attach_part("base", Cube((0.4, 0.3, 0.2), center=(0, 0, 0.1)))
    b.attach_part("lid", Cube((0.4, 0.3, 0.02), center=(0, 0, 0.21)))
    b.revolute("lid", axis=axis, origin=(0, 0.15, 0.2), limit=(0.0, 1.9))
    return b


def cabinet(axis="-y", drawer_gap=0.0):
    c = Asset("Cabinet")
    c.attach_part("bottom", Cube((0.5, 0.5, 0.02), center=(0, 0, 0.01)))
    c.attach_part("back", Cube((0.5, 0.02, 0.4), center=(0, 0.24, 0.22)))
    c.attach_part("drawer", Cube((0.46, 0.4, 0.15), center=(0, 0.02, 0.095 + drawer_gap)))
    c.prismatic("drawer", axis=axis, limit=(0.0, 0.3))
    return c


def slab():
    return Cube((1.0, 1.0, 0.1), center=(0, 0, 0.05))


# -- cases: (asset, [(constraint, expected passed)], failing default ids) -----
@case
def clean_table():
    return (
        table(),
        [
            ({"kind": "contact", "a": "leg_*", "b": "top"}, True),
            ({"kind": "count", "part": "leg_*", "n": 4}, True),
            ({"kind": "supported_by", "a": "top", "b": "leg_*"}, True),
            ({"kind": "grounded"}, True),
            ({"kind": "symmetric", "part": "**", "plane": "x"}, True),
            ({"kind": "symmetric", "part": "**", "plane": "y"}, True),
            ({"kind": "stable"}, True),
            ({"kind": "connected"}, True),
            ({"kind": "no_overlap", "a": "**", "b": "**"}, True),
            ({"kind": "above", "a": "top", "b": "leg_*"}, True),
        ],
        set(),
    )


@case
def floating_leg():
    # leg_3 is shorter and hangs in the air: 0.02 below the top, 0.05 above the floor
    def short(leg):
        return Cylinder(0.03, height=0.63, center=(0.45, 0.25, 0.365))

    return (
        table(leg_overrides={3: short}),
        [
            ({"kind": "contact", "a": "leg_*", "b": "top"}, False),
            ({"kind": "contact", "a": "leg_0", "b": "top"}, True),
            ({"kind": "connected"}, False),
        ],
        {"default:connected"},
    )


@case
def leg_sunk_into_the_floor():
    # leg_3 slid down: 0.02 short of the top and 0.02 into the floor. Poking
    # through the floor is not resting on it, so the leg still floats.
    def sunk(leg):
        return translate_shape(leg, (0, 0, -0.02))

    return (
        table(leg_overrides={3: sunk}),
        [
            ({"kind": "contact", "a": "leg_3", "b": "top"}, False),
            ({"kind": "connected"}, False),
            ({"kind": "grounded"}, False),
        ],
        {"default:connected", "default:grounded"},
    )


@case
def leg_through_top():
    def long(leg):
        return Cylinder(0.03, height=0.8, center=(-0.45, 0.25, 0.4))

    return (
        table(leg_overrides={2: long}),
        [
            ({"kind": "contact", "a": "leg_2", "b": "top"}, False),
            ({"kind": "contact", "a": "leg_1", "b": "top"}, True),
            ({"kind": "no_overlap"}, False),
            ({"kind": "no_overlap", "a": "leg_0", "b": "top"}, True),
        ],
        {"default:overlap:shallow"},
    )


@case
def three_legged_table():
    return (
        table(legs=3),
        [
            ({"kind": "count", "part": "leg_*", "n": 4}, False),
            ({"kind": "count", "part": "leg_*", "min": 3}, True),
            ({"kind": "count", "part": "leg_*", "max": 2}, False),
        ],
        set(),
    )


@case
def lifted_table():
    return (
        table(lift=0.1),
        [
            ({"kind": "grounded"}, False),
            ({"kind": "grounded", "z": 0.1}, True),
            ({"kind": "connected"}, True),
        ],
        {"default:grounded"},
    )


@case
def clean_chair():
    return (
        chair(),
        [
            ({"kind": "symmetric", "part": "**", "plane": "x"}, True),
            ({"kind": "supported_by", "a": "seat", "b": "leg_*"}, True),
            ({"kind": "contact", "a": "back", "b": "seat"}, True),
            ({"kind": "stable"}, True),
        ],
        set(),
    )


@case
def asymmetric_chair():
    return (
        chair(shift_leg=0.05),
        [
            ({"kind": "symmetric", "part": "**", "plane": "x"}, False),
            ({"kind": "symmetric", "part": "leg_*", "plane": "y"}, False),
            ({"kind": "symmetric", "part": "seat", "plane": "x"}, True),
        ],
        set(),
    )


@case
def even_shelves():
    return (
        bookcase((0.3, 0.6, 0.9)),
        [
            ({"kind": "evenly_spaced", "part": "shelf_*", "axis": "z"}, True),
            ({"kind": "contact", "a": "shelf_*", "b": "side_*"}, True),
            ({"kind": "count", "part": "shelf_*", "n": 3}, True),
        ],
        set(),
    )


@case
def uneven_shelves():
    return (
        bookcase((0.3, 0.5, 0.9)),
        [
            ({"kind": "evenly_spaced", "part": "shelf_*", "axis": "z"}, False),
            ({"kind": "evenly_spaced", "part": "shelf_*", "axis": "z", "tol": 0.25}, True),
        ],
        set(),
    )


@case
def distributed_shelves():
    shelves = [Cube((0.8, 0.3, 0.02), center=(0, 0, 0.3)) for _ in range(4)]
    b = bookcase(())
    b.attach_part("shelves", distribute_along_axis(shelves, axis="+z", spacing=0.25))
    return (
        b,
        [
            ({"kind": "evenly_spaced", "part": "shelves/*", "axis": "z"}, True),
            ({"kind": "count", "part": "shelves/part_*", "n": 4}, True),
        ],
        set(),
    )


@case
def books_on_shelf():
    b = Asset("Shelf")
    b.attach_part("board", slab())
    books = [Cube((0.2, 0.3, h)) for h in (0.05, 0.08, 0.04)]
    stack = place_on_axis(stack_shapes(books, axis="+z"), b["board"], axis="+z")
    b.attach_part("books", stack)
    return (
        b,
        [
            ({"kind": "supported_by", "a": "books/part_0", "b": "board"}, True),
            ({"kind": "supported_by", "a": "books/part_2", "b": "books/part_1"}, True),
            ({"kind": "supported_by", "a": "books", "b": "board"}, True),
            ({"kind": "connected", "part": "books/**"}, True),
        ],
        set(),
    )


@case
def hovering_books():
    b = Asset("Shelf")
    b.attach_part("board", slab())
    books = [Cube((0.2, 0.3, h)) for h in (0.05, 0.08, 0.04)]
    stack = place_on_axis(stack_shapes(books, axis="+z", gap=0.03), b["board"], axis="+z", gap=0.05)
    b.attach_part("books", stack)
    return (
        b,
        [
            ({"kind": "supported_by", "a": "books/part_0", "b": "board"}, False),
            ({"kind": "supported_by", "a": "books/part_1", "b": "books/part_0"}, False),
            ({"kind": "above", "a": "books/part_1", "b": "books/part_0", "gap_min": 0.02, "gap_max": 0.04}, True),
            ({"kind": "above", "a": "books", "b": "board", "gap_max": 0.01}, False),
        ],
        {"default:connected"},
    )


@case
def clean_lamp():
    return (
        lamp(),
        [
            ({"kind": "above", "a": "shade", "b": "base"}, True),
            ({"kind": "aligned", "a": "shade", "b": "base", "axes": ["x", "y"]}, True),
            ({"kind": "supported_by", "a": "pole", "b": "base"}, True),
            ({"kind": "contact", "a": "shade", "b": "pole"}, True),
        ],
        set(),
    )


@case
def lamp_shade_below_base():
    moved = lamp()
    moved.detach_part("shade")
    moved.attach_part("shade", Cylinder(0.15, height=0.2, center=(0.4, 0, 0.1)))
    return (
        moved,
        [
            ({"kind": "above", "a": "shade", "b": "base"}, False),
            ({"kind": "aligned", "a": "shade", "b": "base", "axes": ["x", "y"]}, False),
            ({"kind": "aligned", "a": "shade", "b": "base", "axes": ["y"]}, True),
            ({"kind": "right_of", "a": "shade", "b": "base"}, True),
        ],
        set(),
    )  # it stands on the floor: not floating


@case
def lid_opens_up():
    return (
        lidded_box("-x"),
        [
            ({"kind": "joint", "name": "lid", "type": "revolute", "axis": "-x"}, True),
            ({"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z"}, True),
            ({"kind": "joint_clearance", "name": "lid"}, True),
            ({"kind": "attached", "name": "lid"}, True),
        ],
        set(),
    )


@case
def lid_opens_into_base():
    return (
        lidded_box("+x"),
        [
            ({"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z"}, False),
            ({"kind": "joint_clearance", "name": "lid"}, False),
            ({"kind": "joint", "name": "lid", "axis": "-x"}, False),
            ({"kind": "joint", "name": "lid", "type": "prismatic"}, False),
            (
                {
                    "kind": "joint_motion",
                    "name": "lid",
                    "part": "lid",
                    "direction": "+z",
                    "at": "lower",
                    "start": "upper",
                },
                True,
            ),
        ],
        {"default:clearance:lid"},
    )


@case
def drawer_slides_out():
    return (
        cabinet("-y"),
        [
            ({"kind": "joint_motion", "name": "drawer", "part": "drawer", "direction": "-y"}, True),
            ({"kind": "joint_clearance", "name": "drawer", "samples": 6}, True),
            ({"kind": "inside", "a": "drawer", "b": "**"}, True),
            ({"kind": "joint", "name": "drawer", "type": "prismatic", "axis": "-y"}, True),
        ],
        set(),
    )


@case
def drawer_into_back_wall():
    return (
        cabinet("+y"),
        [
            ({"kind": "joint_motion", "name": "drawer", "part": "drawer", "direction": "-y"}, False),
            ({"kind": "joint_clearance", "name": "drawer", "samples": 6}, False),
            ({"kind": "joint_motion", "name": "drawer", "part": "bottom", "direction": "-y"}, False),
        ],
        {"default:clearance:drawer"},
    )  # the default sweep sees it too (a warning)


@case
def detached_drawer():
    return (
        cabinet("-y", drawer_gap=0.03),
        [
            ({"kind": "attached", "name": "drawer"}, False),
            ({"kind": "attached", "name": "drawr"}, False),
        ],
        {"default:attached:drawer", "default:connected"},
    )


@case
def rotated_sphere_on_slab():
    s = Asset("Scene")
    s.attach_part("slab", slab())
    ball = place_on_axis(rotate_shape(Sphere(0.2), euler=(31, 47, 13)), s["slab"], axis="+z")
    s.attach_part("ball", ball)
    return (
        s,
        [
            ({"kind": "supported_by", "a": "ball", "b": "slab"}, True),
            ({"kind": "contact", "a": "ball", "b": "slab"}, True),
            ({"kind": "stable", "part": "ball"}, True),
        ],
        set(),
    )


@case
def hovering_sphere():
    s = Asset("Scene")
    s.attach_part("slab", slab())
    s.attach_part("ball", place_on_axis(Sphere(0.2), s["slab"], axis="+z", gap=0.01))
    return (
        s,
        [
            ({"kind": "supported_by", "a": "ball", "b": "slab"}, False),
            ({"kind": "contact", "a": "ball", "b": "slab"}, False),
            ({"kind": "above", "a": "ball", "b": "slab", "gap_min": 0.005}, True),
        ],
        {"default:connected"},
    )


@case
def sunk_sphere():
    s = Asset("Scene")
    s.attach_part("slab", slab())
    s.attach_part("ball", translate_shape(place_on_axis(Sphere(0.2), s["slab"], axis="+z"), (0, 0, -0.05)))
    return (
        s,
        [
            ({"kind": "supported_by", "a": "ball", "b": "slab"}, False),
            ({"kind": "contact", "a": "ball", "b": "slab"}, False),
            ({"kind": "no_overlap"}, False),
        ],
        {"default:overlap:shallow"},
    )


@case
def nested_room():
    room = Asset("Room")
    room.attach_part("floor", Cube((4, 4, 0.02), center=(0, 0, 0.01)))
    t1 = place_on_axis(table(label="T1"), room["floor"], axis="+z")
    t2 = translate_shape(t1, (1.5, 0, 0))
    room.attach_part("table_a", t1)
    room.attach_part("table_b", t2)
    return (
        room,
        [
            ({"kind": "count", "part": "**/leg_*", "n": 8}, True),
            ({"kind": "count", "part": "table_*", "n": 2}, True),
            ({"kind": "count", "part": "*/top", "n": 2}, True),
            ({"kind": "contact", "a": "table_*/leg_*", "b": "table_*/top"}, True),
            ({"kind": "supported_by", "a": "table_*", "b": "floor"}, True),
            ({"kind": "exists", "part": "table_b/leg_3"}, True),
            ({"kind": "exists", "part": "table_c/leg_3"}, False),
            ({"kind": "no_overlap", "a": "table_a", "b": "table_b"}, True),
            ({"kind": "left_of", "a": "table_a", "b": "table_b"}, True),
            ({"kind": "left_of", "a": "table_a", "b": "table_b", "gap_min": 1.0}, False),
            ({"kind": "right_of", "a": "table_a/top", "b": "table_b/top"}, False),
            ({"kind": "contact", "a": "table_a/leg_9", "b": "floor"}, False),
        ],
        set(),
    )


@case
def root_label_prefix():
    return (
        table(),
        [
            ({"kind": "contact", "a": "table/leg_*", "b": "table/top"}, True),
            ({"kind": "count", "part": "table/leg_*", "n": 4}, True),
        ],
        set(),
    )


@case
def front_and_back():
    s = Asset("Desk")
    s.attach_part("desk", Cube((1.2, 0.6, 0.75), center=(0, 0, 0.375)))
    s.attach_part("chair", Cube((0.45, 0.45, 0.9), center=(0, -0.6, 0.45)))
    s.attach_part("wall", Cube((2, 0.05, 2), center=(0, 0.325, 1.0)))
    return (
        s,
        [
            ({"kind": "in_front_of", "a": "chair", "b": "desk"}, True),
            ({"kind": "behind", "a": "wall", "b": "desk"}, True),
            ({"kind": "behind", "a": "chair", "b": "desk"}, False),
            ({"kind": "contact", "a": "wall", "b": "desk"}, True),
            ({"kind": "below", "a": "chair", "b": "wall"}, False),
            ({"kind": "inside", "a": "chair", "b": "desk"}, False),
        ],
        set(),
    )


@case
def sizes_and_anchors():
    t = table()
    return (
        t,
        [
            ({"kind": "size", "part": "top", "axis": "x", "min": 0.9, "max": 1.1}, True),
            ({"kind": "size", "part": "leg_*", "axis": "z", "max": 0.5}, False),
            ({"kind": "size", "part": "**", "axis": "z", "min": 0.74}, False),
            (
                {
                    "kind": "aligned",
                    "a": "leg_0",
                    "b": "top",
                    "axes": ["z"],
                    "anchor": "top",
                    "target_anchor": "bottom",
                },
                True,
            ),
            ({"kind": "aligned", "a": "leg_0", "b": "top", "axes": ["x", "y"], "anchor": "left_front"}, False),
            ({"kind": "inside", "a": "leg_*", "b": "top"}, False),
        ],
        set(),
    )


@case
def leaning_tower():
    s = Asset("Tower")
    s.attach_part("foot", Cube((0.2, 0.2, 0.05), center=(0, 0, 0.025)))
    s.attach_part("arm", Cube((1.0, 0.2, 0.2), center=(0.5, 0, 0.15)))
    return (
        s,
        [
            ({"kind": "stable"}, False),
            ({"kind": "supported_by", "a": "arm", "b": "foot"}, True),
        ],
        set(),
    )


@case
def box_inside_box():
    s = Asset("Crate")
    s.attach_part("crate", Cube((1, 1, 1), center=(0, 0, 0.5)))
    s.attach_part("gem", Cube((0.2, 0.2, 0.2), center=(0, 0, 0.5)))
    return (
        s,
        [
            ({"kind": "no_overlap"}, False),
            ({"kind": "inside", "a": "gem", "b": "crate"}, True),
            ({"kind": "contact", "a": "gem", "b": "crate"}, False),
            ({"kind": "connected"}, True),
        ],
        {"default:overlap:crate|gem"},
    )


@case
def peg_in_hole():
    s = Asset("Board")
    plate = boolean_difference(Cube((0.4, 0.4, 0.05), center=(0, 0, 0.025)),
                               Cylinder(0.05, height=0.2, center=(0, 0, 0.025)))  # fmt: skip
    s.attach_part("plate", plate)
    s.attach_part("peg", Cylinder(0.05, height=0.1, center=(0, 0, 0.05)))
    s.attach_part("loose", Cylinder(0.03, height=0.1, center=(0.15, 0.15, 0.1)))
    return (
        s,
        [
            ({"kind": "no_overlap", "a": "peg", "b": "plate"}, True),
            ({"kind": "contact", "a": "peg", "b": "plate"}, True),
            ({"kind": "contact", "a": "loose", "b": "plate"}, True),
            ({"kind": "count", "part": "plate/**", "n": 1}, True),
        ],
        set(),
    )


@case
def bracket_notch_gap():
    # A C-shaped bracket (non-convex) with a block in its notch, 0.05 clear:
    # convex-hull tests would call this a collision.
    s = Asset("Bracket")
    bracket = boolean_difference(Cube((0.6, 0.3, 0.6), center=(0, 0, 0.3)),
                                 Cube((0.4, 0.4, 0.4), center=(0.15, 0, 0.3)))  # fmt: skip
    s.attach_part("bracket", bracket)
    s.attach_part("block", Cube((0.2, 0.2, 0.2), center=(0.15, 0, 0.3)))
    return (
        s,
        [
            ({"kind": "contact", "a": "block", "b": "bracket"}, False),
            ({"kind": "no_overlap"}, True),
            ({"kind": "inside", "a": "block", "b": "bracket"}, True),
        ],
        {"default:connected"},
    )


@case
def grid_legs_spacing():
    return (
        table(),
        [
            ({"kind": "evenly_spaced", "part": "leg_*", "axis": "x"}, True),
            ({"kind": "aligned", "a": "leg_0", "b": "leg_2", "axes": ["x"]}, True),
            ({"kind": "aligned", "a": "leg_0", "b": "leg_1", "axes": ["x"]}, False),
        ],
        set(),
    )


@case
def empty_asset():
    return (
        Asset("Nothing"),
        [
            ({"kind": "exists", "part": "**"}, False),
            ({"kind": "count", "part": "**", "n": 0}, True),
        ],
        {"default:not_empty"},
    )


@case
def hinged_door_free():
    c = Asset("Cupboard")
    c.attach_part("body", Cube((0.5, 0.4, 0.8), center=(0, 0, 0.4)))
    c.attach_part("door", Cube((0.5, 0.02, 0.8), center=(0, -0.21, 0.4)))
    c.revolute("door", axis="+z", origin=(-0.25, -0.2, 0.4), limit=(-math.radians(100), 0.0))
    return (
        c,
        [
            ({"kind": "joint_motion", "name": "door", "part": "door", "direction": "-y", "at": "lower"}, True),
            ({"kind": "joint_clearance", "name": "door"}, True),
            ({"kind": "joint", "name": "door", "type": "revolute", "axis": "+z"}, True),
            ({"kind": "joint_motion", "name": "door", "part": "door", "direction": "-y"}, False),
        ],
        set(),
    )


@case
def leg_aligned_to_corner():
    t = Asset("Stool")
    top = t.attach_part("top", Cube((0.4, 0.4, 0.04), center=(0, 0, 0.5)))
    leg = Cube((0.04, 0.04, 0.48), center=(0, 0, 0.24))
    t.attach_part("leg", align_anchors(leg, top, anchor="top_left_front", target_anchor="bottom_left_front"))
    return (
        t,
        [
            ({"kind": "aligned", "a": "leg", "b": "top", "axes": ["x", "y"], "anchor": "left_front"}, True),
            ({"kind": "contact", "a": "leg", "b": "top"}, True),
            ({"kind": "stable"}, False),
        ],
        set(),
    )


@case
def laptop_resting_open():
    # The DSL guide's laptop: the lid rests open at 1.83 rad, past vertical.
    laptop = Asset("Laptop")
    laptop.attach_part("base", Cube((0.3, 0.2, 0.02), center=(0, 0, 0.01)))
    laptop.attach_part("lid", Cube((0.3, 0.2, 0.01), center=(0, -0.1, 0.025)))
    laptop.revolute("lid", axis="-x", origin=(0, 0, 0.02), limit=(0.0, 2.18), initial=1.83)
    return (
        laptop,
        [
            ({"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z", "start": "lower"}, True),
            # from the lower limit by default, whatever the rest pose: opens up, not down
            ({"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z"}, True),
            ({"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "-z"}, False),
            ({"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+z", "start": "rest"}, False),
            ({"kind": "joint_motion", "name": "lid", "part": "lid", "direction": "+y", "at": "lower"}, False),
            ({"kind": "joint", "name": "lid", "type": "revolute", "axis": "-x"}, True),
        ],
        {"default:overlap:shallow", "default:clearance:lid"},
    )  # its back edge dips into the base when open


# -- the test -------------------------------------------------------------------
def test_corpus_is_large_enough():
    total = sum(len(CASES[name]()[1]) for name in CASES)
    assert len(CASES) >= 30 and total >= 100


@pytest.mark.parametrize("name", sorted(CASES))
def test_case(name):
    asset, labelled, failing_defaults = CASES[name]()
    constraints = [dict(c, id=f"c{i}") for i, (c, _) in enumerate(labelled)]
    report = check_constraints(asset, constraints)
    by_id = {v.id: v for v in report.verdicts}
    wrong = []
    for i, (c, expected) in enumerate(labelled):
        v = by_id[f"c{i}"]
        if v.passed != expected:
            wrong.append(f"{c} -> passed={v.passed}: {v.message}")
        if not v.passed:
            assert v.message and v.hint, v
    defaults = [v for v in report.verdicts if (v.id or "").startswith("default:")]
    failed = {v.id for v in defaults if not v.passed}
    assert not wrong, "\n".join(wrong)
    assert failed == failing_defaults, [v.message for v in defaults if not v.passed]


def _shifted(scene, offset):
    from dataclasses import replace

    offset = np.asarray(offset, dtype=float)
    parts = tuple(replace(p, vertices=p.vertices + offset, bounds=p.bounds + offset) for p in scene.parts)
    return replace(scene, parts=parts)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(n for n in CASES if n not in JOINTED))
def test_verdicts_do_not_depend_on_where_the_asset_stands(name):
    # Sliding the whole asset across the floor (x, y) must not change any verdict.
    from adsl.evaluate import evaluate

    asset, labelled, _ = CASES[name]()
    scene = evaluate(asset)
    constraints = [c for c, _ in labelled]
    here = check_constraints(scene, constraints)
    there = check_constraints(_shifted(scene, (12.25, -3.5, 0.0)), constraints)
    assert [v.passed for v in here.verdicts] == [v.passed for v in there.verdicts]
