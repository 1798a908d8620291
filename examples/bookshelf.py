"""Bookshelf: shelves spread with distribute_along_axis, rows of books with stack_shapes,
each book with slightly rounded covers and its title in raised gold letters down the spine."""

from adsl import *

W, D, H, T = 0.9, 0.3, 1.5, 0.02  # outer size and board thickness
WOOD = (0.6, 0.42, 0.26)
COLORS = [(0.7, 0.15, 0.15), (0.15, 0.35, 0.65), (0.2, 0.55, 0.3), (0.85, 0.7, 0.25), (0.4, 0.25, 0.5)]
GOLD = (0.9, 0.75, 0.35)
TITLES = ["MOBY DICK", "EMMA", "ULYSSES", "DUNE", "BEOWULF", "WALDEN", "IVANHOE", "HAMLET", "ODYSSEY",
          "DRACULA", "CANDIDE", "PERSUASION", "MIDDLEMARCH", "WAVERLEY"]


def book(size, color, title):
    """A book standing on z=0 with its spine toward -y, titled top to bottom."""
    cover = round_edges(Cube(size, center=(0, 0, size[2] / 2), color=color), 0.002)
    letters = extrude(text_profile(title, size=min(0.45 * size[0], 0.011), align="center"), 0.001,
                      axis="-y", color=GOLD)
    letters = rotate_shape(letters, "y", 90)  # runs down the spine, as English spines read
    b = Asset("book", material="paper")
    b.attach_part("cover", cover)
    b.attach_part("title", align_anchors(letters, cover, anchor="back", target_anchor="front"))
    return b


shelf = Asset("bookshelf", material="wood")  # the books are paper
shelf.attach_part("left_side", Cube((T, D, H), center=(-W / 2 + T / 2, 0, H / 2), color=WOOD))
shelf.attach_part("right_side", Cube((T, D, H), center=(W / 2 - T / 2, 0, H / 2), color=WOOD))
inner_w = W - 2 * T
shelf.attach_part("back", Cube((inner_w, T, H), center=(0, D / 2 - T / 2, H / 2), color=WOOD))

# Bottom, three middle shelves and the top, evenly spaced between the sides and in front of the back.
boards = distribute_along_axis(
    [Cube((inner_w, D - T, T), center=(0, -T / 2, T / 2), color=WOOD) for _ in range(5)],
    axis="+z", spacing=(H - T) / 4,
)
shelf.attach_part("boards", boards)

# Books standing on the bottom three boards, pushed against the left side.
books = Asset("books")
for row, board in enumerate(list(boards.parts.values())[:3], 1):
    sizes = [(0.03 + 0.008 * (k % 3), 0.2 - 0.01 * (k % 2), 0.22 + 0.03 * ((k * 7 + row) % 4))
             for k in range(8 + row)]
    # stack_shapes only moves along its axis, so give every book its bottom at z=0 first:
    # books of different heights then all stand on the board instead of hovering.
    volumes = [book(size, COLORS[(k + row) % len(COLORS)], TITLES[(k + 3 * row) % len(TITLES)])
               for k, size in enumerate(sizes)]
    line = stack_shapes(volumes, axis="+x")
    line = align_anchors(line, board, anchor="left_front_bottom", target_anchor="left_front_top",
                         offset=(0, 0.03, 0))
    books.attach_part(f"row_{row}", line)
shelf.attach_part("books", books)

scene = shelf
