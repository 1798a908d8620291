"""``to_urdf`` and ``export_manifest``: the two exporters of the paper's public
names that write nothing by default (from ``adsl.core``)."""

from __future__ import annotations

import json
import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from adsl.core import *

# slow: a URDF export round trip through a real App
pytestmark = pytest.mark.slow


def _hinged_box():
    box = Asset("Box")
    box.attach_part("body", Cube((0.4, 0.3, 0.2), center=(0, 0, 0.1), color=(0.5, 0.2, 0.1)))
    box.attach_part("lid", translate_shape(Cube((0.4, 0.3, 0.02)), (0, 0, 0.21)))
    box.revolute("lid", axis="-x", origin=(0, 0.15, 0.2), limit=(0, 1.5), initial=0.4)
    box.attach_part("cut", boolean_difference(Cube(0.1, center=(0.5, 0, 0.05)), Sphere(0.06, center=(0.5, 0, 0.1))))
    return box


@pytest.mark.parametrize("stem", ["robot", "my box"])
def test_export_to_urdf_is_the_text_export_urdf_writes(tmp_path, stem):
    box = _hinged_box()
    text = to_urdf(box, name=stem)
    assert isinstance(text, str) and not list(tmp_path.iterdir())
    path = export_urdf(box, tmp_path / f"{stem}.urdf")
    assert (tmp_path / f"{stem}.urdf").read_text(encoding="utf-8") == text and path.endswith(".urdf")
    meshes = [m.get("filename") for m in ET.fromstring(text).iter("mesh")]
    assert meshes and all(os.path.isfile(tmp_path / m) for m in meshes)  # relative to the URDF
    assert [j.get("name") for j in ET.fromstring(text).iter("joint")] == ["lid"]
    with pytest.raises(ValueError, match="name must be a non-empty"):
        to_urdf(box, name="")
    with pytest.raises(ValueError, match="density"):
        to_urdf(box, density=-1)


def test_export_manifest_describes_the_tree(tmp_path):
    box = _hinged_box()
    target = tmp_path / "nested" / "box.json"
    manifest = export_manifest(box, target)
    assert json.loads(target.read_text()) == manifest == json.loads(json.dumps(manifest))
    assert manifest["label"] == "Box" and list(manifest["children"]) == ["body", "cut"]
    body = manifest["children"]["body"]["primitives"][0]
    assert body["type"] == "cube" and body["params"] == {"center": [0, 0, 0.1], "scale": [0.4, 0.3, 0.2]}
    assert body["color"] == [0.5, 0.2, 0.1] and body["alpha"] is None
    cut = manifest["children"]["cut"]
    assert cut["primitives"][0]["params"] == {"mode": "DIFFERENCE"} and list(cut["children"]) == ["base", "op_0"]
    lid = manifest["joints"]["lid"]
    assert lid["spec"]["joint_type"] == "revolute" and lid["spec"]["limit"] == [0, 1.5]
    assert lid["spec"]["initial"] == 0.4 and lid["spec"]["axis"] == [-1, 0, 0]
    np.testing.assert_allclose(np.array(lid["spec"]["origin"])[:3, 3], [0, 0.15, 0.2])
    # xform @ params gives the zero-pose world geometry (children are not rebased)
    prim = lid["child"]["primitives"][0]
    corner = np.array(prim["xform"]) @ [
        *(np.array(prim["params"]["center"]) + np.array(prim["params"]["scale"]) / 2),
        1,
    ]
    np.testing.assert_allclose(corner[:3], [0.2, 0.15, 0.22], atol=1e-12)
    bare = export_manifest(box, include_transforms=False, include_children=False)
    assert "origin" not in bare["joints"]["lid"]["spec"] and bare["joints"]["lid"]["child"] is None
    assert "xform" not in bare["children"]["body"]["primitives"][0]
    assert export_manifest(box, include_joints=False)["joints"] == {}
    assert export_manifest(box, include_primitives=False)["children"]["body"]["primitives"] == []
    tinted = Asset("t").set_link_color((1, 0, 0), alpha=0.5)
    assert export_manifest(tinted)["link_color"] == [1, 0, 0, 0.5]
    with pytest.raises(TypeError, match="must be an Asset"):
        export_manifest({"label": "x"})


def test_manifest_records_densities_only_where_set():
    lamp = Asset("Lamp")
    lamp.attach_part("base", set_density(Cylinder(0.1, height=0.02, center=(0, 0, 0.01)), 7850))
    lamp.attach_part("pole", Cylinder(0.01, height=0.4, center=(0, 0, 0.22)))
    m = export_manifest(lamp)
    assert m["children"]["base"]["density"] == 7850.0
    assert "density" not in m["children"]["pole"] and "density" not in m  # the paper's layout otherwise
