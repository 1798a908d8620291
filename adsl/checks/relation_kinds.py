"""Constraint kinds about parts: what exists, how parts touch, sit and line up, their sizes and spacing,
which way a face points and how much the parts vary."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BeforeValidator, Field, field_validator, model_validator

from adsl.checks.constraint_fields import (
    Axis,
    Length,
    Selector,
    SignedAxis,
    _axes_list,
    _Base,
    _Pair,
    _plane_normal,
    anchor_fractions,
)

__all__ = [
    "Above", "Aligned", "Behind", "Below", "Connected", "Contact", "Count", "EvenlySpaced", "Exists", "Facing",
    "Grounded", "InFrontOf", "Inside", "LeftOf", "NoOverlap", "RightOf", "Size", "Stable", "SupportedBy",
    "Symmetric", "Varies",
]  # fmt: skip


class Exists(_Base):
    """The selector matches at least one part."""

    kind: Literal["exists"]
    part: Selector


class Count(_Base):
    """The number of matched parts is ``n`` (or within ``[min, max]``)."""

    kind: Literal["count"]
    part: Selector
    n: int | None = Field(None, ge=0)
    min: int | None = Field(None, ge=0)
    max: int | None = Field(None, ge=0)

    @model_validator(mode="after")
    def _needs_a_bound(self) -> Count:
        if self.n is None and self.min is None and self.max is None:
            raise ValueError("count needs 'n' or 'min'/'max'")
        if self.n is not None and (self.min is not None or self.max is not None):
            raise ValueError("count takes either 'n' or 'min'/'max', not both")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"count: min ({self.min}) is greater than max ({self.max})")
        return self


class Contact(_Pair):
    """Every match of ``a`` touches ``b`` without interpenetrating."""

    kind: Literal["contact"]


class SupportedBy(_Pair):
    """Every match of ``a`` rests on the surface of ``b`` under it along ``axis`` (a drawer on its bay's floor);
    ``'-z'``: ``a`` hangs from ``b``."""

    kind: Literal["supported_by"]
    axis: SignedAxis = "+z"


class _Directional(_Pair):
    gap_min: Length | None = None
    gap_max: Length | None = None

    @model_validator(mode="after")
    def _gap_order(self):
        if self.gap_min is not None and self.gap_max is not None and self.gap_min > self.gap_max:
            raise ValueError(f"gap_min ({self.gap_min}) is greater than gap_max ({self.gap_max})")
        return self


class Above(_Directional):
    kind: Literal["above"]


class Below(_Directional):
    kind: Literal["below"]


class LeftOf(_Directional):
    kind: Literal["left_of"]


class RightOf(_Directional):
    kind: Literal["right_of"]


class InFrontOf(_Directional):
    kind: Literal["in_front_of"]


class Behind(_Directional):
    kind: Literal["behind"]


class Aligned(_Pair):
    """The anchor of ``a`` equals that of ``b`` on each listed axis."""

    kind: Literal["aligned"]
    axes: Annotated[list[Axis], BeforeValidator(_axes_list)] = Field(min_length=1)
    anchor: str = "center"
    target_anchor: str | None = Field(None, description="extension: b's anchor (default: anchor)")

    @field_validator("anchor", "target_anchor")
    @classmethod
    def _anchor_grammar(cls, v):
        if v is not None:
            anchor_fractions(v)
        return v


class Inside(_Pair):
    """``a`` lies within the region ``b`` encloses: its convex hull (a drawer in its bay, a book on a shelf,
    a bulb in its shade), within tol; a skin on ``b``'s outer surface is not inside."""

    kind: Literal["inside"]
    mode: Literal["hull", "box"] = Field("hull", description="'box': within b's bounding box instead")


class NoOverlap(_Base):
    """No two distinct matched parts interpenetrate by more than ``max_volume``."""

    kind: Literal["no_overlap"]
    a: Selector = "**"
    b: Selector = "**"
    max_volume: Length | None = Field(None, ge=0)


class Connected(_Base):
    """The matched parts form one piece among themselves: their own contacts join them all (parts outside
    the selector do not bridge them; with ``ground``, the floor does)."""

    kind: Literal["connected"]
    part: Selector = "**"
    ground: bool = Field(True, description="extension: parts resting on z = 0 are joined by the floor")


class Grounded(_Base):
    """The lowest point is at ``z``."""

    kind: Literal["grounded"]
    part: Selector | None = None
    z: Length = 0.0


class Stable(_Base):
    """The centre of mass projects inside the ground contact polygon."""

    kind: Literal["stable"]
    part: Selector | None = None


class Symmetric(_Base):
    """The matched set is its own mirror image across a plane."""

    kind: Literal["symmetric"]
    part: Selector
    plane: Annotated[Axis, BeforeValidator(_plane_normal)] = Field(
        description="normal of the mirror plane ('x' mirrors left/right); 'yz' also means 'x'"
    )
    about: Length | None = Field(None, description="plane coordinate; default the set's centre")


class Size(_Base):
    """The extent along ``axis`` lies in ``[min, max]``."""

    kind: Literal["size"]
    part: Selector
    axis: Axis
    min: Length | None = Field(None, ge=0)
    max: Length | None = Field(None, ge=0)

    @model_validator(mode="after")
    def _needs_a_bound(self) -> Size:
        if self.min is None and self.max is None:
            raise ValueError("size needs 'min' and/or 'max'")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"size: min ({self.min}) is greater than max ({self.max})")
        return self


class EvenlySpaced(_Base):
    """The matched parts' centres along ``axis`` have equal gaps and no two coincide (members may share a
    position only as the rows of a regular grid); with ``around``, their angles about that axis split the
    full turn evenly (blades, spokes, chair arms)."""

    kind: Literal["evenly_spaced"]
    part: Selector
    axis: Axis | None = None
    around: Axis | None = Field(None, description="instead of axis: spacing by angle about this axis")
    center: tuple[Length, Length, Length] | None = Field(
        None, description="a point on the 'around' axis; default the members' mean centre"
    )

    @model_validator(mode="after")
    def _one_axis(self) -> EvenlySpaced:
        if (self.axis is None) == (self.around is None):
            raise ValueError("evenly_spaced takes either 'axis' (along it) or 'around' (about it)")
        return self


class Facing(_Base):
    """A face of ``part`` points along ``direction`` within ``angle``: the named face (the part's side that
    looks toward ``face`` at rest, turned with its joints), or else its thinnest axis, signed away from what
    it is attached to (a screen faces the user, a seat faces up)."""

    kind: Literal["facing"]
    part: Selector
    direction: SignedAxis
    face: SignedAxis | None = Field(None, description="the part's face that looks this way at rest")
    angle: float = Field(15.0, gt=0, le=180, description="allowed angle", json_schema_extra={"x-unit": "degrees"})
    at: dict[str, Length] = Field(default_factory=dict, description="joint values first, e.g. {'lid': 1.9}")


class Varies(_Base):
    """The matched parts differ: their sizes along ``axis`` (max - min), or their colours (largest RGB
    distance, 0..1.73), spread by at least ``min`` (books of varied heights and colours)."""

    kind: Literal["varies"]
    part: Selector
    axis: Axis | None = None
    color: bool = Field(False, description="compare colours instead of sizes")
    min: float = Field(
        gt=0,
        description="smallest spread",
        json_schema_extra={"x-unit": "m along axis, or RGB distance 0..1.73 with color"},
    )

    @model_validator(mode="after")
    def _one_measure(self) -> Varies:
        if (self.axis is None) == (not self.color):
            raise ValueError("varies takes either 'axis' (sizes along it) or 'color': true")
        return self
