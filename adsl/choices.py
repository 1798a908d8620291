"""The closed choices of the language, one definition each: signed axes, joint
types, boolean modes, render modes, export formats and collision modes, as
``Literal`` types and their values; and the standard views' settings.

The language validates against these tuples, the checks schema and the tool
signatures use the ``Literal`` types, so a new choice is added here once.
"""

from __future__ import annotations

from typing import Literal, get_args

__all__ = [
    "AXIS_NAMES",
    "BOOLEAN_MODES",
    "COLLISION_MODES",
    "EXPORT_FORMATS",
    "JOINT_TYPES",
    "PROJECTIONS",
    "LIMIT_SLACK",
    "RENDER_MODES",
    "VIEW_COUNT",
    "VIEW_ELEVATION",
    "VIEW_SIZE",
    "VIEW_SIZE_MAX",
    "VIEW_SIZE_MIN",
    "BooleanMode",
    "CollisionMode",
    "ExportFormat",
    "JointType",
    "RenderMode",
    "SignedAxis",
]

SignedAxis = Literal["+x", "-x", "+y", "-y", "+z", "-z"]
JointType = Literal["revolute", "continuous", "prismatic", "fixed"]
BooleanMode = Literal["union", "intersection", "difference", "xor", "hull"]
RenderMode = Literal["shaded", "parts", "depth"]
# glb: the scene with colours and hierarchy; obj/stl/ply: one mesh; urdf/mjcf/usd: robot bundles.
ExportFormat = Literal["glb", "obj", "stl", "ply", "urdf", "mjcf", "usd"]
# Robot collision shapes: exact primitives else convex pieces, convex pieces only, or one mesh per link.
CollisionMode = Literal["auto", "convex", "mesh"]

AXIS_NAMES: tuple[str, ...] = get_args(SignedAxis)
# How a picture is laid on a surface (adsl.textures).
PROJECTIONS = ("planar", "box", "cylindrical")
JOINT_TYPES: tuple[str, ...] = get_args(JointType)
BOOLEAN_MODES: tuple[str, ...] = get_args(BooleanMode)
RENDER_MODES: tuple[str, ...] = get_args(RenderMode)
EXPORT_FORMATS: tuple[str, ...] = get_args(ExportFormat)
COLLISION_MODES: tuple[str, ...] = get_args(CollisionMode)

# The standard turntable: how many views, from how high (degrees), how many
# pixels a side; and the sizes a view may have (16 px is still a silhouette;
# 2048 px is 16 MiB of RGBA a view on a CPU rasteriser).
VIEW_COUNT = 8
VIEW_ELEVATION = 15.0
VIEW_SIZE = 512
VIEW_SIZE_MIN, VIEW_SIZE_MAX = 16, 2048

# How far past a joint limit a value may be and still count as inside it
# (rounding of a value that was computed to sit exactly on the limit).
LIMIT_SLACK = 1e-9
