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
    box.revolute(
        "lid",
        axis="-x",
        origin=(0, d / 2 if hinge == "back" else -d / 2, h + 0.0005),
        limit=(0.0, math.radians(110)),
        effort=effort,
    )
    return box


def cart(axis: str = "+x") -> Asset:
    """A plastic cart of about 4.5 kg: a deck on four rubber wheels, each on a continuous axle along x
    (``axis="+y"`` turns each wheel about the wrong axis, into the deck)."""
    cart = Asset(label="Cart")
    cart.attach_part("deck", Cube((0.4, 0.3, 0.02), center=(0, 0, 0.07), material="plastic"))
    cart.attach_part("load", Cube((0.3, 0.2, 0.018), center=(0, 0, 0.089), material="plastic"))
    r, width = 0.05, 0.02
    for i, (x, y) in enumerate([(-0.21, -0.1), (0.21, -0.1), (-0.21, 0.1), (0.21, 0.1)]):
        name = f"wheel_{i}"
        cart.attach_part(name, Cylinder(r, height=width, center=(x, y, r), axis="x", material="rubber"))
        cart.revolute(name, axis=axis, origin=(x, y, r), limit=None)
    return cart


def salad_bowl() -> Asset:
    """A wide ceramic salad bowl: a spline outline hollowed by wall=, on a foot ring."""
    from adsl import Tube, revolve, spline_points

    bowl = Asset(label="SaladBowl")
    bowl.attach_part("foot", Tube(0.06, 0.05, height=0.01, center=(0, 0, 0.005), material="ceramic"))
    outline = spline_points([(0, 0.01), (0.07, 0.012), (0.13, 0.04), (0.15, 0.09)], 24)
    bowl.attach_part("bowl", revolve(outline, wall=0.005, material="ceramic"))
    return bowl


def nightstand() -> Asset:
    """A nightstand on four legs: an 18 mm carcass with a rail between two bays, and two drawers (open
    boxes with a front and a steel bar handle), 5 mm clear of the sides, sliding 0.3 m out toward -y."""
    from adsl import boolean_union, set_material

    w, d, h, t, leg = 0.45, 0.40, 0.55, 0.018, 0.10
    ns = Asset("Nightstand", material="wood")
    for i, (x, y) in enumerate([(sx * (w / 2 - 0.02), sy * (d / 2 - 0.02)) for sy in (-1, 1) for sx in (-1, 1)]):
        ns.attach_part(f"leg_{i}", Cylinder(0.015, height=leg, center=(x, y, leg / 2)))
    inner = h - 2 * t
    ns.attach_part("bottom", Cube((w, d, t), center=(0, 0, leg + t / 2)))
    ns.attach_part("top", Cube((w, d, t), center=(0, 0, leg + h - t / 2)))
    for side, x in (("side_left", -w / 2 + t / 2), ("side_right", w / 2 - t / 2)):
        ns.attach_part(side, Cube((t, d, inner), center=(x, 0, leg + t + inner / 2)))
    ns.attach_part("back", Cube((w - 2 * t, t, inner), center=(0, d / 2 - t / 2, leg + t + inner / 2)))
    bay = (inner - t) / 2
    rail_z = leg + t + bay + t / 2
    ns.attach_part("rail", Cube((w - 2 * t, d - t, t), center=(0, -t / 2, rail_z)))
    dw, dd, wall, dh = w - 2 * t - 0.01, d - t - 0.03, 0.01, bay - 0.01
    yc = -d / 2 + 0.005 + dd / 2
    for k, z in enumerate([rail_z + t / 2, leg + t]):  # drawer_1 on top
        dr = Asset(f"drawer_{k + 1}", material="wood")
        zc = z + wall + (dh - wall) / 2
        dr.attach_part("floor", Cube((dw, dd, wall), center=(0, yc, z + wall / 2)))
        for name, x in (("left", -dw / 2 + wall / 2), ("right", dw / 2 - wall / 2)):
            dr.attach_part(name, Cube((wall, dd, dh - wall), center=(x, yc, zc)))
        for name, y in (("rear", yc + dd / 2 - wall / 2), ("inner_front", yc - dd / 2 + wall / 2)):
            dr.attach_part(name, Cube((dw - 2 * wall, wall, dh - wall), center=(0, y, zc)))
        dr.attach_part(
            "front", Cube((w - 0.006, t, bay + t - 0.006), center=(0, -d / 2 - t / 2, z + (bay + t) / 2 - 0.007))
        )
        hz, hy = z + bay / 2, -d / 2 - t - 0.025
        bar = Cylinder(0.006, p0=(-0.06, hy, hz), p1=(0.06, hy, hz))
        posts = [Cylinder(0.005, p0=(sx, -d / 2 - t, hz), p1=(sx, hy, hz)) for sx in (-0.055, 0.055)]
        dr.attach_part("handle", set_material(boolean_union(bar, *posts), "steel"))
        ns.attach_part(f"drawer_{k + 1}", dr)
        ns.prismatic(f"drawer_{k + 1}", axis="-y", limit=(0.0, 0.30))
    return ns


def desk_fan() -> Asset:
    """A desk fan: a steel base, a pole, a head oscillating +-40 degrees about z and a three-blade
    plastic rotor turning freely about the head's -y axis (nested joints)."""
    from adsl import rotate_shape

    fan = Asset("DeskFan")
    fan.attach_part("base", Cylinder(0.1, height=0.03, center=(0, 0, 0.015), material="steel"))
    fan.attach_part("pole", Cylinder(0.012, height=0.25, center=(0, 0, 0.155), material="aluminium"))
    head = Asset("head", material="plastic")
    z = 0.335  # the rotor's axis height
    head.attach_part("yoke", Cylinder(0.02, height=0.01, center=(0, 0, 0.285)))
    head.attach_part("motor", Cylinder(0.045, height=0.09, center=(0, 0.01, z), axis="y"))
    head.attach_part("shaft", Cylinder(0.006, height=0.02, center=(0, -0.045, z), axis="y", material="steel"))
    rotor = Asset("rotor", material="plastic")
    rotor.attach_part("hub", Cylinder(0.025, height=0.03, center=(0, -0.07, z), axis="y"))
    for i in range(3):
        blade = rotate_shape(Cube((0.05, 0.003, 0.085), center=(0, -0.07, z + 0.0675)), "+z", 25)  # pitch
        rotor.attach_part(f"blade_{i}", rotate_shape(blade, "-y", 120 * i, center=(0, -0.07, z)))
    head.attach_part("rotor", rotor)
    head.revolute("rotor", axis="-y", origin=(0, -0.055, z), limit=None)
    fan.attach_part("head", head)
    fan.revolute("head", axis="+z", origin=(0, 0, 0.28), limit=(-math.radians(40), math.radians(40)))
    return fan
