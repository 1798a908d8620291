"""A 1 m square plate drilled with 100 holes in a 10 x 10 grid, lying on the floor."""

from adsl import *

SIZE, THICK = 1.0, 0.02  # metres
N, PITCH, HOLE_R = 10, 0.09, 0.025

plate = Cube((SIZE, SIZE, THICK), center=(0, 0, THICK / 2), color=(0.6, 0.62, 0.66), material="steel")
offsets = [PITCH * (i - (N - 1) / 2) for i in range(N)]
holes = [Cylinder(HOLE_R, height=THICK * 3, center=(x, y, THICK / 2)) for x in offsets for y in offsets]

scene = Asset("plate_100_holes")
scene.attach_part("plate", boolean_difference(plate, *holes))
