"""Per-part density: set_density, its inheritance, the Scene field, URDF
inertials and the centre of mass of the `stable` check."""

from __future__ import annotations

import io
import json
import math
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from adsl.checks import check_constraints
from adsl.core import (
    Asset,
    Cube,
    boolean_difference,
    set_density,
    to_urdf,
    translate_shape,
)
from adsl.evaluate import evaluate
from adsl.scene import Scene

STEEL, ALUMINIUM, WOOD = 7850.0, 2700.0, 600.0


def _densities(asset: Asset) -> dict[str, float | None]:
    return {p.path: p.density for p in evaluate(asset).parts}


# -- validation ---------------------------------------------------------------
@pytest.mark.parametrize("bad", [0, -5.0, math.nan, math.inf, -math.inf])
def test_density_must_be_finite_and_positive(bad):
    with pytest.raises(ValueError) as err:
        set_density(Cube(1), bad)
    text = str(err.value)
    assert "set_density" in text and "density" in text and repr(bad) in text
    assert "> 0" in text and "steel ~7850" in text and "water 1000" in text


@pytest.mark.parametrize("bad", ["heavy", None, True, (1000,)])
def test_density_must_be_a_number(bad):
    with pytest.raises(TypeError, match=r"set_density: density must be a number in kg/m\^3") as err:
        set_density(Cube(1), bad)
    assert repr(bad) in str(err.value) and "wood ~600" in str(err.value)


def test_shape_must_be_an_asset():
    with pytest.raises(TypeError, match="set_density: shape must be an Asset"):
        set_density(7850, Cube(1))


# -- inheritance ----------------------------------------------------------------
def _lamp_tree() -> Asset:
    lamp = Asset("Lamp")
    lamp.attach_part("foot", Cube((0.2, 0.2, 0.05), center=(0, 0, 0.025)))
    head = Asset("Head")
    head.attach_part("shade", Cube(0.1, center=(0, 0, 0.4)))
    head.attach_part("bulb", set_density(Cube(0.02, center=(0, 0, 0.34)), 2500))
    lamp.attach_part("head", head)
    lamp.revolute("head", axis="+z", origin=(0, 0, 0.3))
    return lamp


def test_leaves_inherit_and_their_own_density_wins():
    lamp = set_density(_lamp_tree(), ALUMINIUM)
    assert _densities(lamp) == {"foot": ALUMINIUM, "head/shade": ALUMINIUM, "head/bulb": 2500.0}
    # Jointed children inherit too: density is a material, not a link property.
    assert {p.link for p in evaluate(lamp).parts} == {"base", "head"}
    # The nearest setting wins: a subtree set later overrides the whole-asset default.
    lamp.detach_part("foot")
    lamp.attach_part("foot", set_density(Cube((0.2, 0.2, 0.05), center=(0, 0, 0.025)), STEEL))
    assert _densities(lamp)["foot"] == STEEL
    # Setting the root again replaces the root's own value, not the leaves' own.
    again = set_density(lamp, WOOD)
    assert _densities(again) == {"head/shade": WOOD, "head/bulb": 2500.0, "foot": STEEL}


def test_unset_density_is_none():
    assert set(_densities(_lamp_tree()).values()) == {None, 2500.0}


def test_boolean_takes_its_own_else_its_first_operand_else_inherited():
    plate = Cube((0.4, 0.4, 0.02))
    hole = set_density(Cube(0.05), STEEL)  # a subtractor's density is not the result's
    group = Asset("G")
    group.attach_part("plain", boolean_difference(plate, hole))
    group.attach_part("steel", boolean_difference(set_density(plate, STEEL), Cube(0.05)))
    group.attach_part("own", set_density(boolean_difference(set_density(plate, STEEL), hole), WOOD))
    assert _densities(group) == {"plain": None, "steel": STEEL, "own": WOOD}
    assert _densities(set_density(group, ALUMINIUM)) == {"plain": ALUMINIUM, "steel": STEEL, "own": WOOD}


def test_no_aliasing_the_input_keeps_no_density():
    tree = _lamp_tree()
    before = evaluate(tree)
    heavy = set_density(tree, STEEL)
    assert heavy is not tree and heavy["head"] is not tree["head"]
    assert evaluate(tree) is before  # the input was not touched (its cache survives)
    assert _densities(tree)["foot"] is None
    # A part taken from a tree comes back as an unparented copy; the tree is unchanged.
    foot = set_density(tree["foot"], STEEL)
    assert foot.parent is None and tree["foot"].parent is tree
    assert _densities(tree)["foot"] is None and _densities(foot) == {"Cube": STEEL}


def test_copies_and_transforms_keep_the_density():
    cube = set_density(Cube(1), WOOD)
    assert _densities(cube.copy()) == {"Cube": WOOD}
    assert _densities(translate_shape(cube, (1, 0, 0))) == {"Cube": WOOD}


# -- Scene ------------------------------------------------------------------------
def test_scene_round_trip_carries_density():
    scene = evaluate(set_density(_lamp_tree(), ALUMINIUM))
    back = Scene.from_bytes(scene.to_bytes())
    assert [p.density for p in back.parts] == [ALUMINIUM, ALUMINIUM, 2500.0]
    plain = Scene.from_bytes(evaluate(_lamp_tree()).to_bytes())
    assert [p.density for p in plain.parts] == [None, None, 2500.0]


def test_scene_written_before_densities_loads_as_none():
    data = evaluate(set_density(_lamp_tree(), ALUMINIUM)).to_bytes()
    src = zipfile.ZipFile(io.BytesIO(data))
    header = json.loads(src.read("scene.json"))
    for part in header["parts"]:
        del part["density"]
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as out:
        for name in src.namelist():
            out.writestr(name, json.dumps(header) if name == "scene.json" else src.read(name))
    old = Scene.from_bytes(buf.getvalue())
    assert [p.density for p in old.parts] == [None, None, None]
    assert np.array_equal(old.parts[0].vertices, evaluate(_lamp_tree()).parts[0].vertices)


# -- URDF -----------------------------------------------------------------------------
def _inertial(asset, **kwargs) -> tuple[float, np.ndarray, dict[str, float]]:
    link = ET.fromstring(to_urdf(asset, **kwargs)).find("link")
    inertial = link.find("inertial")
    com = np.array([float(x) for x in inertial.find("origin").get("xyz").split()])
    inertia = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
    return float(inertial.find("mass").get("value")), com, inertia


def _box_inertia(m: float, size) -> np.ndarray:
    a, b, c = size
    return m / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


def test_urdf_two_densities_in_one_link_match_the_hand_values():
    # A wooden 0.2 x 0.1 x 0.1 block at the origin and a steel 0.1 cube beside
    # it, offset in x and y (touching, not overlapping), both on the root link.
    size_a, centre_a = (0.2, 0.1, 0.1), np.array([0.0, 0.0, 0.05])
    size_b, centre_b = (0.1, 0.1, 0.1), np.array([0.15, 0.05, 0.05])
    asset = Asset("Pair")
    asset.attach_part("wood", set_density(Cube(size_a, center=centre_a), WOOD))
    asset.attach_part("steel", set_density(Cube(size_b, center=centre_b), STEEL))
    m_a, m_b = WOOD * 0.002, STEEL * 0.001  # 1.2 kg and 7.85 kg
    mass = m_a + m_b
    com = (m_a * centre_a + m_b * centre_b) / mass
    # Parallel-axis theorem: I = sum(I_own + m (|r|^2 E - r r^T)), r from the common COM.
    expected = np.zeros((3, 3))
    for m, size, centre in ((m_a, size_a, centre_a), (m_b, size_b, centre_b)):
        r = centre - com
        expected += _box_inertia(m, size) + m * (r @ r * np.eye(3) - np.outer(r, r))
    got_mass, got_com, got = _inertial(asset)
    assert got_mass == pytest.approx(mass, rel=1e-12)
    assert np.allclose(got_com, com, rtol=0, atol=1e-12)
    assert got["izz"] == pytest.approx(expected[2, 2], rel=1e-9)
    assert got["izz"] == pytest.approx(
        m_a * (0.04 + 0.01) / 12
        + m_a * (com[0] ** 2 + com[1] ** 2)
        + m_b * (0.01 + 0.01) / 12
        + m_b * ((0.15 - com[0]) ** 2 + (0.05 - com[1]) ** 2),
        rel=1e-9,
    )
    for key, (i, j) in {"ixx": (0, 0), "iyy": (1, 1), "ixy": (0, 1), "ixz": (0, 2), "iyz": (1, 2)}.items():
        assert got[key] == pytest.approx(expected[i, j], rel=1e-9, abs=1e-15), key
    assert got["ixy"] < 0  # the offsets in x and y have the same sign


def test_urdf_unset_parts_use_the_export_density():
    asset = Asset("Pair")
    asset.attach_part("plain", Cube(0.1, center=(0, 0, 0.05)))
    asset.attach_part("steel", set_density(Cube(0.1, center=(0.1, 0, 0.05)), STEEL))
    mass, com, _ = _inertial(asset, density=WOOD)
    assert mass == pytest.approx(0.001 * (WOOD + STEEL), rel=1e-12)
    assert com[0] == pytest.approx(0.1 * STEEL / (WOOD + STEEL), rel=1e-12)
    assert _inertial(set_density(asset, 1.0), density=WOOD)[0] == pytest.approx(0.001 * (1.0 + STEEL))


def test_urdf_overlap_is_united_only_within_one_density():
    def pair(second_density):
        asset = Asset("Overlap")
        asset.attach_part("a", Cube(0.1, center=(0, 0, 0.05)))
        asset.attach_part("b", set_density(Cube(0.1, center=(0.05, 0, 0.05)), second_density))
        return asset

    # Same density: the union (0.15 x 0.1 x 0.1), the shared half-cube weighed once.
    assert _inertial(pair(1000.0))[0] == pytest.approx(1000.0 * 0.0015, rel=1e-9)
    # Different densities: each part keeps its whole volume (the per-part sum).
    assert _inertial(pair(STEEL))[0] == pytest.approx(0.001 * (1000.0 + STEEL), rel=1e-9)


# -- stable ---------------------------------------------------------------------------
def _desk_lamp(base_density=None, arm_density=None) -> Asset:
    """A 0.2 m square foot with a post, an arm reaching 0.4 m out and a shade
    hanging from its end: by volume alone the centre of mass is past the foot."""
    foot = Cube((0.2, 0.2, 0.05), center=(0, 0, 0.025))
    arm = Asset("Arm")
    arm.attach_part("post", Cube((0.02, 0.02, 0.4), center=(0, 0, 0.25)))
    arm.attach_part("reach", Cube((0.4, 0.02, 0.02), center=(0.2, 0, 0.46)))
    arm.attach_part("shade", Cube(0.1, center=(0.35, 0, 0.40)))
    lamp = Asset("Lamp")
    lamp.attach_part("foot", foot if base_density is None else set_density(foot, base_density))
    lamp.attach_part("arm", arm if arm_density is None else set_density(arm, arm_density))
    return lamp


def _stable(asset):
    return check_constraints(asset, [{"kind": "stable"}], defaults=False).verdicts[0]


def test_stable_follows_a_heavy_base():
    heavy = _stable(_desk_lamp(STEEL, ALUMINIUM))
    assert heavy.passed, heavy.message
    assert heavy.measured > 0.04  # COM about 0.054 from the centre: well inside the 0.1 half-width
    for uniform in (_desk_lamp(), _desk_lamp(STEEL, STEEL), set_density(_desk_lamp(), ALUMINIUM)):
        verdict = _stable(uniform)
        assert not verdict.passed and "would tip" in verdict.message
        assert verdict.measured == pytest.approx(_stable(_desk_lamp()).measured, abs=1e-12)
        assert "set_density" in verdict.hint
