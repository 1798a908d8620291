"""Constraint kinds checked in physics (MuJoCo on the exported MJCF): standing, driving joints, containing."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from adsl.checks.constraint_fields import Length, Selector, _Base

__all__ = ["PHYSICS_KINDS", "SimContains", "SimJoint", "SimStands"]

PHYSICS_KINDS = ("sim_stands", "sim_joint", "sim_contains")  # need MuJoCo; off unless asked for


class SimStands(_Base):
    """Physics (MuJoCo, the exported MJCF with a free base): dropped 1 cm onto a floor, its servos holding the
    initial pose, the asset settles upright in place."""

    kind: Literal["sim_stands"]
    max_tilt_deg: float = Field(
        3.0, gt=0, le=90, description="allowed tilt after settling", json_schema_extra={"x-unit": "degrees"}
    )
    max_shift: Length | None = Field(None, gt=0, description="allowed sliding (scene units); default 5 mm")
    seconds: float = Field(2.0, gt=0, le=10, description="simulated time", json_schema_extra={"x-unit": "s"})


class SimJoint(_Base):
    """Physics (MuJoCo, the exported MJCF): its position servo (force capped at the joint's effort) drives each
    matched joint through its range; it reaches every target without pressing into other parts (a jam names
    the parts in contact; a servo too weak for the load says so)."""

    kind: Literal["sim_joint"]
    name: str = Field("*", min_length=1, description="joint name or glob; '*' is every joint")
    samples: int = Field(6, ge=2, le=32, description="targets from the lower to the upper limit")


class SimContains(_Base):
    """Physics (MuJoCo): a small ball dropped above the container part comes to rest inside it (or on it)."""

    kind: Literal["sim_contains"]
    part: Selector
    at: dict[str, Length] = Field(default_factory=dict, description="joint values first, e.g. {'drawer': 0.25}")
    drop: tuple[Length, Length, Length] | None = Field(None, description="drop point; default above the part's centre")
    radius: Length | None = Field(None, gt=0, description="ball radius; default min(2 cm, 15% of the part's width)")
    mode: Literal["inside", "on"] = Field("inside", description="'inside': below its rim; 'on': on top (a shelf)")
