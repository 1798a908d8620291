"""The "did you mean" vocabulary of aDSL: for a name or attribute a program got
wrong, the aDSL name it most likely meant, with that name's signature.

Besides edit distance (difflib) it knows what other modelling tools call things:
shapes aDSL builds from its primitives (a ``Torus`` stand-in, a ``Box`` is a
``Cube``), the profile operations under their OpenSCAD, build123d, CadQuery and
three.js names, and the words robotics APIs use for ``Asset``'s methods. The
sandbox's diagnostics put these hints on a program's error; nothing here knows
of the sandbox or MCP.
"""

from __future__ import annotations

import builtins
import difflib
import re

__all__ = ["dsl_namespace", "signature_of", "closest", "name_hint", "attribute_hint", "shape_hint", "profile_hint"]


def dsl_namespace() -> dict:
    """The names ``from adsl import *`` provides (empty if adsl is broken)."""
    try:
        import adsl
    except Exception:
        return {}
    return {name: getattr(adsl, name) for name in getattr(adsl, "__all__", ()) if hasattr(adsl, name)}


def signature_of(func, name: str | None = None) -> str | None:
    """``cube(scale: Any = 1.0, center: Any = (0, 0, 0), ...)``, as the program
    would call it (``self`` dropped, no return annotation)."""
    import inspect

    target = func
    if isinstance(func, type):
        name = name or func.__name__
    elif getattr(func, "__name__", None) == "__init__":
        name = name or func.__qualname__.rsplit(".", 1)[0]
    try:
        sig = inspect.signature(target)
    except (TypeError, ValueError):
        return None
    params = list(sig.parameters.values())
    if params and params[0].name == "self":
        params = params[1:]
    shown = []
    star_done = False
    for p in params:
        if p.kind is p.KEYWORD_ONLY and not star_done:
            shown.append("*")
            star_done = True
        if p.kind is p.VAR_POSITIONAL:
            star_done = True
        text = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "") + p.name
        if p.annotation is not p.empty:
            note = p.annotation if isinstance(p.annotation, str) else inspect.formatannotation(p.annotation)
            note = note.strip("'\"")  # a quoted forward reference
            text += f": {note}"
        if p.default is not p.empty:
            text += f" = {p.default!r}"
        shown.append(text)
    return f"{name or getattr(func, '__name__', 'function')}({', '.join(shown)})"


def closest(name: str, candidates, n: int = 3) -> list[str]:
    return difflib.get_close_matches(name, sorted(set(candidates)), n=n, cutoff=0.6)


# Shapes other modelling tools have built in, by a normalised name (lower
# case, no underscores): the aDSL primitive that stands in for it, or None,
# and how to build it. Without this difflib answers `Torus` with `None`.
_SHAPE_STAND_INS = {
    **dict.fromkeys(("box", "cuboid", "block", "brick", "rectangle"),
                    ("Cube", "use `Cube((sx, sy, sz), center=...)`, which takes full edge lengths")),
    **dict.fromkeys(("plane", "slab", "sheet", "plate", "panel", "board"),
                    ("Cube", "there are no infinite planes: use a thin box, `Cube((sx, sy, 0.01))`")),
    **dict.fromkeys(("roundedbox", "roundbox", "roundedcuboid"),
                    ("RoundedCube", "use `RoundedCube((sx, sy, sz), radius)`")),
    **dict.fromkeys(("ball", "orb", "globe"), ("Sphere", "use `Sphere(radius, center=...)`")),
    **dict.fromkeys(("ellipsoid", "spheroid", "egg"),
                    ("Sphere", "stretch a sphere: `scale_shape(Sphere(1.0), (a, b, c))`")),
    **dict.fromkeys(("hemisphere", "dome"),
                    ("Sphere", "cut a sphere in half: "
                     "`boolean_difference(Sphere(r), Cube(2 * r, center=(0, 0, -r)))`")),
    **dict.fromkeys(("disc", "disk", "coin"), ("Cylinder", "use a thin cylinder: `Cylinder(r, height=0.01)`")),
    **dict.fromkeys(("rod", "shaft", "post"), ("Cylinder", "use `Cylinder(r, height=h)` or `Cylinder(r, p0, p1)`")),
    **dict.fromkeys(("hollowcylinder", "annulus", "washer"),
                    ("Tube", "use `Tube(outer_radius, inner_radius, height=h)` (or with end centres p0, p1)")),
    **dict.fromkeys(("frustum", "truncatedcone"), ("Cone", "use `Cone(radius_bottom, radius_top, height=h)`")),
    **dict.fromkeys(("donut", "doughnut", "ring"),
                    ("Torus", "use `Torus(major_radius, minor_radius, center, axis=...)`; a flat ring is a `Tube`")),
    **dict.fromkeys(("pyramid", "spike"),
                    ("Cone", "a pointed cone is `Cone(r, 0, height=h)`; for a square pyramid cut a box "
                     "with four tilted boxes (`boolean_difference` with `rotate_shape`d Cubes)")),
    **dict.fromkeys(("pill", "stadium"),
                    ("Capsule", "use `Capsule(radius, height=h)` (h is the tip-to-tip length) or `Capsule(radius, p0, p1)`")),
    **dict.fromkeys(("prism", "wedge", "ramp"),
                    ("Cube", "a rectangular prism is a `Cube`; for a wedge cut a Cube with a rotated Cube "
                     "(`boolean_difference` and `rotate_shape`)")),
    **dict.fromkeys(("mesh", "polyhedron"),
                    (None, "there are no free-form meshes: compose primitives and profile solids (`extrude`, "
                     "`revolve`, `loft`, `sweep`, `hull`) with booleans, transforms and layouts")),
}  # fmt: skip

# Names other CAD tools (OpenSCAD, build123d, CadQuery, three.js) give the
# profile operations: the aDSL function to use instead, and how. Looked up
# before _SHAPE_STAND_INS, by the same normalised name.
_PROFILE_NAMES = {
    **dict.fromkeys(("linearextrude", "extrusion", "extrude", "prism", "extrudegeometry"),
                    ("extrude", "`extrude(profile, height, scale_top=..., twist=...)` with a `Polygon`, `Circle` "
                     "or `Rectangle` profile")),
    **dict.fromkeys(("rotateextrude", "lathe", "lathegeometry", "revolve", "revolution", "spin"),
                    ("revolve", "`revolve(profile, angle=360)` with the profile in the (r, z) half-plane; "
                     "`wall=` hollows an open curve into a vase or cup")),
    **dict.fromkeys(("loft", "skin", "thrusections"),
                    ("loft", "`loft([profile, ...], [height, ...], smooth=True)`")),
    **dict.fromkeys(("sweep", "pipe", "hose", "pipeshell", "tubegeometry", "extrudealongpath"),
                    ("sweep", "`sweep(profile, path)` along a 3D polyline, e.g. "
                     "`sweep(Circle(r) - Circle(r_in), spline_points(points))` for a bent pipe")),
    **dict.fromkeys(("hull", "convexhull", "chull"), ("hull", "`hull(*shapes)` makes one convex solid")),
    **dict.fromkeys(("polygon", "polyline2d", "sketch"),
                    ("Polygon", "a 2D profile is `Polygon(points, holes=())`, `Circle` or `Rectangle`")),
    **dict.fromkeys(("circle2d", "circle"), ("Circle", "a 2D disk profile is `Circle(radius, center=(0, 0))`")),
    **dict.fromkeys(("square", "rect", "rectangle2d"),
                    ("Rectangle", "a 2D profile is `Rectangle(size, center=(0, 0), radius=0)`; a 3D box is `Cube`")),
    **dict.fromkeys(("offset", "offset2d", "inset", "minkowski"),
                    ("offset_profile", "`offset_profile(profile, delta)` grows (> 0) or shrinks (< 0) a profile")),
    **dict.fromkeys(("roundededges", "roundedges", "roundcorners", "chamfer", "bevel", "roundover"),
                    ("round_edges", "`round_edges(shape, radius)` rounds a solid's convex edges")),
    **dict.fromkeys(("filletedges", "fillets", "filletall"),
                    ("fillet", "`fillet(shape, radius)` fills inside corners and the seams between parts")),
    **dict.fromkeys(("smoothunion", "smin", "blendunion", "meld"),
                    ("blend", "`blend(a, b, radius=r)` unions solids with a smooth fillet where they meet")),
    **dict.fromkeys(("subdivide", "subdivision", "catmullclark", "smoothmesh"),
                    ("smooth", "`smooth(shape, rounding=0.25)` turns a few boxes into a smooth surface")),
    **dict.fromkeys(("text", "text3d", "textgeometry", "lettering", "label"),
                    ("text_profile", "`extrude(text_profile('Moby Dick', size=cap_height), depth)` makes letters")),
    **dict.fromkeys(("texture", "settexture", "applytexture", "addtexture", "uvmap", "materialtexture"),
                    ("set_texture", "`set_texture(shape, 'wood', tile=0.2)` repeats a picture over the shape "
                     "(projection='box', 'planar' or 'cylindrical')")),
    **dict.fromkeys(("sticker", "projectimage", "applydecal", "adddecal", "image", "texturedecal"),
                    ("decal", "`decal(shape, picture, side='-y')` puts one copy of a picture on one side, or "
                     "`side='around'` for a label")),
    **dict.fromkeys(("loadimage", "imread", "readimage", "openimage", "imageopen"),
                    ("picture", "files cannot be read; `picture('name')` gives a built-in pattern or an image "
                     "the host passed by that name, and any (h, w, 3) numpy array is a picture too")),
    **dict.fromkeys(("spline", "bspline", "bezier", "catmullrom", "interpolate", "splinecurve"),
                    ("spline_points", "`spline_points(points, samples=None)` gives a smooth curve through the points")),
}  # fmt: skip


def profile_hint(name: str, dsl: dict, code: str | None) -> str | None:
    """For another tool's name of a profile operation (``linear_extrude``,
    ``lathe``, ``Pipe``): ours, how to call it and its signature."""
    entry = _PROFILE_NAMES.get(name.lower().replace("_", ""))
    called = re.search(rf"\b{re.escape(name)}\s*\(", code or "") is not None
    if entry is None or entry[0] not in dsl or not (name[:1].isupper() or called or "_" in name):
        return None
    ours, how = entry
    sig = signature_of(dsl[ours], ours)
    return f"aDSL has no `{name}`; use `{ours}`: {how}." + (f" Its signature is {sig}." if sig else "")


def shape_hint(name: str, dsl: dict, code: str | None) -> str | None:
    """For a shape aDSL does not have (``Torus``, ``Box``): its primitives and
    how to build or approximate that shape from them. A lower-case name
    (``box``) counts only where the line calls it: elsewhere it is more
    likely a variable of the program's own."""
    profile = profile_hint(name, dsl, code)
    if profile:
        return profile
    entry = _SHAPE_STAND_INS.get(name.lower().replace("_", ""))
    called = re.search(rf"\b{re.escape(name)}\s*\(", code or "") is not None
    if entry is None or not dsl or not (name[:1].isupper() or called):
        return None
    stand_in, how = entry
    primitives = [
        n for n, v in dsl.items() if isinstance(v, type) and v.__module__ == "adsl.primitives" and n[:1].isupper()
    ]  # the classes, not their lower-case aliases
    hint = (
        f"aDSL has no `{name}`; its primitives are {', '.join(primitives)} (also in lower case). For this shape, {how}."
    )
    sig = signature_of(dsl[stand_in], stand_in) if stand_in in dsl else None
    return hint + (f" {stand_in}'s signature is {sig}." if sig else "")


def name_hint(name: str, namespace: dict, code: str | None = None) -> str | None:
    dsl = dsl_namespace()
    if name == "np":
        return "add `import numpy as np` at the top of the program"
    if name in (
        "math",
        "random",
        "itertools",
        "functools",
        "copy",
        "dataclasses",
        "typing",
        "collections",
        "enum",
    ):
        return f"add `import {name}` at the top of the program"
    if name == "numpy":
        return "add `import numpy` (or `import numpy as np` and use `np`)"
    user = [k for k in namespace if not k.startswith("__")]
    own = [k for k in user if k not in dsl and not hasattr(builtins, k)]
    shape = None if closest(name, own) else shape_hint(name, dsl, code)  # a misspelt own name comes first
    if shape:
        return shape
    close = closest(name, list(dsl) + user + dir(builtins))
    if not close:
        if dsl and name[:1].isalpha():
            return (
                f"`{name}` is not defined and is not an aDSL name; define it before this line "
                "or use one of the DSL functions (see the DSL reference)"
            )
        return None
    best = close[0]
    hint = f"Did you mean `{best}`?"
    if best in dsl:
        sig = signature_of(dsl[best], best)
        if sig:
            hint += f" Its signature is {sig}."
        close = [c for c in close if dsl.get(c) is not dsl[best]]
        close.insert(0, best)
    if len(close) > 1:
        hint += " Other close names: " + ", ".join(f"`{c}`" for c in close[1:])
    return hint


_ASSET_SYNONYMS = {
    "hinge": "revolute", "add_hinge": "revolute", "add_revolute": "revolute", "rotary": "revolute",
    "slide": "prismatic", "slider": "prismatic", "add_prismatic": "prismatic", "add_slider": "prismatic",
    "add_joint": "attach_joint", "joint": "attach_joint", "add_fixed": "fixed",
    "add": "attach_part", "add_part": "attach_part", "add_child": "attach_part", "attach": "attach_part",
    "remove": "detach_part", "remove_part": "detach_part",
}  # fmt: skip


def attribute_hint(exc: AttributeError) -> str | None:
    obj, name = getattr(exc, "obj", None), getattr(exc, "name", None)
    if name is None or obj is None:
        return None
    try:
        names = [n for n in dir(obj) if not n.startswith("_")]
    except Exception:
        return None
    close = closest(name, names)
    if close:
        return f"Did you mean `.{close[0]}`?" + (
            " Other close names: " + ", ".join(f"`.{c}`" for c in close[1:]) if len(close) > 1 else ""
        )
    dsl = dsl_namespace()
    asset = dsl.get("Asset")
    if isinstance(asset, type) and isinstance(obj, asset) and name.lower() in _ASSET_SYNONYMS:
        # words from other CAD/robotics APIs for what an Asset method does
        method = _ASSET_SYNONYMS[name.lower()]
        sig = signature_of(getattr(asset, method), f"Asset.{method}")
        return f"Did you mean `.{method}(...)`?" + (f" Its signature is {sig}." if sig else "")
    if isinstance(asset, type) and isinstance(obj, asset):
        # shape.translate(...) -> translate_shape(shape, ...): the DSL's verbs are functions
        verbs = [n for n in dsl if callable(dsl[n]) and (n.startswith(f"{name}_") or n.endswith(f"_{name}"))]
        if verbs:
            sig = signature_of(dsl[verbs[0]], verbs[0])
            return f"aDSL operations are functions, not methods: use `{verbs[0]}(...)`" + (
                f"; its signature is {sig}" if sig else ""
            )
    return None
