"""A corpus of failing models and the machinery that applies their hints.

Each case is a program and the constraints it is checked against. Every
failed verdict's ``fix`` is appended to the program, the program runs again,
and :func:`apply_every_hint` reports, for each fix, whether the check that
produced it now passes, whether a check fails that passed before, and whether
the number of parts and joints stayed the same (a mirrored partner adds the
one part its hint names). A failed verdict without a fix must say that it has
no safe fix. The cases are the ones of issue 24 (hints that deleted joints,
moved parts the wrong way or could not succeed) plus failures made by
moving parts of every shipped example.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from adsl.checks import check_constraints
from adsl.checks.hints import NO_SAFE_FIX

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
HEAD = "from adsl import *\n"


@dataclass
class Outcome:
    case: str
    check: str
    fix: str | None
    passed: bool = False  # the check passes after the fix
    new_failures: tuple[str, ...] = ()
    counts: tuple[tuple[int, int], tuple[int, int]] = ((0, 0), (0, 0))  # (parts, joints) before, after
    error: str | None = None

    @property
    def ok(self) -> bool:
        if self.fix is None:
            return self.error is None
        added = len(re.findall(r"\.attach_part\(", self.fix))  # a mirrored partner
        (p0, j0), (p1, j1) = self.counts
        return self.error is None and self.passed and not self.new_failures and p1 == p0 + added and j1 == j0


def run(source: str):
    namespace: dict = {}
    exec(compile(source, "<program>", "exec"), namespace)
    return namespace["scene"]


def _counts(asset) -> tuple[int, int]:
    from adsl.evaluate import evaluate

    scene = evaluate(asset)
    return len(scene.parts), len(scene.joints)


def failed(report) -> dict[str, object]:
    """Failed verdicts by id, leaving out the checker's own time-budget notices
    (which pairs it had time to test depends on the machine's load, not on the model)."""
    return {v.id or v.kind: v for v in report.verdicts if not v.passed and not _budget_notice(v)}


def _budget_notice(v) -> bool:
    return v.id == "default:overlap:budget" or v.message.startswith("too many touching parts to check")


def apply_every_hint(case: str, program: str, constraints: list[dict]) -> list[Outcome]:
    asset = run(program)
    before = failed(check_constraints(asset, constraints))
    counts = _counts(asset)
    out = []
    for check, verdict in before.items():
        if verdict.fix is None:
            error = None if verdict.hint and NO_SAFE_FIX in verdict.hint else f"no fix, and no word why: {verdict.hint}"
            out.append(Outcome(case, check, None, error=error))
            continue
        outcome = Outcome(case, check, verdict.fix)
        try:
            fixed = run(program.rstrip("\n") + "\n" + verdict.fix + "\n")
            after = failed(check_constraints(fixed, constraints))
        except Exception as exc:  # a fix that does not run is a failure of the hint
            outcome.error = f"{type(exc).__name__}: {exc}"
            out.append(outcome)
            continue
        outcome.passed = check not in after
        outcome.new_failures = tuple(sorted(set(after) - set(before)))
        outcome.counts = (counts, _counts(fixed))
        out.append(outcome)
    return out


# -- the issue's cases ---------------------------------------------------------
PROPELLER_OVERLAP = (
    HEAD
    + """
plane = Asset("Plane")
plane.attach_part("body", Cylinder(0.06, height=0.6, center=(0.3, 0, 0.3), axis="x"))
prop = Asset("prop")
prop.attach_part("hub", Cylinder(0.03, height=0.04, center=(-0.01, 0, 0.3), axis="x"))  # 1 cm into the nose
prop.attach_part("blade", Cube((0.01, 0.4, 0.03), center=(-0.02, 0, 0.3)))
plane.revolute(prop, axis="-x", origin=(0, 0, 0.3), limit=None, joint_name="propeller")
plane.attach_part("stand", Cylinder(0.01, height=0.24, center=(0.3, 0, 0.12)))
scene = plane
"""
)

CASTER_HOOD = (
    HEAD
    + """
caster = Asset("Caster")
caster.attach_part("plate", Cube((0.08, 0.08, 0.01), center=(0, 0, 0.125)))
caster.attach_part("hood", boolean_difference(Cube((0.05, 0.09, 0.06), center=(0, 0, 0.09)),
                                              Cube((0.04, 0.1, 0.06), center=(0, 0, 0.08))))
wheel = Cylinder(0.04, height=0.03, center=(0, 0, 0.075), axis="x")  # its top 5 mm into the hood's roof
caster.attach_part("wheel", wheel)
caster.revolute("wheel", axis="+x", origin=(0, 0, 0.075), limit=None)
caster.attach_part("axle", Cylinder(0.004, height=0.05, center=(0, 0, 0.075), axis="x"))
scene = caster
"""
)

TEAPOT = (
    HEAD
    + """
pot = Asset("Teapot")
pot.attach_part("body", boolean_difference(Cylinder(0.08, height=0.12, center=(0, 0, 0.06)),
                                           Cylinder(0.07, height=0.12, center=(0, 0, 0.07))))
pot.attach_part("handle", Torus(0.035, 0.008, center=(0.115 + 0.01, 0, 0.07), axis="y"))  # 1 cm off the wall
pot.attach_part("lid", Cylinder(0.078, height=0.01, center=(0, 0, 0.12 + 0.005 + 0.027)))  # 2.7 cm above the rim
pot.attach_part("knob", Sphere(0.012, center=(0, 0, 0.12 + 0.027 + 0.01 + 0.01)))
scene = pot
"""
)

BAY_DRAWER = (
    HEAD
    + """
chest = Asset("Chest")
chest.attach_part("shell", boolean_difference(Cube((0.6, 0.5, 0.4), center=(0, 0, 0.2)),
                                              Cube((0.54, 0.5, 0.16), center=(0, -0.03, 0.2))))
for i in range(1):  # built in a loop: no variable holds it
    chest.attach_part(f"drawer_{i}", Cube((0.53, 0.44, 0.14), center=(0, -0.03, 0.12 + 0.004 + 0.07)))
scene = chest
"""
)

GUITAR = (
    HEAD
    + """
guitar = Asset("Guitar")
guitar.attach_part("body", Cube((0.4, 0.1, 0.3), center=(0, 0, 0.15)))
guitar.attach_part("neck", Cube((0.6, 0.05, 0.04), center=(0.2 + 0.3 - 0.012, 0, 0.2)))  # 12 mm into the body
scene = guitar
"""
)

ARMREST = (
    HEAD
    + """
chair = Asset("Chair")
chair.attach_part("seat", Cube((0.5, 0.5, 0.05), center=(0, 0, 0.45)))
chair.attach_part("cushion", Cube((0.46, 0.46, 0.04), center=(0, 0, 0.495)))
chair.attach_part("armrest_l", Cube((0.02, 0.4, 0.2), center=(-0.24, 0, 0.575)))
scene = chair
"""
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

BOOK_ROW = (
    HEAD
    + """
shelf = Asset("Shelf")
shelf.attach_part("board", Cube((0.7, 0.25, 0.02), center=(0, 0, 0.01)))
shelf.attach_part("side_l", Cube((0.02, 0.25, 0.3), center=(-0.36, 0, 0.15)))
shelf.attach_part("side_r", Cube((0.02, 0.25, 0.3), center=(0.36, 0, 0.15)))
books = Asset("books")
row = Asset("row")
xs = [-0.3 + 0.04 * i for i in range(16)]
xs[5] += 0.012  # book 5 leans into book 6
for i, x in enumerate(xs):
    row.attach_part(f"part_{i}", Cube((0.03, 0.2, 0.22), center=(x, 0, 0.13)))
books.attach_part("row", row)
shelf.attach_part("books", books)
scene = shelf
"""
)

SLATS = (
    HEAD
    + """
bench = Asset("Bench")
bench.attach_part("frame", Cube((1.0, 0.4, 0.04), center=(0, 0, 0.42)))
for i, x in enumerate([-0.4, -0.2, 0.03, 0.2, 0.37]):  # slats 2 and 4 are off
    bench.attach_part(f"slat_{i}", Cube((0.06, 0.4, 0.02), center=(x, 0, 0.45)))
scene = bench
"""
)

DRAWER_LIMIT = (
    HEAD
    + """
cab = Asset("Cabinet")
cab.attach_part("shell", boolean_difference(Cube((0.5, 0.45, 0.3), center=(0, 0, 0.15)),
                                            Cube((0.44, 0.45, 0.24), center=(0, -0.02, 0.15))))
cab.attach_part("drawer", Cube((0.44, 0.41, 0.1), center=(0, -0.02, 0.03 + 0.05)))
cab.prismatic("drawer", axis="-y", limit=(0.0, 0.7))  # the drawer is only 0.41 deep
scene = cab
"""
)

HINGES = (
    HEAD
    + """
cab = Asset("Cupboard")
cab.attach_part("back", Cube((0.8, 0.02, 0.6), center=(0, 0.21, 0.3)))
cab.attach_part("side_l", Cube((0.02, 0.45, 0.6), center=(-0.39, -0.025, 0.3)))  # beside the doors' edges
cab.attach_part("side_r", Cube((0.02, 0.45, 0.6), center=(0.39, -0.025, 0.3)))
cab.attach_part("door_l", Cube((0.38, 0.02, 0.58), center=(-0.19, -0.21, 0.3)))
cab.attach_part("door_r", Cube((0.38, 0.02, 0.58), center=(0.19, -0.21, 0.3)))
cab.revolute("door_l", axis="-z", origin=(-0.38, -0.22, 0), limit=(0.0, 3.1))  # swings into the side panel
cab.revolute("door_r", axis="+z", origin=(0.38, -0.22, 0), limit=(0.0, 3.1))
scene = cab
"""
)

ROTATED_SUBTREE = (
    HEAD
    + """
robot = Asset("Robot")
robot.attach_part("base", Cube((0.2, 0.2, 0.1), center=(0, 0, 0.05)))
arm = Asset("arm")
arm.attach_part("link", Cube((0.04, 0.04, 0.3), center=(0, 0, 0.25)))
arm.attach_part("tool", Cube((0.06, 0.06, 0.02), center=(0, 0, 0.41 + 0.01)))  # floats 1 cm above the link
robot.attach_part("arm", rotate_shape(arm, axis="+y", angle=30, center=(0, 0, 0.1)))
robot.revolute("arm", axis="+y", origin=(0, 0, 0.1), limit=(-1.0, 1.0), initial=0.5)  # posed: turned 29 deg more
scene = robot
"""
)

FAN = (
    HEAD
    + """
fan = Asset("Fan")
fan.attach_part("hub", Cylinder(0.03, height=0.02, center=(0, 0, 0.01)))
for i, angle in enumerate([0, 72, 150, 216, 288]):  # blade 2 is 6 degrees off
    blade = Cube((0.12, 0.03, 0.004), center=(0.03 + 0.06 - 0.001, 0, 0.01))
    fan.attach_part(f"blade_{i}", rotate_shape(blade, "+z", angle, center=(0, 0, 0)))
scene = fan
"""
)

TRAY = (
    HEAD
    + """
tray = Asset("Tray")
tray.attach_part("box", boolean_difference(Cube((0.3, 0.2, 0.05), center=(0, 0, 0.025)),
                                           Cube((0.28, 0.18, 0.05), center=(0, 0, 0.035))))
tray.attach_part("spoon", Cube((0.16, 0.02, 0.01), center=(0.08, 0, 0.015)))  # 3 cm past the rim
scene = tray
"""
)

TURNED_CHEST = (
    HEAD
    + """
chest = Asset("Chest")
chest.attach_part("body", Cube((0.6, 0.4, 0.3), center=(0, 0, 0.15)))
chest.attach_part("lid", Cube((0.6, 0.4, 0.03), center=(0, 0, 0.315)))
chest.revolute("lid", axis="+y", origin=(0, 0.2, 0.3), limit=(0.0, 1.5))  # should turn about the back edge (x)
scene = rotate_shape(chest, "+z", 30, center=(0, 0, 0))  # the whole chest, turned: its back edge is not along x
"""
)

INWARD_DOOR = (
    HEAD
    + """
cab = Asset("Cupboard")
cab.attach_part("carcass", boolean_difference(Cube((0.6, 0.4, 0.8), center=(0, 0, 0.4)),
                                              Cube((0.56, 0.4, 0.76), center=(0, -0.02, 0.4))))
cab.attach_part("door", Cube((0.6, 0.02, 0.8), center=(0, -0.21, 0.4)))
cab.revolute("door", axis="+z", origin=(-0.3, -0.2, 0), limit=(0.0, 1.6))  # opens into the carcass
scene = cab
"""
)

OFF_DOOR = (
    HEAD
    + """
cab = Asset("Wardrobe")
cab.attach_part("body", Cube((0.8, 0.5, 1.6), center=(0, 0, 0.8)))
door = Asset("door")
door.attach_part("panel", Cube((0.8, 0.02, 1.6), center=(0, -0.25 - 0.01 - 0.003, 0.8)))  # built 3 mm off the front
door.attach_part("knob", Sphere(0.02, center=(0.35, -0.25 - 0.02 - 0.003 - 0.02, 0.9)))
cab.revolute(door, axis="+z", origin=(-0.4, -0.25 - 0.003, 0), limit=(0.0, 1.5), joint_name="door")
scene = cab
"""
)

ISSUE_CASES: dict[str, tuple[str, list[dict]]] = {
    "door_built_off_its_body": (OFF_DOOR, []),
    "turned_subtree_axis": (
        TURNED_CHEST,
        [{"kind": "joint", "name": "lid", "type": "revolute", "axis": [0.866025, 0.5, 0.0], "id": "hinge"}],
    ),
    "inward_door": (
        INWARD_DOOR,
        [{"kind": "joint_motion", "name": "door", "part": "door", "direction": "-y", "id": "opens-out"}],
    ),
    "fan_blades": (
        FAN,
        [{"kind": "evenly_spaced", "part": "blade_*", "around": "z", "center": [0, 0, 0.01], "id": "radial"}],
    ),
    "spoon_in_tray": (TRAY, [{"kind": "inside", "a": "spoon", "b": "box", "id": "in"}]),
    "propeller_overlap": (PROPELLER_OVERLAP, []),
    "caster_hood": (CASTER_HOOD, []),
    "teapot_handle_and_lid": (
        TEAPOT,
        [
            {"kind": "supported_by", "a": "lid", "b": "body", "id": "lid"},
            {"kind": "contact", "a": "handle", "b": "body", "id": "handle"},
        ],
    ),
    "bay_drawer": (BAY_DRAWER, [{"kind": "supported_by", "a": "drawer_*", "b": "shell", "id": "rests"}]),
    "guitar_neck": (GUITAR, [{"kind": "right_of", "a": "neck", "b": "body", "id": "neck"}]),
    "one_part_symmetry": (
        ARMREST,
        [{"kind": "symmetric", "part": "armrest_*", "plane": "x", "about": 0, "id": "arms"}],
    ),
    "whole_asset_symmetry": (LOPSIDED_DESK, [{"kind": "symmetric", "part": ".", "plane": "x", "id": "sym"}]),
    "book_row": (
        BOOK_ROW,
        [
            {"kind": "no_overlap", "a": "books/row/*", "b": "books/row/*", "id": "books"},
            {"kind": "size", "part": "books/row/part_3", "axis": "z", "min": 0.5, "id": "tall"},
        ],
    ),
    "slats": (SLATS, [{"kind": "evenly_spaced", "part": "slat_*", "axis": "x", "id": "even"}]),
    "drawer_limit": (DRAWER_LIMIT, [{"kind": "attached", "name": "drawer", "at": "limits", "id": "runs"}]),
    "identical_hinges": (HINGES, [{"kind": "joint_clearance", "name": "door_*", "id": "swing"}]),
    "rotated_subtree": (ROTATED_SUBTREE, []),
}


# -- failures made by moving parts of every example ------------------------------
PERTURBATIONS = {"lifted": (0.0, 0.0, 0.02), "shifted": (0.015, 0.0, 0.0), "sunk": (0.0, 0.0, -0.01)}


def perturbed_names() -> list[str]:
    """``example:perturbation`` for every shipped example (cheap: nothing runs)."""
    return [f"{p.stem}:{k}" for p in sorted(EXAMPLES.glob("*.py")) for k in PERTURBATIONS]


def perturbed_case(name: str) -> tuple[str, list[dict]]:
    """The example with one of its parts (the middle one of its parts list,
    a stable choice) lifted 2 cm or shifted 1.5 cm along x, or its last part
    sunk 1 cm."""
    stem, kind = name.split(":")
    source = (EXAMPLES / f"{stem}.py").read_text()
    paths = _part_paths(source)
    target = paths[-1] if kind == "sunk" else paths[len(paths) // 2]  # the last part sinks into what holds it
    return source.rstrip("\n") + f"\nscene.move_part({target!r}, {PERTURBATIONS[kind]})\n", []


def perturbed_cases() -> dict[str, tuple[str, list[dict]]]:
    return {name: perturbed_case(name) for name in perturbed_names()}


def _part_paths(source: str) -> list[str]:
    from adsl.evaluate import evaluate

    return [p.path for p in evaluate(run(source)).parts]
