"""The hooks into pyrender (adsl/render/_gl.py) are in use, and fail here, not
silently, when a pyrender release no longer fits them; the shipped shaders
draw pyrender's own picture."""

from __future__ import annotations

import runpy
from pathlib import Path

import numpy as np
import pytest

from adsl.evaluate import as_scene
from adsl.render import RenderUnavailable, render_views
from adsl.render._gl import PYRENDER_VERSION, SHADER_DIR, fitted_shadow_light, run_on_gl_thread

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


def _stock() -> Path:
    return Path(__import__("pyrender").__file__).parent / "shaders"


def _inner(ctx):
    return ctx._renderer._renderer


def _use(ctx, folder: str) -> None:
    from pyrender.shader_program import ShaderProgramCache

    inner = _inner(ctx)
    inner._program_cache.clear()
    inner._program_cache = ShaderProgramCache(shader_dir=folder)


def test_every_hook_is_in_use(table):
    import pyrender

    assert pyrender.__version__ == PYRENDER_VERSION  # pyproject pins it; the hooks fit that version only
    assert np.infty == np.inf
    inner = run_on_gl_thread(_inner)
    assert type(inner).__mro__[1] is pyrender.Renderer  # our subclass, not pyrender's own
    assert Path(inner._program_cache.shader_dir) == SHADER_DIR
    assert fitted_shadow_light().__mro__[1] is pyrender.DirectionalLight  # the shadow map fitted to the scene
    before, drawn = inner.color_reads, inner.shadow_draws
    render_views(table, views=2, size=64)  # shaded: the colour alone is read back
    assert inner.color_reads == before + 2
    assert inner.shadow_draws > drawn  # the shadow pass goes through the hook that lightens translucent shadows
    depth = render_views(table, views=1, size=64, mode="depth")  # depth still gets pyrender's read-back
    assert inner.color_reads == before + 2 and depth.depths is not None


def _changed_blocks(ours: str, stock: str) -> list[str]:
    """Each changed stretch of ``ours`` with the 12 lines above it (where its "adsl" comment sits)."""
    import difflib

    a, b = stock.splitlines(), ours.splitlines()
    return [
        "\n".join(b[max(0, j1 - 12) : j2])
        for tag, _i1, _i2, j1, j2 in difflib.SequenceMatcher(None, a, b, autojunk=False).get_opcodes()
        if tag != "equal"
    ]


def test_the_shipped_shaders_are_the_pinned_pyrenders_but_the_marked_edits():
    # the edits: the one-tap shadow filter, the sky-ground ambient (mesh.frag) and the
    # partial shadows of translucent parts (mesh_depth.frag); each changed block says "adsl"
    stock = _stock()
    ours = {p.name for p in SHADER_DIR.iterdir()} - {"LICENSE.pyrender"}
    assert ours == {p.name for p in stock.iterdir() if p.is_file()}
    edited = {"mesh.frag", "mesh_depth.frag"}
    for name in sorted(ours - edited):
        assert (SHADER_DIR / name).read_text() == (stock / name).read_text(), name
    for name in sorted(edited):
        blocks = _changed_blocks((SHADER_DIR / name).read_text(), (stock / name).read_text())
        assert blocks, name
        for block in blocks:
            assert "adsl" in block or not block.strip(), (name, block)
    assert "one bilinear tap" in (SHADER_DIR / "mesh.frag").read_text()


def _flat_ambient_shaders(folder: Path) -> str:
    """Our shaders with the stock flat ambient (the one edit that changes every picture)."""
    for p in SHADER_DIR.iterdir():
        (folder / p.name).write_text(p.read_text())
    frag = (folder / "mesh.frag").read_text()
    hemisphere = "mix(GROUND_AMBIENT, SKY_AMBIENT, 0.5 + 0.5 * n.z)"
    assert frag.count(hemisphere) == 1
    (folder / "mesh.frag").write_text(frag.replace(hemisphere, "1.0"))
    return str(folder)


def test_the_shipped_shaders_draw_the_stock_picture_within_a_tenth_of_a_grey_level(table, tmp_path):
    run_on_gl_thread(_use, _flat_ambient_shaders(tmp_path))
    try:
        fast = render_views(table, views=2, size=256)
        run_on_gl_thread(_use, str(_stock()))
        slow = render_views(table, views=2, size=256)
    finally:
        run_on_gl_thread(_use, str(SHADER_DIR))
    for a, b in zip(fast.images, slow.images, strict=True):
        diff = np.abs(a.astype(int) - b.astype(int))
        assert diff.mean() < 0.1 and diff.max() < 64
        assert (a != 255).any()  # not an empty picture on both sides
