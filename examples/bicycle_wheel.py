"""Bicycle wheel: rings from boolean differences and 24 spokes from radial_shapes."""

from adsl import *

TIRE_R, TIRE_IN, RIM_IN = 0.34, 0.315, 0.295  # radii, metres
HUB_R, WIDTH = 0.025, 0.03
CENTER = (0, 0, TIRE_R)  # the tire touches the ground at z = 0


def ring(outer, inner, width, color, material):
    """A flat annulus around the y axis (the wheel's axle direction)."""
    return boolean_difference(
        Cylinder(outer, height=width, axis="y", center=CENTER, color=color, material=material),
        Cylinder(inner, height=width * 2, axis="y", center=CENTER),
    )


wheel = Asset("bicycle_wheel")
# The tyre and rim are solid rings standing in for a rubber skin around air and a hollow rim
# extrusion, so each weighs what the real part would (about 0.45 kg and 0.5 kg).
wheel.attach_part("tire", set_density(ring(TIRE_R, TIRE_IN, WIDTH, (0.08, 0.08, 0.08), "rubber"), 300))
rim = ring(TIRE_IN, RIM_IN, WIDTH * 0.8, (0.75, 0.75, 0.78), "aluminium")
wheel.attach_part("rim", set_density(rim, 550))
AXLE_R = 0.006
wheel.attach_part("hub", ring(HUB_R, AXLE_R, 0.1, (0.5, 0.5, 0.55), "aluminium"))  # bored for the axle
axle = Cylinder(AXLE_R, height=0.14, axis="y", center=CENTER, color=(0.3, 0.3, 0.3), material="steel")
wheel.attach_part("axle", axle)

# Each spoke runs from just inside the hub to just inside the rim; built along z
# (the zero-angle direction for a y axis) and turned with its slot.
overlap = 0.002
length = RIM_IN - HUB_R + 2 * overlap
spokes = radial_shapes(
    [Cube((0.003, 0.003, length), color=(0.85, 0.85, 0.88), material="steel") for _ in range(24)],
    radius=(RIM_IN + HUB_R) / 2,
    axis="+y",
    center=CENTER,
    rotate_with_layout=True,
)
wheel.attach_part("spokes", spokes)

scene = wheel
