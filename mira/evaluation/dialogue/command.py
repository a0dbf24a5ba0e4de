"""`mira eval dialogue`: load the cases, run them against CORTEX (ours, or the one at --url), report."""

from __future__ import annotations

import sys
import time
from datetime import datetime
from pathlib import Path
from typing import Any

from mira.evaluation.dialogue.cases import load_cases
from mira.evaluation.dialogue.checks import CaseResult
from mira.evaluation.dialogue.report import case_line, format_report, rates
from mira.evaluation.dialogue.runner import Pacing, run_cases, served_llm, with_cortex
from mira_common.config import MiraConfig
from mira_common.paths import configs_dir


def default_cases() -> Path:
    return configs_dir() / "eval" / "dialogue.yaml"


def tool_names(config: MiraConfig) -> set[str]:
    """The tools CORTEX registers, from its own registry: a case may only expect one of these."""
    from services.cortex.tools import ToolRegistry

    return set(ToolRegistry(config.tools, datetime.now).tools)


def evaluate_dialogue(
    config: MiraConfig, cases_path: Path, url: str | None, token: str | None
) -> tuple[str, dict[str, Any]]:
    """The table and the JSON report. Raises ValueError for a bad case file, CortexUnavailable when ours won't start."""
    case_file = load_cases(cases_path, tool_names(config), config.cues.names())
    cases = case_file.cases
    pacing = Pacing.of(config)
    started_at = datetime.now().astimezone()
    clock = time.monotonic()

    def progress(index: int, result: CaseResult) -> None:  # on stderr: stdout is the table, then the JSON
        print(f"[{index}/{len(cases)}] {case_line(result, 0, 0)}", file=sys.stderr, flush=True)

    def run(session_url: str) -> tuple[str, list[CaseResult]]:
        return served_llm(session_url), run_cases(session_url, cases, pacing, token, progress)

    llm, results = run(url) if url else with_cortex(config, run)
    if not url:  # ours: the configured model is the one it serves
        llm = f"{llm} ({config.llm.model})"
    table = rates(results, list(case_file.categories))
    where = url or "started here (cortex alone)"
    heading = (
        f"mira eval dialogue: {len(cases)} cases from {cases_path}, CORTEX {where}, LLM {llm}, "
        f"started {started_at:%Y-%m-%d %H:%M:%S %Z}, {time.monotonic() - clock:.0f} s"
    )
    report = {
        "cases_file": str(cases_path),
        "cortex": where,
        "llm": llm,
        "started_at": started_at.isoformat(timespec="seconds"),
        "elapsed_s": round(time.monotonic() - clock, 1),
        "categories": {name: row for name, row in table.items() if name != "overall"},
        "overall": table.get("overall"),
        "cases": [result.as_dict() for result in results],
    }
    return format_report(results, table, heading), report
