"""Turn a failed run into a :class:`ProgramError` an agent can act on.

Every error names the line of the *program* (never our library), shows
the traceback trimmed to the program's own frames and adds a hint: the
closest DSL name for a typo, the real signature for a bad call, the fix
for a missing ``scene``. Functions return plain dicts (the child sends
them as JSON); the supervisor builds the pydantic model.
"""

from __future__ import annotations

import builtins
import difflib
import re
import traceback

PROGRAM_FILE = "program.py"
_GIB = 1 << 30

_SIGNATURE_MESSAGES = (
    re.compile(r"^(?P<func>[\w.<>]+)\(\) got an unexpected keyword argument '(?P<kw>\w+)'"),
    re.compile(r"^(?P<func>[\w.<>]+)\(\) missing \d+ required"),
    re.compile(r"^(?P<func>[\w.<>]+)\(\) takes .* positional argument"),
    re.compile(r"^(?P<func>[\w.<>]+)\(\) got multiple values for argument"),
    re.compile(r"^(?P<func>[\w.<>]+)\(\) got some positional-only arguments"),
)


def _size(n: int) -> str:
    return f"{n / _GIB:.3g} GiB" if n >= _GIB else f"{n / (1 << 20):.0f} MiB"


# -- tracebacks -----------------------------------------------------------


def _frames(exc: BaseException) -> list[traceback.FrameSummary]:
    return list(traceback.extract_tb(exc.__traceback__))


def _user_frames(frames: list[traceback.FrameSummary]) -> list[traceback.FrameSummary]:
    return [f for f in frames if f.filename == PROGRAM_FILE]


def _library_of(frame: traceback.FrameSummary) -> str:
    path = frame.filename.replace("\\", "/")
    for marker in ("/site-packages/", "/dist-packages/"):
        if marker in path:
            return path.split(marker, 1)[1].split("/", 1)[0]
    if "/adsl/" in path:
        return "adsl"
    return "the Python library"


def format_traceback(exc: BaseException, frames: list[traceback.FrameSummary] | None = None) -> str:
    frames = _frames(exc) if frames is None else frames
    user = _user_frames(frames)
    lines = ["Traceback (most recent call last):\n"]
    lines += traceback.StackSummary.from_list(user).format()
    if frames and frames[-1].filename != PROGRAM_FILE:
        hidden = len(frames) - (frames.index(user[-1]) + 1 if user else 0)
        lines.append(f"  [{hidden} frame(s) inside {_library_of(frames[-1])} omitted]\n")
    lines += traceback.format_exception_only(type(exc), exc)
    return "".join(lines)


def _where(frames: list[traceback.FrameSummary]) -> tuple[int | None, str | None]:
    user = _user_frames(frames)
    if not user:
        return None, None
    return user[-1].lineno, (user[-1].line or "").strip() or None


def _error(kind: str, message: str, *, line=None, code=None, hint=None, tb="") -> dict:
    return {"type": kind, "message": message, "line": line, "code": code, "hint": hint, "traceback": tb}


# -- names and signatures ---------------------------------------------------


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


def _resolve(dotted: str, namespace: dict):
    """``Book.__init__`` / ``cube`` / ``Asset.attach_part`` -> the object."""
    parts = dotted.split(".")
    for scope in (namespace, dsl_namespace(), builtins.__dict__):
        obj = scope.get(parts[0])
        if obj is None:
            continue
        try:
            for attr in parts[1:]:
                obj = getattr(obj, attr)
        except AttributeError:
            continue
        if isinstance(obj, type):
            obj = obj.__init__
        return obj
    return None


def _closest(name: str, candidates, n: int = 3) -> list[str]:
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
    **dict.fromkeys(("spline", "bspline", "bezier", "catmullrom", "interpolate", "splinecurve"),
                    ("spline_points", "`spline_points(points, samples=None)` gives a smooth curve through the points")),
}  # fmt: skip


def _profile_hint(name: str, dsl: dict, code: str | None) -> str | None:
    """For another tool's name of a profile operation (``linear_extrude``,
    ``lathe``, ``Pipe``): ours, how to call it and its signature."""
    entry = _PROFILE_NAMES.get(name.lower().replace("_", ""))
    called = re.search(rf"\b{re.escape(name)}\s*\(", code or "") is not None
    if entry is None or entry[0] not in dsl or not (name[:1].isupper() or called or "_" in name):
        return None
    ours, how = entry
    sig = signature_of(dsl[ours], ours)
    return f"aDSL has no `{name}`; use `{ours}`: {how}." + (f" Its signature is {sig}." if sig else "")


def _shape_hint(name: str, dsl: dict, code: str | None) -> str | None:
    """For a shape aDSL does not have (``Torus``, ``Box``): its primitives and
    how to build or approximate that shape from them. A lower-case name
    (``box``) counts only where the line calls it: elsewhere it is more
    likely a variable of the program's own."""
    profile = _profile_hint(name, dsl, code)
    if profile:
        return profile
    entry = _SHAPE_STAND_INS.get(name.lower().replace("_", ""))
    called = re.search(rf"\b{re.escape(name)}\s*\(", code or "") is not None
    if entry is None or not dsl or not (name[:1].isupper() or called):
        return None
    stand_in, how = entry
    primitives = [n for n, v in dsl.items() if isinstance(v, type) and v.__module__ == "adsl.primitives"
                  and n[:1].isupper()]  # the classes, not their lower-case aliases
    hint = (f"aDSL has no `{name}`; its primitives are {', '.join(primitives)} (also in lower case). "
            f"For this shape, {how}.")
    sig = signature_of(dsl[stand_in], stand_in) if stand_in in dsl else None
    return hint + (f" {stand_in}'s signature is {sig}." if sig else "")


def _name_hint(name: str, namespace: dict, code: str | None = None) -> str | None:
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
    shape = None if _closest(name, own) else _shape_hint(name, dsl, code)  # a misspelt own name comes first
    if shape:
        return shape
    close = _closest(name, list(dsl) + user + dir(builtins))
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


def _attribute_hint(exc: AttributeError) -> str | None:
    obj, name = getattr(exc, "obj", None), getattr(exc, "name", None)
    if name is None or obj is None:
        return None
    try:
        names = [n for n in dir(obj) if not n.startswith("_")]
    except Exception:
        return None
    close = _closest(name, names)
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


def _signature_hint(message: str, namespace: dict) -> str | None:
    for pattern in _SIGNATURE_MESSAGES:
        match = pattern.match(message)
        if match is None:
            continue
        called = match.group("func")
        func = _resolve(called, namespace)
        sig = signature_of(func, called.removesuffix(".__init__")) if func is not None else None
        if sig is None:
            return None
        hint = f"The signature is {sig}."
        keyword = match.groupdict().get("kw")
        if keyword:
            import inspect

            names = list(inspect.signature(func).parameters)
            close = _closest(keyword, names)
            if close:
                hint = f"Did you mean `{close[0]}=`? " + hint
        return hint
    return None


def _dsl_call_hint(frames: list[traceback.FrameSummary]) -> str | None:
    """For an error raised inside adsl: name the DSL function the program
    called and show its signature."""
    user = _user_frames(frames)
    if not user or frames[-1].filename == PROGRAM_FILE:
        return None
    entry = frames[frames.index(user[-1]) + 1]
    if _library_of(entry) != "adsl":
        return None
    dsl = dsl_namespace()
    name = entry.name
    asset = dsl.get("Asset")
    method = getattr(asset, name, None) if name not in dsl and not name.startswith("_") else None
    if method is not None:  # an Asset method such as attach_part
        dsl = {**dsl, name: method}
    elif name not in dsl:  # e.g. a class's __init__: take the DSL call on the program's line
        on_line = [n for n in dsl if re.search(rf"\b{re.escape(n)}\s*\(", user[-1].line or "")]
        name = on_line[0] if on_line else name
    func = dsl.get(name)
    sig = signature_of(func, name) if func is not None else None
    called = f"`{name}`" if func is not None else "an aDSL function"
    hint = (
        f"the arguments passed to {called} at line {user[-1].lineno} were rejected; "
        "change the argument the message names to a value in the range it gives"
    )
    if sig:
        hint += f". Signature: {sig}"
    return hint


# -- the entry points -----------------------------------------------------


def describe(exc: BaseException, source: str, namespace: dict, limits: dict) -> dict:
    """A :class:`ProgramError` dict for an exception the program raised."""
    from adsl_mcp.sandbox.guard import SandboxViolation, allowed_list

    if isinstance(exc, SyntaxError):
        line = exc.lineno
        code = (exc.text or "").strip() or None
        message = exc.msg or str(exc)
        where = f" (column {exc.offset})" if exc.offset else ""
        return _error(
            type(exc).__name__,
            message,
            line=line,
            code=code,
            hint=f"the program is not valid Python near line {line}{where}; "
            "check brackets, quotes, colons and indentation",
            tb="".join(traceback.format_exception_only(type(exc), exc)),
        )

    frames = _frames(exc)
    line, code = _where(frames)
    tb = format_traceback(exc, frames)
    kind = type(exc).__name__
    message = str(exc)
    hint = None

    if isinstance(exc, MemoryError):
        detail = f" ({message})" if message else ""
        return _error(
            "MemoryLimit",
            f"the program needed more memory than the {_size(limits['memory'])} limit{detail}",
            line=line,
            code=code,
            tb=tb,
            hint="build fewer or smaller arrays/parts; a mesh needs far fewer than millions of elements",
        )
    if isinstance(exc, RecursionError):
        func = _user_frames(frames)[-1].name if _user_frames(frames) else None
        return _error(
            "RecursionError",
            f"maximum recursion depth exceeded{f' in `{func}`' if func else ''}",
            line=line,
            code=code,
            tb=tb,
            hint="a function keeps calling itself; give it a stopping case or use a loop",
        )
    if isinstance(exc, SystemExit):
        return _error(
            "SystemExit",
            f"the program called exit({exc.code!r}) before it finished",
            line=line,
            code=code,
            tb=tb,
            hint="remove the exit call: the sandbox reads the module-level `scene` when the program ends",
        )
    if isinstance(exc, SandboxViolation):
        return _error(
            "SandboxViolation",
            message,
            line=line,
            code=code,
            tb=tb,
            hint="aDSL programs only build geometry: use the DSL, numpy and " + allowed_list(),
        )
    if isinstance(exc, ImportError) and "not allowed in aDSL programs" in message:
        hint = "remove this import; everything needed comes from `from adsl import *` and numpy"
    elif isinstance(exc, NameError):
        name = getattr(exc, "name", None) or _quoted(message)
        hint = _name_hint(name, namespace, code) if name else None
    elif isinstance(exc, AttributeError):
        hint = _attribute_hint(exc)
    elif isinstance(exc, LookupError) and " has no child " in message:  # asset['name'] of a missing part
        hint = ("asset['leg_1'] (or asset.leg_1) reaches a direct child by the name given to attach_part; "
                "use one of the names the message lists, or index step by step for deeper parts "
                "(asset['table']['leg_1'])")
    if hint is None and isinstance(exc, TypeError):
        hint = _signature_hint(message, namespace)
    if hint is None and isinstance(exc, (ValueError, TypeError, LookupError)):
        hint = _dsl_call_hint(frames)
    return _error(kind, message, line=line, code=code, hint=hint, tb=tb)


def _quoted(message: str) -> str | None:
    match = re.search(r"'([^']+)'", message)
    return match.group(1) if match else None


def limit_error(kind: str, exc: BaseException, source: str, limits: dict) -> dict:
    """The program was interrupted by its time (or CPU) budget."""
    frames = _frames(exc)
    line, code = _where(frames)
    return timeout_error(
        limits["timeout"], line, code, cpu=kind == "CpuLimit", tb=format_traceback(exc, frames)
    )


def timeout_error(seconds: float, line=None, code=None, *, cpu=False, tb="") -> dict:
    budget = "CPU-time" if cpu else "time"
    where = f"; it was at line {line} when stopped" if line else ""
    return _error(
        "Timeout",
        f"the program ran longer than its {seconds:g} s {budget} limit and was stopped{where}",
        line=line,
        code=code,
        tb=tb,
        hint="look for a loop that never ends, or do less work (fewer parts, fewer segments, smaller arrays)",
    )


def missing_scene(namespace: dict) -> dict:
    assets, built = [], []
    try:
        from adsl import Asset

        assets = [
            k
            for k, v in namespace.items()
            if isinstance(v, type) and issubclass(v, Asset) and v.__module__ == "__main__"
        ]  # only the program's own classes, not the DSL's shapes
        # an Asset the program built under another name is the likeliest root
        built = [k for k, v in namespace.items() if isinstance(v, Asset) and not k.startswith("_")]
    except Exception:
        pass
    if built:
        example = f"scene = {built[-1]}"
    else:
        example = f"scene = {assets[-1]}()" if assets else "scene = MyAsset()"
    return _error(
        "MissingScene",
        "the program finished without setting a module-level variable `scene`",
        hint=f"end the program with a top-level assignment such as `{example}` "
        "(not inside a function or an `if __name__ == ...` block)",
    )


def not_an_asset(value) -> dict:
    kind = type(value).__name__
    hint = "assign an Asset: an instance of your Asset subclass or a DSL shape such as `cube(...)`"
    if isinstance(value, type):
        hint = f"`scene` is the class `{value.__name__}` itself; instantiate it: `scene = {value.__name__}()`"
    elif isinstance(value, (list, tuple)):
        hint = "`scene` is a list; attach the parts to one Asset (attach_part) and assign that Asset"
    elif value is None:
        hint = "`scene` is None; did a function forget to `return` its asset?"
    return _error("NotAnAsset", f"`scene` must be an aDSL Asset, but it is a {kind}", hint=hint)


def too_big(kind: str, count: int, limit: int, what: str) -> dict:
    return _error(
        kind,
        f"the scene has {count} {what}, more than the limit of {limit}",
        hint=f"reduce the number of {what}: merge repeated parts into fewer, larger ones or lower segment counts",
    )


# -- supervisor-side (no exception object, only what the parent saw) -------

_FAULT_LINE = re.compile(r'File "' + re.escape(PROGRAM_FILE) + r'", line (\d+)')


def line_from_dump(dump: str, source: str) -> tuple[int | None, str | None]:
    """Innermost program line in a faulthandler dump (first listed frame)."""
    match = _FAULT_LINE.search(dump)
    if not match:
        return None, None
    line = int(match.group(1))
    lines = source.splitlines()
    return line, (lines[line - 1].strip() if 0 < line <= len(lines) else None)


def crash_error(signal_name: str, line=None, code=None) -> dict:
    where = f" at line {line}" if line else ""
    memory = " (an abort often means a native library ran out of memory)" if signal_name == "SIGABRT" else ""
    return _error(
        "Crash",
        f"the program crashed the interpreter with {signal_name}{where}{memory}",
        line=line,
        code=code,
        hint="avoid raw-memory numpy tricks and extreme recursion; if this came from a DSL call with valid "
        "arguments, simplify that part and report it",
    )


def killed_error(memory: int, line=None, code=None) -> dict:
    return _error(
        "MemoryLimit",
        f"the program was killed by the kernel, most likely for using more than its {_size(memory)} memory limit",
        line=line,
        code=code,
        hint="build fewer or smaller arrays/parts",
    )


def output_error(limit: int) -> dict:
    return _error(
        "OutputLimit",
        f"the program printed more than {limit} bytes and was stopped",
        hint="print summaries (counts, bounds) instead of whole arrays or long loops of prints",
    )


def exited_error(code: int) -> dict:
    return _error(
        "Crash",
        f"the program's process ended (exit status {code}) before producing a result",
        hint="do not end the process yourself; let the program finish and assign `scene`",
    )
