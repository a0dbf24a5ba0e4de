"""The motion's clock: it slows briefly on every onset the features show in speech, then catches up.

The trajectory is rendered at warped times (`onset_clock`), so the speed dips to about half its value just after
each onset and the clock catches up over the next ~0.3 s. The dip starts at the onset and never before it, so a
causal model that hears the onset can make it. Beats are planned on this clock, so strokes still end on them;
shapes, holds and loops are unchanged.
"""

from __future__ import annotations

import numpy as np

# The clock's rate dips by this fraction (less the catch-up already begun: to ~0.48 of normal), lowest
# ONSET_DIP_S after the onset ...
ONSET_DIP_DEPTH = 0.6
ONSET_DIP_S = 0.05
ONSET_CATCH_UP = 4.0  # ... and runs fast over a bump this many times wider, which returns the lost time
ONSET_REACH_S = 3.0  # an onset's effect on the clock after this long is below a microsecond: it is cut there


def _lost_time(x: np.ndarray, width: float) -> np.ndarray:
    """∫₀ˣ of the bump (s / w)·e^(1 − s / w), zero for x <= 0: it peaks (at 1) at x = w and holds e·w in all."""
    x = np.maximum(x, 0.0)
    return width * np.e * (1.0 - (1.0 + x / width) * np.exp(-x / width))


def onset_clock(times: np.ndarray, onsets: np.ndarray) -> np.ndarray:
    """The motion's clock τ(t) at sorted `times`: t, slowed by a dip after each onset and sped by a wider bump
    that repays it.

    dτ/dt = 1 − depth · Σ (dip − catch-up), both bumps causal (zero before their onset) with equal area, so τ − t
    returns to 0 after each onset and τ never runs backwards (ONSET_DIP_DEPTH < 1; the catch-up is positive).
    """
    times = np.asarray(times, dtype=np.float64)  # sorted
    clock = times.copy()
    wide = ONSET_CATCH_UP * ONSET_DIP_S
    for onset in np.asarray(onsets, dtype=np.float64):
        # Each onset touches only the times within its reach, so the cost is linear in the clip's length.
        lo, hi = np.searchsorted(times, [onset, onset + ONSET_REACH_S])
        x = times[lo:hi] - onset
        clock[lo:hi] -= ONSET_DIP_DEPTH * (_lost_time(x, ONSET_DIP_S) - (ONSET_DIP_S / wide) * _lost_time(x, wide))
    return clock
