"""Toy propeller plane: a lofted fuselage, tapered extruded wings, Torus wheels, a spinning propeller.

Fuselage, airfoil wings, stabilisers and fin are one solid (boolean_union); the lathed
spinner, flush with the cowling, and the twisted, tapered blades turn on a continuous joint about the nose;
a tinted canopy sits on the fuselage.
"""

from adsl import *

PAINT, TRIM, RUBBER = (0.85, 0.2, 0.15), (0.95, 0.95, 0.92), (0.12, 0.12, 0.12)
Z = 0.25  # height of the fuselage axis

# Sections along x from the nose (x = 0) to the tail: round in front, flattened behind the cockpit.
# The cowling opens from the spinner's base radius, so the two meet flush. (A third cowling section
# made it rounder but pushed the airframe's collision slabs past their budget, to CoACD.)
NOSE_R = 0.042
sections = [
    Circle(NOSE_R),
    Circle(0.07),
    Rectangle((0.13, 0.15), radius=0.06),
    Rectangle((0.09, 0.1), radius=0.04),
    Rectangle((0.03, 0.05), radius=0.012),
]
fuselage = loft(sections, [0, 0.08, 0.3, 0.6, 0.9], axis="x", center=(0, 0, Z), color=PAINT)

# A cambered airfoil; extruding along y maps the profile's y to world -z, so the camber is drawn downward.
airfoil = spline_points([(0.0, 0.0), (0.04, -0.018), (0.16, 0.0), (0.04, 0.008)], closed=True)
# Each wing starts inside the fuselage and tapers to half its chord at the tip.
wings = [
    extrude(airfoil, 0.55, scale_top=0.5, axis=axis, center=(0.2, side * 0.275, Z - 0.02))
    for axis, side in (("y", 1), ("-y", -1))
]
stabilisers = [
    extrude(airfoil, 0.22, scale_top=0.6, axis=axis, center=(0.78, side * 0.11, Z + 0.01))
    for axis, side in (("y", 1), ("-y", -1))
]
fin = extrude([(0.74, 0.0), (0.9, 0.0), (0.9, 0.14), (0.84, 0.14)], 0.012, axis="-y", center=(0, 0, Z))
# Main gear struts down to the axles, and a tail skid ending in a ball that rests on the floor (a bare
# cylinder's tilted end would stop 5 mm short, and the plane would tip back onto it).
struts = [Cylinder(0.008, (0.16, s * 0.09, Z), (0.16, s * 0.12, 0.14)) for s in (1, -1)]
skid = boolean_union(Cylinder(0.006, (0.82, 0, Z), (0.86, 0, 0.006)), Sphere(0.006, center=(0.86, 0, 0.006)))

# A toy of moulded plastic; the airframe is a solid standing in for a thin shell (about 1.5 kg).
plane = Asset("propeller_plane", material="plastic")
# A wing-root blend (blend(fuselage, *wings, radius=0.012)) costs 4 s for a fillet too small to see here,
# and a rounded fin pushes the airframe's collision past its slab budget (to CoACD): both left out.
airframe = boolean_union(fuselage, *wings, *stabilisers, fin, *struts, skid)
plane.attach_part("airframe", set_density(airframe, 120))  # the loft's colour
for side, s in (("left", 1), ("right", -1)):
    # the tyre's top touches the strut's end; its bottom is on the floor
    tyre = Torus(0.05, 0.02, (0.16, s * 0.12, 0.07), axis="y", color=RUBBER, material="rubber")
    plane.attach_part(f"wheel_{side}", tyre)

# A tinted bubble canopy behind the cowling: an ellipsoid with the fuselage cut out of it, so it sits on the skin.
bubble = scale_shape(
    Sphere(0.05, center=(0.33, 0, Z + 0.06), color=(0.12, 0.17, 0.25), material="tinted_glass"), (2.2, 0.8, 1.1)
)
plane.attach_part("canopy", boolean_difference(bubble, fuselage))

# The propeller: a lathed spinner whose base meets the cowling flush, and three twisted, tapered blades.
spinner = revolve(
    spline_points([(NOSE_R, 0), (0.04, 0.02), (0.03, 0.05), (0.012, 0.072), (0, 0.078)]),
    axis="-x",
    center=(0, 0, Z),
    color=TRIM,
)
blade = extrude(Rectangle((0.035, 0.008), radius=0.003), 0.17, scale_top=0.5, twist=25, center=(-0.025, 0, Z + 0.085))
blades = [rotate_shape(blade, "x", 120 * k, center=(0, 0, Z)) for k in range(3)]
plane.attach_part("propeller", boolean_union(spinner, *blades))
plane.revolute("propeller", axis="-x", origin=(0, 0, Z), limit=None)

scene = plane
