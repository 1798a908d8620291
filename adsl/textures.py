"""Pictures on surfaces: ``set_texture`` (a repeating texture) and ``decal`` (one copy).

Both return a copy of the shape that carries a :class:`~adsl.scene.Texture`:
the picture and a *projection frame* fixed to the shape where it stood when
the call was made, so moving, rotating or jointing the shape later carries the
picture along. No UVs come from the program: :func:`textured_pieces`
computes them on the trusted side, from the part's triangles and the frame,
for the renderer and the GLB exporter alike.

Projections (named as Blender and trimesh name them):

* ``planar``: straight along ``axis``, like a slide projector;
* ``box``: each face takes the plane of the frame axis nearest its normal
  (tri-planar), so a plank, a crate or a sofa is covered without stretching;
* ``cylindrical``: around ``axis``; the picture's width runs around it (a can,
  a log, a lamp shade), and end caps get a planar copy.

A decal covers only the faces turned toward it, clipped exactly at the
picture's edges (the triangles are cut there), so the rest of the part keeps
its colour: a screen on a laptop lid, a title on a book's spine, a label
around a can (``side="around"``). A picture with transparency is laid over
the part's own colour.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from adsl.asset import Asset, ensure_asset, rebuild
from adsl.axes import as_vec3, is_number, parse_axis, positive, suggest
from adsl.choices import PROJECTIONS
from adsl.errors import DslArgumentError, DslTypeError
from adsl.materials import material_name
from adsl.pictures import as_picture, picture
from adsl.scene import Texture
from adsl.shading import corner_normals
from adsl.walks import exact_box

__all__ = [
    "set_texture",
    "decal",
    "textured_pieces",
    "texture_uv",
    "picture_over",
    "wrap_modes",
    "MAX_TEXTURES_PER_SHAPE",
    "REPEAT",
    "CLAMP_TO_EDGE",
]

MAX_TEXTURES_PER_SHAPE = 16  # the scene decoder allows as many per part
# A decal covers the faces turned toward it by less than this.
_FACING_DEGREES = 60.0


def _picture(value: Any, func: str) -> np.ndarray:
    return picture(value) if isinstance(value, str) else as_picture(value, "picture", func)


def _shape_box(shape: Asset, func: str) -> np.ndarray:
    box = exact_box(shape)
    if box is None:
        raise DslArgumentError(f"{func}: shape has no solids to put a picture on")
    return np.asarray(box)


def _basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(right, up) for a picture seen from outside a face with outward ``normal``:
    up is world +z where it can be, right = up x normal (so text reads correctly)."""
    up = np.array([0.0, 0.0, 1.0])
    if abs(normal[2]) > 0.9:  # a top or bottom face: its picture stands up along +y (top) or -y (bottom)
        up = np.array([0.0, 1.0 if normal[2] > 0 else -1.0, 0.0])
    up = up - normal * float(up @ normal)
    up /= np.linalg.norm(up)
    return np.cross(up, normal), up


def _extent(box: np.ndarray, direction: np.ndarray) -> float:
    """The box's width along a unit ``direction``."""
    return float(np.abs(direction) @ (box[1] - box[0]))


def _tile(value: Any, func: str) -> tuple[float, float] | None:
    if value is None:
        return None
    if is_number(value):
        t = positive(value, "tile", func)
        return t, t
    try:
        w, h = value
    except (TypeError, ValueError):
        raise DslTypeError(
            f"{func}: tile must be a length or (width, height) in scene units, got {value!r:.60}"
        ) from None
    return positive(w, "tile width", func), positive(h, "tile height", func)


def _frame(columns: tuple[np.ndarray, np.ndarray, np.ndarray], origin: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2] = columns
    m[:3, 3] = origin
    return m


def _cylinder_axes(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(front, side) perpendicular to ``axis``: u = 0.5 faces the front (-y, the
    first standard view) and u grows to the right as seen from outside."""
    front = np.array([0.0, -1.0, 0.0])
    if abs(axis @ front) > 0.9:
        front = np.array([0.0, 0.0, -1.0])
    front = front - axis * float(front @ axis)
    front /= np.linalg.norm(front)
    return front, np.cross(axis, front)


def _with(shape: Asset, texture: Texture, func: str) -> Asset:
    if len(shape._textures) >= MAX_TEXTURES_PER_SHAPE:
        raise DslArgumentError(f"{func}: shape already has {MAX_TEXTURES_PER_SHAPE} pictures, the most allowed")
    out = rebuild(shape, None)
    out._textures = (*shape._textures, texture)
    out._touch()
    return out


def set_texture(shape: Asset, picture: Any, *, projection: str = "box", axis: Any = None, tile: Any = None) -> Asset:
    """A copy of ``shape`` whose whole surface shows ``picture``, repeating.

    Parameters
    ----------
    picture : name or array
        A built-in pattern (``'wood'``, ``'fabric'``, ``'brushed_metal'``,
        ``'checker'``, ``'screen'``), a host picture's name, ``picture('label',
        text=...)``, or an ``(h, w, 3|4)`` array (uint8 0..255 or float 0..1).
    projection : ``'box'`` (default), ``'planar'`` or ``'cylindrical'``
    axis : direction
        box: the way the picture's width (wood's grain) runs, default ``'x'``;
        planar: the direction it is projected along, default ``'-y'`` (onto the front);
        cylindrical: the cylinder's axis, default ``'z'``.
    tile : length or (width, height), optional
        Scene units covered by one copy of the picture. By default one copy
        spans the shape (box: its longest side; cylindrical: once around).
    """
    f = "set_texture"
    shape = ensure_asset(shape, f)
    pic = _picture(picture, f)
    if projection not in PROJECTIONS:
        raise DslArgumentError(
            f"{f}: projection must be one of {', '.join(map(repr, PROJECTIONS))}, got "
            f"{projection!r}{suggest(projection, PROJECTIONS)}"
        )
    size = _tile(tile, f)
    box = _shape_box(shape, f)
    center = box.mean(axis=0)
    turns = 1.0
    if projection == "planar":
        normal = parse_axis("-y" if axis is None else axis, "axis", f)
        right, up = _basis(normal)
        w, h = size or (_extent(box, right), _extent(box, up))
        frame = _frame((right * w, up * h, normal), center - right * w / 2 - up * h / 2)
    elif projection == "box":
        along = parse_axis("x" if axis is None else axis, "axis", f)
        right, up = _basis(along)  # any two directions square to it
        w, h = size or (float(np.max(box[1] - box[0])),) * 2
        frame = _frame((along * w, np.cross(up, along) * w, up * h), box[0])
    else:
        along = parse_axis("z" if axis is None else axis, "axis", f)
        front, side = _cylinder_axes(along)
        radius = max(_extent(box, front), _extent(box, side)) / 2
        height = _extent(box, along)
        if size is not None:
            turns = max(1.0, round(2 * math.pi * radius / size[0]))
            height = size[1]
        bottom = center - along * (_extent(box, along) / 2)
        frame = _frame((front * radius, side * radius, along * height), bottom)
    return _with(shape, Texture(pic, projection, frame, decal=False, turns=turns), f)


def decal(
    shape: Asset,
    picture: Any,
    *,
    side: Any = "-y",
    size: Any = None,
    center: Any = None,
    axis: Any = "z",
    material: str | None = None,
    depth: Any = None,
) -> Asset:
    """A copy of ``shape`` with one copy of ``picture`` on one side (a screen, a
    painting, a spine title) or wrapped around it (a can's label).

    Parameters
    ----------
    picture : name or array, as for :func:`set_texture`
    side : direction or ``'around'``
        The outward direction of the faces it goes on (``'-y'``: the front,
        ``'+z'``: the top, or a vector); ``'around'`` wraps it around ``axis``.
    size : length or (width, height), optional
        Scene units. By default the picture fills the side as far as its
        aspect allows (around: once round the shape); one number is the width.
    center : (x, y, z), optional
        The point it is centred on (default: the shape's centre); around, only
        its height along ``axis`` counts.
    axis : direction
        The axis a label wraps around (only with ``side='around'``).
    material : preset name, optional
        The decal's own finish (``'paper'`` for a label on a metal can,
        ``'screen'`` for a display); by default the part's.
    depth : length, optional
        How far behind the shape's front (along ``side``) faces still take a flat
        decal; by default a quarter of the shape's depth, so a crate's far
        inside wall, seen through a gap, stays bare.
    """
    f = "decal"
    shape = ensure_asset(shape, f)
    finish = material_name(material, f)
    pic = _picture(picture, f)
    aspect = pic.shape[1] / pic.shape[0]  # width / height
    box = _shape_box(shape, f)
    middle = box.mean(axis=0) if center is None else as_vec3(center, "center", f)

    def dimensions(fit_w: float, fit_h: float) -> tuple[float, float]:
        if size is None:
            w = min(fit_w, fit_h * aspect)
            return w, w / aspect
        if is_number(size):
            w = positive(size, "size", f)
            return w, w / aspect
        w, h = _tile(size, f) or (0.0, 0.0)
        return w, h

    if isinstance(side, str) and side.strip().lower() == "around":
        along = parse_axis(axis, "axis", f)
        front, right = _cylinder_axes(along)
        radius = max(_extent(box, front), _extent(box, right)) / 2
        circumference = 2 * math.pi * radius
        w, h = dimensions(circumference, _extent(box, along))
        w = min(w, circumference)
        axis_point = box.mean(axis=0) + along * float((middle - box.mean(axis=0)) @ along)
        frame = _frame((front * radius, right * radius, along * h), axis_point - along * h / 2)
        texture = Texture(pic, "cylindrical", frame, decal=True, turns=circumference / w, material=finish)
    else:
        if isinstance(side, str) and side.strip().lower() not in {"x", "y", "z"} | {s + a for s in "+-" for a in "xyz"}:
            raise DslArgumentError(
                f"{f}: side must be a direction such as '-y' (front), '+z' (top) or a vector, or 'around', got {side!r}"
            )
        normal = parse_axis(side, "side", f)
        right, up = _basis(normal)
        w, h = dimensions(_extent(box, right), _extent(box, up))
        reach = positive(depth, "depth", f) if depth is not None else max(0.25 * _extent(box, normal), 1e-9)
        front = float(np.maximum(box[0] * normal, box[1] * normal).sum())  # the box's farthest point along side
        on_front = middle + normal * (front - float(middle @ normal))
        frame = _frame((right * w, up * h, normal * reach), on_front - right * w / 2 - up * h / 2)
        texture = Texture(pic, "planar", frame, decal=True, material=finish)
    return _with(shape, texture, f)


# -- UVs (trusted side: renderer and exporter) ---------------------------------------------------


def texture_uv(texture: Texture, corners: np.ndarray, face_normals: np.ndarray) -> np.ndarray:
    """(m, 3, 2) UVs of the corners (m, 3, 3) of m triangles with unit ``face_normals`` (m, 3)."""
    inverse = np.linalg.inv(texture.frame)
    local = corners @ inverse[:3, :3].T + inverse[:3, 3]
    if texture.projection == "planar":
        return local[..., :2].copy()
    axes = texture.frame[:3, :3] / np.linalg.norm(texture.frame[:3, :3], axis=0)
    along = np.abs(face_normals @ axes)  # (m, 3): how square each face is to each frame axis
    if texture.projection == "box":
        dominant = np.argmax(along, axis=1)
        pairs = np.array([[1, 2], [0, 2], [0, 1]])[dominant]  # the end face shows (side, up), the others (along, .)
        return np.take_along_axis(local, np.repeat(pairs[:, None, :], 3, axis=1), axis=2)
    angle = np.arctan2(local[..., 1], local[..., 0])
    u = 0.5 + texture.turns * angle / (2 * math.pi)
    # A triangle across the seam at the back: bring its corners onto one side.
    span = texture.turns
    wrap = (u.max(axis=1) - u.min(axis=1)) > span / 2
    u = np.where(wrap[:, None] & (u < 0.5), u + span, u)
    uv = np.stack([u, local[..., 2]], axis=2)
    caps = along[:, 2] > math.cos(math.radians(45.0))
    if caps.any() and not texture.decal:  # end caps: a planar copy across the disc
        uv[caps] = 0.5 + 0.5 * local[caps][..., :2]
    return uv


def _split(s: np.ndarray, attributes: list[np.ndarray]):
    """Cut triangles where the per-corner value ``s`` (m, 3) crosses 0; every
    attribute (m, 3, k) is interpolated along the cut edges. Returns
    (inside attributes, outside attributes), inside meaning s >= 0."""
    out_mask = s < 0
    count = out_mask.sum(axis=1)
    whole_in, whole_out = count == 0, count == 3
    mixed = ~(whole_in | whole_out)
    inside = [a[whole_in] for a in attributes]
    outside = [a[whole_out] for a in attributes]
    if mixed.any():
        sm, om = s[mixed], out_mask[mixed]
        lone_out = count[mixed] == 1
        lone = np.argmax(np.where(lone_out[:, None], om, ~om), axis=1)  # the corner alone on its side
        order = (lone[:, None] + np.arange(3)) % 3  # rotating keeps the winding
        sa, sb, sc = np.moveaxis(np.take_along_axis(sm, order, axis=1), 1, 0)
        tab, tac = (sa / (sa - sb))[:, None], (sa / (sa - sc))[:, None]
        lone_pieces, pair_pieces = [], []
        for a in attributes:
            x = np.take_along_axis(a[mixed], order[:, :, None], axis=1)
            pa, pb, pc = x[:, 0], x[:, 1], x[:, 2]
            ab, ac = pa + tab * (pb - pa), pa + tac * (pc - pa)
            lone_pieces.append(np.stack([pa, ab, ac], axis=1))
            pair_pieces.append(np.concatenate([np.stack([ab, pb, pc], axis=1), np.stack([ab, pc, ac], axis=1)]))
        pair_out = np.concatenate([~lone_out, ~lone_out])  # the pair is outside when the lone corner is inside
        for k in range(len(attributes)):
            inside[k] = np.concatenate([inside[k], lone_pieces[k][~lone_out], pair_pieces[k][~pair_out]])
            outside[k] = np.concatenate([outside[k], lone_pieces[k][lone_out], pair_pieces[k][pair_out]])
    return inside, outside


def textured_pieces(vertices: np.ndarray, faces: np.ndarray, textures, normals: np.ndarray | None = None):
    """A part's triangles shared out among its textures.

    Returns ``(base, pieces)``: ``base`` is ``(corners, corner_normals)``, each
    (m, 3, 3), for what no picture covers; ``pieces`` is a list of
    ``(texture, corners, corner_normals, uv)`` with uv (k, 3, 2). The last
    texture is on top: each claims what it covers from what the later ones left.
    ``normals`` are the corner normals of ``faces`` (computed when omitted)."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    corners = v[f]
    cn = corner_normals(v, f) if normals is None else np.asarray(normals, dtype=np.float64)
    pieces = []
    for texture in reversed(textures):
        if not len(corners):
            break
        fn = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        fn /= np.maximum(np.linalg.norm(fn, axis=1, keepdims=True), 1e-300)
        uv = texture_uv(texture, corners, fn)
        if not texture.decal:
            pieces.append((texture, corners, cn, uv))
            corners, cn = corners[:0], cn[:0]
            break
        direction = texture.frame[:3, 2] / np.linalg.norm(texture.frame[:3, 2])
        inverse = np.linalg.inv(texture.frame)
        local = corners @ inverse[:3, :3].T + inverse[:3, 3]
        if texture.projection == "planar":
            turned = fn @ direction > math.cos(math.radians(_FACING_DEGREES))
            depth = local[..., 2:3]  # 0 on the shape's front, -1 at the decal's depth behind it
        else:  # around: the sides turned outward, not the end caps or an inner wall
            radial = local[..., :2].mean(axis=1)
            radial = np.column_stack([radial, np.zeros(len(radial))]) @ texture.frame[:3, :3].T
            radial /= np.maximum(np.linalg.norm(radial, axis=1, keepdims=True), 1e-300)
            turned = np.einsum("ij,ij->i", fn, radial) > math.cos(math.radians(_FACING_DEGREES))
            depth = np.zeros((*local.shape[:2], 1))
        keep = [corners[~turned], cn[~turned]]
        attrs = [corners[turned], cn[turned], uv[turned], depth[turned]]
        bounds = [(2, 1, 0.0, 1.0), (2, 1, 1.0, -1.0)]  # v >= 0, 1 - v >= 0
        if texture.projection == "planar" or texture.turns > 1.0 + 1e-9:
            bounds += [(2, 0, 0.0, 1.0), (2, 0, 1.0, -1.0)]
        if texture.projection == "planar":
            bounds.append((3, 0, 1.0, 1.0))  # no deeper than the decal reaches: not the far wall behind a gap
        for a, k, offset, sign in bounds:
            if not len(attrs[0]):
                break
            attrs, cut = _split(offset + sign * attrs[a][..., k], attrs)
            keep = [np.concatenate([x, y]) for x, y in zip(keep, cut[:2], strict=True)]
        attrs = _without_slivers(attrs)
        if len(attrs[0]):
            n = attrs[1] / np.maximum(np.linalg.norm(attrs[1], axis=2, keepdims=True), 1e-300)
            pieces.append((texture, attrs[0], n, attrs[2]))
        corners, cn = _without_slivers(keep)
    pieces.reverse()
    return (corners, cn), pieces


def _without_slivers(attributes: list[np.ndarray]) -> list[np.ndarray]:
    """Drop the zero-area triangles a cut through a corner leaves (pyrender drew a
    whole textured piece blank in some views when one was among its triangles)."""
    c = attributes[0]
    if not len(c):
        return attributes
    doubled = np.linalg.norm(np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]), axis=1)
    scale = float(np.abs(c).max()) or 1.0
    keep = doubled > 1e-12 * scale * scale
    return attributes if keep.all() else [a[keep] for a in attributes]


REPEAT, CLAMP_TO_EDGE = 10497, 33071  # GL / glTF sampler wrap modes


def picture_over(texture: Texture, rgb) -> np.ndarray:
    """The texture's picture composited over ``rgb`` (sRGB 0..1): (h, w, 3) uint8."""
    pic = texture.picture
    if int(pic[..., 3].min()) == 255:
        return np.ascontiguousarray(pic[..., :3])
    a = pic[..., 3:4].astype(np.float32) / 255.0
    under = np.asarray(rgb, dtype=np.float32) * 255.0
    return np.round(pic[..., :3] * a + under * (1.0 - a)).astype(np.uint8)


def wrap_modes(texture: Texture) -> tuple[int, int]:
    """(wrapS, wrapT): a tiled picture repeats; a decal is clamped at its edges
    (except around a label that goes all the way round, which meets itself)."""
    if not texture.decal:
        return REPEAT, REPEAT
    around = texture.projection == "cylindrical" and texture.turns <= 1.0 + 1e-9
    return (REPEAT if around else CLAMP_TO_EDGE), CLAMP_TO_EDGE
