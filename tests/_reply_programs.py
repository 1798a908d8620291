"""Programs and constraints the reply-size bench (and its test) send through the MCP tools.

The 13-part desk is an 11-part desk (the example desk before it had drawer boxes and a carcass)
with a keyboard tray and a monitor riser;
the 60-part asset is a bookshelf stocked with four rows of thirteen books.
"""

from __future__ import annotations

from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

# Kept here rather than read from examples/desk.py, so the bench measures the same 13 parts and the
# constraints below keep naming real parts whatever the example becomes.
_DESK_11 = '''"""Office desk: panel legs, a modesty panel and a pedestal with fixed drawer fronts."""

from adsl import *

WIDTH, DEPTH, HEIGHT = 1.4, 0.7, 0.75
BOARD = 0.025  # panel thickness
WOOD, METAL = (0.76, 0.6, 0.42), (0.72, 0.72, 0.74)

desk = Asset("desk")
top = desk.attach_part("desktop", Cube((WIDTH, DEPTH, BOARD), center=(0, 0, HEIGHT - BOARD / 2), color=WOOD))

# Side panels hang from the top, 2 cm in from each end.
panel = (BOARD, DEPTH - 0.04, HEIGHT - BOARD)
left = desk.attach_part("left_panel", align_anchors(
    Cube(panel, color=WOOD), top, anchor="left_top", target_anchor="left_bottom", offset=(0.02, 0, 0)))
right = desk.attach_part("right_panel", align_anchors(
    Cube(panel, color=WOOD), top, anchor="right_top", target_anchor="right_bottom", offset=(-0.02, 0, 0)))

# The modesty panel spans exactly between the side panels, set 5 cm in from the back.
span = shape_min(right)[0] - shape_max(left)[0]
modesty = align_anchors(Cube((span, BOARD, 0.35), color=WOOD), top,
                        anchor="back_top", target_anchor="back_bottom", offset=(0, -0.05, 0))
desk.attach_part("modesty_panel", modesty)

# A drawer pedestal under the top, against the right panel, in front of the modesty panel.
pedestal_size = (0.42, shape_min(modesty)[1] - shape_min(top)[1] - 0.04, 0.45)
pedestal = align_anchors(Cube(pedestal_size, color=WOOD), modesty, anchor="back_top", target_anchor="front_top")
pedestal = align_anchors(pedestal, right, anchor="right", target_anchor="left",
                         offset=(0, shape_center(pedestal)[1] - shape_center(right)[1], 0))
pedestal = offset_from(pedestal, None, (None, None, shape_min(top)[2] - pedestal_size[2] / 2))
desk.attach_part("pedestal", pedestal)

# Three fixed drawer fronts (no joints) stacked downwards on the pedestal's face, each with a bar handle.
drawers = Asset("drawers")
fronts = stack_shapes([Cube((0.4, 0.018, 0.14), color=WOOD) for _ in range(3)], axis="-z", gap=0.006)
fronts = align_anchors(fronts, pedestal, anchor="back_top", target_anchor="front_top", offset=(0, 0, -0.006))
for i, front in enumerate(fronts.parts.values(), 1):
    drawer = drawers.attach_part(f"drawer_{i}", Asset(f"drawer_{i}"))
    drawer.attach_part("front", front)
    handle = align_anchors(Cylinder(0.007, height=0.14, axis="x", color=METAL), front,
                           anchor="back", target_anchor="front")
    drawer.attach_part("handle", handle)
desk.attach_part("drawers", drawers)

scene = desk
'''

_DESK_EXTRAS = """
# A keyboard tray under the top and a monitor riser on it: 13 parts in all.
tray = align_anchors(Cube((0.6, 0.35, 0.015), color=WOOD), top, anchor="front_top",
                     target_anchor="front_bottom", offset=(-0.2, 0.02, 0))
desk.attach_part("keyboard_tray", tray)
desk.attach_part("monitor_riser", align_anchors(Cube((0.5, 0.22, 0.08), color=METAL), top,
                                                anchor="back_bottom", target_anchor="back_top", offset=(0, -0.05, 0)))
"""


def desk_13() -> str:
    head, tail = _DESK_11.rsplit("scene = desk", 1)
    return head + _DESK_EXTRAS + "\nscene = desk" + tail


def table_with_books() -> str:
    return (EXAMPLES / "table_with_books.py").read_text("utf-8")


STOCKED_BOOKSHELF = '''"""A bookshelf stocked with 52 books on four boards: 60 parts."""

from adsl import *

W, D, H, T = 1.0, 0.3, 1.6, 0.02
WOOD = (0.6, 0.42, 0.26)
COLORS = [(0.7, 0.15, 0.15), (0.15, 0.35, 0.65), (0.2, 0.55, 0.3), (0.85, 0.7, 0.25), (0.4, 0.25, 0.5)]

shelf = Asset("stocked_bookshelf")
shelf.attach_part("left_side", Cube((T, D, H), center=(-W / 2 + T / 2, 0, H / 2), color=WOOD))
shelf.attach_part("right_side", Cube((T, D, H), center=(W / 2 - T / 2, 0, H / 2), color=WOOD))
inner_w = W - 2 * T
shelf.attach_part("back", Cube((inner_w, T, H), center=(0, D / 2 - T / 2, H / 2), color=WOOD))
boards = distribute_along_axis(
    [Cube((inner_w, D - T, T), center=(0, -T / 2, T / 2), color=WOOD) for _ in range(5)],
    axis="+z", spacing=(H - T) / 4,
)
shelf.attach_part("boards", boards)

books = Asset("books")
for row, board in enumerate(list(boards.parts.values())[:4], 1):
    sizes = [(0.03 + 0.008 * (k % 3), 0.2 - 0.01 * (k % 2), 0.22 + 0.03 * ((k * 7 + row) % 4)) for k in range(13)]
    volumes = [Cube(size, center=(0, 0, size[2] / 2), color=COLORS[(k + row) % len(COLORS)])
               for k, size in enumerate(sizes)]
    line = stack_shapes(volumes, axis="+x")
    line = align_anchors(line, board, anchor="left_front_bottom", target_anchor="left_front_top",
                         offset=(0, 0.03, 0))
    books.attach_part(f"row_{row}", line)
shelf.attach_part("books", books)

scene = shelf
'''

# Twenty checks an agent might ask of the desk: sixteen pass, four probes are wrong on purpose.
DESK_CONSTRAINTS = [
    {"id": "top-exists", "kind": "exists", "part": "desktop"},
    {"id": "three-drawers", "kind": "count", "part": "drawers/drawer_*", "n": 3},
    {"id": "panels", "kind": "count", "part": "*_panel", "n": 3},
    {"id": "left-under-top", "kind": "supported_by", "a": "desktop", "b": "left_panel"},
    {"id": "right-under-top", "kind": "supported_by", "a": "desktop", "b": "right_panel"},
    {"id": "left-grounded", "kind": "grounded", "part": "left_panel"},
    {"id": "deep-probe", "kind": "size", "part": "desktop", "axis": "y", "min": 0.8},
    {"id": "one-piece", "kind": "connected"},
    {"id": "drawers-grounded-probe", "kind": "grounded", "part": "drawers/*"},
    {"id": "height", "kind": "size", "part": ".", "axis": "z", "min": 0.72, "max": 0.85},
    {"id": "width", "kind": "size", "part": "desktop", "axis": "x", "min": 1.3, "max": 1.5},
    {"id": "panels-apart", "kind": "left_of", "a": "left_panel", "b": "right_panel"},
    {"id": "pedestal-right", "kind": "right_of", "a": "pedestal", "b": "left_panel"},
    {"id": "modesty-behind", "kind": "behind", "a": "modesty_panel", "b": "pedestal"},
    {"id": "riser-on-top", "kind": "above", "a": "monitor_riser", "b": "desktop"},
    {"id": "tray-above-probe", "kind": "above", "a": "keyboard_tray", "b": "desktop"},
    {"id": "handles-on-fronts", "kind": "contact", "a": "drawers/drawer_1/handle", "b": "drawers/drawer_1/front"},
    {"id": "no-overlap", "kind": "no_overlap", "a": "pedestal", "b": "left_panel"},
    {"id": "drawers-spaced", "kind": "evenly_spaced", "part": "drawers/drawer_*/front", "axis": "z"},
    {"id": "symmetric-probe", "kind": "symmetric", "part": ".", "plane": "x"},
]
