"""Constraint kinds about joints: their type, axis and limits, what a joint moves and which way,
and that the moving link stays attached and clear of the rest."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, field_validator, model_validator

from adsl.checks.constraint_fields import JointAxis, Length, Selector, SignedAxis, _Base
from adsl.choices import JointType

__all__ = ["Attached", "Joint", "JointClearance", "JointMotion", "JointValue", "Swing"]


class Joint(_Base):
    """A joint with this name exists, with this type ('revolute' has a limit, 'continuous' spins freely),
    axis and limits."""

    kind: Literal["joint"]
    name: str = Field(min_length=1, description="joint name or glob ('wheel_*'): each match is checked")
    type: JointType | None = None
    axis: JointAxis | tuple[float, float, float] | None = Field(
        None, description="world direction at the zero pose: '+x', 'x' (either sense) or a 3-vector"
    )
    limit: tuple[Length, Length] | None = Field(
        None, description="(lower, upper) in joint units (rad for revolute, m for prismatic), each within limit_tol"
    )
    limit_tol: float | None = Field(
        None,
        gt=0,
        description="default 0.01 rad (revolute) or tol (prismatic)",
        json_schema_extra={"x-unit": "joint units"},
    )

    @model_validator(mode="after")
    def _limit_order(self) -> Joint:
        if self.limit is not None and self.limit[0] > self.limit[1]:
            raise ValueError(f"limit lower {self.limit[0]:g} is greater than upper {self.limit[1]:g}")
        return self

    @field_validator("axis")
    @classmethod
    def _nonzero(cls, v):
        if isinstance(v, tuple) and not (all(math.isfinite(c) for c in v) and any(abs(c) > 0 for c in v)):
            raise ValueError(f"axis must be a finite non-zero vector, got {v}")
        return v


JointValue = Literal["upper", "lower"] | Length


class JointMotion(_Base):
    """Moving the joint from ``start`` to ``at`` moves each match of ``part`` along ``direction``."""

    kind: Literal["joint_motion"]
    name: str = Field(min_length=1, description="joint name or glob ('door_*')")
    part: Selector
    direction: SignedAxis
    at: JointValue = Field("upper", description="the pose the motion goes to")
    start: JointValue | Literal["rest"] | None = Field(
        None,
        description="where the motion starts: 'lower', 'upper', 'rest' or a value; default the end of "
        "the limit opposite to at (the lower limit for at='upper'), whatever the rest pose; rest without a limit",
    )


class JointClearance(_Base):
    """Over the joint's range the moving link does not run into the rest."""

    kind: Literal["joint_clearance"]
    name: str = Field(min_length=1, description="joint name or glob ('wheel_*'): each match is checked")
    samples: int = Field(8, ge=2, le=256)
    max_volume: Length | None = Field(None, ge=0, description="extension: allowed new overlap volume")


class Attached(_Base):
    """At rest (and, with ``at``, over the range) the joint's child link touches its parent link."""

    kind: Literal["attached"]
    name: str = Field(min_length=1, description="joint name or glob ('wheel_*'): each match is checked")
    at: Literal["rest", "limits", "range"] = Field(
        "rest", description="extension: also at both ends of the limit, or at samples over the whole range"
    )


class Swing(_Base):
    """Rotation sense: as the joint opens (from ``start`` toward ``at``), the point of ``part`` farthest from
    the joint axis moves toward ``direction`` (a lid's front edge goes up, a door's handle edge comes out)."""

    kind: Literal["swing"]
    name: str = Field(min_length=1, description="joint name or glob")
    part: Selector
    direction: SignedAxis
    at: JointValue = Field("upper", description="the pose the motion goes toward")
    start: JointValue | Literal["rest"] | None = Field(None, description="default as joint_motion")
