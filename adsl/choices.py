"""The closed choices of the language, one definition each: signed axes, joint
types, boolean modes and render modes, as ``Literal`` types and their values.

The language validates against these tuples, the checks schema and the tool
signatures use the ``Literal`` types, so a new choice is added here once.
"""

from __future__ import annotations

from typing import Literal, get_args

__all__ = [
    "AXIS_NAMES",
    "BOOLEAN_MODES",
    "JOINT_TYPES",
    "LIMIT_SLACK",
    "RENDER_MODES",
    "BooleanMode",
    "JointType",
    "RenderMode",
    "SignedAxis",
]

SignedAxis = Literal["+x", "-x", "+y", "-y", "+z", "-z"]
JointType = Literal["revolute", "continuous", "prismatic", "fixed"]
BooleanMode = Literal["union", "intersection", "difference", "xor", "hull"]
RenderMode = Literal["shaded", "parts", "depth"]

AXIS_NAMES: tuple[str, ...] = get_args(SignedAxis)
JOINT_TYPES: tuple[str, ...] = get_args(JointType)
BOOLEAN_MODES: tuple[str, ...] = get_args(BooleanMode)
RENDER_MODES: tuple[str, ...] = get_args(RenderMode)

# How far past a joint limit a value may be and still count as inside it
# (rounding of a value that was computed to sit exactly on the limit).
LIMIT_SLACK = 1e-9
