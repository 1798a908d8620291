"""Table lamp: a hollow shade (boolean_difference), stem and bulb placed with place_on_axis."""

from adsl import *

BRASS, CLOTH, GLASS = (0.78, 0.62, 0.3), (0.93, 0.88, 0.75), (1.0, 0.97, 0.8)

lamp = Asset("lamp", material="steel")  # brass-coloured; socket, bulb and shade below
base = lamp.attach_part("base", round_edges(Cylinder(0.09, height=0.025, center=(0, 0, 0.0125), color=BRASS), 0.008))
stem = lamp.attach_part("stem", place_on_axis(Cylinder(0.008, height=0.36, color=BRASS), base, axis="+z"))
socket = Cylinder(0.016, height=0.03, color=(0.2, 0.2, 0.2), material="plastic")
socket = lamp.attach_part("socket", place_on_axis(socket, stem, axis="+z"))
# A bulb is a thin glass skin around gas: the solid sphere weighs what it would (about 15 g).
bulb = set_density(Sphere(0.03, color=GLASS, alpha=0.9, material="light"), 130)
bulb = lamp.attach_part("bulb", place_on_axis(bulb, socket, axis="+z"))

# The shade is an open tube centred on the bulb, held by a cross bar (the harp)
# that rests on the socket and reaches the shade's inner wall on both sides.
outer, wall, tall = 0.13, 0.004, 0.2
shade = boolean_difference(
    Cylinder(outer, height=tall, color=CLOTH, material="fabric"),
    Cylinder(outer - wall, height=tall * 1.5),
)
shade = align_centers(shade, bulb, axes=("x", "y", "z"))
lamp.attach_part("shade", shade)
harp = Cube((2 * (outer - wall), 0.008, 0.006), color=BRASS)
harp = align_anchors(harp, socket, anchor="bottom", target_anchor="top", offset=(0, 0.02, 0))
lamp.attach_part("harp", harp)

scene = lamp
