"""Bookshelf: shelves spread with distribute_along_axis, rows of books and a pile with stack_shapes. Each book is a
hardback: a cover wrapped round a rounded spine with the boards standing proud of a cream page block, and its
title in raised letters down the spine between two bands, gold on dark cloth and dark on light cloth. The case
shows wood grain (set_texture), running up the sides and along the boards."""

from adsl import *

W, D, H, T = 0.9, 0.3, 1.5, 0.02  # outer size and board thickness
WOOD = (0.6, 0.42, 0.26)
GRAIN = picture("wood", color=(0.66, 0.47, 0.3), background=(0.5, 0.34, 0.2))  # light and dark grain
GOLD, INK, PAGES = (0.9, 0.75, 0.35), (0.1, 0.08, 0.06), (0.93, 0.9, 0.8)
CLOTHS = [
    ((0.55, 0.1, 0.1), GOLD),
    ((0.12, 0.25, 0.5), GOLD),
    ((0.15, 0.4, 0.25), GOLD),
    ((0.88, 0.74, 0.35), INK),
    ((0.35, 0.2, 0.45), GOLD),
    ((0.85, 0.82, 0.72), INK),
    ((0.12, 0.12, 0.14), GOLD),
]
TITLES = [
    "MOBY DICK",
    "EMMA",
    "ULYSSES",
    "DUNE",
    "BEOWULF",
    "WALDEN",
    "IVANHOE",
    "HAMLET",
    "ODYSSEY",
    "DRACULA",
    "CANDIDE",
    "PERSUASION",
    "MIDDLEMARCH",
    "WAVERLEY",
]
BOARD = 0.0025  # cover board thickness; the boards stand this far proud of the pages at the top and bottom


def book(size, cloth, ink, title):
    """A hardback standing on z=0 with its spine toward -y, titled top to bottom."""
    w, d, h = size
    b = Asset("book", material="paper")
    # Top view: the cover is a U (two boards and the spine, round-cornered at the spine), open at the fore-edge.
    outer = Rectangle((w, d), radius=0.25 * w)  # the spine is flat across the lettering
    block = offset_profile(outer, -BOARD)  # the pages fill the cover's inside, short of the boards' edges
    hole = profile_union(block, Rectangle((w - 2 * BOARD, d), center=(0, d / 2)))
    cover = b.attach_part("cover", extrude(profile_difference(outer, hole), h, center=(0, 0, h / 2), color=cloth))
    b.attach_part("pages", extrude(block, h - 2 * BOARD, center=(0, 0, h / 2), color=PAGES))
    # Title and bands on the xz plane, 0.6 mm proud of the spine.
    size = min(0.42 * w, 0.011)
    letters = rotate_shape(extrude(text_profile(title, size=size, align="center"), 0.0006, axis="-y"), "y", 90)
    lettering = [align_anchors(letters, cover, anchor="back", target_anchor="front")]  # reads top to bottom
    for z in (0.025, h - 0.025):
        lettering.append(Cube((0.5 * w, 0.0006, 0.0015), center=(0, -d / 2 - 0.0003, z)))
    b.attach_part("title", set_link_color(boolean_union(*lettering), ink))
    return b


shelf = Asset("bookshelf", material="wood")  # the books are paper
EASE = 0.003  # the sides' and boards' edges are eased (round_edges keeps their boxes, so they still meet flush)
for name, x in (("left_side", -W / 2 + T / 2), ("right_side", W / 2 - T / 2)):  # the grain runs up the sides
    side = round_edges(Cube((T, D, H), center=(x, 0, H / 2), color=WOOD), EASE)
    shelf.attach_part(name, set_texture(side, GRAIN, axis="z", tile=0.6))
inner_w = W - 2 * T
shelf.attach_part(
    "back", set_texture(Cube((inner_w, T, H), center=(0, D / 2 - T / 2, H / 2), color=WOOD), GRAIN, axis="z", tile=0.6)
)

# Bottom, three middle shelves and the top, evenly spaced between the sides and in front of the back.
boards = distribute_along_axis(
    [
        set_texture(
            round_edges(Cube((inner_w, D - T, T), center=(0, -T / 2, T / 2), color=WOOD), EASE), GRAIN, tile=0.6
        )
        for _ in range(5)
    ],
    axis="+z",
    spacing=(H - T) / 4,
)
shelf.attach_part("boards", boards)

# Three more lie in a pile on the fourth board, spines out, the largest at the bottom.
lying = [
    rotate_shape(book(size, *CLOTHS[k], TITLES[k + 5]), "y", -90)  # titles read left to right
    for k, size in enumerate([(0.045, 0.21, 0.3), (0.035, 0.2, 0.27), (0.03, 0.18, 0.24)])
]
pile = align_anchors(
    stack_shapes(lying, axis="+z"),
    list(boards.parts.values())[3],
    anchor="right_front_bottom",
    target_anchor="right_front_top",
    offset=(-0.04, 0.03, 0),
)
shelf.attach_part("pile", pile)

# Books standing on the bottom three boards, pushed against the left side.
books = Asset("books")
for row, board in enumerate(list(boards.parts.values())[:3], 1):
    sizes = [(0.03 + 0.008 * (k % 3), 0.2 - 0.01 * (k % 2), 0.22 + 0.03 * ((k * 7 + row) % 4)) for k in range(8 + row)]
    # stack_shapes only moves along its axis, so give every book its bottom at z=0 first:
    # books of different heights then all stand on the board instead of hovering.
    volumes = [
        book(size, *CLOTHS[(k + 2 * row) % len(CLOTHS)], TITLES[(k + 3 * row) % len(TITLES)])
        for k, size in enumerate(sizes)
    ]
    line = stack_shapes(volumes, axis="+x")
    line = align_anchors(line, board, anchor="left_front_bottom", target_anchor="left_front_top", offset=(0, 0.03, 0))
    books.attach_part(f"row_{row}", line)
shelf.attach_part("books", books)

scene = shelf
