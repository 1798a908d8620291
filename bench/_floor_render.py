"""The bare floor for ``bench_main_job.py``: a plain pyrender turntable, cold.

    python bench/_floor_render.py MESHES.npz SIZE OUT_DIR

Loads the meshes, cameras and lights that the bench saved, draws 8 shaded
views with directional shadows and writes ``OUT_DIR/view_k.png``. It imports
neither adsl nor trimesh itself (pyrender does import trimesh: that is part
of the floor).
"""

import os
import sys

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np

if not hasattr(np, "infty"):  # pyrender still spells it the numpy 1 way
    np.infty = np.inf

import pyrender
from PIL import Image


def flat(tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(m, 3, 3) corners -> non-indexed positions and the face normal repeated per corner."""
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)
    return tri.reshape(-1, 3), np.repeat(n, 3, axis=0)


def main() -> None:
    path, size, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    data = np.load(path)
    scene = pyrender.Scene(bg_color=[1.0, 1.0, 1.0, 1.0], ambient_light=[0.3, 0.3, 0.3])
    for i, rgba in enumerate(data["rgba"]):
        tri = data[f"v{i}"][data[f"f{i}"]].astype(np.float32)
        positions, normals = flat(tri)
        material = pyrender.MetallicRoughnessMaterial(
            baseColorFactor=rgba,
            metallicFactor=0.0,
            roughnessFactor=0.8,
            alphaMode="BLEND" if rgba[3] < 1 else "OPAQUE",
        )
        scene.add(pyrender.Mesh([pyrender.Primitive(positions=positions, normals=normals, mode=4, material=material)]))
    z, radius = data["ground"]
    angles = np.linspace(0.0, 2 * np.pi, 97)
    rim = np.stack([radius * np.cos(angles), radius * np.sin(angles), np.full(97, z)], axis=1)
    hub = np.array([0.0, 0.0, z])
    disk = np.stack([np.broadcast_to(hub, (96, 3)), rim[:-1], rim[1:]], axis=1).astype(np.float32)
    positions, normals = flat(disk)
    ground = pyrender.MetallicRoughnessMaterial(
        baseColorFactor=[0.85, 0.85, 0.85, 1.0], metallicFactor=0.0, roughnessFactor=1.0
    )
    scene.add(pyrender.Mesh([pyrender.Primitive(positions=positions, normals=normals, mode=4, material=ground)]))
    yfov, znear, zfar = data["lens"]
    camera = scene.add(pyrender.PerspectiveCamera(yfov=float(yfov), znear=float(znear), zfar=float(zfar)))
    key = scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=2.4))
    fill = scene.add(pyrender.PointLight(color=np.ones(3), intensity=10.0))
    renderer = pyrender.OffscreenRenderer(size, size)
    os.makedirs(out, exist_ok=True)
    for k, (pose, key_pose) in enumerate(zip(data["cameras"], data["keys"], strict=True)):
        scene.set_pose(camera, pose)
        scene.set_pose(key, key_pose)
        scene.set_pose(fill, pose)
        color, _ = renderer.render(scene, flags=pyrender.RenderFlags.SHADOWS_DIRECTIONAL)
        Image.fromarray(color).save(os.path.join(out, f"view_{k}.png"))
    renderer.delete()


if __name__ == "__main__":
    main()
