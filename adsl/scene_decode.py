"""Decode a scene file as hostile input: every field is checked before use.

A scene file may have been written by an untrusted program (the sandbox
child builds it, and the public ``Scene``/``Part`` types can be filled with
anything). Native code downstream (coal's BVH builder, manifold3d, the GL
renderer) trusts face indices and array shapes, and replies and the store
repeat names and labels, so nothing leaves this module unchecked:

* the JSON header is measured and its nesting depth counted before parsing,
  so no recursion limit can be reached;
* the part, triangle and joint counts are compared with the limits from the
  zip directory, before any array is read;
* arrays must have whole rows, finite vertices and face indices in range;
* names, paths and labels have bounded length and depth.

Every refusal is a :class:`SceneRejected` (a ``ValueError``) whose message
names the field, the offending value (shortened) and what is allowed.
"""

from __future__ import annotations

import io
import json
import math
import re
import zipfile

import numpy as np

__all__ = [
    "MAX_LABEL",
    "MAX_PATH",
    "MAX_PATH_DEPTH",
    "SceneRejected",
    "decode_scene",
    "loads_bounded",
]

SPARE_VERTICES = 64  # vertices a part may hold beyond three per triangle
MAX_LABEL = 256  # characters in a label, a link or joint name, a kind, a unit
MAX_PATH = 1024  # characters in a node path ...
MAX_PATH_DEPTH = 48  # ... and "/"-separated levels
MAX_JSON_DEPTH = 8  # a scene header nests 5 levels deep (joints -> origin rows)
MAX_JOINTS = 10_000
HEADER_BYTES_PER_PART = 4096  # generous: path, link, label and numbers take ~1.5 KB at the bounds

_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"', re.DOTALL)


class SceneRejected(ValueError):
    """The scene file breaks a structural bound; the message says which and why."""


def _short(value: object, keep: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= keep else f"{text[:keep]}... ({len(text)} characters)"


def json_depth(raw: bytes) -> int:
    """Deepest ``[``/``{`` nesting of a JSON text, counted without parsing it."""
    stripped = _STRING.sub(b'""', raw)
    codes = np.frombuffer(stripped, dtype=np.uint8)
    steps = (np.isin(codes, (ord("["), ord("{")))).astype(np.int32) - np.isin(codes, (ord("]"), ord("}")))
    return int(np.cumsum(steps).max(initial=0))


def loads_bounded(raw: bytes | str, *, max_depth: int, what: str = "JSON") -> object:
    """``json.loads`` that refuses nesting deeper than ``max_depth`` before parsing."""
    if isinstance(raw, str):
        raw = raw.encode("utf-8", errors="surrogatepass")
    depth = json_depth(raw)
    if depth > max_depth:
        raise SceneRejected(f"{what} nests {depth} levels deep; at most {max_depth} are allowed")
    try:
        return json.loads(raw)
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise SceneRejected(f"{what} is not valid JSON: {exc}") from None


# -- field checks --------------------------------------------------------------


_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029]")  # C0, DEL, C1 and the Unicode line breaks


def text(value: object, what: str, *, limit: int = MAX_LABEL, empty: bool = True, inert: bool = True) -> str:
    """A string of at most ``limit`` characters; ``inert`` turns control characters into spaces
    (a label printed in a terminal or written into a text format must not act there)."""
    if not isinstance(value, str):
        raise SceneRejected(f"{what} must be a string, got {type(value).__name__} {_short(value)}")
    if len(value) > limit:
        raise SceneRejected(f"{what} {_short(value)} is longer than the {limit} characters allowed; use a shorter name")
    if not empty and not value:
        raise SceneRejected(f"{what} is empty")
    return _CONTROL.sub(" ", value) if inert else value


def path(value: object, what: str) -> str:
    """A node path: bounded length and depth."""
    depth = value.count("/") + 1 if isinstance(value, str) else 0
    if depth > MAX_PATH_DEPTH:
        raise SceneRejected(
            f"{what} {_short(value)} is {depth} levels deep; at most {MAX_PATH_DEPTH} are allowed "
            "(nest fewer sub-assets)"
        )
    return text(value, what, limit=MAX_PATH, inert=False)  # a key: changing it could merge two parts


def number(value: object, what: str, *, low: float = -math.inf, high: float = math.inf) -> float:
    """A finite number within ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneRejected(f"{what} must be a number, got {type(value).__name__} {_short(value)}")
    x = float(value)
    if not (math.isfinite(x) and low <= x <= high):
        raise SceneRejected(f"{what} = {x!r} is not a finite number in [{low:g}, {high:g}]")
    return x


def optional_number(value: object, what: str, **bounds: float) -> float | None:
    return None if value is None else number(value, what, **bounds)


def numbers(value: object, what: str, shape: tuple[int, ...], *, finite: bool = True) -> np.ndarray:
    """A nested list of numbers (finite ones unless ``finite=False``) of exactly ``shape``."""
    if not isinstance(value, list):
        raise SceneRejected(f"{what} must be a list of numbers of shape {shape}, got {_short(value)}")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise SceneRejected(f"{what} must be numbers of shape {shape}, got {_short(value)}") from None
    if arr.shape != shape:
        raise SceneRejected(f"{what} has shape {arr.shape}; shape {shape} is required")
    if finite and not np.isfinite(arr).all():
        raise SceneRejected(f"{what} holds NaN or infinite values: {_short(value)}")
    return arr


def entries(value: object, what: str, limit: int, kind: type = list) -> list | dict:
    if not isinstance(value, kind):
        raise SceneRejected(f"{what} must be a {kind.__name__}, got {type(value).__name__}")
    if len(value) > limit:
        raise SceneRejected(f"{what} has {len(value)} entries; at most {limit} are allowed")
    return value


def mesh_arrays(z: zipfile.ZipFile, i: int, where: str) -> tuple[np.ndarray, np.ndarray]:
    """Part ``i``'s vertices and faces, with whole rows, finite values and in-range indices."""
    vraw, fraw = z.read(f"{i}.v"), z.read(f"{i}.f")
    if len(vraw) % 24:
        raise SceneRejected(f"{where}: vertex data is {len(vraw)} bytes, not a whole number of (x, y, z) rows")
    vertices = np.frombuffer(vraw, dtype="<f8").reshape(-1, 3)
    width = 4 if len(vertices) < 2**31 else 8
    if len(fraw) % (3 * width):
        raise SceneRejected(f"{where}: face data is {len(fraw)} bytes, not a whole number of triangles")
    faces = np.frombuffer(fraw, dtype=f"<i{width}").reshape(-1, 3)
    if len(vertices) > 3 * len(faces) + SPARE_VERTICES:  # no face uses them: bytes for the server to hold
        raise SceneRejected(
            f"{where} has {len(vertices)} vertices for {len(faces)} triangles; a mesh needs at most three per triangle"
        )
    if not np.isfinite(vertices).all():
        raise SceneRejected(f"{where} has NaN or infinite vertex coordinates; give every size a finite value")
    if len(faces):
        lo, hi = int(faces.min()), int(faces.max())
        if lo < 0 or hi >= len(vertices):
            raise SceneRejected(
                f"{where} has face indices from {lo} to {hi}, but only vertices 0 to {len(vertices) - 1} "
                "exist (indices must be >= 0 and < the vertex count)"
            )
    return vertices.astype(np.float64), faces.astype(np.int64)


# -- the file ------------------------------------------------------------------


def decode_scene(data: bytes, types, *, max_parts: int | None = None, max_triangles: int | None = None):
    """The :class:`~adsl.scene.Scene` in ``data``; raises :class:`SceneRejected`
    (or ``ValueError`` for a file that is not a scene at all). ``types`` is
    ``(format version, Scene, Part, Link, JointSpec)``, given by
    :meth:`adsl.scene.Scene.from_bytes` (so this module never imports that one).
    Every array of the result is read-only."""
    SCENE_FORMAT_VERSION, Scene, Part, Link, JointSpec, Texture = types

    try:
        z = zipfile.ZipFile(io.BytesIO(data))
        infos = {info.filename: info for info in z.infolist()}
        head = infos["scene.json"]
    except (zipfile.BadZipFile, KeyError) as exc:
        raise ValueError(f"not an adsl scene file: {exc}") from None
    parts_in_file = sum(1 for name in infos if name.endswith(".v"))
    if max_parts is not None and parts_in_file > max_parts:
        raise SceneRejected(f"the scene has {parts_in_file} parts, more than the limit of {max_parts}")
    header_limit = HEADER_BYTES_PER_PART * max(parts_in_file, 1) + (1 << 20)
    if head.file_size > header_limit:
        raise SceneRejected(
            f"the scene header is {head.file_size} bytes, more than {header_limit} for {parts_in_file} parts: "
            "names or labels are far too long"
        )
    if max_triangles is not None:
        triangles = sum(info.file_size // 12 for name, info in infos.items() if name.endswith(".f"))
        if triangles > max_triangles:
            raise SceneRejected(f"the scene has {triangles} triangles, more than the limit of {max_triangles}")
    try:
        header = loads_bounded(z.read("scene.json"), max_depth=MAX_JSON_DEPTH, what="the scene header")
    except SceneRejected as exc:
        raise ValueError(f"not an adsl scene file: {exc}") from None
    if not isinstance(header, dict) or header.get("format") != "adsl-scene":
        raise ValueError("not an adsl scene file: missing format marker")
    if header.get("version") != SCENE_FORMAT_VERSION:
        raise ValueError(
            f"scene format version {_short(header.get('version'))} is not supported "
            f"(this build reads version {SCENE_FORMAT_VERSION})"
        )
    part_rows = entries(header.get("parts"), "parts", parts_in_file)
    if len(part_rows) != parts_in_file:
        raise SceneRejected(f"the header lists {len(part_rows)} parts but the file holds {parts_in_file} meshes")
    link_rows = entries(header.get("links"), "links", parts_in_file + MAX_JOINTS + 1)
    links = []
    for k, row in enumerate(link_rows):
        if not (isinstance(row, list) and len(row) == 3):
            raise SceneRejected(f"links[{k}] must be [name, path, parent_joint], got {_short(row)}")
        name, where, parent = row
        links.append(Link(
            text(name, f"links[{k}].name", empty=False), path(where, f"links[{k}].path"),
            None if parent is None else text(parent, f"links[{k}].parent_joint", limit=MAX_PATH, inert=False),
        ))  # fmt: skip
    link_names = {link.name for link in links}
    joints = []
    for k, j in enumerate(entries(header.get("joints"), "joints", MAX_JOINTS)):
        joints.append(_joint(JointSpec, j, k, link_names))
    pictures = _pictures(z, infos, header.get("pictures", []))
    parts = []
    for i, p in enumerate(part_rows):
        if not isinstance(p, dict):
            raise SceneRejected(f"parts[{i}] must be an object, got {_short(p)}")
        where = f"part {_short(p.get('path'))}"
        name = path(p.get("path"), f"parts[{i}].path")
        link = text(p.get("link"), f"{where}: link", limit=MAX_PATH)
        if link not in link_names:
            raise SceneRejected(f"{where} is on link {_short(link)}, which the scene does not define")
        vertices, faces = mesh_arrays(z, i, where)
        parts.append(Part(
            path=name, link=link, vertices=vertices, faces=faces,
            color=tuple(numbers(p.get("color"), f"{where}: color", (3,)).clip(0.0, 1.0)),
            alpha=number(p.get("alpha", 1.0), f"{where}: alpha", low=0.0, high=1.0),
            bounds=numbers(p.get("bounds"), f"{where}: bounds", (2, 3)),
            kind=text(p.get("kind", "mesh"), f"{where}: kind"), label=text(p.get("label", ""), f"{where}: label"),
            deviation=number(p.get("deviation", 0.0), f"{where}: deviation", low=0.0),
            density=optional_number(p.get("density"), f"{where}: density", low=0.0),
            primitive=None if p.get("primitive") is None else numbers(p["primitive"], f"{where}: primitive", (4, 4)),
            material=_material(p.get("material"), where),
            textures=_textures(Texture, p.get("textures", []), pictures, where),
        ))  # fmt: skip
        if max_triangles is not None and sum(len(q.faces) for q in parts) > max_triangles:
            raise SceneRejected(f"the scene has more than the limit of {max_triangles} triangles")
    labels = entries(header.get("labels", {}), "labels", 2 * parts_in_file * MAX_PATH_DEPTH + 1, dict)
    labels = {path(key, "a labels key"): text(value, f"labels[{_short(key)}]") for key, value in labels.items()}
    emptied = entries(header.get("emptied", []), "emptied", parts_in_file + MAX_JOINTS + 1000)
    for item in (
        *parts,
        *joints,
        *(t for p in parts for t in p.textures),
    ):  # the decoded scene is a value: nobody edits its arrays in place
        for value in vars(item).values():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
    return Scene(
        label=text(header.get("label"), "the scene label"), parts=tuple(parts), links=tuple(links),
        joints=tuple(joints), labels=labels, units=text(header.get("units", "m"), "units"),
        emptied=tuple(path(e, f"emptied[{k}]") for k, e in enumerate(emptied)),
    )  # fmt: skip


def _pictures(z: zipfile.ZipFile, infos: dict, rows: object) -> list[np.ndarray]:
    """The scene's shared pictures: each (h, w, 4) uint8 within the size bounds,
    all of them within the byte budget, checked before any is read."""
    from adsl.pictures import MAX_PICTURE_BYTES, MAX_PICTURES, MAX_SIDE

    rows = entries(rows, "pictures", MAX_PICTURES)
    sizes = []
    for k, row in enumerate(rows):
        if not (
            isinstance(row, list) and len(row) == 2 and all(isinstance(n, int) and not isinstance(n, bool) for n in row)
        ):
            raise SceneRejected(f"pictures[{k}] must be [height, width] in pixels, got {_short(row)}")
        h, w = row
        if not (1 <= h <= MAX_SIDE and 1 <= w <= MAX_SIDE):
            raise SceneRejected(f"pictures[{k}] is {w} x {h} pixels; each side must be 1 to {MAX_SIDE}")
        info = infos.get(f"picture{k}.rgba")
        if info is None or info.file_size != h * w * 4:
            raise SceneRejected(
                f"pictures[{k}] should hold {h * w * 4} bytes of RGBA pixels, but holds "
                f"{None if info is None else info.file_size}"
            )
        sizes.append((h, w))
    total = sum(4 * h * w for h, w in sizes)
    if total > MAX_PICTURE_BYTES:
        raise SceneRejected(
            f"the scene's pictures take {total} bytes as RGBA, more than the {MAX_PICTURE_BYTES} "
            "allowed; use fewer or smaller pictures"
        )
    out = []
    for k, (h, w) in enumerate(sizes):
        a = np.frombuffer(z.read(f"picture{k}.rgba"), dtype=np.uint8).reshape(h, w, 4).copy()
        a.setflags(write=False)
        out.append(a)
    return out


MAX_TEXTURES = 16  # per part: a base texture and a few decals


def _textures(Texture, rows: object, pictures: list[np.ndarray], where: str) -> tuple:
    from adsl.choices import PROJECTIONS

    out = []
    for k, t in enumerate(entries(rows, f"{where}: textures", MAX_TEXTURES)):
        what = f"{where}: textures[{k}]"
        if not isinstance(t, dict):
            raise SceneRejected(f"{what} must be an object, got {_short(t)}")
        index = t.get("picture")
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(pictures):
            raise SceneRejected(f"{what}: picture {_short(index)} is not one of the scene's {len(pictures)} pictures")
        projection = t.get("projection")
        if projection not in PROJECTIONS:
            raise SceneRejected(f"{what}: projection {_short(projection)} is not one of {', '.join(PROJECTIONS)}")
        frame = numbers(t.get("frame"), f"{what}: frame", (4, 4))
        if not np.allclose(frame[3], (0.0, 0.0, 0.0, 1.0)):
            raise SceneRejected(f"{what}: frame must be affine (last row 0 0 0 1), got {frame[3].tolist()}")
        scale = float(np.abs(frame[:3, :3]).max())
        if not (scale > 0 and abs(np.linalg.det(frame[:3, :3])) > (1e-9 * scale) ** 3):
            raise SceneRejected(f"{what}: frame is singular (a zero-sized picture); every axis needs a length")
        decal = t.get("decal", False)
        if not isinstance(decal, bool):
            raise SceneRejected(f"{what}: decal must be true or false, got {_short(decal)}")
        turns = number(t.get("turns", 1.0), f"{what}: turns", low=1e-3, high=1e4)
        out.append(Texture(pictures[index], projection, frame, decal, turns, _material(t.get("material"), what)))
    return tuple(out)


def _material(value: object, where: str) -> str | None:
    """A preset name from :data:`adsl.materials.MATERIALS`, or None."""
    from adsl.materials import MATERIALS

    if value is None:
        return None
    if not (isinstance(value, str) and value in MATERIALS):
        raise SceneRejected(f"{where}: material {_short(value)} is not one of {', '.join(MATERIALS)}")
    return value


def _joint(JointSpec, j: object, k: int, link_names: set[str]):
    if not isinstance(j, dict):
        raise SceneRejected(f"joints[{k}] must be an object, got {_short(j)}")
    name = path(j.get("name"), f"joints[{k}].name")
    where = f"joint {_short(name)}"
    ends = {}
    for end in ("parent", "child"):
        ends[end] = text(j.get(end), f"{where}: {end}", limit=MAX_PATH)
        if ends[end] not in link_names:
            raise SceneRejected(f"{where}: {end} link {_short(ends[end])} is not one of the scene's links")
    limit = j.get("limit")
    if limit is not None:
        limit = tuple(numbers(limit, f"{where}: limit", (2,), finite=False))
    try:
        return JointSpec(
            name=name, joint_type=text(j.get("joint_type"), f"{where}: joint_type"), **ends,
            origin=numbers(j.get("origin"), f"{where}: origin", (4, 4)),
            # The default checks report a bad axis, limit or initial value in words.
            axis=numbers(j.get("axis"), f"{where}: axis", (3,), finite=False), limit=limit,
            initial=float(numbers([j.get("initial", 0.0)], f"{where}: initial", (1,), finite=False)[0]),
            effort=_maybe(j.get("effort"), f"{where}: effort"),
            velocity=_maybe(j.get("velocity"), f"{where}: velocity"),
            damping=_maybe(j.get("damping"), f"{where}: damping"),
            friction=_maybe(j.get("friction"), f"{where}: friction"),
            path=path(j.get("path", ""), f"{where}: path"),
        )  # fmt: skip
    except ValueError as exc:  # an unknown joint_type
        raise SceneRejected(str(exc)) from None


def _maybe(value: object, what: str) -> float | None:
    return None if value is None else float(numbers([value], what, (1,), finite=False)[0])
