"""The public aDSL surface: ``from adsl.core import *`` (or ``from adsl import *``).

Grouped as the paper's operator families. Every name is the defining
module's own object (no wrappers), exporters included.
"""

from __future__ import annotations

from adsl.asset import Asset, concat_shapes, get_link_rgba, set_density, set_link_color, set_material
from adsl.axes import P, T, as_vec3, axis_index, parse_axis, unsigned_axis_name
from adsl.booleans import boolean_difference, boolean_intersection, boolean_union, boolean_xor
from adsl.bounds import (
    shape_aabb,
    shape_anchor,
    shape_bounds_along,
    shape_center,
    shape_extent_along,
    shape_max,
    shape_min,
    shape_size,
    shape_support,
)
from adsl.contact import drop_onto
from adsl.curves import spline_points
from adsl.deform import bend, taper, twist
from adsl.export import export_glb, export_mesh, export_urdf, to_urdf
from adsl.joints import Joint
from adsl.layout import (
    align_anchors,
    align_centers,
    distribute_along_axis,
    grid_shapes,
    offset_from,
    place_on_axis,
    radial_shapes,
    stack_shapes,
)
from adsl.lofts import loft, sweep
from adsl.manifest import export_manifest
from adsl.pictures import picture
from adsl.primitives import (
    Capsule,
    Cone,
    Cube,
    Cylinder,
    RoundedCube,
    Sphere,
    Torus,
    Tube,
    capsule,
    cone,
    cube,
    cylinder,
    rounded_cube,
    sphere,
    torus,
    tube,
)
from adsl.profile_solids import extrude, hull, revolve
from adsl.profiles import (
    Circle,
    Polygon,
    Rectangle,
    offset_profile,
    profile_difference,
    profile_intersection,
    profile_union,
)
from adsl.rounding import blend, fillet, round_edges, smooth
from adsl.scene import Scene
from adsl.text import text_profile
from adsl.textures import decal, set_texture
from adsl.transforms import (
    rotate_shape,
    rotation_matrix,
    scale_shape,
    scaling_matrix,
    transform_shape,
    translate_shape,
    translation_matrix,
)

__all__ = [
    # types and hierarchy
    "P", "T", "Asset", "Joint", "Scene", "concat_shapes",
    # primitives
    "Cube", "Sphere", "Cylinder", "Cone", "RoundedCube", "cube", "sphere", "cylinder", "cone", "rounded_cube",
    "Torus", "Capsule", "Tube", "torus", "capsule", "tube",
    # appearance, material and axis helpers
    "set_link_color", "get_link_rgba", "set_density", "set_material", "as_vec3", "parse_axis", "unsigned_axis_name", "axis_index",
    # booleans
    "boolean_union", "boolean_intersection", "boolean_difference", "boolean_xor",
    # transforms
    "translation_matrix", "scaling_matrix", "rotation_matrix",
    "transform_shape", "translate_shape", "scale_shape", "rotate_shape",
    # bounds, anchors, support
    "shape_aabb", "shape_min", "shape_max", "shape_size", "shape_center", "shape_anchor",
    "shape_support", "shape_bounds_along", "shape_extent_along",
    # placement and layouts
    "drop_onto",
    "align_centers", "align_anchors", "place_on_axis", "offset_from",
    "distribute_along_axis", "stack_shapes", "grid_shapes", "radial_shapes",
    # exporters
    "export_glb", "export_mesh", "export_urdf", "to_urdf", "export_manifest",
    # profiles and the solids made from them (adsl/docs/shapes.md)
    "Polygon", "Circle", "Rectangle", "offset_profile", "profile_union", "profile_difference",
    "profile_intersection", "spline_points", "extrude", "revolve", "loft", "sweep", "hull",
    # rounded, blended and deformed solids, lettering
    "round_edges", "fillet", "blend", "smooth", "bend", "twist", "taper", "text_profile",
    # pictures on surfaces (adsl/docs/shapes.md)
    "set_texture", "decal", "picture",
]  # fmt: skip
