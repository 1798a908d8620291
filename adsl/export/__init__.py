"""Exporters: GLB, single-file meshes (OBJ/STL/PLY), URDF, MJCF and USD bundles.

Each takes an ``Asset`` (evaluated through :func:`adsl.evaluate.as_scene`) or
a :class:`~adsl.scene.Scene`, refuses unexportable input with a
``ValueError``, and writes atomically: a failed export leaves no file behind.
"""

from adsl.export.glb import export_glb, glb_bytes
from adsl.export.lint import URDFLintError, lint_urdf
from adsl.export.mesh import export_mesh
from adsl.export.mjcf import export_mjcf, to_mjcf
from adsl.export.urdf import export_urdf, to_urdf
from adsl.export.usd import export_usd  # pxr loads on the first call only

__all__ = [
    "export_glb",
    "glb_bytes",
    "export_mesh",
    "export_urdf",
    "to_urdf",
    "export_mjcf",
    "to_mjcf",
    "export_usd",
    "lint_urdf",
    "URDFLintError",
]
