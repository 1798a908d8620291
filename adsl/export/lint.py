"""A strict URDF linter: the checks common URDF tools skip.

``check_urdf`` accepts ``lower > upper``, zero axes, negative masses and
missing mesh files; other loaders accept duplicate names or orphan links.
:func:`lint_urdf` refuses all of these and names the link or joint at fault.
It runs on every URDF :func:`adsl.export.export_urdf` writes, before the
file is published.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping

import numpy as np

from adsl.errors import URDFLintError

__all__ = ["lint_urdf", "URDFLintError", "is_closed"]

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


def lint_urdf(path, *, check_meshes: bool = True, meshes: Mapping[str, tuple] | None = None) -> dict:
    """Check the URDF at ``path``; raise :class:`URDFLintError` listing all
    problems, or return ``{"links": n, "joints": m, "root": name}``.

    ``meshes`` (``{filename as in the URDF: (vertices, faces)}``): the
    arrays an exporter has just written to those files; each such file must
    exist, and its closure is checked on the arrays instead of reading the
    file back (a fresh export then loads no mesh library)."""
    path = os.fspath(path)
    try:
        robot = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise URDFLintError(path, [f"cannot parse XML: {exc}"]) from None
    problems: list[str] = []
    if robot.tag != "robot" or not robot.get("name"):
        problems.append("the root element must be <robot name=...>")
    links = robot.findall("link")
    link_names = [link.get("name", "") for link in links]
    _unique("link", link_names, problems)
    joint_names = [j.get("name", "") for j in robot.findall("joint")]
    _unique("joint", joint_names, problems)
    for link in links:
        _lint_link(link, os.path.dirname(os.path.abspath(path)), problems, check_meshes, meshes or {})
    parent_of: dict[str, str] = {}
    for joint in robot.findall("joint"):
        _lint_joint(joint, set(link_names), parent_of, problems)
    root = _lint_tree(link_names, parent_of, problems)
    if problems:
        raise URDFLintError(path, problems)
    return {"links": len(links), "joints": len(joint_names), "root": root}


def _unique(kind: str, names: list[str], problems: list[str]) -> None:
    seen = set()
    for name in names:
        if not name:
            problems.append(f"a {kind} has no name")
        elif name in seen:
            problems.append(f"{kind} name {name!r} is used more than once")
        seen.add(name)


def _floats(text: str | None, n: int, what: str, problems: list[str]) -> np.ndarray | None:
    try:
        values = np.array([float(t) for t in (text or "").split()])
    except ValueError:
        problems.append(f"{what} is not numeric: {text!r}")
        return None
    if values.shape != (n,) or not np.isfinite(values).all():
        problems.append(f"{what} must be {n} finite numbers, got {text!r}")
        return None
    return values


def _lint_origin(el, what: str, problems: list[str]) -> None:
    origin = el.find("origin")
    if origin is not None:
        _floats(origin.get("xyz", "0 0 0"), 3, f"{what} origin xyz", problems)
        _floats(origin.get("rpy", "0 0 0"), 3, f"{what} origin rpy", problems)


def _lint_link(link, base_dir: str, problems: list[str], check_meshes: bool, meshes: Mapping[str, tuple]) -> None:
    name = link.get("name", "")
    inertial = link.find("inertial")
    if inertial is not None:
        _lint_origin(inertial, f"link {name!r} inertial", problems)
        mass_el = inertial.find("mass")
        mass = _floats(mass_el.get("value") if mass_el is not None else None, 1, f"link {name!r} mass", problems)
        if mass is not None and not mass[0] > 0:
            problems.append(f"link {name!r} has non-positive mass {mass[0]}")
        _lint_inertia(inertial.find("inertia"), name, problems)
    for kind in ("visual", "collision"):
        for element in link.findall(kind):
            _lint_origin(element, f"link {name!r} {kind}", problems)
            mesh = element.find("geometry/mesh")
            if mesh is not None and check_meshes:
                _lint_mesh(mesh.get("filename", ""), base_dir, f"link {name!r} {kind}", problems, meshes)


def _lint_inertia(el, name: str, problems: list[str]) -> None:
    if el is None:
        problems.append(f"link {name!r} has <inertial> without <inertia>")
        return
    try:
        i = {k: float(el.get(k, "nan")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    except ValueError:
        problems.append(f"link {name!r} inertia is not numeric")
        return
    tensor = np.array([[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]])
    if not np.isfinite(tensor).all():
        problems.append(f"link {name!r} inertia has missing or non-finite entries")
        return
    principal = np.linalg.eigvalsh(tensor)
    scale = max(abs(principal).max(), 1e-300)
    if principal.min() <= 0:
        problems.append(f"link {name!r} inertia is not positive definite (principal {principal})")
    elif 2 * principal.max() > principal.sum() * (1 + 1e-6) + 1e-12 * scale:
        problems.append(f"link {name!r} inertia breaks the triangle inequality (principal {principal})")


def _lint_mesh(filename: str, base_dir: str, what: str, problems: list[str], meshes: Mapping[str, tuple]) -> None:
    if filename.startswith("file://"):
        filename = filename[len("file://") :]
    if "://" in filename:
        problems.append(f"{what} mesh {filename!r}: only plain relative or absolute paths are checked")
        return
    full = os.path.join(base_dir, filename)
    if not os.path.isfile(full):
        problems.append(f"{what} mesh {filename!r} does not exist")
        return
    if filename in meshes:
        vertices, faces = meshes[filename]
    else:
        import trimesh

        try:
            mesh = trimesh.load(full, force="mesh", process=False)
        except Exception as exc:  # any loader failure is a lint finding, not a crash
            problems.append(f"{what} mesh {filename!r} cannot be read: {exc}")
            return
        vertices, faces = mesh.vertices, mesh.faces
    if not len(faces):
        problems.append(f"{what} mesh {filename!r} has no triangles")
    elif not is_closed(vertices, faces):
        problems.append(f"{what} mesh {filename!r} is not watertight (it has open or mis-oriented edges)")


def is_closed(vertices: np.ndarray, faces: np.ndarray) -> bool:
    """True when every directed edge ``a->b`` is matched by a ``b->a``.

    That is watertight with consistent winding, and unlike trimesh's
    ``is_watertight`` it also holds for closed parts that touch at an edge or
    a vertex (where an edge is shared by four faces, not two).
    """
    # Vertices equal to 9 decimals are one vertex (as trimesh's unique_rows(digits=9)).
    keys = np.round(np.asarray(vertices, dtype=np.float64) * 1e9).astype(np.int64)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    f = np.asarray(inverse).reshape(-1)[faces]
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0])]
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]).astype(np.int64)
    n = int(f.max()) + 1 if len(f) else 1
    forward = np.sort(edges[:, 0] * n + edges[:, 1])
    backward = np.sort(edges[:, 1] * n + edges[:, 0])
    return len(f) > 0 and bool(np.array_equal(forward, backward))


def _lint_joint(joint, links: set[str], parent_of: dict[str, str], problems: list[str]) -> None:
    name = joint.get("name", "")
    kind = joint.get("type", "")
    what = f"joint {name!r}"
    if kind not in JOINT_TYPES:
        problems.append(f"{what} has type {kind!r}; use one of {JOINT_TYPES}")
    parent = joint.find("parent")
    child = joint.find("child")
    p = parent.get("link") if parent is not None else None
    c = child.get("link") if child is not None else None
    for role, link in (("parent", p), ("child", c)):
        if not link:
            problems.append(f"{what} has no <{role} link=...>")
        elif link not in links:
            problems.append(f"{what} {role} link {link!r} does not exist")
    if c:
        if c in parent_of:
            problems.append(f"link {c!r} is the child of two joints")
        parent_of[c] = p or ""
    _lint_origin(joint, what, problems)
    if kind in ("revolute", "continuous", "prismatic", "planar"):
        axis_el = joint.find("axis")
        axis = _floats(axis_el.get("xyz") if axis_el is not None else "1 0 0", 3, f"{what} axis", problems)
        if axis is not None and not np.linalg.norm(axis) > 1e-9:
            problems.append(f"{what} has a zero axis")
    limit = joint.find("limit")
    if kind in ("revolute", "prismatic"):
        if limit is None:
            problems.append(f"{what} ({kind}) needs a <limit lower upper effort velocity>")
            return
        values = {}
        for key in ("lower", "upper", "effort", "velocity"):
            v = _floats(limit.get(key, "0"), 1, f"{what} limit {key}", problems)
            values[key] = v[0] if v is not None else math.nan
        if values["lower"] > values["upper"]:
            problems.append(f"{what} limit lower {values['lower']} > upper {values['upper']}")
        for key in ("effort", "velocity"):
            if key not in limit.attrib:
                problems.append(f"{what} limit has no {key}")
            elif values[key] < 0:
                problems.append(f"{what} limit {key} is negative")


def _lint_tree(links: list[str], parent_of: dict[str, str], problems: list[str]) -> str | None:
    roots = [link for link in dict.fromkeys(links) if link not in parent_of]
    if len(roots) != 1:
        problems.append(f"the links must form one tree with a single root; roots found: {roots or 'none (a cycle)'}")
        return roots[0] if roots else None
    for link in links:
        seen, node = set(), link
        while node in parent_of:
            if node in seen:
                problems.append(f"link {link!r} is on a joint cycle")
                break
            seen.add(node)
            node = parent_of[node]
    return roots[0]
