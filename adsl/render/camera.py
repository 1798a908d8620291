"""Orbit cameras and the one framing shared by every view of an asset.

Convention (the renderer and its tests rely on it):

* view 0 looks from the front: the camera sits on the ``-y`` side looking
  toward ``+y`` with ``+z`` up, so ``+x`` is to the right of the image;
* view ``k`` of ``n`` orbits counter-clockwise seen from above by
  ``360/n * k`` degrees, so with 8 views view 2 looks from ``+x`` (``+y`` on
  the right) and view 4 from ``+y`` (``+x`` on the left);
* ``elevation`` (degrees) lifts the camera above the horizon.

Pure numpy: nothing here needs OpenGL.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from adsl.errors import DslArgumentError

__all__ = ["Framing", "frame_points", "orbit_azimuths", "orbit_direction", "look_at", "orbit_pose"]

#: Vertical (and, for square images, horizontal) field of view, degrees.
DEFAULT_YFOV = 35.0
#: Extra room around the bounding sphere, as a factor on its radius.
DEFAULT_MARGIN = 1.06


@dataclass(frozen=True)
class Framing:
    """Where every camera of one render call looks and from how far.

    All views share ``center``, ``distance`` and ``yfov``, so one scene unit
    has the same size in every view. ``radius`` bounds what is framed (a
    sphere around ``center``); ``reach``, when set, bounds everything drawn
    (a zoomed framing shows more than it frames, and the near plane cuts
    away what lies in front of the framed parts); together they set the
    clipping planes.
    """

    center: np.ndarray  # (3,) float, scene units
    radius: float  # scene units
    distance: float  # camera to center, scene units
    yfov: float  # radians
    reach: float | None = None  # scene units; None: the same as radius

    @property
    def drawn_radius(self) -> float:
        return self.radius if self.reach is None else max(self.radius, self.reach)

    @property
    def znear(self) -> float:
        if self.reach is not None:  # zoomed: cut away what lies between the camera and the framed parts
            return max(self.distance - 1.05 * self.radius, self.distance * 1e-3)
        return max(0.5 * (self.distance - self.radius), self.distance * 1e-3)

    @property
    def zfar(self) -> float:
        return self.distance + 1.5 * self.drawn_radius


def frame_points(
    points: np.ndarray,
    directions: np.ndarray | None = None,
    *,
    yfov_deg: float = DEFAULT_YFOV,
    margin: float = DEFAULT_MARGIN,
) -> Framing:
    """One framing that shows all ``(n, 3)`` points from every view direction.

    The cameras look at the centre of the points' box from ``directions``
    (unit vectors toward the camera; default: from anywhere, which frames the
    bounding sphere). The distance is the smallest that keeps every point
    inside the field of view of every listed view, with ``margin`` to spare,
    and never inside the bounding sphere.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if not len(pts) or not np.isfinite(pts).all():
        raise DslArgumentError("frame_points: need at least one finite point")
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    center = (lo + hi) / 2.0
    rel = pts - center
    radius = float(np.sqrt((rel**2).sum(axis=1).max()))
    # A single point or a degenerate sliver still needs a visible extent.
    radius = max(radius, 1e-6, 1e-3 * float(np.abs(center).max(initial=0.0)))
    yfov = math.radians(yfov_deg)
    tan_half = math.tan(yfov / 2.0) / margin
    # Any direction: the cone tangent to the sphere, sin(fov/2) = r / d.
    distance = margin * radius / math.sin(yfov / 2.0)
    if directions is not None:
        fit = 0.0
        for u in np.asarray(directions, dtype=np.float64).reshape(-1, 3):
            pose = look_at(u, np.zeros(3))
            right, up = pose[:3, 0], pose[:3, 1]
            # A point at depth (d - rel.u) with offsets (x, y) stays in view
            # when max(|x|, |y|) <= tan_half * depth, i.e. d >= this:
            need = np.maximum(np.abs(rel @ right), np.abs(rel @ up)) / tan_half + rel @ u
            fit = max(fit, float(need.max()))
        distance = min(distance, max(fit, 1.1 * radius))
    return Framing(center=center, radius=radius, distance=distance, yfov=yfov)


def orbit_azimuths(views: int) -> list[float]:
    """Azimuths in degrees for ``views`` evenly spaced views, starting at 0."""
    return [360.0 * k / views for k in range(views)]


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """4x4 camera-to-world pose looking from ``eye`` at ``target``.

    OpenGL cameras look down their local ``-z`` with ``+y`` up.
    """
    eye = np.asarray(eye, dtype=np.float64)
    back = eye - np.asarray(target, dtype=np.float64)
    back /= np.linalg.norm(back)
    right = np.cross(np.asarray(up, dtype=np.float64), back)
    norm = np.linalg.norm(right)
    if norm < 1e-9:  # looking straight down or up: any right vector works
        right = np.array([1.0, 0.0, 0.0])
    else:
        right /= norm
    true_up = np.cross(back, right)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = right, true_up, back, eye
    return pose


def orbit_direction(azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """Unit vector from the target toward the camera.

    Azimuth 0 is the ``-y`` side; positive azimuth turns counter-clockwise
    seen from above (toward ``+x``).
    """
    a, e = math.radians(azimuth_deg), math.radians(elevation_deg)
    return np.array([math.cos(e) * math.sin(a), -math.cos(e) * math.cos(a), math.sin(e)])


def orbit_pose(framing: Framing, azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """Camera pose for one view of ``framing``."""
    eye = framing.center + framing.distance * orbit_direction(azimuth_deg, elevation_deg)
    return look_at(eye, framing.center)
