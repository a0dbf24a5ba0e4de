"""Table 2's results: one method's row, the prediction / reference table, paired margins, and their formatting."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, is_dataclass
from typing import Any

import numpy as np


def json_ready(record: Any) -> dict[str, Any]:
    """A dataclass's fields as JSON-ready values: NaN (undefined) becomes null, in dicts, tuples and nested
    dataclasses too."""

    def clean(value: Any) -> Any:
        if is_dataclass(value):
            return json_ready(value)
        if isinstance(value, dict):
            return {key: clean(item) for key, item in value.items()}
        if isinstance(value, tuple):
            return [clean(item) for item in value]
        return None if isinstance(value, float) and not math.isfinite(value) else value

    return {name: clean(getattr(record, name)) for name in record.__dataclass_fields__}


@dataclass(frozen=True)
class MetricsRow:
    """One method's line of Table 2 plus what it was computed over."""

    method: str
    clips: int
    frames: int
    bc: float
    beat_align: float
    fid_g: float
    collision_self: float
    collision_environment: float
    seam: dict[str, float]
    acceleration: float  # mean FK acceleration (m/s²) of the tracked bodies: jitter shows here first
    onset_dip: float  # relative speed change right after the audio onsets (negative: slows at onsets)
    seam_beats: float  # share of BeatAlign's beats on a commit seam (~0.2 when the motion ignores the RHPC clock)
    beat_rate: float  # BeatAlign's motion beats per second
    hold_share: float  # share of the time the motion holds (speed below 0.2 of its mean)
    bc_per_clip: tuple[float, ...] = ()  # in clip order: paired comparisons between methods on the same clips
    beat_align_per_clip: tuple[float, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        return json_ready(self)


@dataclass(frozen=True)
class PairedMargin:
    """Per-clip differences of one metric between two methods on the same clips: mean, standard error, wins."""

    mean: float
    standard_error: float
    ahead: int
    clips: int

    @classmethod
    def of(cls, better: Sequence[float], worse: Sequence[float]) -> PairedMargin:
        if len(better) != len(worse):
            raise ValueError(f"paired metrics need the same clips: {len(better)} vs {len(worse)}")
        difference = np.asarray(better, dtype=np.float64) - np.asarray(worse, dtype=np.float64)
        difference = difference[np.isfinite(difference)]
        if len(difference) == 0:
            return cls(math.nan, math.nan, 0, 0)
        spread = float(difference.std(ddof=1) / math.sqrt(len(difference))) if len(difference) > 1 else math.nan
        return cls(float(difference.mean()), spread, int((difference > 0).sum()), len(difference))

    def format(self) -> str:
        spread = f" ± {self.standard_error:.4f}" if math.isfinite(self.standard_error) else " (one clip: no spread)"
        return f"{self.mean:+.4f}{spread} (ahead on {self.ahead}/{self.clips} clips)"

    def as_dict(self) -> dict[str, Any]:
        return json_ready(self)


def format_rows(rows: Sequence[MetricsRow]) -> str:
    """Plain-text table in the paper's Table 2 layout, plus the streaming and beat-timing diagnostics."""

    def number(value: float, spec: str) -> str:
        return format(value, spec) if math.isfinite(value) else "--"

    header = (
        "Method",
        "BC ↑",
        "BeatAlign ↑",
        "FID-G ↓",
        "Collision Rate (%) ↓",
        "Seam jerk ratio",
        "Accel m/s²",
        "Onset dip",
        "Seam beats",
        "Beats/s",
        "Holds",
    )
    lines = [header]
    for row in rows:
        collision = number(100.0 * row.collision_self, ".2f") + ("%" if math.isfinite(row.collision_self) else "")
        scores = (number(row.bc, ".4f"), number(row.beat_align, ".4f"), number(row.fid_g, ".4f"))
        lines.append(
            (
                row.method,
                *scores,
                collision,
                number(row.seam["ratio"], ".2f"),
                number(row.acceleration, ".2f"),
                number(row.onset_dip, "+.3f"),
                number(row.seam_beats, ".2f"),
                number(row.beat_rate, ".2f"),
                number(row.hold_share, ".2f"),
            )
        )
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    text = ["  ".join(cell.ljust(width) for cell, width in zip(line, widths, strict=True)) for line in lines]
    text.insert(1, "-" * len(text[0]))
    return "\n".join(line.rstrip() for line in text)


@dataclass(frozen=True)
class MetricsTable:
    """Table 2 for one prediction set, with the reference set as the GT row when one was given."""

    prediction: MetricsRow
    reference: MetricsRow | None

    def rows(self) -> list[MetricsRow]:
        return [self.reference, self.prediction] if self.reference else [self.prediction]

    def format(self) -> str:
        return format_rows(self.rows())

    def as_dict(self) -> dict[str, Any]:
        return {
            "prediction": self.prediction.as_dict(),
            "reference": self.reference.as_dict() if self.reference else None,
        }
