"""Turn a :class:`~adsl.scene.Scene` into one pyrender scene per render call.

Everything here is CPU work (numpy and pyrender objects that have not been
uploaded yet), so it runs in the calling thread; only drawing runs on the GL
thread. The pyrender scene is built once and every view only moves the
camera and the lights that follow it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from adsl.render._gl import load_pyrender
from adsl.render.camera import Framing, look_at, orbit_direction
from adsl.render.colors import srgb_to_linear
from adsl.scene import Scene

__all__ = ["PartStyle", "GlScene", "build_gl_scene", "part_nodes", "ground_radii", "GROUND_RGB"]

#: Light grey ground, shown where nothing shadows it.
GROUND_RGB = (0.90, 0.90, 0.89)
# Lights, in linear units: a key from above one shoulder of the camera
# (casting the shadows), a weaker fill from the other side, plus ambient.
_KEY_INTENSITY = 2.4
# (azimuth offset from the camera, elevation). 22.5° keeps the light well
# away from grazing any face of an axis-aligned box in the 8 standard views
# (grazing light shows shadow-map acne as streaks).
_KEY_OFFSET_DEG = (22.5, 50.0)
_FILL_INTENSITY = 1.0
_FILL_OFFSET_DEG = (-60.0, 10.0)
_AMBIENT = 0.30


@dataclass
class PartStyle:
    """How one leaf part is drawn in this call."""

    path: str
    vertices: np.ndarray  # (n, 3) world
    faces: np.ndarray  # (m, 3)
    rgb: tuple[float, float, float]  # display colour in [0, 1]
    alpha: float
    id_rgb: tuple[int, int, int] = (0, 0, 0)  # parts-mode colour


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


def ground_radii(scene: Scene) -> tuple[float, float, float]:
    """(height z, inner radius, outer radius) of the ground disk under ``scene``.

    The disk is centred under the asset's box, opaque out to the inner
    radius and fading to nothing at the outer one.
    """
    lo, hi = scene.bounds
    half_xy = 0.5 * float(np.hypot(*(hi - lo)[:2]))
    size = float(np.linalg.norm(hi - lo))
    # Tall thin assets still get a readable floor.
    inner = max(1.02 * half_xy, 0.25 * size)
    return float(lo[2]), inner, 1.22 * inner


def _flat_mesh_arrays(vertices: np.ndarray, faces: np.ndarray, center: np.ndarray):
    """Unshared corners and per-face normals, as pyrender draws flat faces."""
    tri = (vertices - center)[faces].astype(np.float32)  # (m, 3, 3)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
    return tri.reshape(-1, 3), np.repeat(normals, 3, axis=0)


def _material(pyrender, rgb, alpha: float, double_sided: bool = False, emissive=None):
    return pyrender.MetallicRoughnessMaterial(
        baseColorFactor=[*srgb_to_linear(rgb).tolist(), float(alpha)],
        metallicFactor=0.0,
        roughnessFactor=0.8,
        alphaMode="BLEND" if alpha < 1.0 else "OPAQUE",
        doubleSided=double_sided,
        emissiveFactor=None if emissive is None else [float(e) for e in emissive],
    )


def _part_arrays(style: PartStyle, center: np.ndarray):
    """Flat-shaded corners, normals and linear RGBA vertex colours of one part."""
    positions, normals = _flat_mesh_arrays(style.vertices, style.faces, center)
    rgba = np.float32([*srgb_to_linear(style.rgb), style.alpha])
    return positions, normals, np.tile(rgba, (len(positions), 1))


def _is_closed_outward(style: PartStyle) -> bool:
    """A positive signed volume: back faces are hidden, so they can be culled.
    Open or inside-out meshes would vanish under culling."""
    tri = style.vertices[style.faces]
    return bool(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() > 0)


def _node(pyrender, name, arrays, pose, *, translucent: bool, double_sided: bool):
    positions, normals, colors = arrays
    # Colours ride on the vertices over one white material, so parts of any
    # colour can share a draw call; the shader multiplies them in linear space.
    material = pyrender.MetallicRoughnessMaterial(
        baseColorFactor=[1.0, 1.0, 1.0, 1.0],
        metallicFactor=0.0,
        roughnessFactor=0.8,
        alphaMode="BLEND" if translucent else "OPAQUE",
        doubleSided=double_sided,
    )
    primitive = pyrender.Primitive(
        positions=positions, normals=normals, color_0=colors, material=material,
        mode=pyrender.constants.GLTF.TRIANGLES,
    )
    return pyrender.Node(name=name, mesh=pyrender.Mesh([primitive], name=name), matrix=pose)


def part_nodes(
    pyrender, styles: list[PartStyle], *, merge_opaque: bool
) -> list[tuple[object, PartStyle | None]]:
    """pyrender nodes for the parts, each with its style (None when merged).

    Every translucent part gets its own node placed at its centre: pyrender
    sorts translucent meshes back to front by node position. With
    ``merge_opaque`` the opaque parts share one node (per culling mode), which
    saves a draw call per part and view in both the shadow and colour passes.
    """
    out = []
    merged: dict[bool, list] = {True: [], False: []}
    for style in styles:
        if not len(style.faces):
            continue
        double_sided = not _is_closed_outward(style)
        translucent = style.alpha < 1.0
        if merge_opaque and not translucent:
            merged[double_sided].append(_part_arrays(style, np.zeros(3)))
            continue
        center = (style.vertices.min(axis=0) + style.vertices.max(axis=0)) / 2.0
        pose = np.eye(4)
        pose[:3, 3] = center
        node = _node(
            pyrender, style.path, _part_arrays(style, center), pose,
            translucent=translucent, double_sided=double_sided,
        )
        out.append((node, style))
    for double_sided, chunks in merged.items():
        if chunks:
            arrays = tuple(np.concatenate(column) for column in zip(*chunks))
            name = "_opaque_parts_2sided" if double_sided else "_opaque_parts"
            out.append(
                (_node(pyrender, name, arrays, np.eye(4), translucent=False, double_sided=double_sided), None)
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


def _ground_nodes(pyrender, scene: Scene):
    z, r0, r1 = ground_radii(scene)
    lo, hi = scene.bounds
    # A hair below the lowest point so resting faces do not z-fight the floor.
    z -= 1e-4 * max(float(np.linalg.norm(hi - lo)), 1e-9)
    (dv, df), (rv, rf) = _disk(z, ((lo + hi) / 2.0)[:2], r0, r1)
    # Emission keeps the floor light at grazing light angles; its diffuse
    # part is what the key light's shadow darkens.
    emissive = 0.55 * srgb_to_linear(GROUND_RGB)
    base = 0.55 * np.asarray(GROUND_RGB)
    size = max(float(np.linalg.norm(hi - lo)), 1e-9)
    nodes = []
    for v, f, fade in ((dv, df, False), (rv, rf, True)):
        world = v[f].reshape(-1, 3)
        pose = np.eye(4)
        colors = None
        if fade:
            # Alpha 1 on the inner circle to 0 on the outer one.
            radial = np.hypot(*(world[:, :2] - ((lo + hi) / 2.0)[:2]).T)
            alpha = np.clip((r1 - radial) / (r1 - r0), 0.0, 1.0)
            colors = np.column_stack([np.ones((len(world), 3)), alpha]).astype(np.float32)
            # pyrender draws translucent meshes far-to-near by node position.
            # Anchoring the ring's node far below the scene makes it the
            # first one drawn, so translucent parts blend over the floor
            # instead of punching holes in it.
            pose[2, 3] = z - 100.0 * size
        primitive = pyrender.Primitive(
            positions=(world - pose[:3, 3]).astype(np.float32),
            normals=np.tile(np.float32([0.0, 0.0, 1.0]), (len(world), 1)),
            color_0=colors,
            # pyrender 0.1.45 multiplies by the emissive factor twice, hence
            # the square root; alpha just under 1 selects blending, so the
            # ring's per-vertex alpha takes effect.
            material=_material(pyrender, base, 0.999 if fade else 1.0, emissive=np.sqrt(emissive)),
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
    origin = np.array([lo[0] - 0.06 * size, lo[1] - 0.06 * size, lo[2]])
    return origin, 0.2 * size


def _gizmo_mesh(pyrender, scene: Scene):
    """An RGB axis triad: x red, y green, z blue."""
    import trimesh

    origin, length = _gizmo_frame(scene)
    triad = trimesh.creation.axis(
        origin_size=0.08 * length, axis_radius=0.04 * length, axis_length=length
    )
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
    for node, style in part_nodes(pyrender, styles, merge_opaque=merge_opaque):
        gl.add_node(node)
        if style is not None:
            seg_map[node] = style.id_rgb
    if ground:
        for node in _ground_nodes(pyrender, scene):
            gl.add_node(node)
    camera = gl.add(
        pyrender.PerspectiveCamera(
            yfov=framing.yfov, znear=framing.znear, zfar=framing.zfar, aspectRatio=1.0
        )
    )
    key = gl.add(pyrender.DirectionalLight(color=np.ones(3), intensity=_KEY_INTENSITY))
    # A point light for the fill: only directional lights cast shadows, so
    # this one adds light without a second shadow pass. Intensity falls off
    # with distance squared; scale it to land at the fill level.
    fill = gl.add(
        pyrender.PointLight(color=np.ones(3), intensity=_FILL_INTENSITY * framing.distance**2)
    )
    return GlScene(
        scene=gl,
        camera=camera,
        key_light=key,
        fill_light=fill,
        gizmo=_gizmo_mesh(pyrender, scene) if gizmo else None,
        seg_map=seg_map,
    )
