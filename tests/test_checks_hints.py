"""Every repair hint here is applied: the statement it suggests is appended
to the program, the program is run again, and the check must pass while no
other check fails that passed before. The cases are the ones where box-based
hints made things worse (issue 14): a drawer floating in its cavity, a spoke
set into a lampshade, a tilted backrest, a hinge barrel beside a laptop base
and a book in a row."""

from __future__ import annotations

import pytest

from adsl.checks import check_constraints

HEAD = "from adsl import *\n"

DRAWER_IN_CAVITY = (
    HEAD
    + """
cab = Asset("Cabinet")
shell = Cube((0.5, 0.45, 0.6), center=(0, 0, 0.3))
cavity = Cube((0.44, 0.45, 0.2), center=(0, -0.02, 0.35))  # open at the front
cab.attach_part("body", boolean_difference(shell, cavity))
for i in range(1):  # drawers built in a loop: no variable holds them
    # 2 mm from each side wall, 3 mm above the cavity's floor
    cab.attach_part(f"drawer_{i}", Cube((0.436, 0.40, 0.15), center=(0, -0.03, 0.25 + 0.003 + 0.075)))
scene = cab
"""
)

SPOKE_IN_SHADE = (
    HEAD
    + """
lamp = Asset("Lamp")
lamp.attach_part("base", Cylinder(0.12, height=0.04, center=(0, 0, 0.02)))
lamp.attach_part("pole", Cylinder(0.01, height=0.56, center=(0, 0, 0.32)))
shade = boolean_difference(Cylinder(0.15, height=0.2, center=(0, 0, 0.5)),
                           Cylinder(0.145, height=0.3, center=(0, 0, 0.5)))
lamp.attach_part("shade", shade)
# a spoke from the pole to the shade's inner wall, 2 mm too long
lamp.attach_part("spoke", Cube((0.137, 0.006, 0.006), center=(0.01 + 0.137 / 2, 0, 0.5)))
scene = lamp
"""
)

TILTED_BACKREST = (
    HEAD
    + """
chair = Asset("Chair")
seat = chair.attach_part("seat", Cube((0.45, 0.45, 0.04), center=(0, 0, 0.47)))
for i, (x, y) in enumerate([(-0.2, -0.2), (0.2, -0.2), (-0.2, 0.2), (0.2, 0.2)]):
    chair.attach_part(f"leg_{i}", Cube((0.04, 0.04, 0.45), center=(x, y, 0.225)))
back = rotate_shape(Cube((0.45, 0.04, 0.5), center=(0, 0.19, 0.75)), euler=(-12, 0, 0))
back = place_on_axis(back, seat, axis="+z", gap=0.004)  # 4 mm above the seat
chair.attach_part("back", back)
scene = chair
"""
)

HINGE_BARREL = (
    HEAD
    + """
laptop = Asset("Laptop")
laptop.attach_part("base", Cube((0.3, 0.2, 0.02), center=(0, 0, 0.01)))
# 1.6 mm behind the base's back face, 5 mm above the floor
laptop.attach_part("barrel", Cylinder(0.005, height=0.26, center=(0, 0.1 + 0.005 + 0.0016, 0.01), axis="x"))
scene = laptop
"""
)

BOOK_IN_ROW = (
    HEAD
    + """
shelf = Asset("Shelf")
shelf.attach_part("board", Cube((0.3, 0.25, 0.02), center=(0, 0, 0.01)))
shelf.attach_part("side_l", Cube((0.02, 0.25, 0.3), center=(-0.16, 0, 0.15)))
shelf.attach_part("side_r", Cube((0.02, 0.25, 0.3), center=(0.16, 0, 0.15)))
row = Asset("row")
xs = [-0.135, -0.095, -0.055, -0.015, 0.029, 0.055, 0.095, 0.135]  # book 4 leans 4 mm into book 5
for i, x in enumerate(xs):
    row.attach_part(f"part_{i}", Cube((0.03, 0.2, 0.22), center=(x, 0, 0.13)))
shelf.attach_part("books", row)
scene = shelf
"""
)


def _run(source: str):
    namespace: dict = {}
    exec(compile(source, "<program>", "exec"), namespace)
    return namespace["scene"]


def _failed(report) -> set[str]:
    return {v.id for v in report.verdicts if not v.passed}


CASES = {
    "drawer_in_cavity": (DRAWER_IN_CAVITY, None, "default:connected", "rest it on body's surface"),
    "spoke_in_shade": (SPOKE_IN_SHADE, {"kind": "contact", "a": "spoke", "b": "shade"}, "c", "shorten"),
    "tilted_backrest": (TILTED_BACKREST, None, "default:connected", "above seat"),
    "hinge_barrel": (HINGE_BARREL, None, "default:connected", "against base"),
    "book_in_row": (BOOK_IN_ROW, {"kind": "no_overlap", "a": "books/*", "b": "books/*"}, "c", "along -x"),
}


LEANING_BOOK = (
    HEAD
    + """
shelf = Asset("Shelf")
shelf.attach_part("board", Cube((0.4, 0.25, 0.02), center=(0, 0, 0.01)))
leaning = rotate_shape(Cube((0.03, 0.2, 0.22), center=(0, 0, 0.13)), euler=(0, 15, 0))
shelf.attach_part("book", place_on_axis(leaning, shelf["board"], axis="+z", gap=0.006))
scene = shelf
"""
)

GAPPED_LEG = (
    HEAD
    + """
t = Asset("Table")
t.attach_part("top", Cube((1.0, 0.6, 0.05), center=(0, 0, 0.725)))
for i, x in enumerate((-0.45, 0.45)):
    h = 0.7 - 0.004 * i  # leg_1 stands on the floor, 4 mm short of the top
    t.attach_part(f"leg_{i}", Cylinder(0.03, height=h, center=(x, 0, h / 2)))
scene = t
"""
)

CASES.update(
    {
        "leaning_book": (
            LEANING_BOOK,
            {"kind": "supported_by", "a": "book", "b": "board"},
            "c",
            "Rest it on board's surface",
        ),
        "gapped_leg": (
            GAPPED_LEG,
            {"kind": "contact", "a": "leg_*", "b": "top"},
            "c",
            "Lengthen it by 0.0040 towards top",
        ),
    }
)


LOPSIDED_DESK = (
    HEAD
    + """
d = Asset("Desk")
d.attach_part("top", Cube((1.2, 0.6, 0.03), center=(0, 0, 0.735)))
d.attach_part("leg", Cube((0.05, 0.6, 0.72), center=(-0.575, 0, 0.36)))
d.attach_part("pedestal", Cube((0.45, 0.6, 0.72), center=(0.375, 0, 0.36)))
scene = d
"""
)

CASES["lopsided_desk"] = (LOPSIDED_DESK, {"kind": "symmetric", "part": ".", "plane": "x"}, "c", "no safe automatic fix")


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_hint_applied_fixes_its_check_and_breaks_nothing(name):
    program, constraint, check_id, words = CASES[name]
    constraints = [dict(constraint, id="c")] if constraint else []
    before = check_constraints(_run(program), constraints)
    verdict = {v.id: v for v in before.verdicts}[check_id]
    assert not verdict.passed, verdict.message
    assert words in verdict.hint, verdict.hint
    assert "floor" not in verdict.hint.split(":")[0] or name == "drawer_in_cavity", verdict.hint
    if verdict.fix is None:  # the hint says why it has no edit, and proposes no deletion
        assert "detach" not in verdict.hint and "no safe automatic fix" in verdict.hint, verdict.hint
        return
    assert verdict.hint.endswith(verdict.fix), (verdict.hint, verdict.fix)
    fixed = program + verdict.fix + "\n"
    after = check_constraints(_run(fixed), constraints)
    now = {v.id: v for v in after.verdicts}
    assert now[check_id].passed, (verdict.hint, now[check_id].message)
    new = _failed(after) - _failed(before)
    assert not new, [now[i].message for i in new]
