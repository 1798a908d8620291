"""Turn a :class:`~adsl.scene.Scene` into one pyrender scene per render call.

Everything here is CPU work (numpy and pyrender objects that have not been
uploaded yet), so it runs in the calling thread; only drawing runs on the GL
thread. The pyrender scene is built once and every view only moves the
camera and the lights that follow it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from adsl.render._gl import fitted_shadow_light, load_pyrender
from adsl.render._textured import sharing_key, textured_node
from adsl.render.camera import Framing, look_at, orbit_direction
from adsl.render.colors import srgb_to_linear
from adsl.scene import Scene
from adsl.shading import corner_normals

__all__ = [
    "PartStyle",
    "GlScene",
    "Ground",
    "build_gl_scene",
    "part_nodes",
    "ground_for",
    "ground_radii",
    "GROUND_RGB",
    "FLOOR_Z",
]

#: Light grey ground, shown where nothing shadows it.
GROUND_RGB = (0.90, 0.90, 0.89)
#: The floor's height: scenes stand on z = 0.
FLOOR_Z = 0.0
# How far below (or above) the asset a view reaches to keep the floor in
# the picture, as a fraction of the asset's diagonal.
_FLOOR_REACH = 0.5
# What parts under the floor fade toward, and by how much.
_BURIED_RGB = (0.42, 0.44, 0.50)
_BURIED_MIX = 0.6
# Opacity of the floor when parts poke through it: enough to read as a
# floor, little enough that what is under it still shows.
_SEE_THROUGH_ALPHA = 0.55
# Lights, in linear units: a key from above one shoulder of the camera
# (casting the shadows), a weaker fill from the other side, plus ambient.
_KEY_INTENSITY = 2.4
# (azimuth offset from the camera, elevation). 22.5° keeps the light well
# away from grazing any face of an axis-aligned box in the 8 standard views
# (grazing light shows shadow-map acne as streaks).
_KEY_OFFSET_DEG = (22.5, 50.0)
_FILL_INTENSITY = 1.0
_FILL_OFFSET_DEG = (-60.0, 10.0)
_AMBIENT = 0.36


@dataclass
class PartStyle:
    """How one leaf part is drawn in this call."""

    path: str
    vertices: np.ndarray  # (n, 3) world
    faces: np.ndarray  # (m, 3)
    rgb: tuple[float, float, float]  # display colour in [0, 1]
    alpha: float
    id_rgb: tuple[int, int, int] = (0, 0, 0)  # parts-mode colour
    look: tuple = (0.0, 0.8, None)  # (metalness, roughness, emissive rgb or None) from a material preset
    # A piece of a textured part (adsl.render._textured): its corner normals (m, 3, 3), worked
    # out on the whole part; its picture and UVs (m, 3, 2); culling decided on the whole part.
    normals: np.ndarray | None = None
    texture: object | None = None
    uv: np.ndarray | None = None
    double_sided: bool | None = None
    seams: bool = False  # a boolean's mesh: its seams stay sharp (adsl.shading)


@dataclass
class GlScene:
    """A built pyrender scene and the nodes a view moves or toggles."""

    scene: object  # pyrender.Scene
    camera: object  # pyrender.Node
    key_light: object
    fill_light: object
    gizmo: object | None = None  # pyrender.Mesh, added for view 0 only
    seg_map: dict = field(default_factory=dict)  # node -> (r, g, b) uint8

    def place_camera(self, pose: np.ndarray, framing: Framing, azimuth: float, elevation: float) -> None:
        self.scene.set_pose(self.camera, pose)
        # Lights follow the camera, so every view is lit the same way. The
        # key keeps its own height (it must light the floor from above even
        # for low cameras); the fill rides at the camera's height.
        key_az, key_el = _KEY_OFFSET_DEG
        fill_az, fill_el = _FILL_OFFSET_DEG
        for node, az, el in (
            (self.key_light, azimuth + key_az, key_el),
            (self.fill_light, azimuth + fill_az, elevation + fill_el),
        ):
            eye = framing.center + framing.distance * orbit_direction(az, el)
            self.scene.set_pose(node, look_at(eye, framing.center))


@dataclass(frozen=True)
class Ground:
    """Where the ground disk lies and which part of it every view must show.

    The disk always stands for the floor at z = 0 (what the ``grounded``
    check measures against), never for the asset's lowest point: an asset
    that floats then shows a gap and an offset shadow, one that sinks shows
    its lower part through the floor.
    """

    z: float  # drawn height: a hair under z = 0, so resting faces do not z-fight it
    center_xy: np.ndarray  # (2,), under the middle of the asset's box
    inner: float  # opaque out to here,
    outer: float  # fading to nothing here
    framed_z: float  # height of the rim the framing holds (FLOOR_Z when the floor is in view)
    see_through: bool  # parts reach under the floor: it turns translucent, they dim

    @property
    def in_view(self) -> bool:
        return self.framed_z == FLOOR_Z


def ground_for(scene: Scene) -> Ground:
    """The floor disk for ``scene``: at z = 0, widened by the shadow's offset
    when the asset floats a little; framed only within reach of the asset."""
    lo, hi = scene.bounds
    size = max(float(np.linalg.norm(hi - lo)), 1e-9)
    z = FLOOR_Z - 1e-4 * size
    half_xy = 0.5 * float(np.hypot(*(hi - lo)[:2]))
    # A view reaches this far past the asset for the floor; beyond it (a
    # wall cabinet at 1.4 m) the floor may leave the picture rather than
    # the asset shrinking to a dot.
    reach = _FLOOR_REACH * size
    framed_z = float(np.clip(FLOOR_Z, lo[2] - reach, hi[2] + reach))
    # The key light's shadow of a floating underside lands gap / tan(elevation)
    # away, mostly behind the asset as the camera sees it. Half that on the
    # radius keeps the shadow's near edge, the one that shows the gap, on
    # the disk without widening every view by the whole shift.
    gap = min(max(float(lo[2]) - FLOOR_Z, 0.0), reach)
    shadow_shift = 0.5 * gap / math.tan(math.radians(_KEY_OFFSET_DEG[1]))
    # Tall thin assets still get a readable floor.
    inner = max(1.02 * half_xy, 0.25 * size) + shadow_shift
    return Ground(
        z=z,
        center_xy=((lo + hi) / 2.0)[:2],
        inner=inner,
        outer=1.22 * inner,
        framed_z=framed_z,
        see_through=bool(lo[2] < z),
    )


def ground_radii(scene: Scene) -> tuple[float, float, float]:
    """(height z, inner radius, outer radius) of the ground disk under ``scene``."""
    ground = ground_for(scene)
    return ground.z, ground.inner, ground.outer


def _shaded_triangles(vertices: np.ndarray, faces: np.ndarray, center: np.ndarray, seams: bool = False):
    """(m, 3, 3) corners relative to ``center`` and (m, 3, 3) unit corner
    normals: smooth across curved surfaces, sharp at creases."""
    tri = (vertices - center)[faces].astype(np.float32)
    return tri, corner_normals(vertices, faces, seams=seams).astype(np.float32)


def split_at_height(tri: np.ndarray, normals: np.ndarray, z: float):
    """Cut (m, 3, 3) triangles by the plane at height ``z``.

    ``normals`` are per face (m, 3) or per corner (m, 3, 3); a corner made
    by the cut gets the normal interpolated along the cut edge.
    Returns (triangles, normals, below): every triangle out lies wholly on
    one side, in the winding of the one it came from, and ``below`` flags
    those under the plane (a corner exactly on it counts as above).
    """
    under = tri[:, :, 2] < z
    count = under.sum(axis=1)
    mixed = (count == 1) | (count == 2)
    if not mixed.any():
        return tri, normals, count == 3
    t, n, u = tri[mixed], normals[mixed], under[mixed]
    lone_under = count[mixed] == 1
    # Rotate each triangle so the corner alone on its side comes first;
    # a rotation keeps the winding.
    lone = np.argmax(np.where(lone_under[:, None], u, ~u), axis=1)
    order = (lone[:, None] + np.arange(3)) % 3
    a, b, c = np.moveaxis(np.take_along_axis(t, order[:, :, None], axis=1), 1, 0)

    def crossing(p, q):  # p and q lie on opposite sides, so q_z != p_z
        s = (z - p[:, 2]) / (q[:, 2] - p[:, 2])
        point = p + s[:, None] * (q - p)
        point[:, 2] = z
        return point, s[:, None]

    (ab, s_ab), (ac, s_ac) = crossing(a, b), crossing(a, c)
    pieces = np.concatenate([np.stack(x, axis=1) for x in ((a, ab, ac), (ab, b, c), (ab, c, ac))])
    if n.ndim == 3:
        na, nb, nc = np.moveaxis(np.take_along_axis(n, order[:, :, None], axis=1), 1, 0)
        nab, nac = na + s_ab * (nb - na), na + s_ac * (nc - na)
        nab /= np.maximum(np.linalg.norm(nab, axis=1, keepdims=True), 1e-12)
        nac /= np.maximum(np.linalg.norm(nac, axis=1, keepdims=True), 1e-12)
        piece_normals = np.concatenate([np.stack(x, axis=1) for x in ((na, nab, nac), (nab, nb, nc), (nab, nc, nac))])
    else:
        piece_normals = np.concatenate([n, n, n])
    whole = ~mixed
    return (
        np.concatenate([tri[whole], pieces]),
        np.concatenate([normals[whole], piece_normals.astype(normals.dtype)]),
        np.concatenate([count[whole] == 3, lone_under, ~lone_under, ~lone_under]),
    )


def _material(pyrender, rgb, alpha: float, double_sided: bool = False, emissive=None):
    return pyrender.MetallicRoughnessMaterial(
        baseColorFactor=[*srgb_to_linear(rgb).tolist(), float(alpha)],
        metallicFactor=0.0,
        roughnessFactor=0.8,
        alphaMode="BLEND" if alpha < 1.0 else "OPAQUE",
        doubleSided=double_sided,
        emissiveFactor=None if emissive is None else [float(e) for e in emissive],
    )


def _unlit_by_key(normals: np.ndarray) -> np.ndarray:
    """Tilt (n, 3) normals down until the key light, from any azimuth at its
    elevation, cannot reach them: under the floor only the ambient and the
    fill (which casts no shadow) shade a face, so the floor's own shadow
    does not draw its rim across buried parts."""
    horizontal = np.linalg.norm(normals[:, :2], axis=1)
    cot = 1.0 / math.tan(math.radians(_KEY_OFFSET_DEG[1]))
    tilted = np.column_stack([normals[:, :2], -(cot * horizontal + 0.2)])
    return (tilted / np.linalg.norm(tilted, axis=1, keepdims=True)).astype(normals.dtype)


def studio_reflection(normals: np.ndarray, roughness: float) -> np.ndarray:
    """(n,) colour factors for a metal's corners: what a studio would show in it.

    pyrender has no environment map, so a metal (no diffuse part) shows only
    its two highlights on flat ambient and reads as dull grey plastic. This
    bakes a world-fixed studio into its vertex colours: a bright softbox
    overhead, a dark horizon band and the light floor below, blurred more the
    rougher the surface (so chrome shows a crisp band, brushed metal a soft
    gradient). It follows the normal, not the reflected view ray, so it costs
    nothing per view; for the 8 orbiting views that ride at one height the two
    differ little."""
    # Elevation (degrees) of the view ray reflected off the corner, for a
    # camera at the standard views' 15°: a face tilted up by t reflects at 2t - 15.
    reflected = 2.0 * np.degrees(np.arcsin(np.clip(normals[:, 2], -1.0, 1.0))) - 15.0
    width = 4.0 + 40.0 * roughness

    def step(edge):  # 0 below edge - width, 1 above edge + width, smooth between
        t = np.clip((reflected - edge + width) / (2.0 * width), 0.0, 1.0)
        return t * t * (3.0 - 2.0 * t)

    floor, horizon, sky = 0.9, 0.3, 1.6
    return floor + (horizon - floor) * step(-6.0) + (sky - horizon) * step(20.0)


def _part_arrays(style: PartStyle, center: np.ndarray, floor_z: float | None = None):
    """Corners, smooth-with-creases normals and linear RGBA vertex colours of one part.

    With ``floor_z``, what lies under the floor is cut off and drawn in the
    buried colour, so a sunk part reads as sunk from any side."""
    if style.normals is None:
        tri, normals = _shaded_triangles(style.vertices, style.faces, center, style.seams)
    else:
        tri, normals = (style.vertices - center)[style.faces].astype(np.float32), style.normals.astype(np.float32)
    rgba = np.float32([*srgb_to_linear(style.rgb), style.alpha])
    if floor_z is None:
        colors = np.tile(rgba, (3 * len(tri), 1))
    else:
        tri, normals, below = split_at_height(tri, normals, floor_z - float(center[2]))
        normals[below] = _unlit_by_key(normals[below].reshape(-1, 3)).reshape(-1, 3, 3)
        buried = (1.0 - _BURIED_MIX) * np.asarray(style.rgb) + _BURIED_MIX * np.asarray(_BURIED_RGB)
        buried_rgba = np.float32([*srgb_to_linear(buried), style.alpha])
        colors = np.repeat(np.where(below[:, None], buried_rgba, rgba), 3, axis=0)
    normals = normals.reshape(-1, 3)
    metalness, roughness = style.look[0], style.look[1]
    if metalness > 0:
        gain = 1.0 + metalness * (studio_reflection(normals, roughness) - 1.0)
        colors[:, :3] = np.minimum(colors[:, :3] * gain[:, None], 1.0)
    return tri.reshape(-1, 3), normals, colors


def _is_closed_outward(style: PartStyle) -> bool:
    """A positive signed volume: back faces are hidden, so they can be culled.
    Open or inside-out meshes would vanish under culling."""
    tri = style.vertices[style.faces]
    return bool(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() > 0)


def _node(pyrender, name, arrays, pose, *, translucent: bool, double_sided: bool, look=(0.0, 0.8, None)):
    positions, normals, colors = arrays
    # Colours ride on the vertices over one white material, so parts of any
    # colour and the same look share a draw call; the shader multiplies them in linear space.
    metalness, roughness, emissive = look
    material = pyrender.MetallicRoughnessMaterial(
        baseColorFactor=[1.0, 1.0, 1.0, 1.0],
        metallicFactor=metalness,
        roughnessFactor=roughness,
        alphaMode="BLEND" if translucent else "OPAQUE",
        doubleSided=double_sided,
        emissiveFactor=None if emissive is None else [float(e) for e in emissive],
    )
    primitive = pyrender.Primitive(
        positions=positions,
        normals=normals,
        color_0=colors,
        material=material,
        mode=pyrender.constants.GLTF.TRIANGLES,
    )
    return pyrender.Node(name=name, mesh=pyrender.Mesh([primitive], name=name), matrix=pose)


def _inward_faces(style: PartStyle, center: np.ndarray) -> np.ndarray:
    """(m,) True for faces turned toward the part's centre: a shell's inner walls."""
    tri = style.vertices[style.faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    return np.einsum("ij,ij->i", normal, tri.mean(axis=1) - center) < 0


def _translucent_node(pyrender, style: PartStyle, name: str, anchor, floor_z, double_sided: bool = False):
    """One node for ``style`` placed at ``anchor`` (pyrender sorts translucent nodes by position)."""
    pose = np.eye(4)
    pose[:3, 3] = anchor
    translucent = style.alpha < 1.0
    return _node(
        pyrender,
        name,
        _part_arrays(style, np.asarray(anchor), floor_z),
        pose,
        translucent=translucent,
        double_sided=double_sided,
        look=style.look,
    )


def part_nodes(
    pyrender, styles: list[PartStyle], *, merge_opaque: bool, floor_z: float | None = None
) -> list[tuple[object, PartStyle | None]]:
    """pyrender nodes for the parts, each with its style (None when merged).

    Every translucent part gets its own node placed at its centre: pyrender
    sorts translucent meshes back to front by node position. With
    ``merge_opaque`` the opaque parts share one node (per culling mode), which
    saves a draw call per part and view in both the shadow and colour passes.
    With ``floor_z``, whatever lies under that height is drawn buried.
    """
    out = []
    merged: dict[tuple, list] = {}
    shared: dict[tuple, list] = {}  # textured opaque styles by picture
    drawn = [s.vertices for s in styles if len(s.faces)]
    reach = float(np.ptp(np.vstack(drawn), axis=0).max()) if drawn else 1.0
    for style in styles:
        if not len(style.faces):
            continue
        double_sided = not _is_closed_outward(style) if style.double_sided is None else style.double_sided
        translucent = style.alpha < 1.0
        if style.texture is not None:
            if merge_opaque and not translucent:  # one node per shared picture, as opaque parts share one
                shared.setdefault(sharing_key(style), []).append(style)
            else:
                out.append((textured_node(pyrender, style, studio_reflection), style))
            continue
        if merge_opaque and not translucent:
            merged.setdefault((double_sided, style.look), []).append(_part_arrays(style, np.zeros(3), floor_z))
            continue
        center = (style.vertices.min(axis=0) + style.vertices.max(axis=0)) / 2.0
        inner = _inward_faces(style, center) if translucent and not double_sided else None
        if inner is not None and inner.any() and not inner.all():
            # A hollow translucent part (a glass bowl): its inner walls go in a
            # node anchored far below, so they are drawn before every other
            # translucent node; the wine inside and then the outer walls blend
            # over them. In one node, triangle order decides, and outer walls
            # drawn first hide the inner ones behind them in streaks.
            anchor = center - np.array([0.0, 0.0, 50.0 * reach])
            for part, name, where in ((inner, "_inner", anchor), (~inner, "", center)):
                piece = dataclasses.replace(style, faces=style.faces[part])
                out.append((_translucent_node(pyrender, piece, style.path + name, where, floor_z), style))
            continue
        out.append((_translucent_node(pyrender, style, style.path, center, floor_z, double_sided), style))
    for group in shared.values():
        out.append((textured_node(pyrender, group, studio_reflection), None))
    for i, ((double_sided, look), chunks) in enumerate(sorted(merged.items(), key=lambda kv: repr(kv[0]))):
        arrays = tuple(np.concatenate(column) for column in zip(*chunks, strict=False))
        name = ("_opaque_parts_2sided" if double_sided else "_opaque_parts") + (f"_{i}" if i else "")
        out.append(
            (_node(pyrender, name, arrays, np.eye(4), translucent=False, double_sided=double_sided, look=look), None)
        )
    return out


def _disk(z: float, center_xy, r0: float, r1: float, segments: int = 96):
    """Disk (0..r0) and fading ring (r0..r1) vertex arrays, facing +z."""
    theta = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    ring = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    cx, cy = center_xy

    def pts(r):
        return np.column_stack([cx + r * ring[:, 0], cy + r * ring[:, 1], np.full(segments, z)])

    nxt = np.roll(np.arange(segments), -1)
    idx = np.arange(segments)
    disk_v = np.vstack([[cx, cy, z], pts(r0)])
    disk_f = np.column_stack([np.zeros(segments, int), idx + 1, nxt + 1])
    ring_v = np.vstack([pts(r0), pts(r1)])
    ring_f = np.vstack(
        [np.column_stack([idx, idx + segments, nxt + segments]), np.column_stack([idx, nxt + segments, nxt])]
    )
    return (disk_v, disk_f), (ring_v, ring_f)


def _ground_nodes(pyrender, scene: Scene, ground: Ground):
    z, r0, r1 = ground.z, ground.inner, ground.outer
    (dv, df), (rv, rf) = _disk(z, ground.center_xy, r0, r1)
    # Emission keeps the floor light at grazing light angles; its diffuse
    # part is what the key light's shadow darkens.
    emissive = 0.55 * srgb_to_linear(GROUND_RGB)
    base = 0.55 * np.asarray(GROUND_RGB)
    lo, hi = scene.bounds
    size = max(float(np.linalg.norm(hi - lo)), 1e-9)
    opacity = _SEE_THROUGH_ALPHA if ground.see_through else 1.0
    nodes = []
    for v, f, fade in ((dv, df, False), (rv, rf, True)):
        world = v[f].reshape(-1, 3)
        pose = np.eye(4)
        colors = None
        if fade:
            # Alpha full on the inner circle to 0 on the outer one.
            radial = np.hypot(*(world[:, :2] - ground.center_xy).T)
            alpha = opacity * np.clip((r1 - radial) / (r1 - r0), 0.0, 1.0)
            colors = np.column_stack([np.ones((len(world), 3)), alpha]).astype(np.float32)
        if fade or ground.see_through:
            # pyrender draws translucent meshes far-to-near by node position.
            # Anchoring the floor's node far below the scene makes it the
            # first one drawn, so translucent parts blend over the floor
            # instead of punching holes in it (and opaque parts under a
            # see-through floor, drawn before any of them, show through it).
            pose[2, 3] = z - 100.0 * size
        # alpha just under 1 selects blending, so the ring's per-vertex alpha
        # takes effect.
        alpha = 0.999 if fade else opacity
        primitive = pyrender.Primitive(
            positions=(world - pose[:3, 3]).astype(np.float32),
            normals=np.tile(np.float32([0.0, 0.0, 1.0]), (len(world), 1)),
            color_0=colors,
            # pyrender 0.1.45 multiplies by the emissive factor twice, hence
            # the square root.
            material=_material(pyrender, base, alpha, emissive=np.sqrt(emissive)),
            mode=pyrender.constants.GLTF.TRIANGLES,
        )
        name = "_ground_fade" if fade else "_ground"
        nodes.append(pyrender.Node(name=name, mesh=pyrender.Mesh([primitive]), matrix=pose))
    return nodes


def _gizmo_frame(scene: Scene) -> tuple[np.ndarray, float]:
    """Origin and arm length of the axis triad: on the floor, just outside
    the asset's front-left corner, so it never hides inside a part."""
    lo, hi = scene.bounds
    size = max(float(np.linalg.norm(hi - lo)), 1e-9)
    ground = ground_for(scene)
    # Under an asset floating out of the floor's reach, stay level with it.
    z = FLOOR_Z if ground.in_view else lo[2]
    origin = np.array([lo[0] - 0.06 * size, lo[1] - 0.06 * size, z])
    return origin, 0.2 * size


def _gizmo_mesh(pyrender, scene: Scene):
    """An RGB axis triad: x red, y green, z blue."""
    import trimesh

    origin, length = _gizmo_frame(scene)
    triad = trimesh.creation.axis(origin_size=0.08 * length, axis_radius=0.04 * length, axis_length=length)
    triad.apply_translation(origin)
    return pyrender.Mesh.from_trimesh(triad, smooth=False)


def gizmo_extent(scene: Scene) -> np.ndarray:
    """The triad's origin and arm tips, so the framing can include them."""
    origin, length = _gizmo_frame(scene)
    return origin + np.vstack([np.zeros(3), length * np.eye(3)])


def build_gl_scene(
    scene: Scene,
    styles: list[PartStyle],
    framing: Framing,
    *,
    background: tuple[int, int, int],
    ground: bool,
    gizmo: bool,
    merge_opaque: bool,
) -> GlScene:
    """Build the pyrender scene for one call.

    ``merge_opaque`` (for shaded images) draws all opaque parts in one call;
    parts mode needs one node per part for its ID colours.
    """
    pyrender = load_pyrender()
    bg = [c / 255.0 for c in background] + [1.0]
    gl = pyrender.Scene(bg_color=bg, ambient_light=[_AMBIENT] * 3)
    seg_map = {}
    ground_plan = ground_for(scene) if ground else None
    # Parts mode and depth have no floor, so nothing there is buried.
    floor_z = ground_plan.z if ground_plan is not None and ground_plan.see_through else None
    for node, style in part_nodes(pyrender, styles, merge_opaque=merge_opaque, floor_z=floor_z):
        gl.add_node(node)
        if style is not None:
            seg_map[node] = style.id_rgb
    if ground_plan is not None:
        for node in _ground_nodes(pyrender, scene, ground_plan):
            gl.add_node(node)
    camera = gl.add(
        pyrender.PerspectiveCamera(yfov=framing.yfov, znear=framing.znear, zfar=framing.zfar, aspectRatio=1.0)
    )
    key = gl.add(fitted_shadow_light()(color=np.ones(3), intensity=_KEY_INTENSITY))
    # A point light for the fill: only directional lights cast shadows, so
    # this one adds light without a second shadow pass. Intensity falls off
    # with distance squared; scale it to land at the fill level.
    fill = gl.add(pyrender.PointLight(color=np.ones(3), intensity=_FILL_INTENSITY * framing.distance**2))
    return GlScene(
        scene=gl,
        camera=camera,
        key_light=key,
        fill_light=fill,
        gizmo=_gizmo_mesh(pyrender, scene) if gizmo else None,
        seg_map=seg_map,
    )
