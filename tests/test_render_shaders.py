"""The shadow filter variant of pyrender's shaders: in use, and the same picture."""

from __future__ import annotations

import runpy
from pathlib import Path

import numpy as np
import pytest

from adsl.evaluate import as_scene
from adsl.render import RenderUnavailable, render_views
from adsl.render._gl import run_on_gl_thread
from adsl.render.shaders import shader_dir

# slow: renders
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def table():
    scene = as_scene(runpy.run_path(str(ROOT / "examples" / "table_with_books.py"))["scene"])
    try:
        render_views(scene, views=1, size=16)
    except RenderUnavailable as exc:
        from external_tools import missing_tool

        missing_tool(f"no EGL driver here ({str(exc)[:160]})")
    return scene


def _program_dir(ctx) -> str:
    return ctx._renderer._renderer._program_cache.shader_dir


def _use(ctx, folder: str) -> None:
    from pyrender.shader_program import ShaderProgramCache

    inner = ctx._renderer._renderer
    inner._program_cache.clear()
    inner._program_cache = ShaderProgramCache(shader_dir=folder)


def test_the_renderer_draws_with_the_one_tap_variant(table):
    folder = Path(run_on_gl_thread(_program_dir))
    stock = Path(__import__("pyrender").__file__).parent / "shaders"
    assert folder != stock and "one bilinear tap" in (folder / "mesh.frag").read_text()
    variant, original = (folder / "mesh.frag").read_text(), (stock / "mesh.frag").read_text()
    # only the PCF function differs
    head = original.index("float PCF(")
    assert variant[:head] == original[:head]
    assert variant[variant.index("float shadow_calc("):] == original[original.index("float shadow_calc("):]
    assert {p.name for p in folder.iterdir()} == {p.name for p in stock.iterdir()}


def test_the_variant_draws_the_stock_picture_within_a_tenth_of_a_grey_level(table):
    folder = run_on_gl_thread(_program_dir)
    stock = str(Path(__import__("pyrender").__file__).parent / "shaders")
    fast = render_views(table, views=2, size=256)
    run_on_gl_thread(_use, stock)
    try:
        slow = render_views(table, views=2, size=256)
    finally:
        run_on_gl_thread(_use, folder)
    for a, b in zip(fast.images, slow.images, strict=True):
        diff = np.abs(a.astype(int) - b.astype(int))
        assert diff.mean() < 0.1 and diff.max() < 64
        assert (a != 255).any()  # not an empty picture on both sides


def test_an_unexpected_pyrender_shader_falls_back_to_stock(tmp_path):
    (tmp_path / "mesh.frag").write_text("void main() {}\n")
    assert shader_dir(str(tmp_path)) is None


def test_the_variant_goes_under_the_user_cache_and_off_keeps_nothing(tmp_path, monkeypatch):
    import shutil

    pyrender_shaders = Path(__import__("pyrender").__file__).parent / "shaders"
    first, second = tmp_path / "stock_a", tmp_path / "stock_b"
    shutil.copytree(pyrender_shaders, first)
    shutil.copytree(pyrender_shaders, second)
    monkeypatch.setenv("ADSL_CACHE_DIR", "off")
    assert shader_dir(str(first)) is None
    monkeypatch.setenv("ADSL_CACHE_DIR", str(tmp_path / "cache"))
    folder = Path(shader_dir(str(second)))
    assert folder.parent == tmp_path / "cache" / "shaders"
    assert (folder / "mesh.vert").resolve() == (second / "mesh.vert").resolve()
