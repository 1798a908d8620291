"""Laptop: flush keyboard and screen set into pockets, and a lid on a revolute hinge."""

from adsl import *

W, D = 0.32, 0.22          # footprint
BASE_T, LID_T = 0.018, 0.008
ALU, BLACK, SCREEN = (0.78, 0.79, 0.81), (0.12, 0.12, 0.13), (0.1, 0.15, 0.25)

# Aluminium, but the base and lid are solid blocks standing in for a hollow case full of
# electronics: 1000 kg/m^3 gives a 1.8 kg laptop (solid aluminium would be 4.9 kg).
laptop = set_density(Asset("laptop", material="aluminium"), 1000)

# Base: an aluminium block with shallow pockets that the keyboard and the
# trackpad fill flush, so the closed lid lies flat on it.
base_block = Cube((W, D, BASE_T), center=(0, 0, BASE_T / 2), color=ALU)
keyboard = align_anchors(Cube((0.28, 0.11, 0.002), color=BLACK, material="plastic"), base_block,
                         anchor="back_top", target_anchor="back_top", offset=(0, -0.02, 0))
trackpad = align_anchors(Cube((0.1, 0.06, 0.001), color=(0.66, 0.67, 0.7)), base_block,
                         anchor="front_top", target_anchor="front_top", offset=(0, 0.015, 0))
laptop.attach_part("base", boolean_difference(base_block, keyboard, trackpad))
laptop.attach_part("keyboard", keyboard)
laptop.attach_part("trackpad", trackpad)

# Lid, built closed on top of the base; the screen sits in a pocket on its underside.
lid = Asset("lid")
shell = Cube((W, D, LID_T), center=(0, 0, BASE_T + LID_T / 2), color=ALU)
screen = align_anchors(Cube((0.29, 0.19, 0.001), color=SCREEN, material="screen"), shell, anchor="bottom", target_anchor="bottom")
lid.attach_part("shell", boolean_difference(shell, screen))
lid.attach_part("screen", screen)
laptop.attach_part("lid", lid)

# The hinge runs along the base's back top edge. The closed lid extends from it
# towards -y, so turning about -x lifts its front edge (right-hand rule).
hinge = shape_anchor(base_block, "back_top")
laptop.revolute("lid", axis="-x", origin=hinge, limit=(0.0, 2.0), initial=1.85)

scene = laptop
