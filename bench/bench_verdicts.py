"""The checker's false passes and false alarms, by kind, over the labelled corpora.

Run: python bench/bench_verdicts.py [--json]

Every labelled claim of ``tests/test_checks_corpus.py`` (the original 40-case
corpus: tables, chairs, shelves, lamps, lids, drawers) and of
``tests/test_checks_real_shapes.py`` (curved, hollow, one-piece and moving
parts: bays, pockets, rims, a guitar, a car body, propellers, wheels) is
checked. A *false pass* is a claim labelled wrong that passed; a *false
alarm* a claim labelled right that failed. Labels are the verdict a careful
person gives; the tests hold the checker to them, so on a green tree both
columns read 0, and a regression shows here by kind.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CORPORA = ("tests/test_checks_corpus.py", "tests/test_checks_real_shapes.py")


def _load(relative: str):
    path = ROOT / relative
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[path.stem] = module
    spec.loader.exec_module(module)
    return module


def labelled_claims():
    """``(corpus, case, constraint, label)`` for every labelled claim."""
    from adsl.checks import check_constraints

    for relative in CORPORA:
        module = _load(relative)
        for name, build in sorted(module.CASES.items()):
            asset, claims, *_ = build()
            verdicts = check_constraints(asset, [c for c, _ in claims], defaults=False).verdicts
            for (constraint, label), verdict in zip(claims, verdicts, strict=True):
                yield Path(relative).stem, name, constraint, label, verdict


def rates() -> dict:
    """Counts by kind: claims, labelled wrong, false passes, labelled right, false alarms."""
    total, wrong, false_pass, right, false_alarm = Counter(), Counter(), Counter(), Counter(), Counter()
    misses = []
    for corpus, case, constraint, label, verdict in labelled_claims():
        kind = constraint["kind"]
        total[kind] += 1
        if label:
            right[kind] += 1
            if not verdict.passed:
                false_alarm[kind] += 1
                misses.append(("false alarm", corpus, case, constraint, verdict.message))
        else:
            wrong[kind] += 1
            if verdict.passed:
                false_pass[kind] += 1
                misses.append(("false pass", corpus, case, constraint, verdict.message))
    kinds = sorted(total)
    rows = [{"kind": k, "claims": total[k], "wrong": wrong[k], "false_passes": false_pass[k],
             "right": right[k], "false_alarms": false_alarm[k]} for k in kinds]  # fmt: skip
    return {"rows": rows, "misses": misses,
            "totals": {key: sum(r[key] for r in rows) for key in ("claims", "wrong", "false_passes", "right",
                                                                    "false_alarms")}}  # fmt: skip


def table(result: dict) -> str:
    lines = ["| kind | claims | labelled wrong | false passes | labelled right | false alarms |",
             "| --- | ---: | ---: | ---: | ---: | ---: |"]  # fmt: skip
    for r in result["rows"] + [dict(result["totals"], kind="**all**")]:
        lines.append(
            f"| {r['kind']} | {r['claims']} | {r['wrong']} | {r['false_passes']} | {r['right']} | {r['false_alarms']} |"
        )
    for what, corpus, case, constraint, message in result["misses"]:
        lines.append(f"- {what}: {corpus}::{case} {json.dumps(constraint)} -> {message}")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the counts as JSON")
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT / "tests"))
    result = rates()
    if args.json:
        print(json.dumps({k: v for k, v in result.items() if k != "misses"} | {"misses": len(result["misses"])}))
    else:
        print(table(result))


if __name__ == "__main__":
    main()
