"""Benchmark: 8-view renders through ``adsl.render`` against a bare pyrender loop.

Run from the repo root::

    python bench/bench_render.py [--repeat 5]
    python bench/bench_render.py --figures docs   # the README figures, no timing

For each asset and image size it times ``render_views`` (validation, framing,
scene building, the GL-thread hop, rendering, read-back) and a bare loop
that draws the *same* pyrender scene, with the same flags and the same
renderer, moving only the camera: the floor for this GPU-less machine.
Times are wall-clock medians over ``--repeat`` warm runs (the first,
cold call, which imports pyrender and compiles shaders, is reported apart).
The box is shared and noisy: compare ratios, not absolute numbers.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np

from adsl.render import render_views
from adsl.render._gl import load_pyrender, run_on_gl_thread
from adsl.render.camera import orbit_azimuths
from adsl.scene import Scene


def table_with_books() -> Scene:
    """The paper's TableWithBooks example, written with the DSL."""
    from adsl.core import Asset, align_anchors, cube, rotate_shape, stack_shapes, translate_shape
    from adsl.evaluate import evaluate

    table = Asset(label="Table")
    top_size, leg_size = (1.0, 0.6, 0.05), (0.08, 0.08, 0.70)
    top = cube(top_size, center=(0.0, 0.0, leg_size[2] + top_size[2] / 2), color=(0.4, 0.2, 0.1))
    table.attach_part("tabletop", top)
    corners = ("left_front", "right_front", "right_back", "left_back")
    for i, corner in enumerate(corners, 1):
        leg = cube(leg_size, color=(0.3, 0.15, 0.07))
        leg = align_anchors(leg, top, anchor=f"{corner}_top", target_anchor=f"{corner}_bottom")
        table.attach_part(f"leg_{i}", leg)
    rng = np.random.default_rng(7)
    books = []
    for _ in range(3):
        book = cube((0.21, 0.29, 0.05), color=(0.6, 0.3, 0.1), alpha=0.8)
        book = translate_shape(book, (rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0))
        books.append(rotate_shape(book, axis="+z", angle=rng.uniform(-15, 15)))
    asset = Asset(label="TableWithBooks")
    asset.attach_part("table", table)
    asset.attach_part(
        "books",
        align_anchors(stack_shapes(books, axis="z"), top, anchor="bottom", target_anchor="top"),
    )
    return evaluate(asset)


def hundred_k() -> Scene:
    """Five 20 480-triangle balls on a plinth: ~102 k triangles."""
    import trimesh

    meshes = {"plinth": trimesh.creation.box((2.2, 0.6, 0.1)).apply_translation((0, 0, 0.05))}
    for i in range(5):
        ball = trimesh.creation.icosphere(subdivisions=5, radius=0.2)
        meshes[f"ball_{i}"] = ball.apply_translation((-0.9 + 0.45 * i, 0, 0.3))
    colors = {f"ball_{i}": (0.2 + 0.15 * i, 0.4, 0.8 - 0.1 * i) for i in range(5)}
    return Scene.from_meshes(meshes, label="Balls100k", colors=colors)


def _bare_loop(ctx, meshes, poses, ground, size):
    """A plain pyrender turntable: the same meshes, lights and flags as ours,
    built straight from trimesh, with our math only for the camera poses."""
    import trimesh

    pyrender = load_pyrender()
    scene = pyrender.Scene(bg_color=[1.0, 1.0, 1.0, 1.0], ambient_light=[0.3, 0.3, 0.3])
    for mesh, rgba in meshes:
        material = pyrender.MetallicRoughnessMaterial(
            baseColorFactor=rgba,
            metallicFactor=0.0,
            roughnessFactor=0.8,
            alphaMode="BLEND" if rgba[3] < 1 else "OPAQUE",
        )
        scene.add(pyrender.Mesh.from_trimesh(mesh, material=material, smooth=False))
    z, radius = ground
    disk = trimesh.creation.cylinder(radius=radius, height=1e-4, sections=96)
    scene.add(pyrender.Mesh.from_trimesh(disk.apply_translation((0, 0, z)), smooth=False))
    camera = scene.add(pyrender.PerspectiveCamera(yfov=np.radians(35.0), znear=0.05, zfar=100.0))
    key = scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=2.4))
    fill = scene.add(pyrender.PointLight(color=np.ones(3), intensity=10.0))
    renderer = ctx.renderer(size, size)
    images = []
    for pose, key_pose in poses:
        scene.set_pose(camera, pose)
        scene.set_pose(key, key_pose)
        scene.set_pose(fill, pose)
        color, _ = renderer.render(scene, flags=pyrender.RenderFlags.SHADOWS_DIRECTIONAL)
        images.append(color)
    ctx.release_buffers()
    return images


def floor(scene: Scene, size: int) -> None:
    """Bare pyrender: trimesh meshes in, 8 shaded views with shadows out."""
    from adsl.render._scene import ground_radii
    from adsl.render.camera import frame_points, look_at, orbit_direction

    meshes = [(p.trimesh(), [*p.color, p.alpha]) for p in scene.parts]
    framing = frame_points(np.vstack([p.vertices for p in scene.parts]))
    poses = []
    for az in orbit_azimuths(8):
        eye = framing.center + framing.distance * orbit_direction(az, 15.0)
        light = framing.center + framing.distance * orbit_direction(az + 22.5, 50.0)
        poses.append((look_at(eye, framing.center), look_at(light, framing.center)))
    z, _, r1 = ground_radii(scene)
    run_on_gl_thread(_bare_loop, meshes, poses, (z, r1), size)


def timed(fn, repeat: int) -> tuple[float, float]:
    """Median wall and CPU seconds (CPU counts llvmpipe's threads too, so it
    is less hurt by other tenants than wall time)."""
    wall, cpu = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return statistics.median(wall), statistics.median(cpu)


def figures(out_dir: str) -> None:
    """The README figures: the 8-view grid of TableWithBooks, one view in
    each mode (shaded, parts, depth, highlight), and view 1 of every example
    in the gallery (``adsl_mcp/examples``)."""
    from adsl.render import compose_grid, to_png

    scene = table_with_books()
    grid = compose_grid(render_views(scene, size=512, gizmo=True))
    modes = [render_views(scene, size=384, views=8, mode=mode)[1] for mode in ("shaded", "parts", "depth")] + [
        render_views(scene, size=384, highlight="table/leg_*")[1]
    ]
    strip = compose_grid(modes, labels=False, columns=4)
    out = [("table_with_books_views.png", grid), ("render_modes.png", strip)]
    try:
        from adsl_mcp import docs
    except ImportError:  # the gallery lives in the server package
        docs = None
    if docs is not None:
        tiles = []
        for example in docs.example_names():
            namespace: dict = {}
            exec(docs.example_source(example), namespace)
            tiles.append(render_views(namespace["scene"], size=256)[1])
        out.append(("render_gallery.png", compose_grid(tiles, labels=False, columns=4)))
    for name, image in out:
        path = os.path.join(out_dir, name)
        with open(path, "wb") as fh:
            fh.write(to_png(image, compress_level=9))
        print(f"wrote {path} ({os.path.getsize(path) // 1024} KB)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--figures", metavar="DIR", help="write the README figures to DIR and exit")
    args = parser.parse_args()
    if args.figures:
        figures(args.figures)
        return

    assets = [("TableWithBooks", table_with_books()), ("100k-tri balls", hundred_k())]
    t = time.perf_counter()
    render_views(assets[0][1], size=1024)
    cold = time.perf_counter() - t

    rows = []
    for name, scene in assets:
        for size in (1024, 512):
            render_views(scene, size=size)  # warm: shaders, framebuffer size
            floor(scene, size)
            # Interleave so both sides see the same background load.
            ours, bare = [], []
            for _ in range(args.repeat):
                ours.append(timed(lambda scene=scene, size=size: render_views(scene, size=size), 1))
                bare.append(timed(lambda scene=scene, size=size: floor(scene, size), 1))
            med = lambda xs, i: statistics.median(x[i] for x in xs)  # noqa: E731
            rows.append((name, scene.triangle_count, size, med(ours, 0), med(bare, 0), med(ours, 1), med(bare, 1)))

    print(f"cold first call (import pyrender, EGL context, shaders, 8 views 1024²): {cold:.2f} s")
    print(f"median of {args.repeat} warm runs, 8 views, shaded with shadows\n")
    header = (
        f"{'asset':<16} {'tris':>7} {'size':>5} {'ours s':>7} {'bare s':>7} {'ratio':>6} "
        f"{'ours cpu':>9} {'bare cpu':>9} {'cpu ratio':>9}"
    )
    print(header)
    print("-" * len(header))
    for name, tris, size, ours, bare, ours_cpu, bare_cpu in rows:
        print(
            f"{name:<16} {tris:>7} {size:>5} {ours:>7.3f} {bare:>7.3f} {ours / bare:>6.2f} "
            f"{ours_cpu:>9.3f} {bare_cpu:>9.3f} {ours_cpu / bare_cpu:>9.2f}"
        )


if __name__ == "__main__":
    main()
