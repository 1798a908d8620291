"""Floor lamp: a lathed base and shade (wall=), a Tube pole, a Torus spider ring; drop_onto seats the shade.

The shade is an open curve with wall=, dropped with drop_onto until its inner wall rests on the
spider ring, which three spokes hold at the socket.
"""

import math

from adsl import *

BRASS, CLOTH, GLASS = (0.75, 0.6, 0.32), (0.95, 0.9, 0.78), (1.0, 0.97, 0.85)

lamp = Asset("floor_lamp", material="steel")  # brass-coloured; socket, bulb and shade below
base = lamp.attach_part(
    "base",
    revolve(
        spline_points([(0, 0.04), (0.05, 0.038), (0.13, 0.018), (0.16, 0.006)]).tolist() + [(0.16, 0), (0, 0)],
        color=BRASS,
    ),
)
pole = lamp.attach_part("pole", place_on_axis(Tube(0.012, 0.009, height=1.35, color=BRASS), base, axis="+z"))
socket = Cylinder(0.02, height=0.06, color=(0.2, 0.2, 0.2), material="plastic")
socket = lamp.attach_part("socket", place_on_axis(socket, pole, axis="+z"))
# A bulb is a thin glass skin around gas: the solid sphere weighs what it would (about 40 g).
bulb = set_density(Sphere(0.045, color=GLASS, alpha=0.9, material="light"), 100)
lamp.attach_part("bulb", place_on_axis(bulb, socket, axis="+z"))

# The spider: a ring around the socket held by three spokes that meet the socket's side and the ring.
ring_z, ring_r, wire = shape_center(socket)[2], 0.18, 0.004
ring = lamp.attach_part("spider", Torus(ring_r, wire, (0, 0, ring_z), color=BRASS))
for i in range(3):
    a = math.radians(90 + 120 * i)
    u = (math.cos(a), math.sin(a), 0)
    lamp.attach_part(
        f"spoke_{i}",
        Cylinder(
            0.0025,
            tuple(0.02 * c + (0, 0, ring_z)[k] for k, c in enumerate(u)),
            tuple((ring_r - wire) * c + (0, 0, ring_z)[k] for k, c in enumerate(u)),
            color=BRASS,
        ),
    )

# The shade: a drum that narrows upward, made from its outer outline and a wall; built
# above the lamp and dropped until its inner wall sits on the spider ring.
outline = spline_points([(0.2, 0), (0.19, 0.12), (0.16, 0.22), (0.12, 0.27)])
shade = translate_shape(revolve(outline, wall=0.003, color=CLOTH, material="fabric"), (0, 0, ring_z + 0.3))
lamp.attach_part("shade", drop_onto(shade, ring))

scene = lamp
