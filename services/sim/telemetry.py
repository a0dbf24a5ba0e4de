"""Control-loop telemetry: tick period error, missed ticks, largest per-tick step, tracking error."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TelemetrySnapshot:
    ticks: int
    missed_ticks: int
    period_error_p50_ms: float
    period_error_p99_ms: float
    period_error_max_ms: float
    max_step_ratio: float
    step_limited_ticks: int
    tracking_error_max_rad: float
    tracking_error_last_rad: float
    self_contacts: int


class TickTelemetry:
    """Keeps the last `window` tick timings; everything else is a running total or maximum."""

    def __init__(self, window: int) -> None:
        self._errors_ms: deque[float] = deque(maxlen=window)
        self.ticks = 0
        self.missed_ticks = 0
        self.max_step_ratio = 0.0
        self.step_limited_ticks = 0
        self.tracking_error_max = 0.0
        self.tracking_error_last = 0.0
        self.self_contacts = 0

    def record(
        self,
        lateness_s: float,
        step_ratio: float,
        step_limited: bool,
        tracking_error: float,
        contacts: int,
    ) -> None:
        self.ticks += 1
        self._errors_ms.append(abs(lateness_s) * 1e3)
        self.max_step_ratio = max(self.max_step_ratio, step_ratio)
        self.step_limited_ticks += int(step_limited)
        self.tracking_error_last = tracking_error
        self.tracking_error_max = max(self.tracking_error_max, tracking_error)
        self.self_contacts += contacts

    def record_missed(self, count: int) -> None:
        self.missed_ticks += count

    def snapshot(self) -> TelemetrySnapshot:
        errors = np.fromiter(self._errors_ms, dtype=float) if self._errors_ms else np.zeros(1)
        p50, p99 = np.percentile(errors, [50, 99])
        return TelemetrySnapshot(
            ticks=self.ticks,
            missed_ticks=self.missed_ticks,
            period_error_p50_ms=float(p50),
            period_error_p99_ms=float(p99),
            period_error_max_ms=float(errors.max()),
            max_step_ratio=self.max_step_ratio,
            step_limited_ticks=self.step_limited_ticks,
            tracking_error_max_rad=self.tracking_error_max,
            tracking_error_last_rad=self.tracking_error_last,
            self_contacts=self.self_contacts,
        )
