"""The one thread that owns the OpenGL context.

An EGL context is bound to the thread that made it current: pyrender's
``OffscreenRenderer`` created in one thread fails with ``EGL_BAD_ACCESS`` when
used from another, and deleting one renderer terminates the EGL display for
every other renderer in the process. So the process has exactly one renderer,
created, used, resized and cleaned by one daemon thread; every caller hands
it a job and waits on a future. Any thread may call (the main thread, an
anyio worker thread behind ``asyncio.to_thread``); jobs run one at a time.

Fork: a child forked while a context is live hangs on its first GL call
(Mesa's threads do not survive ``fork``), so such a child refuses to render
with a clear error. It can also hang at interpreter exit (seen here: numpy
work, then ``sys.exit``); end it with ``os._exit`` or, better, never fork a
process that has rendered: use ``spawn``/``forkserver`` or a subprocess
(``fork`` + ``exec`` is fine). The sandbox starts its zygote with
``subprocess`` and the zygote never imports pyrender, so its forks are safe.

System packages (Debian/Ubuntu): ``libegl1 libegl-mesa0 libgl1-mesa-dri
libgles2`` give EGL with Mesa's llvmpipe CPU rasteriser; no GPU or display
is needed.

This module is where adsl touches pyrender beyond its public scene API, all
of it for the pinned version (:data:`PYRENDER_VERSION`; pyproject pins it):

* ``np.infty``, which pyrender still uses and numpy 2 removed, is restored;
* SciPy can be hidden while pyrender imports (:func:`declare_render_only`);
* the renderer is a subclass (:class:`_Renderer`) that draws with the
  shaders shipped in ``glsl/`` and can read back the colour alone.

The shaders are pyrender's own, file for file, except for three edits marked
"adsl": a sky-ground ambient in ``mesh.frag`` (a face's ambient light grows from
0.85 to 1.25 times the scene's as it turns from the floor to the sky), partial
shadows of translucent parts (``mesh_depth.frag`` leaves out ``1 - opacity`` of
their shadow-map texels in a 2 x 2 pattern, which four half-texel taps average
where the first tap lands between lit and shadowed), and the shadow filter
in ``mesh.frag``: pyrender softens shadow edges with a 3 x 3 grid of bilinear
shadow-map lookups (36 texture fetches for every lit fragment, about a third
of a shaded 1024² view on llvmpipe); with its 2048² shadow map one bilinear
lookup already gives a smooth edge. The pictures differ by under 0.1 grey
level on average, and 8 shaded views of TableWithBooks at 1024² take 0.47 s
instead of 0.73 s (tests/test_render_shaders.py holds both the picture and
that every hook is in use; a new pyrender fails those tests, not silently).
"""

from __future__ import annotations

import importlib.abc
import logging
import os
import queue
import sys
import threading
from collections.abc import Callable
from concurrent.futures import Future
from pathlib import Path
from typing import Any

import numpy as np

from adsl.errors import RenderUnavailable

__all__ = [
    "declare_render_only",
    "fitted_shadow_light",
    "load_pyrender",
    "run_on_gl_thread",
    "GLContext",
    "RenderUnavailable",
    "EGL_HELP",
    "PYRENDER_VERSION",
    "SHADER_DIR",
]

log = logging.getLogger("adsl.render")
PYRENDER_VERSION = "0.1.45"  # the version whose internals and shaders this module fits
SHADER_DIR = Path(__file__).with_name("glsl")  # that version's shaders, with the one-tap shadow filter

_pyrender = None
_import_lock = threading.Lock()


EGL_HELP = (
    "install 'pyrender' with pip and the Debian packages libegl1 libegl-mesa0 libgl1-mesa-dri "
    "libgles2 (Mesa's CPU renderer; no GPU or display needed)"
)


_render_only = False


def declare_render_only() -> None:
    """Say that this process only renders: pyrender's trimesh then loads as
    it does where SciPy is not installed (a configuration trimesh supports:
    its SciPy features raise ImportError when called, and pyrender's
    rendering calls none). That halves the cost of importing pyrender, 1.3 s
    to 0.7 s on this project's machine, all of it on the path to a cold
    render. Call it before the first render, in a process that does nothing
    else with trimesh (the render-only post-processing worker does)."""
    global _render_only
    _render_only = True


class _WithoutScipy(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "scipy" or name.startswith("scipy."):
            raise ModuleNotFoundError(f"No module named {name!r} (left out of this render-only process)", name=name)
        return None


def load_pyrender():
    """Import pyrender for offscreen EGL use (once; thread-safe).

    Sets ``PYOPENGL_PLATFORM=egl`` unless the caller chose a platform, and
    restores ``np.infty``, which pyrender 0.1.45 still uses (numpy 2 removed it).
    Another pyrender version renders with its own shaders and read-back, and says so in the log.
    """
    global _pyrender
    if _pyrender is not None:
        return _pyrender
    with _import_lock:
        if _pyrender is None:
            os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
            if not hasattr(np, "infty"):
                np.infty = np.inf
            without_scipy = _WithoutScipy() if _render_only and "trimesh" not in sys.modules else None
            if without_scipy is not None:
                sys.meta_path.insert(0, without_scipy)
            try:
                import pyrender
            except ImportError as exc:  # pragma: no cover - depends on the machine
                raise ImportError(f"adsl.render needs pyrender and an EGL driver ({exc}); {EGL_HELP}") from exc
            finally:
                if without_scipy is not None:  # SciPy itself stays importable (the parts legend uses it)
                    sys.meta_path.remove(without_scipy)
            if pyrender.__version__ != PYRENDER_VERSION:
                log.warning(
                    "pyrender %s is not the pinned %s: rendering with its own shaders and read-back (slower shadows)",
                    pyrender.__version__,
                    PYRENDER_VERSION,
                )
            _pyrender = pyrender
    return _pyrender


_renderer_classes: tuple[type, type] | None = None


def renderer_classes() -> tuple[type, type]:
    """(offscreen renderer, inner renderer) classes to draw with: our subclasses for
    the pinned pyrender, pyrender's own for any other version."""
    global _renderer_classes
    if _renderer_classes is None:
        pyrender = load_pyrender()
        if pyrender.__version__ != PYRENDER_VERSION:
            _renderer_classes = (pyrender.OffscreenRenderer, pyrender.Renderer)
        else:
            _renderer_classes = _subclasses(pyrender)
    return _renderer_classes


def _subclasses(pyrender) -> tuple[type, type]:
    from pyrender.shader_program import ShaderProgramCache

    class Renderer(pyrender.Renderer):
        """pyrender's renderer, drawing with our shaders; ``color_only`` skips the depth read-back.

        pyrender always reads the depth buffer back and converts it to
        distances in numpy, about a fifth of a shaded 1024² view on llvmpipe;
        shaded views need only the colour."""

        def __init__(self, viewport_width, viewport_height, point_size=1.0):
            super().__init__(viewport_width, viewport_height, point_size)
            self._program_cache = ShaderProgramCache(shader_dir=str(SHADER_DIR))
            self.color_only = False
            self.color_reads = 0  # read-backs of the colour alone (the hooks' test counts them)
            self.in_shadow_pass = False
            self.shadow_draws = 0  # primitives drawn into shadow maps (the hooks' test counts them)

        def _shadow_mapping_pass(self, scene, light_node, flags):
            self.in_shadow_pass = True
            try:
                super()._shadow_mapping_pass(scene, light_node, flags)
            finally:
                self.in_shadow_pass = False

        def _bind_and_draw_primitive(self, primitive, pose, program, flags):
            if self.in_shadow_pass:  # the depth shader's share of texels a translucent part leaves out
                program.set_uniform("shadow_gap", shadow_gap(primitive))
                self.shadow_draws += 1
            super()._bind_and_draw_primitive(primitive, pose, program, flags)

        def _read_main_framebuffer(self, scene, flags):
            if not self.color_only:
                return super()._read_main_framebuffer(scene, flags)
            self.color_reads += 1
            return _read_color(self), None

    class OffscreenRenderer(pyrender.OffscreenRenderer):
        """pyrender's offscreen renderer around :class:`Renderer`."""

        def _create(self):
            super()._create()  # the platform and context; its renderer holds no GL objects yet
            self._renderer = Renderer(self.viewport_width, self.viewport_height, self.point_size)

    return OffscreenRenderer, Renderer


#: How much light a translucent part lets through to its shadow, per unit of
#: transparency: a glass of alpha 0.3 casts a shadow 30 % as dark as an opaque part's.
def shadow_gap(primitive) -> float:
    """Fraction of a primitive's texels left out of the shadow map: ``1 - opacity``
    for a blended (translucent) one, 0 for an opaque one."""
    material = primitive.material
    if getattr(material, "alphaMode", "OPAQUE") != "BLEND":
        return 0.0
    opacity = float(material.baseColorFactor[3])
    colors = primitive.color_0
    if colors is not None and np.shape(colors)[-1] == 4:
        opacity *= float(np.mean(colors[:, 3]))
    return float(np.clip(1.0 - opacity, 0.0, 1.0))


# The key light's shadow map, in scene diagonals: half its width (the
# bounding sphere's radius, a hair more) and its depth range (pyrender's: 1 and 10).
_SHADOW_HALF_WIDTH = 0.51
_SHADOW_DEPTH_RANGE = 20.0
_fitted_light: type | None = None


def fitted_shadow_light() -> type:
    """pyrender's DirectionalLight with a shadow map fitted to the scene (the pinned
    pyrender only; any other version gets its own light).

    pyrender's own shadow camera is a square twice the scene's diagonal wide
    (2 scene radii of margin), with a depth range of ten diagonals. Fitted to
    the bounding sphere instead, the 2048² map has twice the texels along
    each side, which halves the depth step a sloped face makes across one
    texel: the step that, beyond the shader's bias, shows as acne at grazing
    light on smooth thin shells (a vase neck, a glass bowl). The depth range
    grows to twenty diagonals, doubling the bias in world units; at its
    smallest that is still under a thousandth of the diagonal of the scene, too
    little to lift a shadow visibly off its caster."""
    global _fitted_light
    if _fitted_light is None:
        pyrender = load_pyrender()
        if pyrender.__version__ != PYRENDER_VERSION:
            _fitted_light = pyrender.DirectionalLight
        else:

            class FittedShadowLight(pyrender.DirectionalLight):
                def _get_shadow_camera(self, scene_scale):
                    # pyrender places the shadow camera one diagonal behind the
                    # centroid, so the scene's depths are 0.5..1.5 diagonals.
                    return pyrender.OrthographicCamera(
                        znear=0.01 * scene_scale,
                        zfar=_SHADOW_DEPTH_RANGE * scene_scale,
                        xmag=_SHADOW_HALF_WIDTH * scene_scale,
                        ymag=_SHADOW_HALF_WIDTH * scene_scale,
                    )

            _fitted_light = FittedShadowLight
    return _fitted_light


class GLContext:
    """What a job sees on the GL thread: the shared, reusable renderer."""

    def __init__(self) -> None:
        self._renderer = None

    def renderer(self, width: int, height: int):
        """The process's ``OffscreenRenderer``, resized to ``width x height``.

        Resizing reallocates the framebuffers but keeps the context; a new
        renderer is made only the first time (or after a failure).
        """
        if self._renderer is None:
            offscreen, _ = renderer_classes()
            try:
                self._renderer = offscreen(width, height)
            except Exception as exc:  # no EGL device or driver: pyrender's own words are cryptic
                raise RenderUnavailable(
                    f"offscreen rendering is not available on this machine: EGL could not be set up "
                    f"({type(exc).__name__}: {exc}); {EGL_HELP}. Everything except images works without it"
                ) from exc
        elif (self._renderer.viewport_width, self._renderer.viewport_height) != (width, height):
            self._renderer.viewport_width = width
            self._renderer.viewport_height = height
        return self._renderer

    def render_color(self, scene, flags):
        """(h, w, 3) uint8 colour of ``scene``, without pyrender's depth read-back where our renderer is in use."""
        inner = self._renderer._renderer
        if not hasattr(inner, "color_only"):  # another pyrender: its own read-back
            return np.array(self._renderer.render(scene, flags=flags)[0][..., :3])
        inner.color_only = True
        try:
            color, _ = self._renderer.render(scene, flags=flags)
        finally:
            inner.color_only = False
        return color

    def release_buffers(self) -> None:
        """Free the GPU copies of the last job's meshes and textures now,
        rather than at the next job (they can be hundreds of MB)."""
        r = self._renderer
        if r is None:
            return
        inner = getattr(r, "_renderer", None)
        if inner is None or not hasattr(inner, "_update_context"):
            return
        pyrender = load_pyrender()
        # pyrender frees every buffer not in the scene it is given; an empty
        # scene therefore frees them all without drawing anything.
        inner._update_context(pyrender.Scene(), pyrender.RenderFlags.NONE)

    def discard(self) -> None:
        """Drop the renderer after an error so the next job starts clean."""
        r, self._renderer = self._renderer, None
        if r is not None:
            try:
                r.delete()
            except Exception:  # the context may already be unusable
                pass

    @property
    def live(self) -> bool:
        return self._renderer is not None


def _read_color(inner) -> np.ndarray:
    """Resolve the multisampled colour buffer of pyrender's renderer ``inner`` and read it, top row first."""
    from OpenGL import GL

    width, height = inner._main_fb_dims
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, inner._main_fb_ms)
    GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, inner._main_fb)
    GL.glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR)
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, inner._main_fb)
    pixels = GL.glReadPixels(0, 0, width, height, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
    return np.frombuffer(pixels, dtype=np.uint8).reshape(height, width, 3)[::-1].copy()


class _GLThread:
    def __init__(self) -> None:
        self.context = GLContext()
        self._jobs: queue.SimpleQueue = queue.SimpleQueue()
        self.thread = threading.Thread(target=self._loop, name="adsl-render-gl", daemon=True)
        self.thread.start()

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        future: Future = Future()
        self._jobs.put((future, fn, args))
        return future

    def _loop(self) -> None:
        while True:
            future, fn, args = self._jobs.get()
            if not future.set_running_or_notify_cancel():
                continue
            try:
                result = fn(self.context, *args)
            except BaseException as exc:  # hand every failure to the caller
                if not isinstance(exc, (ValueError, TypeError)):
                    self.context.discard()
                future.set_exception(exc)
            else:
                future.set_result(result)


_worker: _GLThread | None = None
_worker_lock = threading.Lock()
_forked_with_context = False


def _after_fork_in_child() -> None:
    global _worker, _forked_with_context, _worker_lock
    if _worker is not None and _worker.context.live:
        _forked_with_context = True
    # The parent's thread does not exist in the child; never wait on it.
    _worker = None
    _worker_lock = threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork_in_child)


def run_on_gl_thread(fn: Callable[..., Any], *args: Any) -> Any:
    """Run ``fn(context, *args)`` on the GL thread and return its result.

    Blocks the calling thread only; called from the GL thread itself (a job
    that renders again) it runs inline instead of deadlocking.
    """
    global _worker
    if _forked_with_context:
        raise RuntimeError(
            "adsl.render: this process was forked from one holding a live OpenGL "
            "context, which cannot be used after fork; render in the parent, or start "
            "workers with the 'spawn' or 'forkserver' method"
        )
    with _worker_lock:
        if _worker is None:
            _worker = _GLThread()
        worker = _worker
    if threading.current_thread() is worker.thread:
        return fn(worker.context, *args)
    return worker.submit(fn, *args).result()
