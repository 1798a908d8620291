"""Laptop: a keyboard of tapered, round-cornered keycaps with printed legends set in a well, a trackpad
flush in its pocket, a screen showing a desktop in the lid, and the lid on a revolute hinge."""

from adsl import *

W, D = 0.32, 0.22  # footprint
BASE_T, LID_T = 0.018, 0.008
CORNER = 0.012  # plan radius of the case corners
ALU, BLACK, SCREEN, INK = (0.78, 0.79, 0.81), (0.12, 0.12, 0.13), (0.1, 0.15, 0.25), (0.85, 0.86, 0.88)

# Aluminium, but the base and lid are solid blocks standing in for a hollow case full of
# electronics: 1000 kg/m^3 gives a 1.8 kg laptop (solid aluminium would be 4.9 kg).
laptop = set_density(Asset("laptop", material="aluminium"), 1000)

# Base: an aluminium slab with a keyboard well and a trackpad pocket cut into its top.
base_block = extrude(Rectangle((W, D), radius=CORNER), BASE_T, center=(0, 0, BASE_T / 2), color=ALU)
well = align_anchors(
    Cube((0.284, 0.108, 0.002)), base_block, anchor="back_top", target_anchor="back_top", offset=(0, -0.018, 0)
)
trackpad = align_anchors(
    extrude(Rectangle((0.1, 0.06), radius=0.004), 0.001, color=(0.66, 0.67, 0.7)),
    base_block,
    anchor="front_top",
    target_anchor="front_top",
    offset=(0, 0.015, 0),
)
laptop.attach_part("base", boolean_difference(base_block, well, trackpad))
laptop.attach_part("trackpad", trackpad)

# Keycaps stand on the well's floor, so aluminium shows between them. Keyboard rows in key units (U),
# each 15 U wide: (legend, width) pairs; the function row is half height.
U, GAP, CAP_H = 0.0185, 0.0025, 0.0014
ROWS = [
    [("esc", 1.5)] + [(f"F{i}", 1) for i in range(1, 13)] + [("", 1.5)],
    [(c, 1) for c in "`1234567890-="] + [("delete", 2)],
    [("tab", 1.5)] + [(c, 1) for c in "QWERTYUIOP[]"] + [("\\", 1.5)],
    [("caps", 1.75)] + [(c, 1) for c in "ASDFGHJKL;'"] + [("return", 2.25)],
    [("shift", 2.25)] + [(c, 1) for c in "ZXCVBNM,./"] + [("shift", 2.75)],
    [
        ("fn", 1),
        ("ctrl", 1),
        ("alt", 1),
        ("cmd", 1.25),
        ("", 5.5),
        ("cmd", 1.25),
        ("alt", 1),
        ("<", 1),
        ("^v", 1),
        (">", 1),
    ],
]
top = shape_min(well)[2]
legend_z = top + CAP_H + 0.00005  # printed 0.1 mm proud of the caps
row_y = shape_max(well)[1] - 0.0025  # back edge of the function row
caps, legends = [], []
for r, row in enumerate(ROWS):
    depth = U / 2 if r == 0 else U
    y, x = row_y - depth / 2, -7.5 * U
    for legend, width in row:
        cx = x + width * U / 2
        pieces = [((cx, y), (width * U - GAP, depth - GAP))]
        if legend == "^v":  # the up and down arrows share one key slot, half height each
            pieces = [((cx, y + U / 4), (U - GAP, U / 2 - GAP)), ((cx, y - U / 4), (U - GAP, U / 2 - GAP))]
        for center, size in pieces:
            caps.append(
                extrude(
                    Rectangle(size, radius=0.0018),
                    CAP_H,
                    scale_top=0.92,
                    center=(*center, top + CAP_H / 2),
                    color=BLACK,
                    material="plastic",
                )
            )
        if legend == "^v":  # the font has no arrows: draw them as triangles
            legends += [
                extrude(
                    Polygon([(-0.0016, -s * 0.001), (0.0016, -s * 0.001), (0, s * 0.0012)]),
                    0.0001,
                    center=(cx, y + s * U / 4, legend_z),
                    color=INK,
                    material="plastic",
                )
                for s in (1, -1)
            ]
        elif legend:
            size = 0.0042 if len(legend) == 1 else 0.0027
            text = text_profile(legend, size=size, align="center")
            legends.append(extrude(text, 0.0001, center=(cx, y - size / 2, legend_z), color=INK, material="plastic"))
        x += width * U
    row_y -= depth
laptop.attach_part("keyboard", boolean_union(*caps))
laptop.attach_part("legends", boolean_union(*legends))

# Lid, built closed on top of the base; the screen sits in a pocket on its underside.
lid = Asset("lid")
shell = extrude(Rectangle((W, D), radius=CORNER), LID_T, center=(0, 0, BASE_T + LID_T / 2), color=ALU)
screen = align_anchors(
    Cube((0.29, 0.19, 0.001), color=SCREEN, material="screen"), shell, anchor="bottom", target_anchor="bottom"
)
screen = decal(screen, "screen", side="-z", size=(0.29, 0.19))  # facing down while the lid is shut; it opens upright
lid.attach_part("shell", boolean_difference(shell, screen))
lid.attach_part("screen", screen)
laptop.attach_part("lid", lid)

# The hinge runs along the base's back top edge. The closed lid extends from it
# towards -y, so turning about -x lifts its front edge (right-hand rule).
hinge = shape_anchor(base_block, "back_top")
laptop.revolute("lid", axis="-x", origin=hinge, limit=(0.0, 2.0), initial=1.85)

scene = laptop
