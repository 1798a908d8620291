"""Sewing box: a lid hinged along its left edge (about y), a drawer that slides out of the front."""

from adsl import *

W, D, H, T = 0.4, 0.28, 0.22, 0.012  # outer size, board thickness
DRAWER_H = 0.07  # height of the drawer bay at the bottom
WOOD, LID, METAL = (0.72, 0.52, 0.34), (0.62, 0.42, 0.28), (0.6, 0.6, 0.62)

box = Asset("sewing_box")

# Carcass: a floor, four walls and a shelf over the drawer bay.
box.attach_part("floor", Cube((W, D, T), center=(0, 0, T / 2), color=WOOD))
for name, x in (("wall_left", -W / 2 + T / 2), ("wall_right", W / 2 - T / 2)):
    box.attach_part(name, Cube((T, D, H - 2 * T), center=(x, 0, H / 2), color=WOOD))
box.attach_part("wall_back", Cube((W - 2 * T, T, H - 2 * T), center=(0, D / 2 - T / 2, H / 2), color=WOOD))
box.attach_part(
    "wall_front", Cube((W - 2 * T, T, H - DRAWER_H - 2 * T), center=(0, -D / 2 + T / 2, (H + DRAWER_H) / 2), color=WOOD)
)
box.attach_part("shelf", Cube((W - 2 * T, D - 2 * T, T), center=(0, 0, DRAWER_H + T / 2), color=WOOD))

# Lid: a board on the walls' top edges; the hinge runs along y under its left edge, and a
# positive angle about -y lifts its free (right) edge.
lid = Asset("lid")
lid.attach_part("board", Cube((W, D, T), center=(0, 0, H - T / 2), color=LID))
knob = align_anchors(
    Sphere(0.012, color=METAL), lid["board"], anchor="bottom", target_anchor="top_right", offset=(-0.03, 0, 0)
)
lid.attach_part("knob", knob)
box.attach_part("lid", lid)
box.revolute("lid", axis="-y", origin=(-W / 2, 0, H - T), limit=(0.0, 1.75))

# Drawer: an open tray in the bay, its front flush with the carcass, sliding out along -y.
tray = Cube(
    (W - 2 * T - 0.006, D - T - 0.01, DRAWER_H - T - 0.004), center=(0, -0.005, (DRAWER_H + T - 0.004) / 2), color=WOOD
)
hollow = translate_shape(scale_shape(tray, (0.9, 0.9, 1.0)), (0, 0, 0.008))
drawer = Asset("drawer")
drawer.attach_part("tray", boolean_difference(tray, hollow))
pull = align_anchors(Cube((0.08, 0.012, 0.012), color=METAL), drawer["tray"], anchor="back", target_anchor="front")
drawer.attach_part("pull", pull)
box.attach_part("drawer", drawer)
box.prismatic("drawer", axis="-y", limit=(0.0, 0.2))

scene = box
