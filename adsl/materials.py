"""Material presets: what a part is made of, for mass, contact and looks.

``material="steel"`` on a primitive or an Asset (or ``set_material``) gives
its solids a density (kg/m^3, used by URDF/MJCF inertials and the
``stable`` check), a sliding friction coefficient (MJCF geoms and PyBullet's
URDF ``<contact>``) and a physically based look for GLB, the renderer and the
viewer: a base colour (used only where the program left the default white),
roughness, metalness, and for glass transparency, for a bulb emission.

An explicit ``set_density`` anywhere above or on a part wins over its
material's density, and an explicit colour wins over its material's colour.
The nearest ``material`` to a part (its own, else its closest ancestor's) applies.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

from adsl.axes import suggest
from adsl.errors import DslArgumentError

__all__ = [
    "DEFAULT_COLOR",
    "MATERIALS",
    "Material",
    "mass_note",
    "material",
    "material_name",
    "solid_material",
]  # set_material: adsl.asset

DEFAULT_COLOR = (1.0, 1.0, 1.0)  # a primitive's colour when the program gives none


@dataclass(frozen=True)
class Material:
    """One preset. ``friction``: Coulomb sliding coefficient against a typical surface."""

    name: str
    density: float  # kg/m^3
    friction: float
    color: tuple[float, float, float]  # base colour (sRGB) where the program gave none
    roughness: float  # glTF roughnessFactor, 0 mirror .. 1 matte
    metalness: float  # glTF metallicFactor
    alpha: float = 1.0  # opacity where the program gave none
    transmission: float = 0.0  # glTF KHR_materials_transmission
    emissive: tuple[float, float, float] = (0.0, 0.0, 0.0)  # glTF emissiveFactor (linear)


# Densities are typical handbook values for the bulk material; fabric and paper
# are for padded upholstery and stacked sheets (a book), not the single fibre.
MATERIALS = MappingProxyType({m.name: m for m in (
    Material("wood", 700.0, 0.5, (0.72, 0.53, 0.34), 0.7, 0.0),
    Material("steel", 7850.0, 0.6, (0.62, 0.63, 0.66), 0.35, 1.0),
    Material("aluminium", 2700.0, 0.45, (0.8, 0.81, 0.83), 0.3, 1.0),
    Material("plastic", 1100.0, 0.35, (0.88, 0.88, 0.88), 0.45, 0.0),
    Material("glass", 2500.0, 0.4, (0.9, 0.95, 0.97), 0.05, 0.0, alpha=0.3, transmission=0.9),
    Material("ceramic", 2400.0, 0.5, (0.95, 0.94, 0.9), 0.25, 0.0),
    Material("rubber", 1100.0, 1.0, (0.12, 0.12, 0.12), 0.9, 0.0),
    Material("fabric", 300.0, 0.6, (0.45, 0.5, 0.6), 1.0, 0.0),
    Material("paper", 800.0, 0.4, (0.96, 0.95, 0.9), 0.9, 0.0),
    Material("light", 2500.0, 0.4, (1.0, 0.97, 0.88), 0.2, 0.0, emissive=(1.0, 0.9, 0.7)),
    # Finishes: the same bulk stuff as a preset above, a different surface.
    Material("chrome", 7850.0, 0.5, (0.82, 0.83, 0.85), 0.08, 1.0),
    Material("brushed_metal", 7850.0, 0.6, (0.7, 0.71, 0.73), 0.5, 1.0),
    Material("glazed_ceramic", 2400.0, 0.4, (0.93, 0.93, 0.9), 0.1, 0.0),
    Material("leather", 860.0, 0.6, (0.42, 0.26, 0.15), 0.6, 0.0),
    Material("tinted_glass", 2500.0, 0.4, (0.45, 0.55, 0.5), 0.05, 0.0, alpha=0.5, transmission=0.7),
    Material("screen", 2500.0, 0.4, (0.03, 0.035, 0.045), 0.15, 0.0),
)})  # fmt: skip
_ALIASES = {
    "aluminum": "aluminium",
    "iron": "steel",
    "metal": "steel",
    "bulb": "light",
    "cloth": "fabric",
    "porcelain": "ceramic",
    "timber": "wood",
    "clear_glass": "glass",
    "glaze": "glazed_ceramic",
    "brushed_aluminium": "brushed_metal",
    "display": "screen",
}


def material(name, func: str = "material") -> Material:
    """The preset called ``name`` (case-insensitive; a few aliases such as
    ``aluminum``); a clear error with the choices otherwise."""
    if isinstance(name, Material):
        return name
    if not isinstance(name, str):
        raise DslArgumentError(
            f"{func}: material must be a preset name ({', '.join(MATERIALS)}), got {type(name).__name__} {name!r}"
        )
    key = name.strip().lower()
    key = _ALIASES.get(key, key)
    if key not in MATERIALS:
        raise DslArgumentError(
            f"{func}: unknown material {name!r}; presets are {', '.join(MATERIALS)}"
            + suggest(key, [*MATERIALS, *_ALIASES])
        )
    return MATERIALS[key]


def material_name(value, func: str) -> str | None:
    """The preset name for a ``material=`` argument (None stays None)."""
    return None if value is None else material(value, func).name


def mass_note(scene, density: float = 1000.0) -> tuple[float, str]:
    """``(total kg, text)``: the scene's mass (part volume x density, overlaps
    counted twice) and, once, how many parts fell back to ``density``."""
    total, unset = 0.0, []
    for part in scene.parts:
        total += max(part.volume(), 0.0) * (density if part.density is None else part.density)
        if part.density is None:
            unset.append(part.path)
    text = f"total mass {total:.3g} kg"
    if unset:
        names = ", ".join(unset[:3]) + (f" and {len(unset) - 3} more" if len(unset) > 3 else "")
        text += (
            f"; {len(unset)} of {len(scene.parts)} parts have no material or density and weigh "
            f"{density:g} kg/m^3 (water): {names}; give them material= ({', '.join(list(MATERIALS)[:4])}, ...) "
            "or set_density"
        )
    return total, text


def solid_material(node, inherited: str | None) -> str | None:
    """The material of the solid ``node``: its own, else (for a boolean) its
    first operand's, else ``inherited`` (as densities and colours go)."""
    n = node
    while n is not None:
        if n._material is not None:
            return n._material
        n = next(iter(n._parts.values()), None)
    return inherited
