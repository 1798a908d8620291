"""``render_views``: the multi-view turntable of one asset."""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from adsl.choices import RENDER_MODES, VIEW_COUNT, VIEW_ELEVATION, VIEW_SIZE_MAX, VIEW_SIZE_MIN
from adsl.errors import DslArgumentError
from adsl.materials import MATERIALS
from adsl.render._gl import load_pyrender, run_on_gl_thread
from adsl.render._scene import GlScene, PartStyle, build_gl_scene, gizmo_extent, ground_for
from adsl.render._textured import split_textured
from adsl.render.camera import Framing, frame_points, orbit_azimuths, orbit_direction, orbit_pose
from adsl.render.colors import GHOST_ALPHA, GHOST_RGB, HIGHLIGHT_RGB, id_palette, parse_color
from adsl.render.selection import match_parts
from adsl.scene import Scene

__all__ = ["RenderedViews", "render_views", "view_caption", "warm_up", "MODES"]

MODES = RENDER_MODES
MAX_VIEWS = 64
# 4x multisampled colour + depth at 2048² is already ~130 MB on the CPU.
SIZE_RANGE = (VIEW_SIZE_MIN, VIEW_SIZE_MAX)
ELEVATION_RANGE = (-89.0, 89.0)
# Depth images: near surfaces dark, far ones light (they fade toward the
# background the way distant things do).
_DEPTH_NEAR_GREY, _DEPTH_FAR_GREY = 0.12, 0.82


@dataclass(frozen=True, eq=False)
class RenderedViews(Sequence):
    """The images of one render call; indexable and iterable like ``images``.

    Attributes
    ----------
    images : list of (size, size, 3) uint8
    azimuths : list of float, degrees (view ``k`` at ``azimuths[k]``)
    elevation : float, degrees
    mode : "shaded" | "parts" | "depth"
    legend : dict path -> (r, g, b) uint8 in parts mode (every leaf part), else None
    depths : list of (size, size) float32 in depth mode (camera distance along
        the view axis, scene units; 0 where nothing was hit), else None
    highlighted : the part paths drawn in the highlight colour
    framed : the part paths the views are framed on (empty: the whole asset)
    """

    images: list
    azimuths: list
    elevation: float
    mode: str
    size: int
    legend: dict | None = None
    depths: list | None = None
    highlighted: tuple = field(default=())
    framed: tuple = field(default=())

    def __len__(self) -> int:
        return len(self.images)

    def __getitem__(self, index):
        return self.images[index]

    def __iter__(self):
        return iter(self.images)

    def labels(self) -> list[str]:
        """One caption per view, as the grid prints them."""
        return [view_caption(k, az, self.elevation) for k, az in enumerate(self.azimuths)]


# Which side of the asset a camera at this azimuth sees (front is -y).
_SIDES = {
    0.0: "front (-y)",
    45.0: "front-right",
    90.0: "right (+x)",
    135.0: "back-right",
    180.0: "back (+y)",
    225.0: "back-left",
    270.0: "left (-x)",
    315.0: "front-left",
}


def view_caption(index: int, azimuth: float, elevation: float | None = None) -> str:
    """``"view 2  right (+x)  az 90°  el 15°"``: what a grid tile is labelled."""
    parts = [f"view {index}"]
    side = _SIDES.get(round(azimuth % 360.0, 6))
    if side:
        parts.append(side)
    parts.append(f"az {azimuth:g}°")
    if elevation is not None:
        parts.append(f"el {elevation:g}°")
    return "  ".join(parts)


def _as_scene(obj) -> Scene:
    if isinstance(obj, Scene):
        return obj
    from adsl.evaluate import as_scene  # only Assets need the geometry kernel

    return as_scene(obj)


def _check_int(name: str, value, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise DslArgumentError(f"render_views: {name} must be an integer in [{lo}, {hi}], got {value!r}")
    if not lo <= int(value) <= hi:
        raise DslArgumentError(f"render_views: {name} must be in [{lo}, {hi}], got {value}")
    return int(value)


def _check_elevation(value) -> float:
    lo, hi = ELEVATION_RANGE
    try:
        el = float(value)
    except (TypeError, ValueError):
        el = math.nan
    if not math.isfinite(el) or not lo <= el <= hi:
        raise DslArgumentError(
            f"render_views: elevation must be a number of degrees in [{lo:g}, {hi:g}], got {value!r}"
        )
    return el


def _pose(scene: Scene, joint_values) -> Scene:
    """``scene`` at ``joint_values``, after checking names, numbers and limits."""
    if not joint_values:
        return scene
    if not isinstance(joint_values, Mapping):
        raise DslArgumentError(
            f"render_views: joint_values must be a mapping of joint name to value, got {joint_values!r}"
        )
    joint_values = scene.resolve_joint_values(joint_values, "render_views")
    return scene.posed(dict(joint_values))


def _styles(scene: Scene, highlighted: list[str], background, pictures: bool = True) -> list[PartStyle]:
    ids = id_palette(len(scene.parts), avoid=[background])
    lit = set(highlighted)
    styles = []
    for part, id_rgb in zip(scene.parts, ids, strict=False):
        rgb, alpha = part.color, part.alpha
        if highlighted:
            rgb, alpha = (HIGHLIGHT_RGB, 1.0) if part.path in lit else (GHOST_RGB, GHOST_ALPHA)
        look = (0.0, 0.8, None)
        if part.material is not None and not highlighted:
            preset = MATERIALS[part.material]
            look = (preset.metalness, preset.roughness, preset.emissive if any(preset.emissive) else None)
        style = PartStyle(part.path, part.vertices, part.faces, rgb, alpha, id_rgb, look, seams=part.kind == "boolean")
        if part.textures and pictures and not highlighted:
            styles.extend(split_textured(part, style))
        else:
            styles.append(style)
    return styles


def _framing(scene: Scene, azimuths, elevation: float, gizmo: bool, focus: Sequence[str] = ()) -> Framing:
    """One framing for every view of the call, holding the asset, its
    ground disk (and the gizmo). It is the same in every mode, so shaded,
    parts and depth images of one asset line up pixel for pixel.

    The disk lies at z = 0; when that is farther from the asset than the
    floor's reach, the framing holds a rim of the same size at the edge of
    that reach instead, so the floor may leave the picture but the asset
    keeps its size.

    With ``focus`` (part paths) the views fill with those parts alone; the
    rest is still drawn around them (the clipping planes reach everything)."""
    ground = ground_for(scene)
    (cx, cy), r1 = ground.center_xy, ground.outer
    theta = np.linspace(0.0, 2.0 * math.pi, 48, endpoint=False)
    rim = np.column_stack([cx + r1 * np.cos(theta), cy + r1 * np.sin(theta), np.full(48, ground.framed_z)])
    points = [rim] + [p.vertices for p in scene.parts if len(p.faces)]
    if gizmo:
        points.append(gizmo_extent(scene))
    directions = np.array([orbit_direction(az, elevation) for az in azimuths])
    everything = np.vstack(points)
    if not focus:
        return frame_points(everything, directions)
    chosen = set(focus)
    framing = frame_points(np.vstack([p.vertices for p in scene.parts if p.path in chosen]), directions)
    reach = float(np.sqrt(((everything - framing.center) ** 2).sum(axis=1).max()))
    return dataclasses.replace(framing, reach=max(reach, framing.radius))


def _depth_image(depth: np.ndarray, framing: Framing, background) -> np.ndarray:
    near = framing.distance - framing.radius
    far = framing.distance + framing.radius
    t = np.clip((depth - near) / (far - near), 0.0, 1.0)
    grey = (_DEPTH_NEAR_GREY + (_DEPTH_FAR_GREY - _DEPTH_NEAR_GREY) * t) * 255.0
    image = np.repeat(np.round(grey).astype(np.uint8)[..., None], 3, axis=2)
    image[depth <= 0] = background
    return image


def _render_job(ctx, gl: GlScene, framing: Framing, azimuths, elevation, size, mode, shadows, background):
    pyrender = load_pyrender()
    flags = pyrender.RenderFlags
    renderer = ctx.renderer(size, size)
    images, depths = [], []
    try:
        for k, az in enumerate(azimuths):
            gl.place_camera(orbit_pose(framing, az, elevation), framing, az, elevation)
            gizmo_node = gl.scene.add(gl.gizmo) if (gl.gizmo is not None and k == 0) else None
            try:
                if mode == "parts":
                    # SEG draws exact colours (no multisampling, no lighting):
                    # every pixel is one part's colour or the background.
                    color, depth = renderer.render(gl.scene, flags=flags.SEG, seg_node_map=gl.seg_map)
                    color = np.array(color[..., :3])
                    color[depth <= 0] = background
                elif mode == "depth":
                    depth = renderer.render(gl.scene, flags=flags.DEPTH_ONLY)
                    color = _depth_image(depth, framing, background)
                    depths.append(np.array(depth, dtype=np.float32))
                else:
                    color = ctx.render_color(gl.scene, flags.SHADOWS_DIRECTIONAL if shadows else flags.NONE)
            finally:
                if gizmo_node is not None:
                    gl.scene.remove_node(gizmo_node)
            images.append(color)
    finally:
        ctx.release_buffers()
    return images, depths


def render_views(
    asset_or_scene,
    views: int = VIEW_COUNT,
    elevation: float = VIEW_ELEVATION,
    size: int = 1024,
    mode: str = "shaded",
    joint_values: Mapping[str, float] | None = None,
    highlight: str | Sequence[str] | None = None,
    background="white",
    gizmo: bool = False,
    frame: str | Sequence[str] | None = None,
) -> RenderedViews:
    """Render ``views`` turntable images of an asset.

    Parameters
    ----------
    asset_or_scene : Asset or Scene
    views : int, 1..64
        View ``k`` looks from azimuth ``360/views * k`` degrees; view 0 from
        the front (``-y``, ``+x`` to the right), turning counter-clockwise
        seen from above (view 2 of 8 from ``+x``, view 4 from ``+y``).
    elevation : float, degrees in [-89, 89]
    size : int, pixels (square images), 16..2048
    mode : "shaded" (lit colours, alpha, a floor at z = 0 with the shadow;
        what lies under z = 0 is drawn dimmed below a see-through floor),
        "parts" (one flat colour per leaf part, see ``legend``; no ground) or
        "depth" (grey by distance, near dark; see ``depths``; no ground)
    joint_values : {joint name: value}, radians or metres
        Render this pose (other joints at their initial value).
    highlight : part path, container path or glob (or a list of them)
        Draw those parts in a strong orange and the rest ghosted.
    background : colour name, "#rrggbb" or (r, g, b)
    gizmo : bool
        Draw an x/y/z axis triad (red/green/blue) in view 0.
    frame : part path, container path or glob (or a list of them)
        Zoom: frame the views on those parts instead of the whole asset (the
        rest is still drawn, cut off at the image edges).

    Returns
    -------
    RenderedViews

    Raises
    ------
    ValueError
        For any out-of-range argument, an unknown joint or highlight path,
        or a scene without geometry.
    """
    scene = _as_scene(asset_or_scene)
    views = _check_int("views", views, 1, MAX_VIEWS)
    size = _check_int("size", size, *SIZE_RANGE)
    elevation = _check_elevation(elevation)
    if mode not in MODES:
        close = difflib.get_close_matches(str(mode), MODES, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise DslArgumentError(f"render_views: mode must be one of {', '.join(MODES)}; got {mode!r}{hint}")
    if not isinstance(gizmo, bool):
        raise DslArgumentError(f"render_views: gizmo must be True or False, got {gizmo!r}")
    bg = parse_color(background, argument="render_views: background")
    scene = _pose(scene, joint_values)
    if scene.is_empty:
        raise DslArgumentError(
            f"render_views: scene {scene.label!r} has no geometry to render "
            f"({len(scene.parts)} parts, 0 triangles); attach at least one part"
        )
    for part in scene.parts:
        if not np.isfinite(part.vertices).all():
            raise DslArgumentError(
                f"render_views: part {part.path!r} has non-finite (NaN or infinite) vertices; "
                "check the numbers that size and place it"
            )
    highlighted: list[str] = []
    if highlight is not None:
        if mode != "shaded":
            raise DslArgumentError(f"render_views: highlight needs mode='shaded', got mode={mode!r}")
        highlighted = match_parts(scene, highlight)

    framed = match_parts(scene, frame, argument="frame") if frame is not None else []
    azimuths = orbit_azimuths(views)
    framing = _framing(scene, azimuths, elevation, gizmo, framed)
    styles = _styles(scene, highlighted, bg, pictures=mode == "shaded")
    gl = build_gl_scene(
        scene,
        styles,
        framing,
        background=bg,
        ground=mode == "shaded",
        gizmo=gizmo and mode == "shaded",
        merge_opaque=mode != "parts",
    )
    # Ghosts would cast full shadows; a highlight reads better without them.
    shadows = mode == "shaded" and not highlighted
    images, depths = run_on_gl_thread(_render_job, gl, framing, azimuths, elevation, size, mode, shadows, bg)
    legend = {s.path: s.id_rgb for s in styles} if mode == "parts" else None
    return RenderedViews(
        images=images,
        azimuths=azimuths,
        elevation=elevation,
        mode=mode,
        size=size,
        legend=legend,
        depths=depths if mode == "depth" else None,
        highlighted=tuple(highlighted),
        framed=tuple(framed),
    )


def warm_up(size: int = 1024, modes: Sequence[str] | None = None) -> float:
    """Import pyrender, create the GL context and compile the shaders now.

    A server can call this at start-up (in a thread) so that the first real
    ``render_views`` does not pay the 1-2 s of one-time setup. ``modes``
    limits the shaders compiled to those modes (default: every mode, and
    the highlight). Returns the seconds it took.
    """
    import time

    start = time.perf_counter()
    half = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    from adsl.scene import Part

    scene = Scene(
        label="warm_up",
        parts=(
            Part("solid", "base", half, faces),
            Part("glass", "base", half + [1.5, 0.0, 0.0], faces, alpha=0.5),
        ),
    )
    for mode in MODES if modes is None else modes:
        render_views(scene, views=1, size=size, mode=mode)
    if modes is None:
        render_views(scene, views=1, size=size, highlight="solid")
    return time.perf_counter() - start
