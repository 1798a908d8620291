"""What the critics look at besides the 8-view grid, and the camera the Planner is told about.

* **Posed views**: a second composite showing the moving joints away from
  rest (each joint's upper limit first, then the values the plan's
  ``joint_motion`` checks name, then the other limits), one tile per pose,
  every tile taken where its motion shows: looking along a revolute joint's
  axis (a hinge about y from the front, about x from the right, about z from
  above) and across a prismatic joint's travel (a slide along y from the
  right), captioned with the joint's full path, its value and that view. So
  "the arm folds upward" is judged on a picture of the fold, not on its edge.
* **Reference pair**: for an image-conditioned request, the reference next
  to the asset's view that the plan says matches it, both cropped to the
  object and padded to one aspect ratio, so proportions compare directly.

Pure functions over ``App.render`` output; the environment runs them in a
worker thread.
"""

from __future__ import annotations

import io
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fnmatch import fnmatchcase
from typing import Any

import numpy as np

from adsl.choices import VIEW_COUNT, VIEW_ELEVATION
from adsl_mcp.agents.backends import ImagePart

__all__ = [
    "POSE_SIZE",
    "MAX_POSES",
    "Pose",
    "PoseView",
    "camera_text",
    "joint_poses",
    "pose_view",
    "posed_composite",
    "reference_pair",
    "upper_pose",
]

POSE_SIZE = 384  # pixels per posed tile: an angle and a gap read at a glance, about 200 image tokens
MAX_POSES = 4  # one row of tiles, about 800 image tokens per critic
PAIR_HEIGHT = 320  # pixels of the reference pair
_SAME = 1e-6


@dataclass(frozen=True)
class PoseView:
    """Where a posed tile is taken from: view ``index`` of a 4-view orbit at ``elevation``."""

    index: int  # 0 front (from -y), 1 right (from +x), 2 back, 3 left
    elevation: float
    side: str  # "front", "right", "above", ...
    why: str  # "along the hinge axis" | "across the slide"


@dataclass(frozen=True)
class Pose:
    label: str  # "lid 1.5 rad (upper), from the right, along the hinge axis" (the critics read it)
    values: dict[str, float]
    view: PoseView = PoseView(1, 15.0, "right", "")

    caption: str = ""  # as drawn on the tile: short enough to fit ("lid 1.5 rad, right")


_SIDES = ("front", "right", "back", "left")
_CARDINAL = np.array([(0.0, -1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (-1.0, 0.0, 0.0)])  # camera sides
_TOWARD_VIEWER = np.array([0.5, -1.0, 0.0])  # of the two ends of an axis, look from the front-right one
_STEEP = 0.7  # an axis steeper than this (|z| of the unit axis) is looked at from above
ABOVE_ELEVATION = 75.0  # "from above": steep enough to see a swing about z, shallow enough to read depth
_ELEVATION = 15.0


def _world_axis(scene: Any, joint: Any) -> np.ndarray:
    """The joint's axis in world coordinates at rest (it is stored in the parent link's frame)."""
    try:
        frame = scene.link_frames()[joint.parent]
        axis = frame[:3, :3] @ np.asarray(joint.axis, dtype=float)
    except Exception:  # an unusual link layout: the stored axis is the world axis at zero pose
        axis = np.asarray(joint.axis, dtype=float)
    n = float(np.linalg.norm(axis))
    return axis / n if n > 0 else np.array([1.0, 0.0, 0.0])


def pose_view(scene: Any, joint: Any) -> PoseView:
    """Where the joint's motion shows: along a revolute axis, across a prismatic travel."""
    axis = _world_axis(scene, joint)
    if joint.joint_type == "prismatic":
        # Across the travel: a slide along y is seen from the side; along x or z, from the front.
        if abs(axis[1]) > max(abs(axis[0]), abs(axis[2])):
            return PoseView(1, _ELEVATION, "right", "across the slide")
        return PoseView(0, _ELEVATION, "front", "across the slide")
    if abs(axis[2]) > _STEEP:
        return PoseView(0, ABOVE_ELEVATION, "above", "along the hinge axis")
    look = axis if axis @ _TOWARD_VIEWER >= 0 else -axis  # the end of the axis the camera sits at
    index = int(np.argmax(_CARDINAL @ look))
    return PoseView(index, _ELEVATION, _SIDES[index], "along the hinge axis")


def _fmt(joint: Any, value: float) -> str:
    unit = "m" if joint.joint_type == "prismatic" else "rad"
    return f"{joint.name} {value:.3g} {unit}"  # the full path, as the verdicts name the joint


def _named_values(constraints: Iterable[dict[str, Any]], joint: Any) -> list[float]:
    """Numeric poses the plan's joint_motion checks name for ``joint``."""
    out = []
    short = joint.name.rsplit("/", 1)[-1]
    for c in constraints:
        name = c.get("name")
        if c.get("kind") != "joint_motion" or not isinstance(name, str):
            continue
        if not (fnmatchcase(joint.name, name) or fnmatchcase(short, name)):  # names may be globs
            continue
        out += [
            float(c[k])
            for k in ("at", "start")
            if isinstance(c.get(k), (int, float)) and not isinstance(c.get(k), bool)
        ]
    return out


def _limits(joint: Any) -> list[tuple[float, str]]:
    if joint.limit is not None:
        lo, hi = joint.limit
        return [(hi, "upper"), (lo, "lower")]
    return [(joint.initial + math.pi / 2, "+90°"), (joint.initial - math.pi / 2, "-90°")]


def _group_label(entries: list[tuple[Any, float, str, PoseView]]) -> str:
    """One joint: ``lid 1.5 rad (upper), from the right, along the hinge axis``; several seen from one
    side: ``door_l 1.9 rad (upper, along its hinge axis) and door_r ..., from above``."""
    view = entries[0][3]
    if len(entries) == 1:
        joint, value, why, _ = entries[0]
        return f"{_fmt(joint, value)} ({why}), from the {view.side}, {view.why}"
    parts = [f"{_fmt(j, v)} ({why}, {pv.why.replace('the ', 'its ')})" for j, v, why, pv in entries]
    return " and ".join(parts) + f", from the {view.side}"


def _pose(entries: list[tuple[Any, float, str, PoseView]]) -> Pose:
    view = entries[0][3]
    caption = " + ".join(_fmt(j, v) for j, v, _, _ in entries) + f", {view.side}"
    return Pose(_group_label(entries), {j.name: float(v) for j, v, _, _ in entries}, view, caption)


def joint_poses(scene: Any, constraints: Iterable[dict[str, Any]] = (), limit: int = MAX_POSES) -> list[Pose]:
    """Posed views of the moving joints away from rest (the rest pose is in the main grid).

    First every joint at its first limit away from rest (its upper limit, or a quarter turn for a
    continuous joint), the joints seen from the same side sharing one tile; then the values the
    plan's joint_motion checks name, one joint per tile; then the other limits, grouped again;
    at most ``limit`` tiles, each taken from where its joints' motion shows.
    """
    constraints = list(constraints)
    moving = [j for j in scene.joints if j.joint_type != "fixed"]
    views = {j.name: pose_view(scene, j) for j in moving}
    seen: dict[str, list[float]] = {j.name: [j.initial] for j in moving}

    def fresh(joint: Any, value: float) -> bool:
        if any(abs(value - s) <= _SAME for s in seen[joint.name]):
            return False
        seen[joint.name].append(value)
        return True

    def grouped(entries: list[tuple[Any, float, str]]) -> list[Pose]:
        groups: dict[tuple[int, float], list[tuple[Any, float, str, PoseView]]] = {}
        for joint, value, why in entries:
            view = views[joint.name]
            groups.setdefault((view.index, view.elevation), []).append((joint, value, why, view))
        return [_pose(g) for g in groups.values()]

    first, named, other = [], [], []
    for joint in moving:
        limits = _limits(joint)
        chosen = next((i for i, (v, _) in enumerate(limits) if fresh(joint, v)), None)
        if chosen is not None:
            first.append((joint, *limits[chosen]))
        for v in _named_values(constraints, joint):
            if (joint.limit is None or joint.limit[0] - _SAME <= v <= joint.limit[1] + _SAME) and fresh(joint, v):
                named.append(_pose([(joint, v, "plan", views[joint.name])]))
        other += [(joint, v, why) for i, (v, why) in enumerate(limits) if i != chosen and fresh(joint, v)]
    return [*grouped(first), *named, *grouped(other)][:limit]


def upper_pose(scene: Any) -> dict[str, float]:
    """Every moving joint at its upper limit (a continuous one a quarter turn on): the asset opened."""
    return {j.name: float(_limits(j)[0][0]) for j in scene.joints if j.joint_type != "fixed"}


class _Captioned(list):
    """Images with their own captions, in the form ``adsl.render.compose_grid`` reads."""

    def __init__(self, images: Sequence[np.ndarray], captions: Sequence[str]):
        super().__init__(images)
        self._captions = list(captions)

    def labels(self) -> list[str]:
        return self._captions


def _png_part(array: np.ndarray) -> ImagePart:
    from adsl.render.grid import to_png

    return ImagePart(to_png(array), "image/png", width=int(array.shape[1]), height=int(array.shape[0]))


def _load(path: Any) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as img:
        return np.asarray(img.convert("RGB"))


def posed_composite(
    app: Any, asset_id: str, version: int, poses: Sequence[Pose], size: int = POSE_SIZE
) -> ImagePart | None:
    """One tile per pose, each from its joint's view, in one captioned row; None without poses."""
    from adsl.render.grid import compose_grid

    if not poses:
        return None
    images = []
    for pose in poses:
        rendered = app.render(
            asset_id,
            version,
            views=4,
            elevation=pose.view.elevation,
            size=size,
            joint_values=pose.values,
            composite=False,
        )
        images.append(_load(rendered.files[pose.view.index]))
    images = _same_rows(images)
    captions = [p.caption or p.label for p in poses]
    return _png_part(compose_grid(_Captioned(images, captions), columns=min(MAX_POSES, len(images))))


def _same_rows(images: list[np.ndarray], caption_rows: int = 24) -> list[np.ndarray]:
    """The tiles cut to the rows where any of them shows something (the asset, its floor and
    shadow), keeping the top rows for the caption: image tokens go by area, and a wide asset
    leaves bands of empty background above and below."""
    top, bottom = images[0].shape[0], 0
    for image in images:
        t, b, _, _ = _foreground_box(image, image[-1, -1])
        top, bottom = min(top, t), max(bottom, b)
    if bottom - top >= images[0].shape[0] - caption_rows:
        return images
    top = max(0, top - caption_rows)
    return [np.ascontiguousarray(image[top:bottom]) for image in images]


def _foreground_box(image: np.ndarray, background: np.ndarray, threshold: float = 24.0) -> tuple[int, int, int, int]:
    """(top, bottom, left, right) of the pixels that differ from ``background``; the whole image if none."""
    diff = np.abs(image.astype(np.int16) - background.astype(np.int16)).max(axis=2) > threshold
    rows, cols = np.flatnonzero(diff.any(axis=1)), np.flatnonzero(diff.any(axis=0))
    h, w = diff.shape
    if diff.sum() < 0.002 * h * w or not len(rows):
        return 0, h, 0, w
    margin = max(2, round(0.04 * max(rows[-1] - rows[0], cols[-1] - cols[0])))
    return (
        max(0, rows[0] - margin),
        min(h, rows[-1] + 1 + margin),
        max(0, cols[0] - margin),
        min(w, cols[-1] + 1 + margin),
    )


def _fit(image: np.ndarray, aspect: float, height: int, fill: Sequence[int]) -> np.ndarray:
    """``image`` padded (centred, with ``fill``) to width/height ``aspect``, then scaled to ``height``."""
    from PIL import Image

    h, w = image.shape[:2]
    if w / h < aspect:
        W, H = round(h * aspect), h
    else:
        W, H = w, round(w / aspect)
    canvas = np.empty((H, W, 3), dtype=np.uint8)
    canvas[:] = np.asarray(fill, dtype=np.uint8)
    y, x = (H - h) // 2, (W - w) // 2
    canvas[y : y + h, x : x + w] = image
    out = Image.fromarray(canvas).resize((max(1, round(height * aspect)), height), Image.LANCZOS)
    return np.asarray(out)


def reference_pair(
    reference: ImagePart, view_png: Any, mask_png: Any, view: int, height: int = PAIR_HEIGHT
) -> ImagePart:
    """The reference (left) beside render view ``view`` (right), both cropped to the object.

    ``mask_png`` is the same view in parts mode (no floor, flat colours on the
    background), which gives the asset's exact silhouette; the reference's
    object is what differs from its border colour.
    """
    from PIL import Image

    from adsl.render.grid import compose_grid

    with Image.open(io.BytesIO(reference.data)) as img:
        ref = np.asarray(img.convert("RGB"))
    border = np.concatenate([ref[0], ref[-1], ref[:, 0], ref[:, -1]])
    ref_bg = np.median(border, axis=0)
    t, b, left, r = _foreground_box(ref, ref_bg)
    ref = ref[t:b, left:r]
    shaded, mask = _load(view_png), _load(mask_png)
    t, b, left, r = _foreground_box(mask, mask[0, 0])
    shaded = shaded[t:b, left:r]
    aspect = ref.shape[1] / ref.shape[0]
    tiles = [_fit(ref, aspect, height, ref_bg), _fit(shaded, aspect, height, (255, 255, 255))]
    captions = ["reference", f"view {view}, cropped alike"]
    return _png_part(compose_grid(_Captioned(tiles, captions), columns=2))


def camera_text(view_size: int, views: int = VIEW_COUNT, elevation: float = VIEW_ELEVATION) -> str:
    """How the renders the critics compare with the reference are made, from the renderer's constants."""
    from adsl.render.camera import DEFAULT_MARGIN, DEFAULT_YFOV

    step = 360 / views
    return (
        f"How the asset will be rendered for the critics: {views} views of {view_size} px, a perspective "
        f"camera with a {DEFAULT_YFOV:g}° field of view, {elevation:g}° above the horizon, aimed at the centre "
        f"of the asset's bounding box, all views at one distance that just fits the asset and its floor disk "
        f"(about {DEFAULT_MARGIN - 1:.0%} margin), so one metre has the same size in every view. View 0 looks "
        f"from the front (from -y toward +y, +x to the right, +z up); each next view turns {step:g}° "
        f"counter-clockwise seen from above (view 2 from +x, view 4 from the back). At {elevation:g}° a "
        f"height shows at about {math.cos(math.radians(elevation)):.2f} of its size and a depth at "
        f"{math.sin(math.radians(elevation)):.2f}. Read proportions from the reference as ratios (height to "
        f"width, width at several heights), allowing for its own camera, and put them in `size` constraints; "
        "set `reference_view` to the view whose direction is closest to the reference's: the critics see "
        "that view cropped to the asset beside the reference, cropped alike."
    )
