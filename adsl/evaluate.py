"""Asset -> Scene: tessellate every leaf solid, derive links and joints.

``evaluate(asset)`` is cached on the asset per tolerance and recomputed only
after the tree changes. Part meshes are in world coordinates at the initial
pose; joint origins and axes are re-expressed in their parent link frame as
:mod:`adsl.scene` specifies.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from adsl import derived
from adsl.asset import Asset, solid_density
from adsl.errors import DslTypeError
from adsl.materials import DEFAULT_COLOR, MATERIALS, solid_material
from adsl.scene import ROOT_LINK, JointSpec, Link, Part, Scene
from adsl.tessellation import DEFAULT_TOLERANCE, check_tolerance
from adsl.walks import walk_posed

__all__ = ["evaluate", "as_scene"]


def evaluate(asset: Asset, tolerance: float = DEFAULT_TOLERANCE) -> Scene:
    """The :class:`~adsl.scene.Scene` of ``asset`` (cached until the tree changes).

    ``tolerance`` sets the chord error, the largest mesh-to-surface gap of
    curved solids: ``tolerance`` times a 4 cm reference radius (the default
    0.005 allows 0.2 mm), each curve cut into as many segments as its own size
    needs (see :mod:`adsl.tessellation`).
    """
    if not isinstance(asset, Asset):
        raise DslTypeError(f"evaluate: expected an Asset, got {type(asset).__name__}")
    tol = check_tolerance(tolerance)
    return derived.memo(asset, derived.scene_key(tol), lambda: _Builder(asset, tol).scene())


def as_scene(obj: Any, tolerance: float = DEFAULT_TOLERANCE) -> Scene:
    """A Scene passes through; an Asset is evaluated."""
    if isinstance(obj, Scene):
        return obj
    if isinstance(obj, Asset):
        return evaluate(obj, tolerance)
    raise DslTypeError(
        f"expected an Asset or a Scene, got {type(obj).__name__}; build the model with the DSL "
        f"and pass the Asset (e.g. the program's `scene` variable)"
    )


def solid_textures(node: Asset, inherited: tuple[tuple, ...]) -> tuple:
    """The pictures on the solid ``node``, bottom first. ``inherited`` holds the
    ancestors' pictures, one tuple per level from the root down.

    A repeating texture is like a material: the nearest wins (a part's own
    brushed metal over the table's wood). Decals all show, over every texture,
    and one put on a whole assembly lies over the parts' own: it was applied
    after they were built."""
    levels = list(inherited)
    n = node
    while n is not None:  # the solid, then a boolean's first operands (innermost last)
        levels.append(n._textures)
        n = next(iter(n._parts.values()), None) if n._leaf is not None and n._leaf.boolean_mode else None
    tiles = [t for level in levels for t in level if not t.decal]
    decals = [t for level in reversed(levels) for t in level if t.decal]
    return (*tiles, *decals)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


class _Builder:
    def __init__(self, root: Asset, tolerance: float) -> None:
        self.root = root
        self.tol = tolerance
        self.parts: list[Part] = []
        self.links: list[Link] = [Link(ROOT_LINK, "")]
        self.joints: list[JointSpec] = []
        self.labels: dict[str, str] = {}
        self.emptied: list[str] = []

    def scene(self) -> Scene:
        # Per visited path: (link name, zero-pose world frame of that link, density and
        # material inherited below; jointed children inherit them too).
        context: dict[tuple[str, ...], tuple[str, np.ndarray, float | None, str | None, tuple]] = {}
        for visit in walk_posed(self.root):
            node, path = visit.node, visit.path
            link, link_frame, density, material, textures = (
                context[path[:-1]] if path else (ROOT_LINK, np.eye(4), None, None, ())
            )
            key = "/".join(path)
            if visit.joint is not None:
                link = self.add_joint(visit.joint, key, link, link_frame)
                link_frame = visit.joint.origin  # zero-pose world frame of the joint (= child link frame)
            self.labels[key] = node.label
            if node._leaf is not None:
                self.add_part(
                    node,
                    key or node.label,
                    link,
                    visit.pose,
                    solid_density(node, density),
                    solid_material(node, material),
                    solid_textures(node, textures),
                )
            if node._density is not None:
                density = node._density
            if node._material is not None:
                material = node._material
            textures = (*textures, node._textures) if node._textures else textures
            context[path] = (link, link_frame, density, material, textures)
        return Scene(
            label=self.root.label,
            parts=tuple(self.parts),
            links=tuple(self.links),
            joints=tuple(self.joints),
            labels=self.labels,
            emptied=tuple(self.emptied),
        )

    def add_joint(self, joint, node_path: str, parent_link: str, parent_frame: np.ndarray) -> str:
        """Record the link below ``joint`` and the joint itself (origin and axis
        re-expressed in the parent link's frame); returns the new link's name."""
        child_link = self.link_name(node_path)
        self.links.append(Link(child_link, node_path, parent_joint=child_link))
        self.joints.append(
            JointSpec(
                name=child_link,
                joint_type="continuous" if joint.is_continuous else joint.joint_type,
                parent=parent_link,
                child=child_link,
                origin=_readonly(np.linalg.inv(parent_frame) @ joint.origin),
                axis=_readonly(parent_frame[:3, :3].T @ joint.axis),
                limit=joint.limit,
                initial=joint.initial,
                effort=joint.effort,
                velocity=joint.velocity,
                damping=joint.damping,
                friction=joint.friction,
                path=node_path,
            )
        )
        return child_link

    def link_name(self, path: str) -> str:
        """The link's name: its path, made unique against the root link 'base'."""
        used = {link.name for link in self.links}
        name = path
        while name in used:
            name += "_link"
        return name

    def add_part(
        self,
        node: Asset,
        path: str,
        link: str,
        pose: np.ndarray | None,
        density: float | None,
        material: str | None = None,
        textures: tuple = (),
    ) -> None:
        mesh = node._leaf.leaf_part(node, pose, self.tol)
        if mesh is None:  # the solid is empty (a boolean removed everything): no part, but the checks say so
            self.emptied.append(path)
            return
        color, alpha = mesh.color, mesh.alpha
        if material is not None:  # the preset's look where the program kept the defaults
            preset = MATERIALS[material]
            if tuple(color) == DEFAULT_COLOR and node._link_color is None:
                color = preset.color
            if alpha is None or (mesh.kind == "boolean" and alpha == 1.0):
                alpha = preset.alpha
        self.parts.append(
            Part(
                path=path,
                link=link,
                vertices=_readonly(np.asarray(mesh.vertices, dtype=np.float64)),
                faces=_readonly(np.asarray(mesh.faces, dtype=np.int64)),
                color=tuple(color),
                alpha=1.0 if alpha is None else float(alpha),
                bounds=_readonly(np.asarray(mesh.bounds, dtype=np.float64)),
                kind=mesh.kind,
                label=node.label,
                deviation=float(mesh.deviation),
                density=density if density is not None or material is None else MATERIALS[material].density,
                primitive=mesh.unit_frame,
                material=material,
                textures=textures if pose is None else tuple(t.moved(pose) for t in textures),
            )
        )
