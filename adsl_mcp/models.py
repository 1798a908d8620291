"""Pydantic models of tool inputs and results (they generate the MCP schemas)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

# Points and sizes are [x, y, z] lists: a fixed-length tuple would spell out three
# item schemas in every output schema, and hosts pay for schema bytes in context.
Vec3 = list[float]


def _drop_property_titles(schema: dict[str, Any]) -> None:
    """Property titles only repeat the names; leaving them out keeps tools/list small."""
    for prop in schema.get("properties", {}).values():
        prop.pop("title", None)


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", json_schema_extra=_drop_property_titles)


# -- inputs ------------------------------------------------------------------
MAX_EDITS = 100  # edits in one edit_program call
MAX_EDIT_CHARS = 200_000  # of one `old` or `new`: the default longest program


class Edit(_Model):
    """One exact search/replace on the program text."""

    old: str = Field(
        min_length=1,
        max_length=MAX_EDIT_CHARS,
        description="Exact text to find; it must occur exactly once unless count is set.",
    )
    new: str = Field(max_length=MAX_EDIT_CHARS, description="Replacement text (may be empty to delete).")
    count: Annotated[int, Field(ge=1)] | Literal["all"] | None = Field(
        None,
        description=(
            'Replace every match: a number n (old must occur exactly n times) or "all". '
            "Omit to require exactly one match."
        ),
    )


# -- shared pieces -----------------------------------------------------------
class ErrorInfo(_Model):
    """Why a program failed, pointing back into its source."""

    type: str = Field(description="Exception type, e.g. NameError, DslArgumentError, Timeout.")
    message: str
    line: int | None = Field(None, description="1-based line in the program where it failed.")
    code: str | None = Field(None, description="The source line at `line`.")
    hint: str | None = Field(None, description="How to fix it, in DSL terms.")


class JointInfo(_Model):
    name: str
    type: str
    parent: str
    child: str
    axis: Vec3 = Field(description="Unit axis in the parent link frame.")
    origin: Vec3 = Field(description="Joint position in the parent link frame.")
    limit: list[float] | None = Field(None, description="[lower, upper]: radians or metres.")
    initial: float


class Verdict(BaseModel):
    """One constraint's result as the checker reports it (read from reports; not sent as is)."""

    model_config = ConfigDict(extra="allow", json_schema_extra=_drop_property_titles)
    kind: str
    passed: bool
    id: str | None = None
    severity: str | None = None
    message: str = ""
    hint: str | None = None


class FailedCheck(BaseModel):
    """A failed check's data. Its message and fix are in the text; the other
    fields the checker measured (measured, expected, parts, ...) are kept."""

    model_config = ConfigDict(extra="allow", json_schema_extra=_drop_property_titles)
    id: str = Field(description="The check's id; kind#i for the i-th constraint (0-based) when it has none.")
    kind: str
    severity: str = "error"


class Checks(_Model):
    """Check outcomes in brief: passed checks by id, failed ones with their data."""

    passed: bool = Field(description="True when no error-severity check failed (failed warnings do not count).")
    total: int = 0
    passed_ids: list[str] = Field(
        default_factory=list,
        description=("Ids of the checks that passed (kind#i for the i-th constraint when it has no id)."),
    )
    failed: list[FailedCheck] = Field(default_factory=list, description="Every failed check, errors first.")


class ErrorRef(_Model):
    """Where a program failed; the text has the message, the source line and the hint."""

    type: str = Field(description="Exception type, e.g. NameError, DslArgumentError, Timeout.")
    line: int | None = Field(None, description="1-based line in the program where it failed.")


class ResourceLinks(_Model):
    program: str
    report: str | None = None
    scene_glb: str | None = None
    robot_urdf: str | None = None
    views: list[str] = Field(default_factory=list)


# -- results -----------------------------------------------------------------
class RunResult(_Model):
    """Result of run_program / edit_program. The text lists the parts, joints, failed checks and
    stdout; inspect_asset has every part's box and anchors."""

    ok: bool = Field(description="False when the program failed; `error` then says where.")
    asset_id: str
    version: int
    parent: int | None
    status: Literal["ok", "failed"]
    error: ErrorRef | None = None
    seconds: float
    part_count: int = 0
    joint_count: int = 0
    triangle_count: int = 0
    bounds: list[Vec3] | None = Field(None, description="World box of the asset: [min, max].")
    checks: Checks | None = Field(None, description="The default checks.")
    resources: ResourceLinks
    rendered: bool = False


class Frame(_Model):
    """The box render_views framed instead of the whole asset."""

    selector: str
    parts: int = Field(description="Parts the selector matched.")
    min: Vec3
    max: Vec3


class RenderResult(_Model):
    asset_id: str
    version: int
    mode: str
    size: int
    elevation: float
    azimuths: list[float]
    joint_values: dict[str, float] = Field(default_factory=dict)
    legend: dict[str, list[int]] | None = Field(
        None, description=("parts mode: part path -> [r, g, b] (the image draws the same legend).")
    )
    frame: Frame | None = Field(None, description="What the camera framed when `frame` was given.")
    view_uris: list[str]
    composite: bool


class CheckResult(Checks):
    """Outcome of check_constraints; the text has each failed check's message and fix."""

    asset_id: str
    version: int


class AnchorSet(_Model):
    center: Vec3
    top: Vec3
    bottom: Vec3
    left: Vec3
    right: Vec3
    front: Vec3
    back: Vec3


class NodeInfo(_Model):
    path: str
    label: str = ""
    is_part: bool
    link: str | None = None
    kind: str | None = None
    children: list[str] = Field(default_factory=list)
    min: Vec3
    max: Vec3
    size: Vec3
    anchors: AnchorSet
    triangles: int
    parts: int


class InspectResult(_Model):
    asset_id: str
    version: int
    label: str
    part_count: int
    triangle_count: int
    bounds: list[Vec3] = Field(description="[min, max] world box.")
    links: list[str]
    joints: list[JointInfo]
    nodes: list[NodeInfo] = Field(description="Hierarchy nodes (containers and parts) in tree order.")
    nodes_truncated: int = Field(0, description="Nodes not listed; pass offset to page.")
    next_offset: int | None = None
    mass_kg: float | None = Field(None, description="Total mass from materials/densities (default 1000 kg/m^3).")


class ExportFile(_Model):
    name: str
    uri: str
    mime_type: str
    bytes: int


class ExportResult(_Model):
    asset_id: str
    version: int
    format: str
    files: list[ExportFile]
    collision: dict[str, int] | None = Field(None, description="URDF/MJCF: collision geoms written, by kind.")
    mass_kg: float | None = Field(None, description="URDF/MJCF: total mass of the bodies.")
    mesh_files: dict[str, int] | None = Field(
        None,
        description=(
            "URDF/MJCF: mesh files not listed in files, by kind (visual: <link>*.obj/.mtl, convex: "
            "<link>_hull_<i>.stl, mesh: <link>.stl); the main file names each, relative to its URI."
        ),
    )
    mesh_bytes: int | None = Field(None, description="URDF/MJCF: total size of those mesh files.")


class AssetSummary(_Model):
    asset_id: str
    name: str
    latest: int
    latest_status: str
    versions: int
    updated: float
    uri: str


class AssetList(_Model):
    assets: list[AssetSummary]
    total: int
    next_offset: int | None = None


class VersionSummary(_Model):
    version: int
    parent: int | None
    status: str
    created: float
    checks_passed: bool | None
    error_type: str | None


class ProgramResult(_Model):
    """A stored program: the text is the source; this is its version data."""

    asset_id: str
    version: int
    status: str
    uri: str = Field(description="The program as a resource.")
    error: ErrorRef | None = None
    versions: list[VersionSummary] = Field(default_factory=list, description="The asset's version history.")


class DslReference(_Model):
    """Where the docs live; the reference itself is the text."""

    uris: dict[str, str]
    examples: list[str] = Field(default_factory=list, description="Names for adsl://examples/{name}.")
