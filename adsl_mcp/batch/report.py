"""A dataset's index, summary and HTML report, all derived from the items' records."""

from __future__ import annotations

import html
import json
from collections.abc import Sequence
from pathlib import Path

from adsl.atomic import atomic_write

__all__ = ["INDEX_FIELDS", "index_line", "summarize", "write_report"]

# One index line per item: what a dataset user filters on. The full record is in the item's folder.
INDEX_FIELDS = (
    "id",
    "status",
    "rounds",
    "approved",
    "checks_passed",
    "checks_failed",
    "warnings",
    "parts",
    "model_calls",
    "tokens_in",
    "tokens_out",
    "cost_usd",
    "seconds",
    "error_type",
    "error",
)


def index_line(record: dict) -> dict:
    return {k: record.get(k) for k in INDEX_FIELDS}


def summarize(records: Sequence[dict], *, mode: str, total: int) -> dict:
    """The paper's table over the finished items, plus failures grouped by error type."""
    n = len(records)
    ran = [r for r in records if r["status"] in ("ok", "unapproved")]
    rounds = [r["rounds"] for r in records if r.get("rounds")]
    tokens_in = sum(r.get("tokens_in") or 0 for r in records)
    failures: dict[str, list[str]] = {}
    for r in records:
        if r["status"] == "failed":
            failures.setdefault(r.get("error_type") or "Error", []).append(r["id"])
    costs = [r["cost_usd"] for r in records if r.get("cost_usd") is not None]
    summary = {
        "mode": mode,
        "items": total,
        "finished": n,
        "ok": sum(r["status"] == "ok" for r in records),
        "unapproved": sum(r["status"] == "unapproved" for r in records),
        "failed": sum(r["status"] == "failed" for r in records),
        "execution_success_rate": round(len(ran) / n, 4) if n else None,
        "checks_passed": sum(r.get("checks_passed") or 0 for r in records),
        "checks_failed": sum(r.get("checks_failed") or 0 for r in records),
        "failures_by_type": dict(sorted(failures.items(), key=lambda kv: (-len(kv[1]), kv[0]))),
    }
    if mode == "create":
        summary.update(
            approval_rate=round(sum(bool(r.get("approved")) for r in records) / n, 4) if n else None,
            mean_rounds=round(sum(rounds) / len(rounds), 3) if rounds else None,
            input_tokens_per_round=round(tokens_in / sum(rounds)) if rounds else None,
            tokens_in=tokens_in,
            tokens_out=sum(r.get("tokens_out") or 0 for r in records),
            model_calls=sum(r.get("model_calls") or 0 for r in records),
            cost_usd=round(sum(costs), 6) if costs else None,
        )
    return summary


def write_report(out: Path, records: Sequence[dict], summary: dict) -> None:
    """``index.jsonl``, ``summary.json`` and ``report.html`` in ``out``, each written atomically."""
    atomic_write(out / "index.jsonl", "".join(json.dumps(index_line(r)) + "\n" for r in records))
    atomic_write(out / "summary.json", json.dumps(summary, indent=1))
    atomic_write(out / "report.html", _html(records, summary))


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.1f} %"


def _html(records: Sequence[dict], s: dict) -> str:
    e = html.escape
    rows = [
        ("items finished", f"{s['finished']} of {s['items']}"),
        ("execution success rate", _pct(s["execution_success_rate"])),
    ]
    if s["mode"] == "create":
        rows += [
            ("approval rate", _pct(s.get("approval_rate"))),
            ("mean rounds", "–" if s.get("mean_rounds") is None else f"{s['mean_rounds']:.2f}"),
            (
                "input tokens per round",
                "–" if s.get("input_tokens_per_round") is None else f"{s['input_tokens_per_round']:,}",
            ),
            ("tokens in / out", f"{s.get('tokens_in', 0):,} / {s.get('tokens_out', 0):,}"),
        ]
        if s.get("cost_usd") is not None:
            rows.append(("cost", f"${s['cost_usd']:.4f}"))
    rows.append(("checks passed / failed", f"{s['checks_passed']} / {s['checks_failed']}"))
    table = "".join(f"<tr><th>{e(k)}</th><td>{e(v)}</td></tr>" for k, v in rows)
    failures = (
        "".join(
            f"<li><b>{e(kind)}</b> ({len(ids)}): {e(', '.join(ids))}</li>"
            for kind, ids in s["failures_by_type"].items()
        )
        or "<li>none</li>"
    )
    cards = []
    for r in records:
        thumb = (
            f'<img src="items/{e(r["id"])}/views.png" alt="views of {e(r["id"])}" loading="lazy">'
            if "views.png" in (r.get("files") or [])
            else '<div class="none">no views</div>'
        )
        facts = [f"checks {r.get('checks_passed', 0)} passed, {r.get('checks_failed', 0)} failed"]
        if r.get("rounds"):
            facts.append(f"{r['rounds']} round(s)")
        detail = (
            f'<p class="err">{e((r.get("error_type") or "") + ": " + (r.get("error") or ""))}</p>'
            if r["status"] == "failed"
            else ""
        )
        cards.append(
            f'<figure class="{e(r["status"])}"><a href="items/{e(r["id"])}/">{thumb}</a>'
            f"<figcaption><b>{e(r['id'])}</b> · {e(r['status'])}<br>{e(' · '.join(facts))}"
            f"{detail}</figcaption></figure>"
        )
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>aDSL dataset</title>
<style>
body {{ font: 14px/1.4 system-ui, sans-serif; margin: 24px; color: #222; }}
table {{ border-collapse: collapse; margin-bottom: 16px; }}
th, td {{ text-align: left; padding: 3px 12px 3px 0; border-bottom: 1px solid #ddd; }}
.grid {{ display: grid; grid-template-columns: repeat(auto-fill, minmax(260px, 1fr)); gap: 12px; }}
figure {{ margin: 0; border: 1px solid #ccc; border-radius: 6px; padding: 6px; background: #fafafa; }}
figure.failed {{ border-color: #c33; background: #fff4f4; }}
figure.unapproved {{ border-color: #c90; }}
img {{ width: 100%; display: block; }}
.none {{ height: 120px; display: flex; align-items: center; justify-content: center; color: #999; }}
.err {{ color: #a00; margin: 4px 0 0; word-break: break-word; }}
</style></head><body>
<h1>aDSL dataset ({e(s["mode"])} mode)</h1>
<table>{table}</table>
<h2>Failures by error type</h2><ul>{failures}</ul>
<h2>Items</h2><div class="grid">{"".join(cards)}</div>
</body></html>
"""
