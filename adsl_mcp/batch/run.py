"""One batch from start to report: resume, schedule on an engine, show progress, write the index.

The dataset is always in a resumable state: every finished item has its own
folder with ``record.json``, ``index.jsonl`` grows a line per finished item
while the batch runs, and the index, summary and report are rewritten in
input order when it ends, also after Ctrl-C.
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from adsl_mcp.batch.items import Item
from adsl_mcp.batch.report import index_line, summarize, write_report
from adsl_mcp.batch.work import ITEMS_DIR, PARTIAL_PREFIX, Job, read_record

__all__ = ["BatchResult", "DatasetInUse", "Progress", "run_batch"]


class DatasetInUse(ValueError):
    """``--out`` already holds a dataset and ``--resume`` was not given."""


@dataclass
class BatchResult:
    summary: dict
    interrupted: bool
    skipped: int  # finished before, kept by --resume


class Progress:
    """done / failed / running / ETA / tokens: a line redrawn on a terminal, a line per item otherwise."""

    def __init__(self, total: int, skipped: int, *, stream: TextIO | None = None, quiet: bool = False):
        self.total, self.skipped = total, skipped
        self.stream = stream or sys.stderr
        self.quiet = quiet
        self.tty = not quiet and self.stream.isatty()
        self.start = time.monotonic()
        self.done = self.failed = 0
        self.tokens_in = self.tokens_out = 0

    def finished(self, record: dict, running: int) -> None:
        self.done += 1
        self.failed += record["status"] == "failed"
        self.tokens_in += record.get("tokens_in") or 0
        self.tokens_out += record.get("tokens_out") or 0
        if self.quiet:
            return
        if self.tty:
            self.redraw(running)
        else:
            error = (
                f" {record.get('error_type')}: {(record.get('error') or '')[:120]}"
                if record["status"] == "failed"
                else ""
            )
            print(
                f"[{self.skipped + self.done}/{self.total}] {record['id']}: {record['status']}{error}",
                file=self.stream,
                flush=True,
            )

    def line(self, running: int) -> str:
        elapsed = time.monotonic() - self.start
        left = self.total - self.skipped - self.done
        eta = "–" if not self.done else _clock(elapsed / self.done * left)
        tokens = f" · tokens {_k(self.tokens_in)} in / {_k(self.tokens_out)} out" if self.tokens_in else ""
        return (
            f"{self.skipped + self.done}/{self.total} done · {self.failed} failed · {running} running · "
            f"ETA {eta}{tokens}"
        )

    def redraw(self, running: int) -> None:
        if self.tty:
            print("\r" + self.line(running).ljust(78), end="", file=self.stream, flush=True)

    def close(self) -> None:
        if self.tty:
            print(file=self.stream, flush=True)


def _clock(seconds: float) -> str:
    m, s = divmod(int(seconds), 60)
    return f"{m // 60}:{m % 60:02d}:{s:02d}" if m >= 60 else f"{m}:{s:02d}"


def _k(n: int) -> str:
    return f"{n / 1000:.1f}k" if n >= 1000 else str(n)


def run_batch(
    job: Job, items: Sequence[Item], engine: Any, *, resume: bool = False, progress: Progress | None = None
) -> BatchResult:
    """Do every item not already finished; always leave index, summary and report in ``job.out``.

    Raises:
        DatasetInUse: ``job.out`` holds finished items and ``resume`` is False.
    """
    out = Path(job.out)
    finished = {item.id: rec for item in items if (rec := read_record(out, item.id)) is not None}
    if finished and not resume:
        raise DatasetInUse(
            f"--out {str(out)!r} already holds {len(finished)} finished item(s) of this input; "
            "pass --resume to continue it, or choose an empty --out"
        )
    (out / ITEMS_DIR).mkdir(parents=True, exist_ok=True)
    for partial in (out / ITEMS_DIR).glob(f"{PARTIAL_PREFIX}*"):  # left by a killed batch: redone below
        shutil.rmtree(partial, ignore_errors=True)
    todo = [item for item in items if item.id not in finished]
    progress = progress or Progress(len(items), len(finished), quiet=True)
    interrupted = False
    with open(out / "index.jsonl", "a", encoding="utf-8") as live:
        try:
            for _item, record in engine.run(job, todo):
                finished[record["id"]] = record
                live.write(json.dumps(index_line(record)) + "\n")
                live.flush()
                progress.finished(record, engine.running)
        except KeyboardInterrupt:
            interrupted = True
            engine.close()
        finally:
            progress.close()
    records = [finished[item.id] for item in items if item.id in finished]
    summary = summarize(records, mode=job.mode, total=len(items))
    summary["interrupted"] = interrupted
    write_report(out, records, summary)
    return BatchResult(summary, interrupted, len(items) - len(todo))
