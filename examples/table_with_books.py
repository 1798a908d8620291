"""Table with a stack of books: reusable Asset classes, anchors and stack_shapes."""

from adsl import *


class Table(Asset):
    """A rectangular table: a top resting on four legs set in from the corners."""

    def __init__(self, top=(1.2, 0.7, 0.04), leg=(0.06, 0.06, 0.71), inset=0.03):
        super().__init__("table", material="wood")
        self.tabletop = self.attach_part(
            "tabletop", Cube(top, center=(0, 0, leg[2] + top[2] / 2), color=(0.55, 0.35, 0.2))
        )
        # corner anchor -> which way to move inwards from that corner
        corners = {"left_front": (1, 1), "right_front": (-1, 1), "right_back": (-1, -1), "left_back": (1, -1)}
        for i, (corner, (sx, sy)) in enumerate(corners.items(), 1):
            leg_part = align_anchors(
                Cube(leg, color=(0.35, 0.22, 0.12)),
                self.tabletop,
                anchor=f"{corner}_top",
                target_anchor=f"{corner}_bottom",
                offset=(sx * inset, sy * inset, 0),
            )
            self.attach_part(f"leg_{i}", leg_part)


def book_stack(books):
    """Books piled bottom-up from (size, colour, twist in degrees) triples."""
    volumes = [
        rotate_shape(Cube(size, color=color, material="paper"), axis="+z", angle=twist) for size, color, twist in books
    ]
    return stack_shapes(volumes, axis="+z")


class TableWithBooks(Asset):
    def __init__(self):
        super().__init__("table_with_books")
        table = self.attach_part("table", Table())
        stack = book_stack(
            [
                ((0.24, 0.17, 0.045), (0.15, 0.3, 0.6), 0),
                ((0.22, 0.15, 0.03), (0.7, 0.2, 0.15), 8),
                ((0.2, 0.14, 0.05), (0.2, 0.5, 0.3), -6),
                ((0.17, 0.12, 0.025), (0.85, 0.75, 0.3), 14),
            ]
        )
        stack = align_anchors(stack, table.tabletop, anchor="bottom", target_anchor="top", offset=(0.3, 0.05, 0))
        self.attach_part("books", stack)


scene = TableWithBooks()
