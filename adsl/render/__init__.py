"""Multi-view offscreen rendering of an evaluated asset.

``render_views(scene)`` gives 8 turntable images that a vision model can
trust: view 0 from the front (``-y``, so ``+x`` is on the right), each next
view 45° further counter-clockwise seen from above, every view framing the
whole asset at one shared scale. Modes: ``shaded`` (part colours and alpha,
key + fill light, a floor disk at z = 0 with the key light's shadow, so a
floating asset shows a gap and a sunk one its buried part, dimmed under a
see-through floor), ``parts`` (exact flat ID colours plus a legend),
``depth``; options for a joint pose, a highlighted part and an axis gizmo.
``compose_grid`` makes the labelled 2 x 4 contact sheet, ``to_png``
encodes, ``save_views`` writes both.

Rendering is pyrender on EGL (Mesa llvmpipe on the CPU; Debian packages
``libegl1 libegl-mesa0 libgl1-mesa-dri libgles2``), imported on first use,
never by ``import adsl``. All GL work runs on one dedicated thread that owns
the renderer, so these functions are safe to call from any thread. Do not
``fork`` a process after it has rendered (see :mod:`adsl.render._gl`).
"""

from adsl.render._gl import RenderUnavailable
from adsl.render.grid import compose_grid, save_views, to_png
from adsl.render.views import MODES, RenderedViews, render_views, warm_up

__all__ = [
    "render_views",
    "compose_grid",
    "to_png",
    "save_views",
    "warm_up",
    "RenderedViews",
    "MODES",
    "RenderUnavailable",
]
