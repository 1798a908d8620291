"""Teapot: a lathed glazed body, a tapered spout bent up from its belly and a looped handle, blended
into it in one solid; a lathed lid with a filleted knob sits in the opening."""

from adsl import *

GLAZE, KNOB = (0.16, 0.33, 0.55), (0.93, 0.91, 0.86)
H, RIM, WALL = 0.15, 0.05, 0.004  # rim height, rim radius, wall

pot = Asset("teapot", material="glazed_ceramic")
# The outer outline from the axis to the rim: a foot ring, the round belly, the shoulder and a short collar.
outline = [(0, 0.004), (0.052, 0.004), (0.056, 0)] + [tuple(p) for p in spline_points(
    [(0.064, 0), (0.088, 0.03), (0.096, 0.07), (0.082, 0.12), (0.056, H - 0.008), (RIM, H - 0.003)])][:] + [(RIM, H)]
body = round_edges(revolve(outline, wall=WALL, color=GLAZE), 0.0015)  # a rolled rim

# The spout: a cone with a bore, bent so it rises from the belly and turns up at the tip.
spout = boolean_difference(loft([Circle(0.022), Circle(0.009)], [0, 0.15], smooth=False),
                           Cylinder(0.0055, height=0.05, center=(0, 0, 0.13)))
spout = rotate_shape(bend(spout, -40, axis="z", toward="+x"), "y", 55, center=(0, 0, 0))  # about its root
spout = translate_shape(spout, (0.065, 0, 0.04))
# The handle: a rounded oval section swept around a loop on the back, both ends sunk in the body.
loop = spline_points([(-0.07, 0, 0.125), (-0.115, 0, 0.13), (-0.14, 0, 0.095), (-0.125, 0, 0.05),
                      (-0.085, 0, 0.035)])
handle = sweep(Rectangle((0.01, 0.018), radius=0.0045), loop)
pot.attach_part("body", blend(body, spout, handle, radius=0.008))

# The lid: a plug that fits the opening, a flange on the rim, a dome and a knob on a neck.
lid_profile = [(0, H - 0.008), (RIM - WALL - 0.0015, H - 0.008), (RIM - WALL - 0.0015, H), (RIM + 0.004, H),
               (RIM + 0.004, H + 0.002)] + [tuple(p) for p in spline_points(
    [(RIM + 0.001, H + 0.004), (0.035, H + 0.016), (0.012, H + 0.024)])] + [
    (0.006, H + 0.026), (0.006, H + 0.03)] + [tuple(p) for p in spline_points(
    [(0.013, H + 0.034), (0.012, H + 0.043), (0, H + 0.046)])]
pot.attach_part("lid", fillet(revolve(lid_profile, color=KNOB), 0.003))

scene = pot
