"""Coffee mug: a lathed body hollowed by wall=, a swept handle and the coffee placed with drop_onto.

The handle is swept along a spline, built a little away and slid against the body along -x; the
coffee is dropped onto the inner floor.
"""

from adsl import *

GLAZE, COFFEE = (0.92, 0.9, 0.84), (0.3, 0.17, 0.08)
R, H, WALL = 0.043, 0.1, 0.004

mug = Asset("mug", material="glazed_ceramic")  # the coffee is set to water's density below
# The outer outline from the axis at the bottom to the rim: a rounded foot, then a straight side.
body = mug.attach_part(
    "body",
    round_edges(  # a rolled rim instead of a cut one
        revolve([(0, 0), (R - 0.006, 0), (R - 0.001, 0.002), (R, 0.008), (R, H)], wall=WALL, color=GLAZE), 0.0018
    ),
)
# The handle's centre line leaves the side at two heights and bows out; swept with a
# rounded section, built a little away from the body and slid against it along -x.
path = spline_points(
    [(R + 0.006, 0, 0.08), (R + 0.03, 0, 0.082), (R + 0.04, 0, 0.05), (R + 0.03, 0, 0.018), (R + 0.006, 0, 0.02)]
)
handle = sweep(Rectangle((0.012, 0.02), radius=0.005), path, color=GLAZE)
mug.attach_part("handle", drop_onto(handle, body, axis="-x"))
coffee = Cylinder(R - WALL - 0.001, height=0.06, center=(0, 0, 0.05), color=COFFEE)
mug.attach_part("coffee", set_density(drop_onto(coffee, body), 1000))

scene = mug
