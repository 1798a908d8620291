"""What the critics look at besides the 8-view grid, and the camera the Planner is told about.

* **Posed views**: a small second composite showing each moving joint at its
  limits (and at any value the plan's ``joint_motion`` checks name), every
  tile captioned with its pose, so "the lid opens upward" is judged on a
  picture of the open lid rather than on the closed one. Front and side view
  of each pose for one or two poses, the side view alone for more.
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

__all__ = ["POSE_SIZE", "POSE_VIEWS", "Pose", "camera_text", "joint_poses", "posed_composite", "reference_pair"]

POSE_SIZE = 192  # pixels per posed tile: enough to read an angle, about 50 image tokens each
POSE_VIEWS = (0, 1)  # of a 4-view orbit: the front, and the right side (+x) where hinges show their angle
MAX_POSES = 6
PAIR_HEIGHT = 320  # pixels of the reference pair
_SAME = 1e-6


@dataclass(frozen=True)
class Pose:
    label: str  # "lid 1.5 rad (upper)"
    values: dict[str, float]


def _fmt(joint: Any, value: float) -> str:
    unit = "m" if joint.joint_type == "prismatic" else "rad"
    return f"{joint.name.rsplit('/', 1)[-1]} {value:.3g} {unit}"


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
        out += [float(c[k]) for k in ("at", "start") if isinstance(c.get(k), (int, float))
                and not isinstance(c.get(k), bool)]
    return out


def joint_poses(scene: Any, constraints: Iterable[dict[str, Any]] = ()) -> list[Pose]:
    """One pose per limit of every moving joint (the rest pose is in the main grid), plus
    the values the plan's joint_motion checks name; continuous joints a quarter turn each way."""
    constraints = list(constraints)
    poses: list[Pose] = []
    for joint in scene.joints:
        if joint.joint_type == "fixed":
            continue
        if joint.limit is not None:
            lo, hi = joint.limit
            ends = [(lo, "lower"), (hi, "upper")]
        else:
            ends = [(joint.initial - math.pi / 2, "-90°"), (joint.initial + math.pi / 2, "+90°")]
        named = [(v, "plan") for v in _named_values(constraints, joint)
                 if joint.limit is None or joint.limit[0] - _SAME <= v <= joint.limit[1] + _SAME]
        seen = [joint.initial]
        for value, why in ends + named:
            if any(abs(value - s) <= _SAME for s in seen):
                continue
            seen.append(value)
            poses.append(Pose(f"{_fmt(joint, value)} ({why})", {joint.name: float(value)}))
    return poses[:MAX_POSES]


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


def posed_composite(app: Any, asset_id: str, version: int, poses: Sequence[Pose],
                    size: int = POSE_SIZE) -> ImagePart | None:
    """The posed tiles (front and right view of each pose) in one captioned grid, or None."""
    from adsl.render.grid import compose_grid

    if not poses:
        return None
    images, captions = [], []
    # Two views of each pose while that fits in one row; past two poses, the side view alone,
    # where hinges show their angle and slides their travel.
    views = POSE_VIEWS if len(poses) <= 2 else POSE_VIEWS[1:]
    for pose in poses:
        rendered = app.render(asset_id, version, views=4, size=size, joint_values=pose.values, composite=False)
        for k in views:
            images.append(_load(rendered.files[k]))
            captions.append(f"{pose.label} {'front' if k == 0 else 'right'}")
    return _png_part(compose_grid(_Captioned(images, captions), columns=min(4, len(images))))


def _foreground_box(image: np.ndarray, background: np.ndarray, threshold: float = 24.0) -> tuple[int, int, int, int]:
    """(top, bottom, left, right) of the pixels that differ from ``background``; the whole image if none."""
    diff = np.abs(image.astype(np.int16) - background.astype(np.int16)).max(axis=2) > threshold
    rows, cols = np.flatnonzero(diff.any(axis=1)), np.flatnonzero(diff.any(axis=0))
    h, w = diff.shape
    if diff.sum() < 0.002 * h * w or not len(rows):
        return 0, h, 0, w
    margin = max(2, round(0.04 * max(rows[-1] - rows[0], cols[-1] - cols[0])))
    return (max(0, rows[0] - margin), min(h, rows[-1] + 1 + margin),
            max(0, cols[0] - margin), min(w, cols[-1] + 1 + margin))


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
    canvas[y:y + h, x:x + w] = image
    out = Image.fromarray(canvas).resize((max(1, round(height * aspect)), height), Image.LANCZOS)
    return np.asarray(out)


def reference_pair(reference: ImagePart, view_png: Any, mask_png: Any, view: int,
                   height: int = PAIR_HEIGHT) -> ImagePart:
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
        "that view cropped to the asset beside the reference, cropped alike.")
