"""`mira eval turn`: build the labelled pauses, let every method decide each, report."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from mira.evaluation.turn.beat import MIN_PAUSE_MS, beat_pauses
from mira.evaluation.turn.methods import Decision, Method, SilenceMethod, SmartTurnMethod, TranscriptMethod
from mira.evaluation.turn.pauses import Pause
from mira.evaluation.turn.report import format_table, score
from mira.evaluation.turn.sentences import Sentence
from mira.evaluation.turn.synthetic import synthetic_pauses
from mira_common.config import MiraConfig
from mira_common.paths import repo_root


def default_beat_folder() -> Path:
    return repo_root().parent / "shared" / "data" / "beat_sample"


def default_cache(config: MiraConfig) -> Path:
    return Path(config.tracing.runs_dir) / "cache" / "turn-eval"


def build_pauses(
    config: MiraConfig,
    sentences: Sequence[Sentence],
    engines: Sequence[str],
    beat: Path | None,
    cache: Path,
    progress: Callable[[str], None],
) -> tuple[list[Pause], list[str]]:
    """The labelled set and notes on what it lacks."""
    pauses, notes = synthetic_pauses(sentences, engines, cache / "synthetic", config.turn.max_silence_ms, progress)
    if beat is None:
        return pauses, notes
    if not beat.is_dir():
        return pauses, [*notes, f"BEAT skipped: {beat} does not exist"]
    # A pause shorter than pause_ms never reaches the model: it is no question for any method here.
    min_pause_ms = max(MIN_PAUSE_MS, config.turn.pause_ms)
    found = beat_pauses(beat, cache / "beat", config.vad, min_pause_ms, progress)
    if not found:
        notes.append(f"BEAT: no pause of {min_pause_ms:.0f} ms or more in {beat}")
    return pauses + found, notes


def evaluate_turn(
    config: MiraConfig,
    sentences: Sequence[Sentence],
    engines: Sequence[str],
    beat: Path | None,
    cache: Path,
    progress: Callable[[str], None] = lambda _: None,
) -> tuple[str, dict[str, Any]]:
    """The table and the JSON report."""
    clock = time.monotonic()
    pauses, notes = build_pauses(config, sentences, engines, beat, cache, progress)
    if not pauses:
        raise ValueError("no pauses to evaluate")
    methods: list[Method] = [SilenceMethod(config), SmartTurnMethod(config), TranscriptMethod(config)]
    decisions: dict[str, list[Decision]] = {}
    for method in methods:
        progress(f"{method.name}: {len(pauses)} pauses")
        method.decide(pauses[0])  # warm-up: a session's first run allocates; CORTEX's is warm by then
        decisions[method.name] = [method.decide(pause) for pause in pauses]
    rows = score(pauses, decisions)
    counts = {source: sum(p.source == source for p in pauses) for source in dict.fromkeys(p.source for p in pauses)}
    turn = config.turn
    heading = (
        f"mira eval turn: {len(pauses)} pauses ({', '.join(f'{s} {n}' for s, n in counts.items())}); "
        f"silence waits {config.vad.min_silence_ms:.0f} ms; smart_turn and transcript asked at {turn.pause_ms:.0f} ms, "
        f"complete at p ≥ {turn.complete_threshold:g}, else {turn.max_silence_ms:.0f} ms; "
        f"{turn.cpu_threads} thread(s) on {os.cpu_count()} cores; {time.monotonic() - clock:.0f} s"
    )
    report = {
        "settings": {
            "silence_ms": config.vad.min_silence_ms,
            "pause_ms": turn.pause_ms,
            "complete_threshold": turn.complete_threshold,
            "max_silence_ms": turn.max_silence_ms,
            "cpu_threads": turn.cpu_threads,
        },
        "pauses_per_source": counts,
        "notes": notes,
        "elapsed_s": round(time.monotonic() - clock, 1),
        "rows": rows,
        "pauses": [
            {**pause.as_dict(), **{name: made[i].as_dict() for name, made in decisions.items()}}
            for i, pause in enumerate(pauses)
        ],
    }
    table = "\n".join([heading, "", format_table(rows), *notes])
    return table, report
