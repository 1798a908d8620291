"""Fruit bowl: a lathed bowl on a Tube foot; oranges, a hull pear, a Capsule plum and a lofted, bent banana dropped in.

Each piece falls with drop_onto onto the bowl and the fruit already in it, so nothing floats or overlaps.
"""

from adsl import *

bowl_set = Asset("fruit_bowl", material="wood")  # the fruit weighs about as much as water
foot = bowl_set.attach_part("foot", Tube(0.06, 0.05, height=0.012, center=(0, 0, 0.006), color=(0.55, 0.35, 0.2)))
outline = [(0, 0), *spline_points([(0.07, 0), (0.13, 0.03), (0.16, 0.075), (0.17, 0.085)])]
bowl = bowl_set.attach_part(
    "bowl", place_on_axis(revolve(outline, wall=0.006, color=(0.62, 0.4, 0.24)), foot, axis="+z")
)

# The banana: a loft thick in the middle and pointed at both ends, bent into an arc and turned to lie across.
BANANA = loft(
    [Circle(0.004), Circle(0.013), Circle(0.016), Circle(0.014), Circle(0.005), Circle(0.003)],
    [0, 0.025, 0.07, 0.12, 0.15, 0.165],
    axis="x",
    color=(0.95, 0.85, 0.25),
)
BANANA = rotate_shape(bend(BANANA, 55, axis="x", toward="+y"), "z", 50)
BANANA = translate_shape(BANANA, (-0.03, 0.02, 0.5) - shape_center(BANANA))
fruit = [
    ("orange_1", Sphere(0.038, center=(0.04, 0.02, 0.4), color=(0.95, 0.55, 0.1))),
    ("orange_2", Sphere(0.036, center=(-0.05, 0.03, 0.4), color=(0.95, 0.5, 0.08))),
    ("pear", hull(Sphere(0.032, center=(0.0, -0.05, 0.4)), Sphere(0.02, center=(0.0, -0.05, 0.45)))),
    ("plum", rotate_shape(Capsule(0.022, height=0.06, center=(0.06, -0.04, 0.5), color=(0.45, 0.15, 0.4)), "x", 70)),
    ("banana", BANANA),
]
# Each piece falls straight down onto whatever is already in the bowl.
for name, piece in fruit:
    resting = Asset("resting")
    for existing in ["bowl", *(n for n, _ in fruit if n in bowl_set.parts)]:
        resting.attach_part(existing, bowl_set[existing])
    bowl_set.attach_part(name, set_density(drop_onto(piece, resting), 950))
bowl_set["pear"].set_link_color((0.7, 0.8, 0.25))

scene = bowl_set
