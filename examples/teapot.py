"""Teapot: a lathed glazed body, a tapered spout bent up from its belly and a looped handle, blended
into it in one solid; a lathed lid with a filleted knob rests on the rim.

The body is a solid standing in for the thin-walled pot (its density gives it a teapot's weight), so its
collision pieces come from its construction (slabs) rather than a slow convex decomposition of a shell.
"""

from adsl import *

GLAZE, KNOB = (0.16, 0.33, 0.55), (0.93, 0.91, 0.86)
H, RIM = 0.15, 0.05  # rim height and radius

pot = Asset("teapot", material="glazed_ceramic")
# The outline from the axis to the rim and back: a foot ring, the round belly, the shoulder, a short collar.
belly = spline_points([(0.064, 0), (0.088, 0.03), (0.096, 0.07), (0.082, 0.12), (0.056, H - 0.008), (RIM, H - 0.003)])
outline = [(0, 0.004), (0.052, 0.004), (0.056, 0), *map(tuple, belly), (RIM, H), (0, H)]
body = round_edges(revolve(outline, color=GLAZE), 0.0015)  # a rolled rim

# The spout: a cone with a bore, bent so it rises from the belly and turns up at the tip.
spout = boolean_difference(
    loft([Circle(0.022), Circle(0.009)], [0, 0.15], smooth=False), Cylinder(0.0055, height=0.05, center=(0, 0, 0.13))
)
spout = rotate_shape(bend(spout, -40, axis="z", toward="+x"), "y", 55, center=(0, 0, 0))  # about its root
spout = translate_shape(spout, (0.065, 0, 0.04))
# The handle: a rounded oval section swept around a loop on the back, both ends sunk in the body.
loop = spline_points([(-0.07, 0, 0.125), (-0.115, 0, 0.13), (-0.14, 0, 0.095), (-0.125, 0, 0.05), (-0.085, 0, 0.035)])
handle = sweep(Rectangle((0.01, 0.018), radius=0.0045), loop)
# A 3 mm glazed wall weighs about 1 kg: 300 kg/m^3 over the solid's 3.4 litres.
pot.attach_part("body", set_density(blend(body, spout, handle, radius=0.008), 300))

# The lid: a flange resting on the rim, a dome and a knob on a neck.
dome = spline_points([(RIM + 0.001, H + 0.004), (0.035, H + 0.016), (0.012, H + 0.024)])
knob = spline_points([(0.013, H + 0.034), (0.012, H + 0.043), (0, H + 0.046)])
lid_profile = [
    (0, H),
    (RIM + 0.004, H),
    (RIM + 0.004, H + 0.002),
    *map(tuple, dome),
    (0.006, H + 0.026),
    (0.006, H + 0.03),
    *map(tuple, knob),
]
pot.attach_part("lid", fillet(revolve(lid_profile, color=KNOB), 0.003))

scene = pot
