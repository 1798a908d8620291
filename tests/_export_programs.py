"""aDSL programs used by the exporter tests and benchmark (written for this project)."""

from __future__ import annotations

import numpy as np

from adsl.core import (
    Asset,
    align_anchors,
    cube,
    cylinder,
    rotate_shape,
    rotation_matrix,
    stack_shapes,
    transform_shape,
    translate_shape,
    translation_matrix,
)


def laptop() -> Asset:
    """A base and a lid hinged at the back edge, opened to 1.83 rad."""
    laptop = Asset(label="Laptop")
    laptop.attach_part("base", cube((0.3, 0.2, 0.02), center=(0, 0, 0.01), color=(0.3, 0.3, 0.35)))
    laptop.attach_part("lid", cube((0.3, 0.2, 0.01), center=(0, -0.1, 0.025), color=(0.1, 0.1, 0.15)))
    laptop.revolute("lid", axis="-x", origin=(0, 0, 0.02), limit=(0.0, 2.18), initial=1.83)
    return laptop


def cabinet() -> Asset:
    """A cabinet: a door on a vertical hinge with a turning handle (the handle's
    joint is made first, inside the door), and a drawer sliding out the front."""
    w, d, h = 0.8, 0.5, 1.0
    cab = Asset(label="Cabinet")
    cab.attach_part("body", cube((w, d, h), center=(0, 0, h / 2), color=(0.6, 0.45, 0.3)))
    cab.attach_part("glass", cube((0.6, 0.02, 0.3), center=(0, d / 2 + 0.01, 0.8), color=(0.7, 0.9, 1.0), alpha=0.4))

    door = Asset(label="Door")
    door.attach_part("panel", cube((w, 0.02, 0.6), center=(0, -d / 2 - 0.01, 0.7), color=(0.7, 0.5, 0.35)))
    door.attach_part("handle", cylinder(0.01, height=0.12, center=(0.3, -d / 2 - 0.04, 0.7), color=(0.2, 0.2, 0.2)))
    door.revolute("handle", axis="+y", origin=(0.3, -d / 2 - 0.04, 0.7), limit=(-0.5, 0.5))
    cab.attach_part("door", door)
    cab.revolute("door", axis="-z", origin=(-w / 2, -d / 2, 0), limit=(0.0, 1.6), initial=0.4)

    drawer = Asset(label="Drawer")
    drawer.attach_part("tray", cube((w - 0.04, d - 0.02, 0.25), center=(0, 0, 0.2), color=(0.5, 0.4, 0.3)))
    drawer.attach_part("knob", cube((0.06, 0.04, 0.03), center=(0, -d / 2 - 0.02, 0.2), color=(0.9, 0.1, 0.1)))
    drawer.fixed("knob", origin=(0, -d / 2 - 0.02, 0.2))
    cab.attach_part("drawer", drawer)
    cab.prismatic("drawer", axis="-y", limit=(0.0, 0.4), initial=0.15)
    return cab


def tilted_flap() -> Asset:
    """A box with a flap on a hinge whose frame is yawed 25 and tilted 30
    degrees: the joint origin rotates, so the joint-frame axis differs from
    the parent-frame one (the case the reference's GLB poses wrongly)."""
    box = Asset(label="Tilted flap")
    box.attach_part("body", cube((0.4, 0.4, 0.3), center=(0, 0, 0.15), color=(0.5, 0.5, 0.55)))
    hinge = translation_matrix((0.0, 0.2, 0.3)) @ rotation_matrix("+z", 25.0) @ rotation_matrix("+x", 30.0)
    flap = cube((0.3, 0.3, 0.01), center=(0, -0.15, 0.005), color=(0.2, 0.5, 0.8))
    box.attach_part("flap", transform_shape(flap, hinge))
    box.revolute("flap", axis="+x", origin=hinge, limit=(-1.0, 0.2), initial=-0.6)
    return box


def table_with_books(num_books: int = 3) -> Asset:
    """A four-legged table with a slightly messy stack of books on its top."""
    top_size, leg_size = (1.0, 0.6, 0.05), (0.08, 0.08, 0.70)
    table = Asset(label="Table")
    top = cube(top_size, center=(0, 0, leg_size[2] + top_size[2] / 2), color=(0.4, 0.2, 0.1))
    table.attach_part("tabletop", top)
    corners = [("left_front", -1, -1), ("right_front", 1, -1), ("right_back", 1, 1), ("left_back", -1, 1)]
    for i, (corner, _, _) in enumerate(corners, 1):
        leg = cube(leg_size, color=(0.3, 0.15, 0.07))
        table.attach_part(f"leg_{i}", align_anchors(leg, top, anchor=f"{corner}_top", target_anchor=f"{corner}_bottom"))
    rng = np.random.default_rng(3)
    books = []
    for _ in range(num_books):
        book = cube((0.21, 0.29, 0.05), color=(0.6, 0.3, 0.1), alpha=0.8)
        book = translate_shape(book, (rng.uniform(-0.04, 0.04), rng.uniform(-0.04, 0.04), 0))
        books.append(rotate_shape(book, axis="+z", angle=rng.uniform(-12, 12)))
    scene = Asset(label="TableWithBooks")
    scene.attach_part("table", table)
    stack = align_anchors(stack_shapes(books, axis="z"), top, anchor="bottom", target_anchor="top")
    scene.attach_part("books", stack)
    return scene


def grid_assembly(n: int = 500) -> Asset:
    """``n`` small parts (cubes and cylinders) on a grid, for benchmarks."""
    grid = Asset(label="Grid")
    side = int(np.ceil(np.sqrt(n)))
    for i in range(n):
        x, y = (i % side) * 0.1, (i // side) * 0.1
        if i % 2:
            part = cylinder(0.03, height=0.05, center=(x, y, 0.025), color=(0.2, 0.4, 0.8))
        else:
            part = cube((0.06, 0.06, 0.06), center=(x, y, 0.03), color=(0.8, 0.4, 0.2))
        grid.attach_part(f"p{i}", part)
    return grid


ARTICULATED = {"laptop": laptop, "cabinet": cabinet, "tilted_flap": tilted_flap}
