"""Office desk: veneered panel legs, a modesty panel and a pedestal of three drawers (align_anchors, prismatic).

The pedestal is a carcass of boards with three bays; each drawer is an open box resting on the board
below its bay, with a front and a bar handle, sliding out along -y on a prismatic joint.
"""

from adsl import *

WIDTH, DEPTH, HEIGHT = 1.4, 0.7, 0.75
BOARD = 0.025  # panel thickness
WOOD, METAL = (0.76, 0.6, 0.42), (0.72, 0.72, 0.74)
VENEER = picture("wood", color=(0.78, 0.62, 0.44), background=(0.64, 0.48, 0.31))


def veneered(shape, along="x"):
    """The board with wood grain running ``along`` it (one picture copy per 80 cm: few seams)."""
    return set_texture(shape, VENEER, axis=along, tile=0.8)


desk = Asset("desk", material="wood")  # every board; the handles are steel
top = desk.attach_part(
    "desktop",
    veneered(
        round_edges(  # eased edges, the box unchanged
            Cube((WIDTH, DEPTH, BOARD), center=(0, 0, HEIGHT - BOARD / 2), color=WOOD), 0.006
        )
    ),
)

# Side panels hang from the top, 2 cm in from each end.
panel = (BOARD, DEPTH - 0.04, HEIGHT - BOARD)
left = desk.attach_part(
    "left_panel",
    align_anchors(
        veneered(Cube(panel, color=WOOD), "z"), top, anchor="left_top", target_anchor="left_bottom", offset=(0.02, 0, 0)
    ),
)
right = desk.attach_part(
    "right_panel",
    align_anchors(
        veneered(Cube(panel, color=WOOD), "z"),
        top,
        anchor="right_top",
        target_anchor="right_bottom",
        offset=(-0.02, 0, 0),
    ),
)

# The modesty panel spans exactly between the side panels, set 5 cm in from the back.
span = shape_min(right)[0] - shape_max(left)[0]
modesty = align_anchors(
    veneered(Cube((span, BOARD, 0.35), color=WOOD)),
    top,
    anchor="back_top",
    target_anchor="back_bottom",
    offset=(0, -0.05, 0),
)
desk.attach_part("modesty_panel", modesty)

# The pedestal's outline: under the top, against the right panel, in front of the modesty panel.
x0, x1 = shape_min(right)[0] - 0.42, shape_min(right)[0]
y0, y1 = shape_min(top)[1] + 0.04, shape_min(modesty)[1]  # front plane, back
z1 = shape_min(top)[2]
z0 = z1 - 0.45
pedestal = Asset("pedestal")


def board(x, y, z):
    """A board filling [x0, x1] x [y0, y1] x [z0, z1] (each argument a (low, high) pair)."""
    size, center = tuple(b - a for a, b in (x, y, z)), tuple((a + b) / 2 for a, b in (x, y, z))
    return veneered(Cube(size, center=center, color=WOOD))


pedestal.attach_part("side", board((x0, x0 + BOARD), (y0, y1), (z0, z1)))
pedestal.attach_part("back", board((x0 + BOARD, x1), (y1 - BOARD, y1), (z0, z1)))
pedestal.attach_part("bottom", board((x0 + BOARD, x1), (y0, y1 - BOARD), (z0, z0 + BOARD)))
# Three equal fronts cover the face with 3 mm gaps; a rail sits behind each gap between two fronts.
GAP, FRONT_H = 0.003, (z1 - z0 - 4 * 0.003) / 3
rails = [z0 + k * (z1 - z0) / 3 for k in (1, 2)]
for k, z in enumerate(rails, 1):
    pedestal.attach_part(f"rail_{k}", board((x0 + BOARD, x1), (y0, y1 - BOARD), (z - BOARD / 2, z + BOARD / 2)))
desk.attach_part("pedestal", pedestal)

# Bays from the top down: drawer_1 is the top drawer. Each box rests on the board below its bay,
# 5 mm clear of the side and the right panel and 1 cm below the board above.
floors = [rails[1] + BOARD / 2, rails[0] + BOARD / 2, z0 + BOARD]
ceilings = [z1, rails[1] - BOARD / 2, rails[0] - BOARD / 2]
box_depth = y1 - BOARD - 0.01 - y0
# A bar pull: a steel rod bent into a flat U whose two legs stand off the drawer front.
PULL = sweep(
    Circle(0.005),
    [(-0.065, 0.0, 0), (-0.065, -0.02, 0), (-0.06, -0.028, 0), (0.06, -0.028, 0), (0.065, -0.02, 0), (0.065, 0.0, 0)],
    color=METAL,
    material="steel",
)
for i, (b0, b1) in enumerate(zip(floors, ceilings, strict=True), 1):
    drawer = desk.attach_part(f"drawer_{i}", Asset(f"drawer_{i}"))
    box = board((x0 + BOARD + 0.005, x1 - 0.005), (y0, y0 + box_depth), (b0, b1 - 0.01))
    cavity = translate_shape(scale_shape(box, (0.94, 0.97, 1.0)), (0, 0, 0.012))  # 8-12 mm walls, a 12 mm floor
    drawer.attach_part("box", boolean_difference(box, cavity))
    f_top = z1 - GAP - (i - 1) * (FRONT_H + GAP)
    front = drawer.attach_part(
        "front", round_edges(board((x0 + 0.01, x1 - 0.01), (y0 - 0.018, y0), (f_top - FRONT_H, f_top)), 0.003)
    )
    handle = align_anchors(PULL, front, anchor="back", target_anchor="front")
    drawer.attach_part("handle", handle)
    # Out along -y by up to 0.4 m of the box's 0.55 m: the rest stays on its runners.
    desk.prismatic(f"drawer_{i}", axis="-y", limit=(0.0, 0.4))

scene = desk
