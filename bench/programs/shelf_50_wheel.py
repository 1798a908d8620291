"""A shelf of about 50 parts (sides, back, boards, rows of books) and a wheel beside it on a revolute axle."""

from adsl import *

W, D, H, T = 1.0, 0.3, 1.2, 0.02  # outer size and board thickness, metres
WOOD = (0.6, 0.42, 0.26)
COLORS = [(0.7, 0.15, 0.15), (0.15, 0.35, 0.65), (0.2, 0.55, 0.3), (0.85, 0.7, 0.25), (0.4, 0.25, 0.5)]

shelf = Asset("shelf_with_wheel")
shelf.attach_part("left_side", Cube((T, D, H), center=(-W / 2 + T / 2, 0, H / 2), color=WOOD))
shelf.attach_part("right_side", Cube((T, D, H), center=(W / 2 - T / 2, 0, H / 2), color=WOOD))
inner_w = W - 2 * T
shelf.attach_part("back", Cube((inner_w, T, H), center=(0, D / 2 - T / 2, H / 2), color=WOOD))

# Bottom, three middle boards and the top, between the sides and in front of the back.
boards = distribute_along_axis(
    [Cube((inner_w, D - T, T), center=(0, -T / 2, T / 2), color=WOOD) for _ in range(5)],
    axis="+z", spacing=(H - T) / 4,
)
shelf.attach_part("boards", boards)

# Nine books standing on each of the lower four boards, pushed against the left side: 36 parts.
books = Asset("books")
for row, board in enumerate(list(boards.parts.values())[:4], 1):
    sizes = [(0.03 + 0.006 * (k % 3), 0.2 - 0.01 * (k % 2), 0.2 + 0.02 * ((k * 7 + row) % 4)) for k in range(9)]
    volumes = [Cube(size, center=(0, 0, size[2] / 2), color=COLORS[(k + row) % len(COLORS)])
               for k, size in enumerate(sizes)]
    line = align_anchors(stack_shapes(volumes, axis="+x"), board, anchor="left_front_bottom",
                         target_anchor="left_front_top", offset=(0, 0.03, 0))
    books.attach_part(f"row_{row}", line)
shelf.attach_part("books", books)

# A wheel standing on the floor right of the shelf, turning about its axle (along y).
R = 0.25
AXLE = (W / 2 + R + 0.05, 0.0, R)
wheel = Asset("wheel")
wheel.attach_part("tire", Torus(R - 0.03, 0.03, center=AXLE, axis="y", color=(0.08, 0.08, 0.08)))
wheel.attach_part("hub", Cylinder(0.04, height=0.06, axis="y", center=AXLE, color=(0.5, 0.5, 0.55)))
spoke_len = R - 0.06 - 0.04 + 0.01
wheel.attach_part("spokes", radial_shapes(
    [Cube((0.012, 0.012, spoke_len), color=(0.8, 0.8, 0.82)) for _ in range(6)],
    radius=0.04 + spoke_len / 2 - 0.005, axis="+y", center=AXLE, rotate_with_layout=True,
))
shelf.attach_part("wheel", wheel)
# The arm that carries the axle: from the right side to the back face of the hub.
shelf.attach_part("arm", Cube((AXLE[0] - W / 2 + 0.04, 0.02, 0.04), center=((AXLE[0] + W / 2 + 0.04) / 2, 0.04, R),
                              color=(0.3, 0.3, 0.32)))
shelf.revolute("wheel", axis="+y", origin=AXLE, limit=None)

scene = shelf
