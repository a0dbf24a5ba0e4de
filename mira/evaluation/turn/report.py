"""What `mira eval turn` reports, per source and method:

- false cut-off: of the incomplete pauses, the share whose turn the method ends (the speaker was still going);
- late: of the complete pauses, the share the model or rule judged incomplete, so that the turn ends only
  after `turn.max_silence_ms`;
- missed: of the complete pauses, the share the method does not end before the speaker goes on (only BEAT's
  pauses have a finite length; a synthetic complete utterance is followed by silence that lasts);
- end delay P50/P90: when a complete utterance's turn ends, from the pause's start (320 ms for silence;
  `turn.pause_ms` + inference, or `turn.max_silence_ms` after an "incomplete", for the others);
- inference P50/P90: the model's or rule's time per pause on this CPU.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from mira.evaluation.turn.methods import Decision
from mira.evaluation.turn.pauses import Pause


def _percentiles(values: Sequence[float]) -> list[float] | None:
    if not values:
        return None
    return [round(float(np.percentile(values, q)), 1) for q in (50, 90)]


def _share(count: int, total: int) -> float | None:
    return round(count / total, 3) if total else None


def score(pauses: Sequence[Pause], decisions: dict[str, list[Decision]]) -> list[dict[str, Any]]:
    """One row per source (in order of appearance, then "all") and method."""
    sources = list(dict.fromkeys(pause.source for pause in pauses))
    rows = []
    for source in [*sources, "all"] if len(sources) > 1 else sources:
        chosen = [i for i, pause in enumerate(pauses) if source in ("all", pause.source)]
        incomplete = [i for i in chosen if not pauses[i].complete]
        complete = [i for i in chosen if pauses[i].complete]
        for method, made in decisions.items():
            cut_off = sum(made[i].ends(pauses[i]) for i in incomplete)
            late = sum(made[i].verdict is False for i in complete)
            missed = sum(not made[i].ends(pauses[i]) for i in complete)
            timed = [ms for i in chosen if (ms := made[i].inference_ms) is not None]
            rows.append(
                {
                    "source": source,
                    "method": method,
                    "incomplete": len(incomplete),
                    "false_cutoffs": cut_off,
                    "false_cutoff_rate": _share(cut_off, len(incomplete)),
                    "complete": len(complete),
                    "late": late,
                    "late_rate": _share(late, len(complete)),
                    "missed": missed,
                    "missed_rate": _share(missed, len(complete)),
                    "end_delay_ms_p50_p90": _percentiles([made[i].end_ms for i in complete]),
                    "inference_ms_p50_p90": _percentiles(timed),
                }
            )
    return rows


def _count(count: int, rate: float | None) -> str:
    return "-" if rate is None else f"{count} ({rate:.0%})"


def _ms(pair: list[float] | None) -> str:
    return "-" if pair is None else f"{pair[0]:.0f} / {pair[1]:.0f}"


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    header = ("source", "method", "incompl.", "false cut-off", "compl.", "late", "missed", "end delay ms", "infer ms")
    lines = [
        (
            row["source"],
            row["method"],
            str(row["incomplete"]),
            _count(row["false_cutoffs"], row["false_cutoff_rate"]),
            str(row["complete"]),
            _count(row["late"], row["late_rate"]),
            _count(row["missed"], row["missed_rate"]),
            _ms(row["end_delay_ms_p50_p90"]),
            _ms(row["inference_ms_p50_p90"]),
        )
        for row in rows
    ]
    widths = [max(len(cells[c]) for cells in [header, *lines]) for c in range(len(header))]
    text = [
        "  ".join(cell.ljust(width) for cell, width in zip(cells, widths, strict=True)) for cells in [header, *lines]
    ]
    text.insert(1, "  ".join("-" * width for width in widths))
    text.append("(end delay and inference: P50 / P90)")
    return "\n".join(line.rstrip() for line in text)
