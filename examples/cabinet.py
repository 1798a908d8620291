"""Cabinet: two hinged doors (revolute) over two sliding drawers (prismatic), built from panels."""

from adsl import *

W, D, H, T = 0.8, 0.45, 0.9, 0.018  # outer size, board thickness
SPLIT = 0.5  # height of the shelf between drawers and doors
GAP = 0.003  # clearance around fronts
WOOD, FRONT, METAL = (0.82, 0.74, 0.6), (0.93, 0.93, 0.9), (0.55, 0.55, 0.58)
FRONT_Y = -D / 2  # the carcass's front plane

cabinet = Asset("cabinet", material="wood")  # every board; the handles are steel

# Carcass: sides on the floor, horizontal boards between them, a back board behind.
inner_w = W - 2 * T
cabinet.attach_part("side_left", Cube((T, D, H), center=(-W / 2 + T / 2, 0, H / 2), color=WOOD))
cabinet.attach_part("side_right", Cube((T, D, H), center=(W / 2 - T / 2, 0, H / 2), color=WOOD))
cabinet.attach_part("back", Cube((inner_w, T, H - 2 * T), center=(0, D / 2 - T / 2, H / 2), color=WOOD))
for name, z in (("bottom", T / 2), ("drawer_shelf", SPLIT / 2), ("middle", SPLIT), ("top", H - T / 2)):
    cabinet.attach_part(name, Cube((inner_w, D - T, T), center=(0, -T / 2, z), color=WOOD))


def front_panel(x0, x1, z0, z1):
    """A front board covering [x0, x1] x [z0, z1], touching the carcass's front plane."""
    return Cube((x1 - x0, T, z1 - z0), center=((x0 + x1) / 2, FRONT_Y - T / 2, (z0 + z1) / 2), color=FRONT)


def with_handle(panel, size, where, inset=0.04):
    """An Asset of a front board and a bar handle on its face, ``inset`` from one edge."""
    part = Asset("front")
    part.attach_part("panel", panel)
    offset = {"left": (inset, 0, 0), "right": (-inset, 0, 0), "top": (0, 0, -inset)}[where]
    handle = align_anchors(
        Cube(size, color=METAL, material="steel"),
        panel,
        anchor=f"back_{where}",
        target_anchor=f"front_{where}",
        offset=offset,
    )
    part.attach_part("handle", handle)
    return part


# Doors: overlay doors on the upper compartment. Each hinges on its outer vertical
# edge at the front plane; positive angles swing it out towards -y.
z0, z1 = SPLIT + GAP, H - GAP
left = with_handle(front_panel(-W / 2 + GAP, -GAP, z0, z1), (0.015, 0.02, 0.15), "right")
right = with_handle(front_panel(GAP, W / 2 - GAP, z0, z1), (0.015, 0.02, 0.15), "left")
cabinet.attach_part("door_left", left)
cabinet.attach_part("door_right", right)
# Each door turns about its back outer edge, so it stays on the carcass; a quarter turn keeps it clear of the side.
cabinet.revolute("door_left", axis="-z", origin=(-W / 2 + GAP, FRONT_Y, 0), limit=(0.0, 1.5708))
cabinet.revolute("door_right", axis="+z", origin=(W / 2 - GAP, FRONT_Y, 0), limit=(0.0, 1.5708))


def drawer(z_bottom, z_top):
    """A drawer: an open box resting on the board below, with a front and handle."""
    d = Asset("drawer")
    box_size = (inner_w - 0.02, D - T - 0.04, z_top - z_bottom - 0.03)
    box = Cube(box_size, center=(0, FRONT_Y + box_size[1] / 2, z_bottom + box_size[2] / 2), color=WOOD)
    cavity = scale_shape(box, (0.94, 0.94, 1.0))
    cavity = translate_shape(cavity, (0, 0, 0.012))
    d.attach_part("box", boolean_difference(box, cavity))
    d.attach_part(
        "front",
        with_handle(
            front_panel(-W / 2 + GAP, W / 2 - GAP, z_bottom - T / 2 + GAP, z_top + T / 2 - GAP),
            (0.2, 0.02, 0.015),
            "top",
        ),
    )
    return d


cabinet.attach_part("drawer_lower", drawer(T, SPLIT / 2 - T / 2))
cabinet.attach_part("drawer_upper", drawer(SPLIT / 2 + T / 2, SPLIT - T / 2))
for name in ("drawer_lower", "drawer_upper"):
    cabinet.prismatic(name, axis="-y", limit=(0.0, 0.3))

scene = cabinet
