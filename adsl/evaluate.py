"""Asset -> Scene: tessellate every leaf solid, derive links and joints.

``evaluate(asset)`` is cached on the asset per tolerance and recomputed only
after the tree changes. Part meshes are in world coordinates at the initial
pose; joint origins and axes are re-expressed in their parent link frame as
:mod:`adsl.scene` specifies.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from adsl.asset import Asset, is_solid, link_rgba, solid_density
from adsl.errors import DslTypeError
from adsl.materials import DEFAULT_COLOR, MATERIALS, solid_material
from adsl.scene import ROOT_LINK, JointSpec, Link, Part, Scene
from adsl.solids import DEFAULT_TOLERANCE, boolean_solid, check_tolerance, primitive_mesh

__all__ = ["evaluate", "as_scene"]


def evaluate(asset: Asset, tolerance: float = DEFAULT_TOLERANCE) -> Scene:
    """The :class:`~adsl.scene.Scene` of ``asset`` (cached until the tree changes).

    ``tolerance`` bounds the mesh-to-surface distance of curved solids
    relative to their radius (0.005 = 0.5 %).
    """
    if not isinstance(asset, Asset):
        raise DslTypeError(f"evaluate: expected an Asset, got {type(asset).__name__}")
    tol = check_tolerance(tolerance)
    key = ("scene", tol)
    cached = asset._cache.get(key)
    if cached is None:
        cached = _Builder(asset, tol).scene()
        asset._cache[key] = cached
    return cached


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
        self.walk(self.root, (), ROOT_LINK, None, np.eye(4), None)
        return Scene(label=self.root.label, parts=tuple(self.parts), links=tuple(self.links),
                     joints=tuple(self.joints), labels=self.labels, emptied=tuple(self.emptied))

    def walk(self, node: Asset, path: tuple[str, ...], link: str, pose: np.ndarray | None,
             link_frame: np.ndarray, density: float | None, material: str | None = None) -> None:
        """``pose``: world move of this subtree at the initial joint values;
        ``link_frame``: zero-pose world frame of the link the node belongs to;
        ``density``, ``material``: the nearest ancestor's (jointed children inherit them too)."""
        key = "/".join(path)
        self.labels[key] = node.label
        if is_solid(node):
            self.add_part(node, key or node.label, link, pose, solid_density(node, density),
                          solid_material(node, material))
        if node._boolean is not None:
            return  # operands live inside the boolean's solid
        if node._density is not None:
            density = node._density
        if node._material is not None:
            material = node._material
        for name, child in node._parts.items():
            self.walk(child, path + (name,), link, pose, link_frame, density, material)
        parent_inv = np.linalg.inv(link_frame) if node._joints else None
        for name, joint in node._joints.items():
            child_path = path + (name,)
            node_path = "/".join(child_path)
            child_link = self.link_name(node_path)
            origin = joint.origin  # zero-pose world frame of the joint (= child link frame)
            joint_type = joint.joint_type
            if joint.is_continuous:
                joint_type = "continuous"
            self.links.append(Link(child_link, node_path, parent_joint=child_link))
            self.joints.append(
                JointSpec(
                    name=child_link,
                    joint_type=joint_type,
                    parent=link,
                    child=child_link,
                    origin=_readonly(parent_inv @ origin),
                    axis=_readonly(link_frame[:3, :3].T @ joint.axis),
                    limit=joint.limit,
                    initial=joint.initial,
                    effort=joint.effort,
                    velocity=joint.velocity,
                    path=node_path,
                )
            )
            move = joint.motion_matrix(joint.initial)
            child_pose = move if pose is None else pose @ move
            self.walk(joint.child, child_path, child_link, child_pose, origin, density, material)

    def link_name(self, path: str) -> str:
        """The link's name: its path, made unique against the root link 'base'."""
        used = {link.name for link in self.links}
        name = path
        while name in used:
            name += "_link"
        return name

    def add_part(self, node: Asset, path: str, link: str, pose: np.ndarray | None,
                 density: float | None, material: str | None = None) -> None:
        if node._primitive is not None:
            prim = node._primitive
            verts, faces, deviation = primitive_mesh(prim, pose, self.tol)
            bounds = prim.bounds(pose)
            color, alpha, kind = prim.color, prim.alpha, prim.kind
            unit_frame = prim.matrix if pose is None else pose @ prim.matrix
        else:
            solid = boolean_solid(node, self.tol)
            if pose is not None:
                solid = solid.transformed(pose)
            bounds = solid.bounds()
            if bounds is None:  # the boolean removed everything: no part, but the checks say so
                self.emptied.append(path)
                return
            verts, faces = solid.arrays
            deviation = solid.deviation
            rgba = link_rgba(node)  # link colour if set, else the base operand's
            color, alpha, kind = rgba[:3], rgba[3], "boolean"
            unit_frame = None
        if material is not None:  # the preset's look where the program kept the defaults
            preset = MATERIALS[material]
            if tuple(color) == DEFAULT_COLOR and node._link_color is None:
                color = preset.color
            if alpha is None or (kind == "boolean" and alpha == 1.0):
                alpha = preset.alpha
        self.parts.append(
            Part(
                path=path,
                link=link,
                vertices=_readonly(np.asarray(verts, dtype=np.float64)),
                faces=_readonly(np.asarray(faces, dtype=np.int64)),
                color=tuple(color),
                alpha=1.0 if alpha is None else float(alpha),
                bounds=_readonly(np.asarray(bounds, dtype=np.float64)),
                kind=kind,
                label=node.label,
                deviation=float(deviation),
                density=density if density is not None or material is None else MATERIALS[material].density,
                primitive=unit_frame,
                material=material,
            )
        )

