"""The field types every constraint kind is built from, and the fields all kinds share.

Axes, selectors and lengths accept the spellings agents write (``x`` for
``+x``, ``"xz"`` for ``["x", "z"]``, a plane for its normal) and normalise them.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, WithJsonSchema

from adsl.choices import AXIS_NAMES, SignedAxis

__all__ = ["Axis", "JointAxis", "Length", "Selector", "Severity", "SignedAxis", "anchor_fractions"]

Severity = Literal["error", "warning"]
SIGNED_AXES = AXIS_NAMES


def _signed_axis(value: Any) -> Any:
    """Accept ``x``/``+X``/`` -z `` and return the canonical signed name."""
    if isinstance(value, str):
        v = value.strip().lower()
        return "+" + v if v in ("x", "y", "z") else v
    return value


def _unsigned_axis(value: Any) -> Any:
    """Accept ``x``, ``+x`` or ``-x`` (the sign is meaningless here) as ``x``."""
    if isinstance(value, str):
        return value.strip().lower().lstrip("+-")
    return value


SignedAxis = Annotated[
    SignedAxis,
    BeforeValidator(_signed_axis),
    WithJsonSchema({"type": "string", "enum": [*SIGNED_AXES, "x", "y", "z"],
                    "description": "signed axis; bare 'x' means '+x'"}),
]  # fmt: skip
Axis = Annotated[Literal["x", "y", "z"], BeforeValidator(_unsigned_axis)]


def _joint_axis(value: Any) -> Any:
    """Keep a bare ``z`` bare (a line, either sense); normalise the spelling only."""
    return value.strip().lower() if isinstance(value, str) else value


JointAxis = Annotated[
    Literal["+x", "-x", "+y", "-y", "+z", "-z", "x", "y", "z"],
    BeforeValidator(_joint_axis),
    WithJsonSchema({"type": "string", "enum": [*SIGNED_AXES, "x", "y", "z"],
                    "description": "'+z' is strict; a bare 'z' accepts either sense of the line"}),
]  # fmt: skip


def _axes_list(value: Any) -> Any:
    """Accept ``"xz"`` (as align_centers does) besides ``["x", "z"]``."""
    if isinstance(value, str):
        return [c for c in value.lower() if c in "xyz"] or [value]
    return value


_PLANE_NORMALS = {"yz": "x", "zy": "x", "xz": "y", "zx": "y", "xy": "z", "yx": "z"}


def _plane_normal(value: Any) -> Any:
    """A plane named by the two axes it spans (``"yz"``) means its normal (``"x"``)."""
    if isinstance(value, str):
        return _PLANE_NORMALS.get(value.strip().lower(), value)
    return value


Selector = Annotated[
    str,
    Field(
        min_length=1,
        description="path selector: 'table/leg_*', '**/handle'; '.' or the root's label is the whole asset",
    ),
]
Length = Annotated[float, Field(allow_inf_nan=False)]


def anchor_fractions(anchor: str) -> tuple[float, float, float]:
    """Box fractions of an anchor name (``top_left`` -> (0, 0.5, 1)): the DSL's own
    grammar and messages, so constraints accept exactly what ``shape_anchor`` does.

    Raises ``ValueError`` naming the bad token.
    """
    from adsl.bounds import anchor_fractions as dsl_anchor_fractions

    try:
        f = dsl_anchor_fractions(anchor, func="constraint", name="anchor")
    except ValueError as exc:  # drop the DSL's "function:" prefix; the field is named already
        raise ValueError(str(exc).split(": ", 1)[-1]) from None
    return (float(f[0]), float(f[1]), float(f[2]))


class _Base(BaseModel):
    """Fields every kind carries."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str | None = Field(None, description="echoed in the verdict")
    tol: Length | None = Field(
        None, gt=0, description="length tolerance (scene units); default 0.1% of the asset diagonal"
    )
    severity: Severity = Field("error", description="extension: 'warning' never fails the report")
    description: str | None = Field(None, description="extension: free text, ignored by the checker")


class _Pair(_Base):
    a: Selector
    b: Selector
