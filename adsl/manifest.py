"""A JSON-safe description of an Asset tree (``export_manifest``).

The layout follows the paper's reference implementation, so tools written for
its manifests can read ours::

    {"label": "Laptop",
     "primitives": [{"type": "cube", "params": {"center": [..], "scale": [..]},
                     "xform": 4x4 rows, "color": [r, g, b], "alpha": null}],
     "children": {"lid": {...}},
     "joints": {"hinge": {"spec": {"name", "joint_type", "axis", "origin", "limit",
                                   "initial", "effort", "velocity", "damping", "friction"},
                          "child": {...}}},
     "link_color": null or [r, g, b, a],
     "density": kg/m^3}                      # only on nodes given one by set_density

A primitive's world geometry is ``xform @ params`` (``scale`` is the full edge
length of a cube). A boolean node lists one marker primitive ``{"type":
"boolean", "params": {"mode": "UNION" | "INTERSECT" | "DIFFERENCE" | "XOR"}}``
and its operands as children (``base``, ``op_0``, ...). Unlike the reference,
joint children are **not** rebased: every coordinate, including a jointed
child's geometry and each joint ``origin``, is in the root's frame at the zero
pose (``axis`` is in that frame too). There is no loader: this is a record,
not a file format to build from.
"""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np

from adsl.asset import Asset, ensure_asset

__all__ = ["asset_manifest", "export_manifest"]

_MODES = {"union": "UNION", "intersection": "INTERSECT", "difference": "DIFFERENCE", "xor": "XOR", "hull": "HULL"}
_PARAM_NAMES = {"size": "scale"}  # our internal name -> the constructor argument


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    return value


def asset_manifest(
    asset: Asset,
    *,
    include_primitives: bool = True,
    include_transforms: bool = True,
    include_joints: bool = True,
    include_children: bool = True,
) -> dict:
    """The manifest of ``asset`` as a plain dict (see the module docstring)."""
    asset = ensure_asset(asset, "export_manifest", "asset")
    flags = {
        "include_primitives": include_primitives,
        "include_transforms": include_transforms,
        "include_joints": include_joints,
        "include_children": include_children,
    }
    primitives = []
    if include_primitives and asset._primitive is not None:
        prim = asset._primitive
        record = {
            "type": prim.kind,
            "params": {_PARAM_NAMES.get(k, k): _plain(v) for k, v in prim.params.items()},
            "color": list(prim.color),
            "alpha": prim.alpha,
        }
        if include_transforms:
            record["xform"] = prim.xform.tolist()
        primitives.append(record)
    elif include_primitives and asset._boolean is not None:
        primitives.append(
            {"type": "boolean", "params": {"mode": _MODES[asset._boolean]}, "color": [1.0, 1.0, 1.0], "alpha": None}
        )
    joints = {}
    if include_joints:
        for name, joint in asset.joints.items():
            spec = joint.to_dict()
            spec["limit"] = None if spec["limit"] is None else list(spec["limit"])
            if not include_transforms:
                spec.pop("origin")
            child = asset_manifest(joint.child, **flags) if include_children else None
            joints[name] = {"spec": spec, "child": child}
    link_color = None
    if asset._link_color is not None:
        link_color = [*asset._link_color, float(asset._link_alpha)]
    out = {
        "label": asset.label,
        "primitives": primitives,
        "children": {name: asset_manifest(part, **flags) for name, part in asset.parts.items()},
        "joints": joints,
        "link_color": link_color,
    }
    if asset._density is not None:  # an extension: only where set_density put one
        out["density"] = float(asset._density)
    return out


def export_manifest(
    asset: Asset,
    filepath: str | os.PathLike | None = None,
    *,
    include_primitives: bool = True,
    include_transforms: bool = True,
    include_joints: bool = True,
    include_children: bool = True,
    indent: int | None = 2,
) -> dict:
    """A JSON-safe dict describing ``asset``'s tree: labels, primitives with
    their parameters, colours and 4x4 ``xform``, joints with their specs and
    child trees. With ``filepath`` it is also written there as JSON (sorted
    keys, parent folders created). ``include_joints=True, include_children=False``
    keeps the joint specs but leaves each ``child`` as ``null``."""
    manifest = asset_manifest(
        asset,
        include_primitives=include_primitives,
        include_transforms=include_transforms,
        include_joints=include_joints,
        include_children=include_children,
    )
    if filepath is not None:
        from adsl.atomic import atomic_write

        atomic_write(filepath, json.dumps(manifest, indent=indent, sort_keys=True, ensure_ascii=False) + "\n")
    return manifest
