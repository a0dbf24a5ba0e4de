"""`mira arbitrate` and `mira parse-cue`: CORTEX's turn arbiter and cue parser over cases, outside the service."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from mira.cli.output import add_json_flag, emit


def cmd_parse_cue(args: argparse.Namespace) -> int:
    """JSON lines `{"chunks": [...]}` on stdin → `{"cue", "text", "fallback"}` per line on stdout."""
    from mira_common.config import get_config
    from services.cortex.cues import parse_reply

    cues = get_config().cues
    status = 0
    for line_no, line in enumerate(sys.stdin, start=1):
        if not line.strip():
            continue
        try:
            chunks = json.loads(line)["chunks"]
            if not isinstance(chunks, list) or not all(isinstance(chunk, str) for chunk in chunks):
                raise TypeError("chunks must be a list of strings")
        except (ValueError, KeyError, TypeError) as exc:
            print(json.dumps({"line": line_no, "error": f"{type(exc).__name__}: {exc}"}))
            status = 1
            continue
        decision, text = parse_reply(chunks, cues.names(), cues.fallback_nonempty, cues.fallback_empty)
        print(json.dumps({"cue": decision.cue, "text": text, "fallback": decision.fallback}))
    return status


def cmd_arbitrate(args: argparse.Namespace) -> int:
    """Run the turn arbiter (the service's code path and configured backend) over JSON-lines cases."""
    from collections import Counter

    from mira.evaluation.arbiter import read_cases
    from mira_common.config import get_config
    from services.cortex.backends import build_arbiter

    arbiter = build_arbiter(get_config())
    results, confusion = [], Counter()
    for case in read_cases(Path(args.file)):
        verdict = arbiter.decide(case.context)
        expected = case.expected
        confusion[expected, verdict.decision.value] += 1
        results.append({
            "id": case.id, "decision": verdict.decision.value, "expected": expected,
            "basis": verdict.rule or verdict.basis, "latency_ms": round(verdict.latency_ms, 3),
            "category": case.category or None,
        })  # fmt: skip
        mark = "" if expected is None else ("ok " if expected == verdict.decision.value else "XX ")
        print(f"{mark}{case.id}: {verdict.decision.value} ({verdict.rule or verdict.basis}, "
              f"{verdict.latency_ms:.2f} ms) {verdict.reason}")  # fmt: skip
    scored = [r for r in results if r["expected"] is not None]
    accuracy = sum(r["decision"] == r["expected"] for r in scored) / len(scored) if scored else None
    labels = ["IGNORE", "REPLY", "INTERRUPT_AND_REPLY"]
    print(f"\naccuracy {accuracy:.3f} over {len(scored)} cases" if accuracy is not None else "\nno expected labels")
    print("expected \\ decided".ljust(22) + "".join(label.ljust(22) for label in labels))
    for row in labels:
        print(row.ljust(22) + "".join(str(confusion[row, col]).ljust(22) for col in labels))
    matrix = {row: {col: confusion[row, col] for col in labels} for row in labels}
    emit("", {"accuracy": accuracy, "cases": results, "confusion": matrix}, args.json)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    arbitrate = sub.add_parser("arbitrate", help="run the turn arbiter over cases (JSON lines)")
    arbitrate.add_argument("file", help="cases like ../shared/eval/arbitration_dev.jsonl")
    add_json_flag(arbitrate)
    arbitrate.set_defaults(func=cmd_arbitrate)

    parse_cue = sub.add_parser("parse-cue", help="parse embodiment cues from chunked replies (JSON lines on stdin)")
    parse_cue.set_defaults(func=cmd_parse_cue)
