"""Smooth shading with sharp creases: corner normals follow the true surface
on curves, stay flat on faces and split at edges; the renderer uses them and
its images of coarse meshes come closer to a fine mesh's than flat shading."""

from __future__ import annotations

import numpy as np
import pytest

from adsl import *
from adsl.evaluate import evaluate
from adsl.shading import CREASE_DEGREES, corner_normals, split_by_normals

# slow: renders
pytestmark = pytest.mark.slow


def _mesh(shape, tolerance=0.005):
    part = evaluate(shape, tolerance).parts[0]
    return part.vertices, part.faces


def _angle(a, b):
    return np.degrees(np.arccos(np.clip(np.einsum("...k,...k->...", a, b), -1, 1)))


def test_a_box_keeps_its_faces_flat_and_its_edges_sharp():
    v, f = _mesh(Cube((1, 2, 3)))
    n = corner_normals(v, f)
    face = np.cross(v[f][:, 1] - v[f][:, 0], v[f][:, 2] - v[f][:, 0])
    face /= np.linalg.norm(face, axis=1, keepdims=True)
    assert _angle(n, face[:, None, :]).max() < 1e-9  # every corner has its own face's normal
    sv, sf, _sn = split_by_normals(v, f)
    assert len(sv) == 24 and np.allclose(sv[sf], v[f])


def test_round_surfaces_get_their_true_normals_and_rims_stay_sharp():
    v, f = _mesh(Cylinder(0.5, height=1.0))
    n = corner_normals(v, f)
    corner = v[f]
    side = np.abs(n[..., 2]) < 1e-9
    radial = corner[..., :2] / np.linalg.norm(corner[..., :2], axis=-1, keepdims=True)
    assert np.allclose(n[side][:, :2], radial[side], atol=1e-12)  # exactly radial on the side
    assert np.allclose(np.abs(n[~side][:, 2]), 1.0)  # the caps flat: the rim is a crease
    for shape, center in [(Sphere(0.3, center=(1, 2, 3)), np.array([1, 2, 3.0])),
                          (Capsule(0.2, height=1.0), None), (Torus(1.0, 0.2), None)]:  # fmt: skip
        v, f = _mesh(shape)
        n = corner_normals(v, f)
        if center is not None:
            true = v[f] - center
        elif shape.kind == "capsule":
            p = v[f]
            true = p - np.stack([np.zeros_like(p[..., 0])] * 2 + [np.clip(p[..., 2], -0.3, 0.3)], axis=-1)
        else:
            p = v[f]
            ring = p.copy()
            ring[..., 2] = 0
            true = p - ring / np.linalg.norm(ring, axis=-1, keepdims=True)
        true /= np.linalg.norm(true, axis=-1, keepdims=True)
        assert _angle(n, true).max() < 2.5, shape  # well within a facet step (7.5 degrees) of the surface


@pytest.mark.parametrize("crease", [10.0, CREASE_DEGREES])
def test_the_crease_angle_decides_what_is_smoothed(crease):
    v, f = _mesh(Cylinder(0.5, height=1.0, resolution=12))  # 30 degrees per facet
    sv, _, _ = split_by_normals(v, f, crease)
    # below a facet step every facet is flat (3 copies of a rim vertex: two facets and the cap); else 2
    assert len(sv) == (3 if crease < 30 else 2) * len(v)


def test_a_sunk_part_split_at_the_floor_keeps_smooth_interpolated_normals():
    from adsl.render._scene import split_at_height

    v, f = _mesh(Sphere(0.3))
    tri = v[f].astype(np.float32)
    n = corner_normals(v, f).astype(np.float32)
    pieces, normals, _below = split_at_height(tri, n, 0.05)
    assert normals.shape == pieces.shape
    true = pieces / np.linalg.norm(pieces, axis=-1, keepdims=True)
    assert _angle(normals, true).max() < 3.0  # cut corners interpolate between their ends
    assert np.allclose(np.linalg.norm(normals, axis=-1), 1, atol=1e-5)


def test_rendered_curves_come_closer_to_the_fine_mesh_than_flat_shading(monkeypatch):
    import adsl.render._scene as scene_module
    from adsl.render import render_views

    shapes = Asset("Round")
    shapes.attach_part("can", Cylinder(0.3, height=0.6, center=(-0.35, 0, 0.3)))
    shapes.attach_part("ball", Sphere(0.3, center=(0.35, 0, 0.3)))

    def image(tolerance):
        views = render_views(evaluate(shapes, tolerance), views=1, size=160, elevation=20)
        return np.asarray(views.images[0], dtype=float)[..., :3]

    def error():
        coarse, fine = image(0.005), image(0.0008)
        on = fine.mean(axis=2) < 240
        return np.abs(coarse - fine).mean(axis=2)[on].mean()

    smooth = error()

    def flat(v, f, *args, **kwargs):
        face = np.cross(v[f][:, 1] - v[f][:, 0], v[f][:, 2] - v[f][:, 0])
        return np.repeat((face / np.linalg.norm(face, axis=1, keepdims=True))[:, None], 3, axis=1)

    monkeypatch.setattr(scene_module, "corner_normals", flat)
    assert smooth < 0.75 * error()


def _cone_side_error(shape, slope: float) -> np.ndarray:
    """Angle (deg) between each corner normal on a cone's side and the true cone normal there."""
    p = evaluate(shape).parts[0]
    tri = p.vertices[p.faces]
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    fn /= np.linalg.norm(fn, axis=1, keepdims=True)
    side = np.abs(np.arcsin(fn[:, 2]) - slope) < np.radians(1)
    pts = tri[side]
    radial = pts[..., :2] / np.linalg.norm(pts[..., :2], axis=-1, keepdims=True)
    true = np.concatenate([radial * np.cos(slope), np.full(pts.shape[:2] + (1,), np.sin(slope))], axis=-1)
    got = corner_normals(p.vertices, p.faces, seams=p.kind == "boolean")[side]
    return np.degrees(np.arccos(np.clip(np.einsum("ijk,ijk->ij", got, true), -1, 1)))


def test_rods_unioned_through_a_cone_leave_no_pleats_and_a_sharp_seam():
    # The seam's vertices lie inside the cone's flat facets; before, the rods' faces (20-35 deg off)
    # were averaged into them and the long facet triangles carried the bend to the rim (up to 15.6 deg).
    cone = Cone(0.2, 0.1, height=0.3, center=(0, 0, 0.15), resolution=48)
    rods = [
        Cylinder(0.01, height=0.4, center=(0.13 * np.cos(a), 0.13 * np.sin(a), 0.2))
        for a in np.linspace(0, 2 * np.pi, 9)[:-1]
    ]
    union = boolean_union(cone, *rods)
    err = _cone_side_error(union, np.arctan(1 / 3))
    step = 360 / 48
    assert err.max() < 0.6 * step  # within the facets' own interpolation error (half a step)
    part = evaluate(union).parts[0]  # without the seam rule the pleats are back
    saved = corner_normals(part.vertices, part.faces, seams=True)
    assert not np.allclose(saved, corner_normals(part.vertices, part.faces))
    # a bare cone is as good: the seam rule changes nothing where there is no seam
    assert _cone_side_error(cone, np.arctan(1 / 3)).max() < 1e-4


def test_a_point_in_the_middle_of_a_straight_profile_edge_stays_smooth():
    plain = revolve([(0, 0), (0.2, 0), (0.1, 0.3), (0, 0.3)], resolution=64)
    split = revolve([(0, 0), (0.2, 0), (0.15, 0.15), (0.1, 0.3), (0, 0.3)], resolution=64)
    for shape in (plain, split):
        assert _cone_side_error(shape, np.arctan(1 / 3)).max() < 1e-4


def test_a_coarse_sweep_keeps_its_rounded_corners_smooth():
    # a handle's rounded-rectangle section at 12 segments per turn: 30-degree steps from its flat sides.
    # Only a boolean's mesh gets the seam rule; with it here, every vertex where a flat side meets an
    # arc would split into two normals (540 GLB vertices instead of 304: a crease along the handle)
    path = [(0, 0, 0), (0.05, 0, 0.02), (0.08, 0, 0.06), (0.05, 0, 0.1), (0, 0, 0.12)]
    v, f = _mesh(sweep(Rectangle((0.012, 0.02), radius=0.005), spline_points(path)))
    plain, with_seams = (len(split_by_normals(v, f, seams=s)[0]) for s in (False, True))
    assert plain < 1.2 * len(v) < with_seams  # only the two end caps' rims split
