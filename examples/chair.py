"""Dining chair: legs at the seat corners braced by stretchers, a slatted back from distribute_along_axis,
rounded edges everywhere a hand or a leg would touch, wood grain (set_texture) and a soft cloth cushion."""

from adsl import *

SEAT = (0.45, 0.45, 0.04)
SEAT_H = 0.45
WOOD, DARK = (0.68, 0.5, 0.32), (0.45, 0.32, 0.2)
OAK = picture("wood", color=(0.72, 0.54, 0.35), background=(0.58, 0.41, 0.25))
STAIN = picture("wood", color=(0.5, 0.36, 0.23), background=(0.38, 0.26, 0.16))
CLOTH = picture("fabric", color=(0.58, 0.17, 0.15))


def grained(shape, grain, along):
    """The shape with wood grain running ``along`` it (one picture copy per 25 cm)."""
    return set_texture(shape, grain, axis=along, tile=0.25)


chair = Asset("chair", material="wood")  # the cushion is fabric
seat = chair.attach_part(
    "seat", grained(round_edges(Cube(SEAT, center=(0, 0, SEAT_H - SEAT[2] / 2), color=WOOD), 0.008), OAK, "x")
)
# The cushion: a loft through round-cornered sections, widest a little above the seat and domed on top.
sections = [
    Rectangle((0.38, 0.36), radius=0.03),
    Rectangle((0.40, 0.38), radius=0.035),
    Rectangle((0.398, 0.378), radius=0.04),
    Rectangle((0.37, 0.35), radius=0.05),
    Rectangle((0.3, 0.28), radius=0.08),
]
cushion = loft(sections, [0, 0.012, 0.03, 0.045, 0.052], color=(0.55, 0.16, 0.14), material="fabric")
cushion = set_texture(cushion, CLOTH, tile=0.08)
chair.attach_part(
    "cushion", align_anchors(cushion, seat, anchor="bottom", target_anchor="top", offset=(0, -0.012, 0))
)  # clear of the back posts

leg = (0.04, 0.04, SEAT_H - SEAT[2])
leg_piece = grained(round_edges(Cube(leg, color=DARK), 0.006), STAIN, "z")
legs = [
    chair.attach_part(
        f"leg_{i}", align_anchors(leg_piece, seat, anchor=f"{corner}_top", target_anchor=f"{corner}_bottom")
    )
    for i, corner in enumerate(["left_front", "right_front", "right_back", "left_back"], 1)
]
# Stretchers brace the legs: one along each side low down, one across the front a little higher,
# each spanning exactly between the legs' inner faces.
(x0, y0, _), (x1, y1, _) = shape_max(legs[0]), shape_min(legs[2])  # inner corners: front-left, back-right leg
side_x = [shape_center(legs[k])[0] for k in (0, 1)]
front_y = shape_center(legs[0])[1]
for name, size, center in (
    ("stretcher_left", (0.018, y1 - y0, 0.024), (side_x[0], (y0 + y1) / 2, 0.14)),
    ("stretcher_right", (0.018, y1 - y0, 0.024), (side_x[1], (y0 + y1) / 2, 0.14)),
    ("stretcher_front", (x1 - x0, 0.018, 0.024), ((x0 + x1) / 2, front_y, 0.2)),
):
    long_axis = "y" if size[1] > size[0] else "x"
    chair.attach_part(name, grained(round_edges(Cube(size, center=center, color=DARK), 0.004), STAIN, long_axis))

# Back: two posts on the rear corners of the seat, a top rail across them,
# and three slats between the seat and the rail.
back = Asset("back")
post = (0.04, 0.04, 0.45)
post_piece = grained(round_edges(Cube(post, color=DARK), 0.006), STAIN, "z")
left_post = back.attach_part(
    "post_left", align_anchors(post_piece, seat, anchor="left_back_bottom", target_anchor="left_back_top")
)
right_post = back.attach_part(
    "post_right", align_anchors(post_piece, seat, anchor="right_back_bottom", target_anchor="right_back_top")
)
rail_w = shape_min(right_post)[0] - shape_max(left_post)[0]
rail_piece = grained(round_edges(Cube((rail_w, 0.03, 0.08), color=WOOD), 0.008), OAK, "x")
rail = back.attach_part("top_rail", align_anchors(rail_piece, left_post, anchor="left_top", target_anchor="right_top"))
slat_h = shape_min(rail)[2] - shape_max(seat)[2]
slats = distribute_along_axis(
    [grained(round_edges(Cube((0.04, 0.02, slat_h), color=WOOD), 0.005), OAK, "z") for _ in range(3)],
    axis="+x",
    spacing=0.11,
)
slats = align_anchors(slats, rail, anchor="top", target_anchor="bottom")  # hang them from the rail's centre
back.attach_part("slats", slats)
chair.attach_part("back", back)

scene = chair
