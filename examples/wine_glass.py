"""Wine glass: a lathed foot and stem, a spline bowl hollowed by wall=, the wine dropped in with drop_onto.

The wine is lathed from the bowl's outline pulled in past the wall and dropped until it meets the
inner surface.
"""

import numpy as np

from adsl import *

GLASS, WINE = (0.85, 0.92, 0.95), (0.45, 0.04, 0.12)
WALL = 0.0015

glass = Asset("wine_glass", material="glass")  # the wine is set to its own density below
# Foot and stem: one closed (r, z) profile, points on the axis close it.
stem_profile = [
    (0, 0),
    (0.036, 0),
    (0.036, 0.002),
    (0.012, 0.006),
    (0.004, 0.014),
    (0.0035, 0.09),
    (0.008, 0.1),
    (0, 0.1),
]
stem = glass.attach_part("stem", revolve(stem_profile, color=GLASS, alpha=0.45))
# The bowl: an open curve from the axis (a closed bottom) to the rim.
bowl_outline = spline_points([(0, 0), (0.02, 0.004), (0.038, 0.03), (0.042, 0.07), (0.034, 0.11)])
bowl = revolve(bowl_outline, wall=WALL, color=GLASS, alpha=0.35)
bowl = glass.attach_part("bowl", place_on_axis(bowl, stem, axis="+z"))

# The wine: the bowl's outline pulled in by more than the wall, cut at a fill line, set
# inside the bowl a little high and dropped down until it meets the inner surface.
inside = np.array(bowl_outline, dtype=float)
inside = inside[inside[:, 1] <= 0.06]
inside[:, 0] = np.maximum(inside[:, 0] - 3 * WALL, 0.0)
wine = revolve([(0, 0), *[tuple(p) for p in inside[1:]], (0, inside[-1, 1])], color=WINE, alpha=0.9)
wine = translate_shape(wine, (0, 0, shape_min(bowl)[2] + 0.01))
glass.attach_part("wine", set_density(drop_onto(wine, bowl), 990))

scene = glass
