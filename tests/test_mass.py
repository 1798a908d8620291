"""Mass properties of closed meshes: the closed forms, and trimesh's answer, under any placement."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from trimesh.triangles import mass_properties as trimesh_mass_properties

from adsl.mass import mass_properties

SHAPES = {
    "box": lambda: trimesh.creation.box((0.3, 0.5, 1.1)),
    "ball": lambda: trimesh.creation.icosphere(3, radius=0.4),
    "ring": lambda: trimesh.creation.annulus(0.2, 0.5, 0.1),
    "rod": lambda: trimesh.creation.cylinder(0.05, 2.0, sections=48),
}


def test_a_box_has_the_textbook_inertia():
    a, b, c = 0.3, 0.5, 1.1
    props = mass_properties(trimesh.creation.box((a, b, c)).triangles, density=7850.0)
    m = 7850.0 * a * b * c
    assert props.volume == pytest.approx(a * b * c) and props.mass == pytest.approx(m)
    assert np.allclose(props.center, 0.0, atol=1e-12)
    expected = np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * m / 12.0
    assert np.allclose(props.inertia, expected, rtol=1e-12, atol=1e-15)


@settings(max_examples=40, deadline=None)
@given(
    shape=st.sampled_from(sorted(SHAPES)),
    seed=st.integers(0, 2**31 - 1),
    shift=st.floats(-50.0, 50.0),
    density=st.floats(1.0, 2e4),
)
@pytest.mark.slow
def test_matches_trimesh_anywhere(shape, seed, shift, density):
    mesh = SHAPES[shape]()
    pose = trimesh.transformations.random_rotation_matrix(np.random.default_rng(seed).random(3))
    pose[:3, 3] = shift
    mesh.apply_transform(pose)
    ours, theirs = mass_properties(mesh.triangles, density), trimesh_mass_properties(mesh.triangles, density=density)
    assert ours.volume == pytest.approx(theirs.volume, rel=1e-9)
    assert np.allclose(ours.center, theirs.center_mass, rtol=1e-9, atol=1e-9)
    scale = np.abs(theirs.inertia).max()
    assert np.allclose(ours.inertia, theirs.inertia, rtol=1e-7, atol=1e-9 * scale)


def test_a_ball_far_from_the_origin_keeps_its_precision():
    ball = trimesh.creation.icosphere(4, radius=0.01)
    near = mass_properties(ball.triangles)
    far = mass_properties(ball.apply_translation((1e4, -2e4, 3e3)).triangles)
    assert far.volume == pytest.approx(near.volume, rel=1e-6)
    assert np.allclose(far.inertia, near.inertia, rtol=1e-5)
    assert np.allclose(far.center, (1e4, -2e4, 3e3), atol=1e-9)
    assert np.allclose(np.diag(near.inertia), 0.4 * near.mass * 1e-4, rtol=5e-3)  # a solid ball: 2/5 m r²
