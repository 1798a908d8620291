"""Vase of flowers: a spline lathe hollowed by wall=, swept stems and flowers placed with drop_onto.

The stems are swept along splines and dropped onto the vase's inner floor; each flower head is dropped
onto its stem's tip.
"""

from adsl import *

GLAZE, STEM = (0.16, 0.34, 0.6), (0.3, 0.55, 0.22)
PETALS = [(0.96, 0.78, 0.2), (0.9, 0.36, 0.42), (0.96, 0.94, 0.9)]

bouquet = Asset("vase", material="glazed_ceramic")  # stems and flowers are plant matter, below
# The outer outline in the (r, z) half-plane: a foot, a round belly, a narrow neck, a flared lip.
# The flat foot is a straight segment, so the spline cannot dip below the floor.
outline = [
    (0, 0),
    *spline_points([(0.055, 0), (0.09, 0.06), (0.085, 0.15), (0.045, 0.24), (0.034, 0.29), (0.048, 0.33)]),
]
body = bouquet.attach_part("body", round_edges(revolve(outline, wall=0.005, color=GLAZE), 0.002))  # a rolled lip

# Three stems rise through the neck and lean out above the lip; each is swept
# along a spline and then dropped straight down until it stands on the inner floor.
for i, (dx, dy) in enumerate([(0.09, 0.0), (-0.06, 0.07), (-0.05, -0.08)]):
    x0, y0 = dx * 0.15, dy * 0.15
    path = spline_points(
        [(x0, y0, 0.1), (x0, y0, 0.36), (x0 + dx * 0.4, y0 + dy * 0.4, 0.47), (x0 + dx, y0 + dy, 0.55)]
    )
    stem = bouquet.attach_part(f"stem_{i}", set_density(drop_onto(sweep(Circle(0.0035), path, color=STEM), body), 600))
    head = Sphere(0.022, center=(*shape_support(stem, "+z")[:2], 0.7), color=PETALS[i])
    bouquet.attach_part(f"flower_{i}", set_density(drop_onto(head, stem), 300))  # loose petals

scene = bouquet
