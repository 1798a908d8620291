"""Solids made from 2D profiles: extrude, revolve (a lathe), hull, and the leaf record they share.

Each solid is one leaf of the asset tree, like a primitive: its node holds a
:class:`ProfileSolid`, an immutable :class:`adsl.leaves.AffineLeaf` (the leaf
protocol of :mod:`adsl.asset`: ``xform``, ``matrix``, ``support``, ``bounds``,
``transformed``, ``template``), so bounds, anchors, layouts, booleans, checks,
rendering and exports treat it like any other solid. Its mesh is built in a
canonical frame (the profile's plane is xy, the solid's axis is +z) once per
tolerance and shared by every transformed copy.

Bounds are exact: a full revolution's support comes from its profile
analytically; every other solid's from its evaluated mesh at the default
tolerance (whose flat and straight parts are exact).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from manifold3d import Error, Manifold

from adsl.asset import Asset
from adsl.axes import alpha01, as_vec3, color3, finite, is_number, parse_axis, positive, rotation3
from adsl.booleans import _boolean, _operands
from adsl.curves import point_array
from adsl.errors import DslArgumentError, DslTypeError, GeometryError
from adsl.leaves import AffineLeaf
from adsl.meshes import mesh_arrays
from adsl.profiles import Profile, as_profile, offset_profile, polygon, profile_union
from adsl.tessellation import DEFAULT_TOLERANCE, check_resolution, circle_segments

__all__ = ["MeshBody", "ProfileSolid", "SolidLeaf", "extrude", "hull", "placement", "revolve", "shell_profile"]


class MeshBody:
    """The canonical-frame solid behind a ProfileSolid: built per tolerance, cached."""

    def __init__(
        self,
        func: str,
        build: Callable[[float], tuple[Manifold, float]],
        support: Callable[[np.ndarray], np.ndarray] | None = None,
    ) -> None:
        self.func = func
        self.build = build
        self.custom_support = support
        self.cache: dict[float, tuple] = {}
        # What :mod:`adsl.rounding` rounds exactly in 2D: (profile, height) of a straight
        # prism centred on z = 0, or the (r, z) profile of a full revolution.
        self.prism: tuple[Profile, float] | None = None
        self.lathe: Profile | None = None

    def template(self, tolerance: float):
        """(vertices, faces, deviation, manifold), canonical frame."""
        out = self.cache.get(tolerance)
        if out is None:
            man, deviation = self.build(tolerance)
            status = man.status()
            if status != Error.NoError or man.is_empty():
                raise GeometryError(
                    f"{self.func}: the geometry kernel could not build this solid "
                    f"({'empty result' if status == Error.NoError else status.name}); check the profile "
                    f"and the numbers given",
                    status=status.name,
                )
            v, f = mesh_arrays(man)
            out = (v, f, float(deviation), man)
            self.cache[tolerance] = out
        return out

    def support(self, dirs: np.ndarray) -> np.ndarray:
        """Support points for ``(k, 3)`` canonical-frame directions."""
        if self.custom_support is not None:
            return self.custom_support(dirs)
        return vertex_support(self.template(DEFAULT_TOLERANCE)[0], dirs)


def vertex_support(v: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Support points of the vertex set ``v`` (ties: the middle of the extreme vertices)."""
    proj = v @ dirs.T  # (n, k)
    best = proj.max(axis=0)
    scale = np.maximum(1.0, np.abs(proj).max(axis=0))
    out = np.empty((dirs.shape[0], 3))
    for j in range(dirs.shape[0]):  # the ties are few: pick them per direction, not as an (n, k, 3) mask
        tied = v[proj[:, j] >= best[j] - 1e-9 * scale[j]]
        out[j] = (tied.min(axis=0) + tied.max(axis=0)) / 2
    return out


@dataclass(frozen=True, eq=False)
class ProfileSolid(AffineLeaf):
    """One profile solid: ``world = xform @ local_matrix @ canonical`` (read-only)."""

    kind: str
    params: Mapping[str, Any]
    xform: np.ndarray
    matrix: np.ndarray
    local_matrix: np.ndarray
    color: tuple[float, float, float]
    alpha: float | None
    body: MeshBody

    def transformed(self, m: np.ndarray) -> ProfileSolid:
        xform, matrix = m @ self.xform, m @ self.matrix
        xform.setflags(write=False)
        matrix.setflags(write=False)
        return ProfileSolid(self.kind, self.params, xform, matrix, self.local_matrix, self.color, self.alpha, self.body)

    def template(self, tolerance: float):
        return self.body.template(tolerance)

    def describe(self) -> str:
        bits = [
            f"{k}={v:g}" if isinstance(v, float) else f"{k}={v!r}"
            for k, v in self.params.items()
            if isinstance(v, (int, float, str)) and not isinstance(v, bool)
        ]
        if not np.allclose(self.xform, np.eye(4)):
            bits.append("transformed")
        return ", ".join(bits)

    def support(self, directions: np.ndarray, pose: np.ndarray | None = None):
        a = self.matrix if pose is None else pose @ self.matrix
        lin, t = a[:3, :3], a[:3, 3]
        pts = self.body.support(directions @ lin) @ lin.T + t
        return np.einsum("ij,ij->i", pts, directions), pts

    def bounds(self, pose: np.ndarray | None = None) -> np.ndarray:
        vals, _ = self.support(_BOX_DIRS, pose)
        return np.stack([-vals[3:], vals[:3]])

    def surface_scale(self, pose: np.ndarray | None = None) -> float:
        a = self.matrix if pose is None else pose @ self.matrix
        return float(np.linalg.norm(a[:3, :3], 2))


_BOX_DIRS = np.vstack([np.eye(3), -np.eye(3)])


class SolidLeaf(Asset):
    """An Asset holding one profile solid (``kind`` is ``'extrude'``, ``'revolve'``, ``'loft'`` or ``'sweep'``)."""

    def __init__(
        self,
        kind: str,
        params: dict,
        body: MeshBody,
        local: np.ndarray,
        color: Any,
        alpha: Any,
        func: str,
        material: str | None = None,
    ) -> None:
        super().__init__(label=func[:1].upper() + func[1:], material=material)
        eye = np.eye(4)
        eye.setflags(write=False)
        local = np.array(local, dtype=np.float64)
        local.setflags(write=False)
        self._set_leaf(
            ProfileSolid(
                kind,
                MappingProxyType(params),
                eye,
                local,
                local,
                color3(color, "color", func),
                alpha01(alpha, "alpha", func),
                body,
            )
        )
        body.template(DEFAULT_TOLERANCE)  # built now, so a bad solid fails at the call that made it


# -- placement -----------------------------------------------------------------------
def placement(center: Any, axis: Any, func: str) -> np.ndarray:
    """4x4 taking the canonical frame (axis +z at the origin) to ``center``
    and ``axis`` by the shortest rotation (``'-z'``: half a turn about x)."""
    c = as_vec3(center, "center", func)
    u = parse_axis(axis, "axis", func)
    m = np.eye(4)
    z = np.array([0.0, 0.0, 1.0])
    if u @ z > 1 - 1e-15:
        pass
    elif u @ z < -1 + 1e-15:
        m[:3, :3] = np.diag([1.0, -1.0, -1.0])
    else:
        k = np.cross(z, u)
        m[:3, :3] = rotation3(k / np.linalg.norm(k), math.degrees(math.acos(float(np.clip(u @ z, -1, 1)))))
    m[:3, 3] = c
    return m


def _segments(radius: float, tolerance: float, resolution: int | None = None) -> int:
    """Segments per turn about the axis for a solid reaching ``radius`` from it."""
    return circle_segments(radius, tolerance, resolution)


# -- walls -----------------------------------------------------------------------------
def shell_profile(curve: Any, wall: float, func: str, *, axis_closes: bool) -> Profile:
    """The uniform wall of thickness ``wall`` inside an open curve (a list of points).

    The curve is closed into a region by straight edges: for a lathe
    (``axis_closes``) through the axis, which closes the solid where an end
    lies on it; otherwise by the chord from its last point to its first. A
    curve whose first and last points coincide is closed already. The wall
    lies inside that region along the curve; the closing edges stay open.
    """
    w = positive(wall, "wall", func)
    c = point_array(curve, func, "profile", minimum=2)
    scale = max(1e-300, float(np.ptp(c, axis=0).max()))
    closed = bool(len(c) > 3 and np.linalg.norm(c[0] - c[-1]) <= 1e-12 * scale)
    if closed:
        region = polygon(c, (), func, "profile")
        return _hollow(region, region, w, func)
    ends = [c[-1]]
    if axis_closes:
        on_axis = np.abs(c[[0, -1], 0]) <= 1e-9 * scale
        ends = ([] if on_axis[1] else [np.array([0.0, c[-1, 1]])]) + ([] if on_axis[0] else [np.array([0.0, c[0, 1]])])
        ring = np.vstack([c, *ends]) if ends else c
    else:
        ring = c
    if len(ring) < 3:
        raise DslArgumentError(
            f"{func}: wall= needs a curve that encloses a region with its closing edge, got the "
            f"{len(c)}-point line {c.tolist()}; give at least 3 points"
        )
    try:
        region = polygon(ring, (), func, "profile")
    except DslArgumentError as exc:
        how = "the axis" if axis_closes else "the straight chord from its last point to its first"
        raise DslArgumentError(
            f"{exc}. (With wall=, the curve is closed through {how}; the closed outline must not cross itself.)"
        ) from None
    # Regions beyond the closing edges keep the inner offset from sealing them.
    n = len(ring)
    sign = 1.0 if _ccw(ring) else -1.0
    beyond, openings = [], []
    for k in range(len(c) - 1, n):  # closing edges: ring[k] -> ring[k + 1]
        a, b = ring[k], ring[(k + 1) % n]
        edge = b - a
        length = float(np.linalg.norm(edge))
        if length <= 1e-12 * scale:
            continue
        out = sign * np.array([edge[1], -edge[0]]) / length  # outward normal of a CCW outline
        along = edge / length * 3 * w
        beyond.append(
            polygon([a - along, b + along, b + along + out * 3 * w, a - along + out * 3 * w], (), func, "profile")
        )
        if not (axis_closes and max(abs(a[0]), abs(b[0])) <= 1e-9 * scale):
            openings.append(beyond[-1])  # an open end (a rim, a chord), not the axis
    hollow = _hollow(region, profile_union(region, *beyond), w, func)
    _check_open_cavity(region, profile_union(region, *beyond), openings, w, func)
    return hollow


def _check_open_cavity(region: Profile, extended: Profile, openings: list[Profile], w: float, func: str) -> None:
    """Refuse a wall that closes the inside off from the open end somewhere
    (a narrow neck filled solid): every part of the cavity must reach an opening."""
    if not openings:
        return
    cavity = offset_profile(extended, -w).cross_section() ^ region.cross_section()
    mouths = profile_union(*openings).cross_section()
    for inside in cavity.decompose():
        if inside.area() <= 1e-12 * max(region.area, 1e-300):
            continue
        if (inside.offset(w * 1e-3) ^ mouths).area() <= 0:
            lo, hi = np.asarray(inside.bounds()).reshape(2, 2)
            raise DslArgumentError(
                f"{func}: wall={w:g} closes the inside off from the open end: the shell is too narrow for "
                f"that wall somewhere between the cavity at ({lo[0]:.4g}..{hi[0]:.4g}, {lo[1]:.4g}.."
                f"{hi[1]:.4g}) and the open end, which would be filled solid; use a wall thinner than "
                f"{'the narrowest radius (a neck)' if func == 'revolve' else 'half the narrowest width'}"
            )


def _ccw(ring: np.ndarray) -> bool:
    x, y = ring[:, 0], ring[:, 1]
    return float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))) > 0


def _hollow(region: Profile, extended: Profile, w: float, func: str) -> Profile:
    lo, hi = region.bounds
    try:
        cavity = offset_profile(extended, -w) & region
    except DslArgumentError:
        cavity = None
    if cavity is None:
        raise DslArgumentError(
            f"{func}: wall={w:g} fills the whole profile (it is {float((hi - lo).min()):g} across at "
            f"most); use a thinner wall, or no wall= for a solid"
        )
    return region - cavity


# -- extrude ------------------------------------------------------------------------------
def _scale2(value: Any, func: str) -> tuple[float, float]:
    if is_number(value):
        s = (finite(value, "scale_top", func),) * 2
    else:
        try:
            s = tuple(float(x) for x in value)
        except (TypeError, ValueError):
            s = ()
        if len(s) != 2 or not all(math.isfinite(x) for x in s):
            raise DslTypeError(f"{func}: scale_top must be a number or two numbers (sx, sy), got {value!r:.80}")
    if min(s) < 0:
        raise DslArgumentError(f"{func}: scale_top must be >= 0 (0 ends in a point), got {value!r}")
    return s


MAX_TWIST = 36_000.0  # degrees: 100 turns; far more would need more divisions than the kernel counts


def extrude(
    profile: Any,
    height: float,
    *,
    scale_top: Any = 1.0,
    twist: float = 0.0,
    center: Any = (0, 0, 0),
    axis: Any = "z",
    wall: float | None = None,
    color: Any = (1, 1, 1),
    alpha: float | None = None,
    material: str | None = None,
    resolution: int | None = None,
) -> Asset:
    """A prism: ``profile`` (xy) swept ``height`` along ``axis``, centred on ``center``.

    Parameters
    ----------
    profile : Profile or (n, 2) points
        The cross-section, in the plane perpendicular to ``axis``; its origin
        lies on the axis line through ``center``.
    height : float, scene units
        Length along ``axis``; the solid spans ``center -/+ axis * height / 2``.
    scale_top : float or (sx, sy)
        Size of the top section relative to the bottom (0: a point, a pyramid).
    twist : float, degrees
        Rotation of the top section about the axis, right-handed.
    axis : signed axis name or vector
        The profile's +z; the profile turns with the shortest rotation from +z.
    wall : float, optional
        Make a shell of this thickness from an open curve ``profile`` (a list of
        points), inside the curve and its closing chord, open along the chord.
    resolution : int, optional
        Divisions per full turn of ``twist`` (default: from the profile's reach
        and the chord tolerance); the profile's own curves follow their sizes.
    """
    f = "extrude"
    res = check_resolution(resolution, f)
    h = positive(height, "height", f)
    st = _scale2(scale_top, f)
    tw = finite(twist, "twist", f)
    if abs(tw) > MAX_TWIST:
        raise DslArgumentError(
            f"{f}: twist must be within +-{MAX_TWIST:g} degrees ({MAX_TWIST / 360:g} turns), got {tw:g}"
        )
    prof = as_profile(profile, f) if wall is None else _wall_profile(profile, wall, f, axis_closes=False)
    lo, hi = prof.bounds
    reach = float(np.abs(np.stack([lo, hi])).max())

    def build(tolerance: float) -> tuple[Manifold, float]:
        n = _segments(reach, tolerance, res)
        divisions = 0 if tw == 0 else math.ceil(abs(tw) / (360.0 / n))
        section = prof.cross_section(tolerance)
        if tw:  # short edges, so the twisted sides stay close to the true helicoid
            section = _subdivided(section, reach * 2 * math.pi / n)
        man = Manifold.extrude(section, h, divisions, tw, st).translate((0, 0, -h / 2))
        dev = prof.deviation(tolerance) * max(1.0, *st)
        if tw:
            dev = max(dev, reach * (1 - math.cos(math.pi / n)))
        return man, dev

    params = {"height": h, "scale_top": st[0] if st[0] == st[1] else list(st), "twist": tw, "profile": prof.describe()}
    if res is not None:
        params["resolution"] = res
    if wall is not None:
        params["wall"] = float(wall)
    body = MeshBody(f, build)
    if tw == 0 and st == (1.0, 1.0):
        body.prism = (prof, h)
    return SolidLeaf("extrude", params, body, placement(center, axis, f), color, alpha, f, material)


def _subdivided(section, longest: float):
    from manifold3d import CrossSection

    out = []
    for c in section.to_polygons():
        c = np.asarray(c, dtype=np.float64)
        nxt = np.roll(c, -1, axis=0)
        pieces = np.maximum(1, np.ceil(np.linalg.norm(nxt - c, axis=1) / longest)).astype(int)
        t = np.concatenate([np.arange(k) / k for k in pieces])
        i = np.repeat(np.arange(len(c)), pieces)
        out.append(c[i] + t[:, None] * (nxt[i] - c[i]))
    return CrossSection(out)


def _wall_profile(profile: Any, wall: Any, func: str, *, axis_closes: bool) -> Profile:
    if isinstance(profile, Profile):  # a closed region: hollow it all round
        w = positive(wall, "wall", func)
        return _hollow(profile, profile, w, func)
    return shell_profile(profile, wall, func, axis_closes=axis_closes)


# -- revolve --------------------------------------------------------------------------------
def revolve(
    profile: Any,
    *,
    angle: float = 360.0,
    center: Any = (0, 0, 0),
    axis: Any = "z",
    wall: float | None = None,
    color: Any = (1, 1, 1),
    alpha: float | None = None,
    material: str | None = None,
    resolution: int | None = None,
) -> Asset:
    """A lathe: ``profile`` in the (r, z) half-plane turned ``angle`` degrees about ``axis``.

    Parameters
    ----------
    profile : Profile or (n, 2) points
        ``(r, z)`` with ``r >= 0`` the distance from the axis and ``z`` the
        height along it from ``center``. Points on the axis close the solid
        there; a profile with an inner wall makes a hollow vessel.
    angle : float, degrees
        In (0, 360]; a partial turn starts at the local +x side and turns
        right-handed about ``axis``.
    wall : float, optional
        From an open curve (a list of points, e.g. ``spline_points(...)``)
        make a shell of this thickness inside it: the curve is the outer
        surface, an end on the axis is closed, an end off it is an open rim.
    resolution : int, optional
        Segments per full turn about the axis (a multiple of 4, 8..1024);
        default: enough for the chord tolerance at the widest radius.
    """
    f = "revolve"
    res = check_resolution(resolution, f)
    a = finite(angle, "angle", f)
    if not 0 < a <= 360:
        raise DslArgumentError(f"{f}: angle must be in (0, 360] degrees, got {angle!r}")
    if not isinstance(profile, Profile):
        _check_half_plane(point_array(profile, f, "profile", minimum=2 if wall is not None else 3), f)
    prof = as_profile(profile, f) if wall is None else _wall_profile(profile, wall, f, axis_closes=True)
    lo, hi = prof.bounds
    scale = max(1e-300, float((hi - lo).max()))
    if lo[0] < -1e-9 * scale:
        raise DslArgumentError(
            f"{f}: the profile crosses the axis (it reaches r = {lo[0]:.6g}); a revolve profile lies "
            f"in the (r, z) half-plane with r >= 0 (r is the distance from the axis): move it to r >= 0"
        )
    if hi[0] <= 1e-9 * scale:
        raise DslArgumentError(f"{f}: the profile lies on the axis (r = 0 everywhere): it has no volume")
    outline = np.vstack(prof.contours())

    def build(tolerance: float) -> tuple[Manifold, float]:
        n = _segments(float(hi[0]), tolerance, res)
        man = Manifold.revolve(prof.cross_section(tolerance), n, a)
        return man, max(prof.deviation(tolerance), float(hi[0]) * (1 - math.cos(math.pi / n)))

    def support(dirs: np.ndarray) -> np.ndarray:
        # a surface of revolution: h(d) = max over profile points of r |d_xy| + z d_z
        rho = np.linalg.norm(dirs[:, :2], axis=1)
        vals = outline[:, :1] * rho[None, :] + outline[:, 1:] * dirs[None, :, 2]
        best = vals.max(axis=0)
        near = vals >= best - 1e-9 * np.maximum(1.0, np.abs(vals).max(axis=0))
        r = np.where(near, outline[:, :1], np.nan)
        z = np.where(near, outline[:, 1:], np.nan)
        r_mid = (np.nanmin(r, axis=0) + np.nanmax(r, axis=0)) / 2
        z_mid = (np.nanmin(z, axis=0) + np.nanmax(z, axis=0)) / 2
        unit = np.where(rho[:, None] > 1e-12, dirs[:, :2] / np.maximum(rho, 1e-300)[:, None], 0.0)
        return np.column_stack([unit * r_mid[:, None], z_mid])

    params = {"angle": a, "profile": prof.describe()}
    if res is not None:
        params["resolution"] = res
    if wall is not None:
        params["wall"] = float(wall)
    body = MeshBody(f, build, support if a == 360 else None)
    if a == 360:
        body.lathe = prof
    return SolidLeaf("revolve", params, body, placement(center, axis, f), color, alpha, f, material)


def _check_half_plane(pts: np.ndarray, func: str) -> None:
    scale = max(1e-300, float(np.ptp(pts, axis=0).max()))
    bad = np.flatnonzero(pts[:, 0] < -1e-9 * scale)
    if len(bad):
        i = int(bad[0])
        raise DslArgumentError(
            f"{func}: profile[{i}] = {tuple(pts[i].tolist())} has r < 0; a revolve profile lies in the "
            f"(r, z) half-plane with r >= 0 (r is the distance from the axis, z the height along it)"
        )


# -- hull --------------------------------------------------------------------------------------
def hull(*shapes: Asset) -> Asset:
    """One solid: the convex hull of every shape (parts ``op_0``, ``op_1``, ...), like a boolean."""
    ops = _operands("hull", shapes, 1)
    return _boolean("hull", [(f"op_{i}", s) for i, s in enumerate(ops)])
