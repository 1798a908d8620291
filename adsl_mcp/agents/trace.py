"""The trace of one agent run: every model call and every round, as JSON.

Stored next to the asset (``trace.json``) so a run can be audited and its
context size measured: each call records the role, the prompt size (text
characters, an estimate of ``characters / 4`` tokens, the image count and
their estimated tokens), the answer, and the tokens the provider reported.
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from adsl_mcp.agents.backends import Completion, Message

__all__ = ["CallRecord", "Trace", "estimate_tokens"]

TRACE_VERSION = 1


def estimate_tokens(chars: int) -> int:
    """Token estimate for text: one token per four characters."""
    return (chars + 3) // 4


def _prompt_text(messages: Sequence[Message], values: Mapping[str, str] | None) -> str:
    out = [f"<{key}>\n{value}" for key, value in (values or {}).items()]
    for m in messages:
        parts = [p if isinstance(p, str) else f"[image {p.width}x{p.height}]" for p in m.parts]
        out.append(f"<{m.role}>\n" + "\n\n".join(parts))
    return "\n\n".join(out)


@dataclass
class CallRecord:
    role: str
    round: int  # 0 for the plan
    attempt: int  # 1 for the first try, 2+ for retries after a bad answer
    system_chars: int
    stable_chars: int  # leading system characters identical in every call of this role (cacheable)
    message_chars: int
    images: int
    image_tokens_est: int
    text_tokens_est: int
    response: str
    prompt: str = ""  # the prompt's values and the messages' text (images as [image WxH]), no DSL docs
    model: str = ""
    input_tokens: int | None = None
    output_tokens: int | None = None
    seconds: float = 0.0
    error: str | None = None  # why the answer was rejected, if it was

    @property
    def input_tokens_est(self) -> int:
        return self.text_tokens_est + self.image_tokens_est


@dataclass
class Trace:
    kind: str  # create | edit | plan | critique
    request: str
    backend: str
    started: float = field(default_factory=time.time)
    calls: list[CallRecord] = field(default_factory=list)
    rounds: list[dict[str, Any]] = field(default_factory=list)
    plan: dict[str, Any] | None = None
    result: dict[str, Any] | None = None
    asset_id: str | None = None  # set once the first version is stored
    articulated: bool = False
    rulings: list[dict[str, Any]] = field(default_factory=list)  # the Code Critic's overrules, accepted or refused

    def record(
        self,
        role: str,
        round_no: int,
        attempt: int,
        system: str,
        messages: Sequence[Message],
        completion: Completion,
        *,
        values: Mapping[str, str] | None = None,
    ) -> CallRecord:
        chars = sum(len(m.text) for m in messages)
        images = [img for m in messages for img in m.images]
        rec = CallRecord(
            role=role,
            round=round_no,
            attempt=attempt,
            system_chars=len(system),
            stable_chars=getattr(system, "stable", 0),
            message_chars=chars,
            images=len(images),
            image_tokens_est=sum(i.estimated_tokens() for i in images),
            text_tokens_est=estimate_tokens(len(system) + chars),
            response=completion.text,
            prompt=_prompt_text(messages, values),
            model=completion.model,
            input_tokens=completion.input_tokens,
            output_tokens=completion.output_tokens,
            seconds=round(completion.seconds, 3),
        )
        self.calls.append(rec)
        return rec

    def input_by_round(self) -> dict[int, dict[str, int]]:
        """Estimated input tokens per round: ``{round: {role: tokens, ..., "total": n}}``."""
        table: dict[int, dict[str, int]] = {}
        for c in self.calls:
            row = table.setdefault(c.round, {"total": 0})
            row[c.role] = row.get(c.role, 0) + c.input_tokens_est
            row["total"] += c.input_tokens_est
        return table

    def to_json(self) -> dict[str, Any]:
        calls = []
        for c in self.calls:
            d = asdict(c)
            d["input_tokens_est"] = c.input_tokens_est
            calls.append(d)
        return {
            "version": TRACE_VERSION,
            "kind": self.kind,
            "request": self.request,
            "backend": self.backend,
            "started": self.started,
            "articulated": self.articulated,
            "plan": self.plan,
            "rounds": self.rounds,
            "rulings": self.rulings,
            "calls": calls,
            "input_tokens_est_by_round": {str(k): v for k, v in self.input_by_round().items()},
            "result": self.result,
        }

    def save(self, path: str | Path) -> str:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(self.to_json(), indent=1, default=str), encoding="utf-8")
        tmp.replace(path)
        return str(path)
