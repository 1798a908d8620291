"""Pipe flange: a boolean-heavy machined part (union, difference, intersection, radial bolt holes)."""

from adsl import *

STEEL = (0.6, 0.62, 0.66)
PLATE_R, PLATE_T = 0.09, 0.014
HUB_R, HUB_H = 0.04, 0.05
BORE_R = 0.022

plate = Cylinder(PLATE_R, height=PLATE_T, center=(0, 0, PLATE_T / 2), color=STEEL)
hub = place_on_axis(Cylinder(HUB_R, height=HUB_H, color=STEEL), plate, axis="+z", gap=-0.0)
# Round the hub's top edge by intersecting it with a large sphere.
crown = Sphere(0.062, center=(0, 0, PLATE_T + HUB_H - 0.062 + 0.012), color=STEEL)
body = boolean_union(
    plate,
    boolean_intersection(
        hub, boolean_union(crown, Cylinder(HUB_R, height=HUB_H - 0.012, center=(0, 0, PLATE_T + (HUB_H - 0.012) / 2)))
    ),
)

bore = Cylinder(BORE_R, height=1.0, center=(0, 0, 0.2))
bolt_holes = radial_shapes(
    [Cylinder(0.007, height=0.1, center=(0, 0, 0.02)) for _ in range(6)], radius=0.068, axis="+z"
)
keyway = Cube((0.008, 0.02, 1.0), center=(0, BORE_R, 0.2))
# A shallow sealing groove on the plate's face: a ring cut from the top.
groove = boolean_difference(
    Cylinder(0.055, height=0.004, center=(0, 0, PLATE_T)), Cylinder(0.05, height=0.01, center=(0, 0, PLATE_T))
)

flange = Asset("flange", material="steel")
flange.attach_part("body", boolean_difference(body, bore, bolt_holes, keyway, groove))

scene = flange
