"""Material presets: density into inertials and checks, friction into MJCF/URDF, looks into GLB and renders."""

from __future__ import annotations

import json
import struct
import xml.etree.ElementTree as ET
from dataclasses import replace

import numpy as np
import pytest

from adsl import Asset, Cube, Cylinder, Sphere, boolean_difference, set_density, set_material
from adsl.errors import DslArgumentError
from adsl.evaluate import evaluate
from adsl.export import export_mjcf, export_urdf, glb_bytes
from adsl.materials import MATERIALS, mass_note
from adsl.scene import Scene

# slow: renders
pytestmark = pytest.mark.slow


def _one(shape, label="a"):
    asset = Asset(label)
    asset.attach_part("p", shape)
    return asset


def test_steel_cube_of_side_a_tenth_weighs_7_85_kg(tmp_path):
    robot = ET.parse(export_urdf(_one(Cube(0.1, material="steel")), tmp_path / "r.urdf")).getroot()
    assert float(robot.find("link/inertial/mass").get("value")) == pytest.approx(7.85, rel=1e-9)
    izz = float(robot.find("link/inertial/inertia").get("izz"))
    assert izz == pytest.approx(7.85 * (0.1**2 + 0.1**2) / 12, rel=1e-9)  # m (a² + b²) / 12
    side = json.load(open(tmp_path / "r.joint_states.json"))
    assert side["mass_kg"] == pytest.approx(7.85) and side["default_density_parts"] == []


def test_aluminium_cylinder_closed_form(tmp_path):
    asset = _one(Cylinder(0.05, height=0.2, material="aluminum"))  # the alias
    part = evaluate(asset).parts[0]
    assert part.material == "aluminium" and part.density == 2700.0
    mass = float(ET.parse(export_urdf(asset, tmp_path / "r.urdf")).getroot().find("link/inertial/mass").get("value"))
    assert mass == pytest.approx(2700 * part.volume(), rel=1e-9)
    assert mass == pytest.approx(2700 * np.pi * 0.05**2 * 0.2, rel=1e-2)  # the mesh is inscribed


def test_explicit_density_and_colour_win_and_assets_pass_materials_down():
    asset = Asset("shelf", material="wood")
    asset.attach_part("board", Cube((1, 0.3, 0.02)))
    asset.attach_part("red", Cube(0.1, center=(0, 0, 0.5), color=(1, 0, 0)))
    asset.attach_part("lead", set_density(Cube(0.1, center=(0, 0, 1)), 11340))
    asset.attach_part("pane", Cube(0.1, center=(0, 0, 2), material="glass"))
    asset.attach_part("cut", boolean_difference(Cube(0.2, center=(0, 0, 3)), Sphere(0.12, center=(0, 0, 3.1))))
    parts = {p.path: p for p in evaluate(asset).parts}
    assert parts["board"].material == "wood" and parts["board"].density == 700
    assert parts["board"].color == MATERIALS["wood"].color
    assert parts["red"].color == (1.0, 0.0, 0.0) and parts["red"].density == 700
    assert parts["lead"].density == 11340 and parts["lead"].material == "wood"
    assert parts["pane"].material == "glass" and parts["pane"].alpha == pytest.approx(0.3)
    assert parts["cut"].material == "wood" and parts["cut"].density == 700
    coated = set_material(Cube(0.1), "rubber")
    assert evaluate(_one(coated)).parts[0].density == MATERIALS["rubber"].density


def test_unknown_material_is_named_with_the_choices():
    with pytest.raises(
        DslArgumentError, match=r"Cube: unknown material 'stell'; presets are wood, steel.*did you mean 'steel'"
    ):
        Cube(1, material="stell")
    with pytest.raises(DslArgumentError, match="set_material: material must be a preset name"):
        set_material(Cube(1), 7850)


def test_material_crosses_the_scene_boundary_and_is_validated():
    scene = evaluate(_one(Cube(0.1, material="ceramic")))
    again = Scene.from_bytes(scene.to_bytes())
    assert again.parts[0].material == "ceramic" and again.parts[0].density == MATERIALS["ceramic"].density
    forged = replace(scene, parts=(replace(scene.parts[0], material="unobtainium"),))
    with pytest.raises(ValueError, match="material 'unobtainium' is not one of wood"):
        Scene.from_bytes(forged.to_bytes())


def test_mass_note_says_once_which_parts_default():
    asset = _one(Cube(0.1, material="steel"))
    asset.attach_part("q", Cube(0.1, center=(1, 0, 0)))
    total, text = mass_note(evaluate(asset))
    assert total == pytest.approx(7.85 + 1.0)
    assert text.count("1000 kg/m^3") == 1 and "1 of 2 parts" in text and ": q;" in text
    assert "parts have no material" not in mass_note(evaluate(_one(Cube(0.1, material="wood"))))[1]


def _gltf(data: bytes) -> dict:
    length = struct.unpack_from("<I", data, 12)[0]
    return json.loads(data[20 : 20 + length])


def test_glb_materials_carry_the_look():
    asset = _one(Cube(0.1, material="steel"))
    asset.attach_part("bulb", Sphere(0.05, center=(0, 0, 0.3), material="light"))
    asset.attach_part("pane", Cube(0.1, center=(0.5, 0, 0), material="glass"))
    asset.attach_part("plain", Cube(0.1, center=(1, 0, 0), color=(0.2, 0.3, 0.4)))
    doc = _gltf(glb_bytes(evaluate(asset)))
    mats = {m["name"].rsplit("_", 1)[-1]: m for m in doc["materials"]}
    assert mats["steel"]["pbrMetallicRoughness"]["metallicFactor"] == 1.0
    assert mats["steel"]["pbrMetallicRoughness"]["roughnessFactor"] == MATERIALS["steel"].roughness
    assert mats["light"]["emissiveFactor"] == list(MATERIALS["light"].emissive)
    assert mats["glass"]["alphaMode"] == "BLEND"
    assert mats["glass"]["extensions"]["KHR_materials_transmission"]["transmissionFactor"] == 0.9
    assert doc["extensionsUsed"] == ["KHR_materials_transmission"]
    plain = [m for m in doc["materials"] if m["pbrMetallicRoughness"]["baseColorFactor"][:3] == [0.2, 0.3, 0.4]]
    assert plain and plain[0]["pbrMetallicRoughness"]["metallicFactor"] == 0.0


def test_friction_reaches_mjcf_and_pybullet(tmp_path):
    asset = _one(Cube(0.1, material="rubber"))
    mujoco = pytest.importorskip("mujoco")
    model = mujoco.MjModel.from_xml_path(export_mjcf(asset, tmp_path / "r.xml"))
    colliding = model.geom_contype > 0
    assert model.geom_friction[colliding, 0] == pytest.approx([MATERIALS["rubber"].friction])
    urdf = ET.parse(export_urdf(asset, tmp_path / "r.urdf")).getroot()
    assert float(urdf.find("link/contact/lateral_friction").get("value")) == MATERIALS["rubber"].friction
    pybullet = pytest.importorskip("pybullet")
    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(tmp_path / "r.urdf"), physicsClientId=client)
        assert pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[1] == pytest.approx(1.0)
    finally:
        pybullet.disconnect(client)


def test_stable_check_weighs_materials():
    """A steel base holds up a padded arm head; a steel head over a padded base tips over."""
    from adsl.checks import check_constraints

    def lamp(base, head):
        a = Asset("lamp")
        a.attach_part("base", Cube((0.1, 0.1, 0.02), center=(0, 0, 0.01), material=base))
        a.attach_part("arm", Cube((0.02, 0.02, 0.5), center=(0, 0, 0.27), material="wood"))
        a.attach_part("head", Cube((0.3, 0.06, 0.06), center=(0.16, 0, 0.55), material=head))
        return evaluate(a)

    def stable(scene):
        (verdict,) = check_constraints(scene, [{"kind": "stable"}], defaults=False).verdicts
        return verdict.passed

    assert stable(lamp("steel", "fabric"))
    assert not stable(lamp("fabric", "steel"))


def _luminance_per_part(scene, size=256):
    """{part path: luminances of its pixels} in one shaded front view."""
    from adsl.render import render_views

    kw = dict(views=1, size=size, elevation=20.0)
    shaded = np.asarray(render_views(scene, **kw).images[0])[..., :3].astype(float).mean(axis=2)
    ids = render_views(scene, mode="parts", **kw)
    out = {}
    for path, rgb in ids.legend.items():
        mask = (np.asarray(ids.images[0])[..., :3] == np.asarray(rgb, np.uint8)).all(axis=2)
        out[path] = shaded[mask]
    return out


def test_chrome_and_rubber_of_one_colour_render_differently():
    asset = Asset("pair")
    for name, x in (("chrome", 0.0), ("rubber", 0.3)):
        asset.attach_part(name, Sphere(0.1, center=(x, 0, 0.12), color=(0.6, 0.6, 0.62), material=name))
    pixels = _luminance_per_part(evaluate(asset))
    chrome, rubber = pixels["chrome"], pixels["rubber"]
    assert len(chrome) > 500 and len(rubber) > 500
    # Chrome: near-white highlights and a studio's dark band; rubber: a soft matte gradient.
    assert chrome.max() > rubber.max() + 40
    assert np.percentile(chrome, 5) < np.percentile(rubber, 5) - 20


def test_finish_presets_reach_the_glb():
    asset = Asset("set")
    for i, name in enumerate(("chrome", "brushed_metal", "glazed_ceramic", "leather", "tinted_glass", "screen")):
        asset.attach_part(name, Cube(0.1, center=(0.2 * i, 0, 0.05), material=name))
    doc = _gltf(glb_bytes(evaluate(asset)))
    for name in ("chrome", "brushed_metal", "glazed_ceramic", "leather", "tinted_glass", "screen"):
        (mat,) = [m for m in doc["materials"] if m["name"].endswith("_" + name)]
        pbr, preset = mat["pbrMetallicRoughness"], MATERIALS[name]
        assert (pbr["metallicFactor"], pbr["roughnessFactor"]) == (preset.metalness, preset.roughness)
        assert pbr["baseColorFactor"][3] == pytest.approx(preset.alpha)
    assert MATERIALS["chrome"].roughness < MATERIALS["brushed_metal"].roughness
    tinted = next(m for m in doc["materials"] if m["name"].endswith("_tinted_glass"))
    assert tinted["alphaMode"] == "BLEND" and "KHR_materials_transmission" in tinted["extensions"]
    assert evaluate(_one(Cube(0.1, material="clear_glass"))).parts[0].material == "glass"
