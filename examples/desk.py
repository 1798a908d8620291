"""Office desk: panel legs, a modesty panel and a drawer pedestal (align_anchors, stack_shapes).

The pedestal is a solid block with fixed drawer fronts: nothing here moves (cabinet.py has prismatic drawers).
"""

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
