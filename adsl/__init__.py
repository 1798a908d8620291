"""aDSL: a relational 3D modelling language for agents.

``from adsl import *`` gives the whole modelling API, the names of
:data:`__all__` (exactly ``adsl.core.__all__``; a test holds them equal).

The names are written out below, and imported as usual for type checkers and
IDEs, but at run time ``adsl.core`` (and with it the geometry kernel) is
imported on the first use of one of them: a process that only decodes scenes
(``import adsl.scene``: the server, the CLI, the viewer) must not pay for it
(tests/test_cold_path.py). Rendering, checking and evaluation stay in their
own modules; their main functions are reachable from here too.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

__all__ = [
    "P",
    "T",
    "Asset",
    "Joint",
    "Scene",
    "concat_shapes",
    "Cube",
    "Sphere",
    "Cylinder",
    "Cone",
    "RoundedCube",
    "cube",
    "sphere",
    "cylinder",
    "cone",
    "rounded_cube",
    "Torus",
    "Capsule",
    "Tube",
    "torus",
    "capsule",
    "tube",
    "set_link_color",
    "get_link_rgba",
    "set_density",
    "set_material",
    "as_vec3",
    "parse_axis",
    "unsigned_axis_name",
    "axis_index",
    "boolean_union",
    "boolean_intersection",
    "boolean_difference",
    "boolean_xor",
    "translation_matrix",
    "scaling_matrix",
    "rotation_matrix",
    "transform_shape",
    "translate_shape",
    "scale_shape",
    "rotate_shape",
    "shape_aabb",
    "shape_min",
    "shape_max",
    "shape_size",
    "shape_center",
    "shape_anchor",
    "shape_support",
    "shape_bounds_along",
    "shape_extent_along",
    "drop_onto",
    "align_centers",
    "align_anchors",
    "place_on_axis",
    "offset_from",
    "distribute_along_axis",
    "stack_shapes",
    "grid_shapes",
    "radial_shapes",
    "export_glb",
    "export_mesh",
    "export_urdf",
    "to_urdf",
    "export_manifest",
    "Polygon",
    "Circle",
    "Rectangle",
    "offset_profile",
    "profile_union",
    "profile_difference",
    "profile_intersection",
    "spline_points",
    "extrude",
    "revolve",
    "loft",
    "sweep",
    "hull",
    "round_edges",
    "fillet",
    "blend",
    "smooth",
    "bend",
    "twist",
    "taper",
    "text_profile",
    "set_texture",
    "decal",
    "picture",
]

if TYPE_CHECKING:
    from adsl.checks import check_constraints as check_constraints
    from adsl.checks import constraint_schema as constraint_schema
    from adsl.checks import default_checks as default_checks
    from adsl.core import (
        Asset,
        Capsule,
        Circle,
        Cone,
        Cube,
        Cylinder,
        Joint,
        P,
        Polygon,
        Rectangle,
        RoundedCube,
        Scene,
        Sphere,
        T,
        Torus,
        Tube,
        align_anchors,
        align_centers,
        as_vec3,
        axis_index,
        bend,
        blend,
        boolean_difference,
        boolean_intersection,
        boolean_union,
        boolean_xor,
        capsule,
        concat_shapes,
        cone,
        cube,
        cylinder,
        decal,
        distribute_along_axis,
        drop_onto,
        export_glb,
        export_manifest,
        export_mesh,
        export_urdf,
        extrude,
        fillet,
        get_link_rgba,
        grid_shapes,
        hull,
        loft,
        offset_from,
        offset_profile,
        parse_axis,
        picture,
        place_on_axis,
        profile_difference,
        profile_intersection,
        profile_union,
        radial_shapes,
        revolve,
        rotate_shape,
        rotation_matrix,
        round_edges,
        rounded_cube,
        scale_shape,
        scaling_matrix,
        set_density,
        set_link_color,
        set_material,
        set_texture,
        shape_aabb,
        shape_anchor,
        shape_bounds_along,
        shape_center,
        shape_extent_along,
        shape_max,
        shape_min,
        shape_size,
        shape_support,
        smooth,
        sphere,
        spline_points,
        stack_shapes,
        sweep,
        taper,
        text_profile,
        to_urdf,
        torus,
        transform_shape,
        translate_shape,
        translation_matrix,
        tube,
        twist,
        unsigned_axis_name,
    )
    from adsl.evaluate import evaluate as evaluate
    from adsl.render import compose_grid as compose_grid
    from adsl.render import render_views as render_views
    from adsl.render import save_views as save_views
    from adsl.render import to_png as to_png

# Names from modules other than adsl.core (not in __all__: ``import *`` gives the language only).
_ELSEWHERE = {
    "render_views": "adsl.render",
    "compose_grid": "adsl.render",
    "save_views": "adsl.render",
    "to_png": "adsl.render",
    "check_constraints": "adsl.checks",
    "default_checks": "adsl.checks",
    "constraint_schema": "adsl.checks",
    "evaluate": "adsl.evaluate",
}
_API = frozenset(__all__)


def __getattr__(name: str):
    """Import the module defining ``name`` on first use, then keep the name here."""
    if name in _API:
        module = "adsl.core"
    elif name in _ELSEWHERE:
        module = _ELSEWHERE[name]
    else:  # a submodule (``from adsl import derived``) is imported by the caller after this
        raise AttributeError(f"module 'adsl' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | _API | set(_ELSEWHERE))
