"""What `mira eval dialogue` prints: one line per case, then the pass rate per category and overall.

A case passes when every check of every one of its turns does. The line shows the robot's words (each
turn's, `|` between turns, shortened to fit) and, for a failed case, its first failed check; the JSON
object has every turn's full transcript and every check.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from mira.evaluation.dialogue.checks import CaseResult

WORDS_WIDTH = 100  # of the robot's words on a case's line


def rates(results: Sequence[CaseResult], categories: Sequence[str]) -> dict[str, dict[str, Any]]:
    """category → {passed, cases, rate}, in the case file's order of categories, plus "overall"."""
    table: dict[str, dict[str, Any]] = {}
    for category in [*categories, "overall"]:
        scored = [r for r in results if category in ("overall", r.case.category)]
        if not scored:
            continue
        passed = sum(r.passed for r in scored)
        table[category] = {"passed": passed, "cases": len(scored), "rate": round(passed / len(scored), 3)}
    return table


def _spoken(result: CaseResult) -> str:
    said = " | ".join(f"[{t.transcript.cue or '-'}] {t.transcript.said}" for t in result.turns)
    return said if len(said) <= WORDS_WIDTH else said[: WORDS_WIDTH - 1] + "…"


def case_line(result: CaseResult, id_width: int, category_width: int) -> str:
    mark = "PASS" if result.passed else "FAIL"
    line = f"{mark}  {result.case.category.ljust(category_width)}  {result.case.id.ljust(id_width)}  {_spoken(result)}"
    failures = result.failures()
    return f"{line}  ✗ {failures[0]}" if failures else line


def format_report(results: Sequence[CaseResult], table: dict[str, dict[str, Any]], heading: str) -> str:
    id_width = max((len(r.case.id) for r in results), default=4)
    category_width = max((len(name) for name in table), default=8)
    lines = [heading, ""]
    lines += [case_line(r, id_width, category_width) for r in results]
    lines += ["", f"{'category'.ljust(category_width)}  passed  cases  rate"]
    for name, row in table.items():
        lines.append(f"{name.ljust(category_width)}  {row['passed']:>6}  {row['cases']:>5}  {row['rate']:.2f}")
    return "\n".join(lines)
