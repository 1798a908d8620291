"""Articulated programs for the simulation tests (written for this project): a hinged box and a cart."""

from __future__ import annotations

import math

from adsl import Asset, Cube, Cylinder


def hinged_box(effort: float = 3, hinge: str = "back") -> Asset:
    """A wooden box open at the top, its lid hinged along the back edge (opens to 110 degrees);
    ``hinge="front"`` puts the hinge on the wrong edge, so the lid swings down into the box."""
    w, d, h, t = 0.3, 0.2, 0.12, 0.01
    wall = h - t
    box = Asset(label="HingedBox")
    for name, size, center in [
        ("floor", (w, d, t), (0, 0, t / 2)),
        ("front", (w, t, wall), (0, -d / 2 + t / 2, t + wall / 2)),
        ("back", (w, t, wall), (0, d / 2 - t / 2, t + wall / 2)),
        ("left", (t, d - 2 * t, wall), (-w / 2 + t / 2, 0, t + wall / 2)),
        ("right", (t, d - 2 * t, wall), (w / 2 - t / 2, 0, t + wall / 2)),
        ("lid", (w, d, t), (0, 0, h + 0.0005 + t / 2)),
    ]:
        box.attach_part(name, Cube(size, center=center, material="wood"))
    # Opening turns the lid about the back top edge; about -x its front rises.
    box.revolute("lid", axis="-x", origin=(0, d / 2 if hinge == "back" else -d / 2, h + 0.0005), limit=(0.0, math.radians(110)), effort=effort)
    return box


def cart() -> Asset:
    """A plastic cart of about 4.5 kg: a deck on four rubber wheels, each on a continuous axle along x."""
    cart = Asset(label="Cart")
    cart.attach_part("deck", Cube((0.4, 0.3, 0.02), center=(0, 0, 0.07), material="plastic"))
    cart.attach_part("load", Cube((0.3, 0.2, 0.018), center=(0, 0, 0.089), material="plastic"))
    r, width = 0.05, 0.02
    for i, (x, y) in enumerate([(-0.21, -0.1), (0.21, -0.1), (-0.21, 0.1), (0.21, 0.1)]):
        name = f"wheel_{i}"
        cart.attach_part(name, Cylinder(r, height=width, center=(x, y, r), axis="x", material="rubber"))
        cart.revolute(name, axis="+x", origin=(x, y, r), limit=None)
    return cart


def salad_bowl() -> Asset:
    """A wide ceramic salad bowl: a spline outline hollowed by wall=, on a foot ring."""
    from adsl import Tube, revolve, spline_points

    bowl = Asset(label="SaladBowl")
    bowl.attach_part("foot", Tube(0.06, 0.05, height=0.01, center=(0, 0, 0.005), material="ceramic"))
    outline = spline_points([(0, 0.01), (0.07, 0.012), (0.13, 0.04), (0.15, 0.09)], 24)
    bowl.attach_part("bowl", revolve(outline, wall=0.005, material="ceramic"))
    return bowl
