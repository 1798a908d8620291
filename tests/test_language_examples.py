"""The paper's showcase programs (table with books, desk, spokes, laptop) give
the documented geometry, and evaluate to valid Scenes."""

from __future__ import annotations

import numpy as np
import pytest

from adsl import *
from adsl.evaluate import as_scene, evaluate
from adsl.scene import Scene


class Book(Asset):
    def __init__(self, size):
        super().__init__(label="Book")
        self.body = self.attach_part("body", cube(size, color=(0.6, 0.3, 0.1), alpha=0.8))


class BookPile(Asset):
    def __init__(self, size, count, seed=7):
        super().__init__(label="Books")
        rng = np.random.default_rng(seed)
        books = []
        for _ in range(count):
            book = translate_shape(Book(size), (rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0))
            books.append(rotate_shape(book, axis="+z", angle=rng.uniform(-15.0, 15.0)))
        self.stack = self.attach_part("stack", stack_shapes(books, axis="z"))


class Table(Asset):
    def __init__(self, top, leg):
        super().__init__(label="Table")
        self.tabletop = self.attach_part(
            "tabletop", cube(top, center=(0, 0, leg[2] + top[2] / 2), color=(0.4, 0.2, 0.1))
        )
        corners = ("left_front", "right_front", "right_back", "left_back")
        for i, corner in enumerate(corners, 1):
            leg_shape = align_anchors(
                cube(leg), self.tabletop, anchor=f"{corner}_top", target_anchor=f"{corner}_bottom"
            )
            self.attach_part(f"leg_{i}", leg_shape)


class TableWithBooks(Asset):
    def __init__(self):
        super().__init__(label="TableWithBooks")
        self.table = self.attach_part("table", Table((1.0, 0.6, 0.05), (0.08, 0.08, 0.70)))
        books = BookPile((0.21, 0.29, 0.05), 3)
        self.books = self.attach_part(
            "books", align_anchors(books, self.table.tabletop, anchor="bottom", target_anchor="top")
        )


def test_language_table_with_books_geometry():
    scene = TableWithBooks()
    lo, hi = shape_aabb(scene)
    np.testing.assert_allclose(lo, [-0.5, -0.3, 0.0], atol=1e-12)
    np.testing.assert_allclose(hi[2], 0.9)
    # legs stand on the floor under the tabletop corners
    for i in range(1, 5):
        leg = scene.table[f"leg_{i}"]
        assert shape_min(leg)[2] == pytest.approx(0.0)
        assert shape_max(leg)[2] == pytest.approx(0.7)
    np.testing.assert_allclose(shape_anchor(scene.table.leg_1, "left_front_top"), [-0.5, -0.3, 0.7])
    # books rest on the top and on each other (rotated boxes: exact bounds)
    books = scene.books.stack
    z = [shape_aabb(books[f"part_{i}"])[0][2] for i in range(3)]
    np.testing.assert_allclose(z, [0.75, 0.80, 0.85], atol=1e-12)
    s = evaluate(scene)
    assert s.label == "TableWithBooks"
    assert s.paths[:2] == ["table/tabletop", "table/leg_1"]
    assert "books/stack/part_2/body" in s.paths
    assert s.labels["books/stack/part_0"] == "Book" and s.labels[""] == "TableWithBooks"
    book = s.part("books/stack/part_0/body")
    assert book.alpha == pytest.approx(0.8) and book.color == pytest.approx((0.6, 0.3, 0.1))
    assert book.volume() == pytest.approx(0.21 * 0.29 * 0.05)
    np.testing.assert_allclose(s.bounds, np.stack(shape_aabb(scene)), atol=1e-12)


def test_language_desk_from_reference():
    desk = Asset("desk")
    desk.attach_part("desktop", Cube((1.4, 0.7, 0.06), center=(0, 0, 0.73)))
    legs = Asset("legs")
    for i, (x, y) in enumerate(((-0.6, -0.25), (-0.6, 0.25), (0.6, -0.25), (0.6, 0.25)), 1):
        legs.attach_part(f"leg_{i}", Cube((0.06, 0.06, 0.7), center=(x, y, 0.35)))
    desk.attach_part("legs", legs)
    s = evaluate(desk)
    assert s.paths == ["desktop", "legs/leg_1", "legs/leg_2", "legs/leg_3", "legs/leg_4"]
    np.testing.assert_allclose(s.bounds, [[-0.7, -0.35, 0.0], [0.7, 0.35, 0.76]])


def test_language_bicycle_spokes_reach_hub_to_rim():
    spokes = radial_shapes(
        [Cube((0.45, 0.015, 0.015)) for _ in range(12)], radius=0.225, axis="+z", rotate_with_layout=True
    )
    assert len(spokes.parts) == 12
    for i, spoke in enumerate(spokes.parts.values()):
        theta = np.radians(30 * i)
        u = np.array([np.cos(theta), np.sin(theta), 0])
        lo, hi = shape_bounds_along(spoke, u)
        assert lo == pytest.approx(0.0, abs=1e-9) and hi == pytest.approx(0.45)
        np.testing.assert_allclose(shape_center(spoke), 0.225 * u, atol=1e-12)


def _laptop():
    laptop = Asset("Laptop")
    laptop.attach_part("body", Cube((0.3, 0.2, 0.02), center=(0, -0.1, 0.01)))
    laptop.attach_part("lid", Cube((0.3, 0.2, 0.01), center=(0, -0.1, 0.025)))
    laptop.revolute("lid", axis="-x", origin=(0, 0, 0.02), limit=(0.0, 2.18), initial=1.83)
    return laptop


def test_language_laptop_lid_opens_upward():
    laptop = _laptop()
    s = evaluate(laptop)
    lid = s.part("lid")
    assert lid.link == "lid"
    np.testing.assert_allclose(lid.bounds, [[-0.15, 0, 0.0174], [0.15, 0.0609, 0.2133]], atol=1e-4)
    closed = s.posed({"lid": 0.0}).part("lid")
    np.testing.assert_allclose(closed.bounds, [[-0.15, -0.2, 0.02], [0.15, 0.0, 0.03]], atol=1e-12)
    # the posed mesh agrees with the exact box
    np.testing.assert_allclose(closed.vertices.min(axis=0), [-0.15, -0.2, 0.02], atol=1e-12)
    j = s.joint("lid")
    assert j.joint_type == "revolute" and j.limit == (0.0, 2.18) and j.parent == "base"
    np.testing.assert_allclose(j.origin[:3, 3], [0, 0, 0.02])
    # articulated parts count for bounds: the open lid raises the top to 0.2133
    assert shape_max(laptop)[2] == pytest.approx(0.2133, abs=1e-4)
    # the Scene round-trips through bytes
    back = Scene.from_bytes(s.to_bytes())
    np.testing.assert_allclose(back.posed({"lid": 0.0}).part("lid").bounds, closed.bounds, atol=1e-12)
    assert as_scene(s) is s and as_scene(laptop) is s
