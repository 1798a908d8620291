"""A small living room: walls, a rug, a sofa, a coffee table, a lamp and a gallery wall (grid_shapes).

The floorboards and the rug are textured, and each frame shows a landscape painted with numpy (decal)."""

import numpy as np

from adsl import *

ROOM_W, ROOM_D, WALL_H, T = 4.0, 3.0, 2.4, 0.1
FLOOR, WALL, RUG = (0.62, 0.48, 0.34), (0.92, 0.9, 0.86), (0.55, 0.2, 0.2)
FABRIC, WOOD = (0.3, 0.38, 0.5), (0.45, 0.3, 0.18)
BRICK = "ceramic"  # fired clay: plastered brick walls

room = Asset("living_room", material="wood")  # floor, table and frames; walls, rug, sofa and lamp below
floor = room.attach_part(
    "floor",
    set_texture(
        Cube((ROOM_W, ROOM_D, 0.05), center=(0, 0, 0.025), color=FLOOR),
        picture("wood", color=(0.66, 0.5, 0.35), background=(0.5, 0.36, 0.24)),
        tile=1.0,
    ),
)  # floorboards
back_wall = room.attach_part(
    "back_wall",
    place_on_axis(
        Cube((ROOM_W, T, WALL_H), center=(0, ROOM_D / 2 - T / 2, 0), color=WALL, material=BRICK), floor, axis="+z"
    ),
)
left_wall = room.attach_part(
    "left_wall",
    place_on_axis(
        Cube((T, ROOM_D - T, WALL_H), center=(-ROOM_W / 2 + T / 2, -T / 2, 0), color=WALL, material=BRICK),
        floor,
        axis="+z",
    ),
)

rug = set_texture(
    Cube((2.0, 1.4, 0.01), center=(0.2, -0.2, 0), color=RUG, material="fabric"), picture("fabric", color=RUG), tile=0.25
)
rug = room.attach_part("rug", place_on_axis(rug, floor, axis="+z"))

# Sofa against the back wall: a seat block, a back cushion and two arms, upholstered: every block has
# well-rounded edges (round_edges keeps its box, so the blocks still meet face to face).
# Upholstery on a frame, mostly foam and air: 90 kg/m^3 makes the solid blocks a 70 kg sofa.
sofa = set_density(Asset("sofa", material="fabric"), 90)
seat = sofa.attach_part("seat", round_edges(Cube((1.8, 0.8, 0.42), center=(0.2, 0, 0.21), color=FABRIC), 0.05))
sofa.attach_part(
    "backrest",
    align_anchors(
        round_edges(Cube((1.8, 0.2, 0.4), color=FABRIC), 0.07), seat, anchor="back_bottom", target_anchor="back_top"
    ),
)
for side in ("left", "right"):
    other = "right" if side == "left" else "left"
    sofa.attach_part(
        f"arm_{side}",
        align_anchors(
            round_edges(Cube((0.18, 0.8, 0.22), color=FABRIC), 0.06),
            seat,
            anchor=f"{other}_bottom",
            target_anchor=f"{side}_bottom",
            offset=(0, 0, 0.2),
        ),
    )
sofa = place_on_axis(sofa, floor, axis="+z")
sofa = place_on_axis(sofa, back_wall, axis="-y")  # its back against the wall's front face
room.attach_part("sofa", sofa)

# Coffee table standing on the rug in front of the sofa.
table = Asset("coffee_table")
top = table.attach_part("top", round_edges(Cube((1.0, 0.5, 0.03), center=(0, 0, 0.385), color=WOOD), 0.008))
for i, corner in enumerate(("left_front", "right_front", "right_back", "left_back"), 1):
    table.attach_part(
        f"leg_{i}",
        align_anchors(
            Cube((0.04, 0.04, 0.37), color=WOOD), top, anchor=f"{corner}_top", target_anchor=f"{corner}_bottom"
        ),
    )
table = place_on_axis(table, rug, axis="+z")
table = offset_from(table, None, (0.2, -0.55, shape_center(table)[2]))
room.attach_part("coffee_table", table)

# Floor lamp in the corner between the sofa and the left wall.
lamp = Asset("floor_lamp", material="aluminium")
foot = lamp.attach_part("foot", Cylinder(0.15, height=0.03, center=(0, 0, 0.015), color=(0.2, 0.2, 0.2)))
pole = lamp.attach_part("pole", place_on_axis(Cylinder(0.015, height=1.5, color=(0.2, 0.2, 0.2)), foot, axis="+z"))
shade = Cylinder(0.2, height=0.3, color=(0.95, 0.9, 0.75), material="fabric")  # solid, but a shade is a thin skin
lamp.attach_part("shade", place_on_axis(set_density(shade, 10), pole, axis="+z"))
lamp = place_on_axis(lamp, floor, axis="+z")
lamp = offset_from(lamp, None, (-1.5, 1.0, shape_center(lamp)[2]))
room.attach_part("floor_lamp", lamp)


# Gallery wall: six framed pictures in a 2 x 3 grid hanging flat on the back wall (xz plane). Each canvas
# is painted here with numpy: a sky fading to a horizon colour, a sun, and hills in front.
def painting(sky, glow, hills, sun_x):
    y, x = np.mgrid[0:60, 0:80] / 60.0
    img = np.array(sky) * (1 - y[..., None]) + np.array(glow) * y[..., None]
    img[(x - sun_x) ** 2 + (y - 0.45) ** 2 < 0.012] = (1.0, 0.93, 0.7)
    img[y > 0.68 + 0.08 * np.sin(6 * x + sun_x * 9)] = hills
    return img


canvases = [
    painting((0.2, 0.3, 0.6), (0.95, 0.6, 0.3), (0.15, 0.25, 0.15), 0.4),
    painting((0.1, 0.15, 0.35), (0.8, 0.4, 0.5), (0.1, 0.1, 0.2), 0.9),
    painting((0.5, 0.75, 0.95), (0.95, 0.95, 0.85), (0.3, 0.5, 0.2), 1.0),
    painting((0.3, 0.1, 0.3), (0.95, 0.5, 0.2), (0.2, 0.1, 0.1), 0.6),
    painting((0.4, 0.6, 0.8), (0.9, 0.8, 0.6), (0.45, 0.35, 0.2), 0.25),
    painting((0.05, 0.05, 0.15), (0.3, 0.3, 0.6), (0.05, 0.1, 0.1), 1.1),
]
frames = grid_shapes(
    [decal(Cube((0.4, 0.03, 0.3), color=(0.25, 0.18, 0.1)), c, side="-y", size=(0.36, 0.26)) for c in canvases],
    rows=2,
    cols=3,
    spacing=(0.55, 0.45),
    plane="xz",
    center=(0.2, 0, 1.6),
)
room.attach_part("gallery", place_on_axis(frames, back_wall, axis="-y"))

scene = room
