"""A shelf of about 50 parts (sides, back, boards, rows of books) and a wheel beside it on a revolute axle."""

from adsl import *

WIDTH, DEPTH, HEIGHT, BOARD = 1.0, 0.3, 1.2, 0.02  # metres
OAK = (0.55, 0.4, 0.25)
SPINES = [(0.7, 0.15, 0.15), (0.15, 0.35, 0.65), (0.2, 0.55, 0.3), (0.85, 0.7, 0.25)]

shelf = Asset("shelf_with_wheel")
carcass = Asset("carcass")
for name, x in (("left", -1), ("right", 1)):
    carcass.attach_part(name, Cube((BOARD, DEPTH, HEIGHT), color=OAK, center=(x * (WIDTH - BOARD) / 2, 0, HEIGHT / 2)))
span = WIDTH - 2 * BOARD
carcass.attach_part("back", Cube((span, BOARD, HEIGHT), center=(0, (DEPTH - BOARD) / 2, HEIGHT / 2), color=OAK))
levels = [BOARD / 2 + i * (HEIGHT - BOARD) / 4 for i in range(5)]
for i, z in enumerate(levels):
    carcass.attach_part(f"board_{i}", Cube((span, DEPTH - BOARD, BOARD), center=(0, -BOARD / 2, z), color=OAK))
shelf.attach_part("carcass", carcass)

# Four rows of nine books standing on the lower boards from the left side: 36 parts.
books = Asset("books")
for row, z in enumerate(levels[:4]):
    x = -span / 2
    for k in range(9):
        w, h = 0.032 + 0.005 * (k % 2), 0.21 + 0.015 * ((3 * k + row) % 5)
        books.attach_part(
            f"book_{row}_{k}",
            Cube((w, 0.19, h), center=(x + w / 2, -0.03, z + BOARD / 2 + h / 2), color=SPINES[(k + row) % len(SPINES)]),
        )
        x += w
shelf.attach_part("books", books)

# A wheel standing on the floor right of the shelf, turning about its axle (along y).
R = 0.25
AXLE = (WIDTH / 2 + R + 0.05, 0.0, R)
wheel = Asset("wheel")
wheel.attach_part("tire", Torus(R - 0.03, 0.03, center=AXLE, axis="y", color=(0.08, 0.08, 0.08)))
wheel.attach_part("hub", Cylinder(0.04, height=0.06, axis="y", center=AXLE, color=(0.5, 0.5, 0.55)))
spoke_len = R - 0.06 - 0.04 + 0.01
wheel.attach_part(
    "spokes",
    radial_shapes(
        [Cube((0.012, 0.012, spoke_len), color=(0.8, 0.8, 0.82)) for _ in range(6)],
        radius=0.04 + spoke_len / 2 - 0.005,
        axis="+y",
        center=AXLE,
        rotate_with_layout=True,
    ),
)
shelf.attach_part("wheel", wheel)
# The arm that carries the axle: from the right side to the back face of the hub.
shelf.attach_part(
    "arm",
    Cube(
        (AXLE[0] - WIDTH / 2 + 0.04, 0.02, 0.04),
        center=((AXLE[0] + WIDTH / 2 + 0.04) / 2, 0.04, R),
        color=(0.3, 0.3, 0.32),
    ),
)
shelf.revolute("wheel", axis="+y", origin=AXLE, limit=None)

scene = shelf
