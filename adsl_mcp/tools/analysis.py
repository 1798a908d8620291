"""Analysis tools: check constraints and inspect the evaluated hierarchy."""

from __future__ import annotations

import json
from typing import Annotated, Any

from mcp.server.mcpserver import Context, MCPServer
from mcp.types import CallToolResult
from pydantic import BeforeValidator, Field

from adsl.select import MAX_SELECTOR_CHARS
from adsl_mcp.app import App
from adsl_mcp.errors import tool_errors
from adsl_mcp.models import CheckResult, InspectResult, Verdict
from adsl_mcp.requests import CheckRequest
from adsl_mcp.summaries import checks_head, failures, fmt_vec, joint_infos, named, nodes, noted, tally, verdict_lines
from adsl_mcp.tools._common import READ_ONLY, Steps, in_thread, respond, session_of, viewer_meta
from adsl_mcp.tools.programs import AssetId
from adsl_mcp.tools.views import Version


def _as_list(value: Any) -> Any:
    """One constraint object, or the list sent as JSON text, is taken as the list it means."""
    if isinstance(value, str):
        try:
            value = json.loads(value)
        except json.JSONDecodeError:
            return value  # the list check then names the problem
    return [value] if isinstance(value, dict) else value


CONSTRAINTS_HELP = (
    "Constraints to verify, each a JSON object with a `kind` (optional `id`, `tol`). Parts are path "
    "selectors with globs ('table/leg_*', '**'; '.' is the whole asset). Kinds: exists{part}; count{part,n|min,max}; contact{a,b}; "
    "supported_by{a,b,axis? ('-z': hangs from b)}; above/below/left_of/right_of/in_front_of/behind{a,b,gap_min?,gap_max?}; "
    "aligned{a,b,axes ('xz' or ['x','z']),anchor?}; inside{a,b,mode? (hull|box)}; no_overlap{a,b,max_volume?}; "
    "connected{part?}; grounded{part?,z?}; stable{part?}; symmetric{part,plane (mirror normal: x|y|z),about?}; "
    "size{part,axis,min?,max?}; evenly_spaced{part,axis|around,center?}; varies{part,axis|color,min}; "
    "joint{name,type?,axis? ('+z' strict, 'z' either sense),limit?}; joint_motion{name,part,direction,at?,start? "
    "(default: from the lower limit to the upper, whatever the rest pose)}; joint_clearance{name,samples?}; "
    "attached{name,at? (rest|limits|range)}; swing{name,part,direction} (which way it turns); "
    "facing{part,direction,face?,angle?,at?}; physics in MuJoCo on the exported MJCF (slower): "
    "sim_stands{max_tilt_deg?,max_shift?}; sim_joint{name? (its servo through the range),samples?}; "
    "sim_contains{part,at? (joint values),mode? (inside|on),radius?,drop?} (a ball dropped in stays). "
    "Joint names take globs ('wheel_*'). A glob checks every match. "
    "Directions: +x right, +y back, +z up."
)


MAX_FAILED_LISTED = 40  # failed checks spelt out in the text; the structured list has them all
MAX_PASSED_NAMED = 40  # passing checks named on the one summary line


def _passed_line(names: list[str]) -> str:
    """``  passed (3): legs-touch, count#1, grounded``: ids, or kind#i where a check has no id."""
    shown = ", ".join(names[:MAX_PASSED_NAMED])
    more = f" ... and {len(names) - MAX_PASSED_NAMED} more" if len(names) > MAX_PASSED_NAMED else ""
    return f"  passed ({len(names)}): {shown}{more}"


def register(mcp: MCPServer, app: App) -> None:
    @mcp.tool(title="Check constraints", annotations=READ_ONLY)
    async def check_constraints(
        asset_id: AssetId,
        constraints: Annotated[
            list[dict[str, Any]], BeforeValidator(_as_list), Field(min_length=1, description=CONSTRAINTS_HELP)
        ],
        ctx: Context,
        version: Version = None,
        include_defaults: Annotated[bool, Field(description="Also run the default checks.")] = False,
    ) -> Annotated[CallToolResult, CheckResult]:
        """Verify constraints (a plan's relations and checklist) on a stored version. Each verdict
        has passed, the measured and expected values and, when failed, a repair hint in DSL terms."""
        with tool_errors("check_constraints"):
            steps = Steps(ctx, 1)
            await steps(0, f"checking {len(constraints)} constraint(s)")
            rec = await in_thread(app.ok_version, asset_id, version)
            request = CheckRequest.of(
                asset_id=asset_id,
                version=rec.version,
                constraints=constraints,
                defaults=include_defaults,
                session=session_of(ctx, app.principal),
            )
            report = await in_thread(app.check, request)
            checks = named([Verdict(**v) for v in report.get("verdicts", [])], len(constraints))
            model = CheckResult(asset_id=asset_id, version=rec.version, **dict(tally(checks)))
            lines = [f"{asset_id} v{rec.version}: {'PASSED' if model.passed else 'FAILED'}: {checks_head(model)}"]
            lines += verdict_lines(failures(checks), limit=MAX_FAILED_LISTED, rest="their ids are in `failed`")
            lines += verdict_lines(noted(checks), limit=MAX_FAILED_LISTED, rest="passed with a note")
            if model.passed_ids:
                lines.append(_passed_line(model.passed_ids))
            return respond(model, "\n".join(lines))

    @mcp.tool(title="Inspect an asset", annotations=READ_ONLY, meta=viewer_meta())
    async def inspect_asset(
        asset_id: AssetId,
        version: Version = None,
        part: Annotated[
            str | None,
            Field(
                max_length=MAX_SELECTOR_CHARS,
                description=("Only this node and its descendants (a path selector with globs, e.g. 'table/leg_*')."),
            ),
        ] = None,
        offset: Annotated[int, Field(ge=0, description="Skip this many nodes (paging).")] = 0,
        limit: Annotated[int, Field(ge=1, le=1000, description="List at most this many nodes.")] = 200,
    ) -> Annotated[CallToolResult, InspectResult]:
        """The evaluated hierarchy of a stored version: every node's box, size and anchors, links,
        joints, part and triangle counts. The text shows each node's size and its bottom and top
        anchors; the structured result has all seven (center, top, bottom, left, right, front, back)."""
        with tool_errors("inspect_asset"):
            rec = await in_thread(app.ok_version, asset_id, version)
            scene = await in_thread(app.scene, asset_id, rec.version)
            page, total = await in_thread(nodes, scene, part, offset, limit)
            if part and not total:
                from adsl_mcp.errors import UserError

                close = await in_thread(_closest_nodes, scene, part)
                raise UserError(f"part {part!r} matches no node; closest paths: {close}")
            nxt = offset + len(page) if offset + len(page) < total else None
            b = scene.bounds
            model = InspectResult(
                asset_id=asset_id,
                version=rec.version,
                label=scene.label,
                part_count=len(scene.parts),
                triangle_count=scene.triangle_count,
                bounds=(tuple(map(float, b[0])), tuple(map(float, b[1]))),
                links=[link.name for link in scene.links],
                joints=joint_infos(scene),
                nodes=page,
                nodes_truncated=total - len(page),
                next_offset=nxt,
            )
            from adsl.materials import mass_note

            model.mass_kg, mass_text = mass_note(scene)
            lines = [
                f"{asset_id} v{rec.version} {scene.label!r}: {len(scene.parts)} parts, "
                f"{scene.triangle_count} triangles, links {model.links}; {mass_text}"
            ]
            for n in page[:60]:
                depth = n.path.count("/")
                tag = f"{n.kind}, link {n.link}" if n.is_part else f"group of {n.parts}"
                lines.append(
                    f"{'  ' * depth}{n.path.rsplit('/', 1)[-1]} [{tag}] size {fmt_vec(n.size)} "
                    f"bottom {fmt_vec(n.anchors.bottom)} top {fmt_vec(n.anchors.top)}"
                )
            for j in model.joints:
                lines.append(f"joint {j.name}: {j.type} {j.parent} -> {j.child} axis {j.axis} limit {j.limit}")
            if nxt is not None:
                lines.append(f"more: inspect_asset(asset_id={asset_id!r}, offset={nxt})")
            return respond(model, "\n".join(lines))


def _closest_nodes(scene, part: str, searched: int = 5000) -> list[str]:
    """Node paths that look like ``part``; difflib reads at most the first ``searched`` of them."""
    import difflib

    paths = scene.node_paths
    return difflib.get_close_matches(part, paths[:searched], n=5, cutoff=0.3) or paths[:8]
