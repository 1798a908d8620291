"""What can be asked of :class:`~adsl_mcp.app.App`: one typed request per kind of work.

The MCP tools, the CLI, batch, the agent loop and the viewer build these;
only ``App`` carries them out. Each default is written here once (the tool
signatures take theirs from :data:`RUN`, :data:`RENDER` ...), the closed
choices come from :mod:`adsl.choices`, and a bad field is a
:class:`~adsl_mcp.errors.UserError` naming the field, the value and what
would be valid.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from adsl.choices import (
    VIEW_COUNT,
    VIEW_ELEVATION,
    VIEW_SIZE,
    VIEW_SIZE_MAX,
    VIEW_SIZE_MIN,
    CollisionMode,
    ExportFormat,
    RenderMode,
)
from adsl_mcp.errors import UserError
from adsl_mcp.store import ASSET_ID_PATTERN

__all__ = [
    "CheckRequest",
    "ExportRequest",
    "RenderRequest",
    "Request",
    "RunRequest",
    "ViewCount",
    "ViewElevation",
    "ViewSize",
    "STANDARD_RENDER",
]

ViewCount = Annotated[int, Field(ge=1, le=16, description="Number of views, evenly spaced in azimuth.")]
ViewElevation = Annotated[float, Field(ge=-89, le=89, description="Camera elevation, degrees.")]
ViewSize = Annotated[int, Field(ge=VIEW_SIZE_MIN, le=VIEW_SIZE_MAX, description="Pixel size of each (square) view.")]
AssetId = Annotated[str, Field(pattern=ASSET_ID_PATTERN)]
Version = Annotated[int | None, Field(ge=1)]
# The MCP session asking, for the per-session cap on concurrent post-processing
# calls (adsl_mcp.session_slots); None (CLI, batch, stdio) is not capped.
Session = Annotated[str | None, Field(max_length=200)]


class Request(BaseModel):
    """A frozen, strictly named request; :meth:`of` turns validation errors into a UserError."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    @classmethod
    def of(cls, **fields: Any):
        try:
            return cls(**fields)
        except ValidationError as exc:
            raise UserError(_explain(cls.__name__, exc)) from None


class RunRequest(Request):
    """Run a program in the sandbox and store it as a new version."""

    source: str
    asset_id: AssetId | None = None  # a new version of this asset; None: a new asset
    name: Annotated[str | None, Field(max_length=120)] = None
    parent: Annotated[int | None, Field(ge=1)] = None  # the version the source was edited from
    physics: bool = False  # also the MuJoCo checks (sim_stands, sim_joint on moving joints)
    session: Session = None
    # Images by name for ``picture(name)``: base64 PNG/JPEG/WebP (adsl_mcp.host_pictures).
    # None: those the parent version (or the asset's latest) ran with.
    pictures: Annotated[dict[str, str] | None, Field(max_length=64)] = None


class RenderRequest(Request):
    """Views of a stored version (``frame``: zoom onto a part selector)."""

    asset_id: AssetId
    version: Version = None
    views: ViewCount = VIEW_COUNT
    elevation: ViewElevation = VIEW_ELEVATION
    size: ViewSize = VIEW_SIZE
    mode: RenderMode = "shaded"
    joint_values: dict[str, float] | None = None
    highlight: list[str] | None = None
    composite: bool = True
    frame: Annotated[str | None, Field(min_length=1, max_length=300)] = None
    session: Session = None


class CheckRequest(Request):
    """Constraints (JSON objects, see ``adsl.checks``) verified on a stored version."""

    asset_id: AssetId
    version: Version = None
    constraints: list[dict[str, Any]]
    defaults: bool = False  # also the default checks
    session: Session = None


class ExportRequest(Request):
    """A stored version as a file (or, for urdf/mjcf, a bundle directory)."""

    asset_id: AssetId
    version: Version = None
    format: ExportFormat
    collision: CollisionMode = "auto"  # urdf/mjcf only
    session: Session = None


# The standard views every run is shown with, and cached under ``views/``.
STANDARD_RENDER = dict(views=VIEW_COUNT, elevation=VIEW_ELEVATION, size=VIEW_SIZE, mode="shaded")


def _explain(kind: str, exc: ValidationError) -> str:
    """``RenderRequest: size = 4: Input should be greater than or equal to 16``, one clause per field."""
    parts = []
    for error in exc.errors():
        where = ".".join(map(str, error["loc"])) or "request"
        value = error.get("input")
        shown = repr(value) if not isinstance(value, dict) or len(repr(value)) < 120 else "{...}"
        if error["type"] == "missing":
            parts.append(f"{where} is required")
        elif error["type"] == "extra_forbidden":
            fields = ", ".join(_fields(kind))
            parts.append(f"{where} is not an option (options: {fields})")
        else:
            parts.append(f"{where} = {shown}: {error['msg']}")
    return f"{kind}: " + "; ".join(parts)


def _fields(kind: str) -> list[str]:
    return list(globals()[kind].model_fields)
