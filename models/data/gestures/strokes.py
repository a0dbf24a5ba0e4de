"""What a gesture plan is made of: strokes on beats, gesture units of strokes, and the finished track.

A stroke ends (speed minimum) on its beat, on a shape scaled by its amplitude; consecutive strokes on the same
arm(s) form a unit that starts from rest (preparation), strikes on each beat, holds, and retracts to rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from models.data.gestures.shapes import GestureShape

MIN_AMPLITUDE = 0.3
LOOP_MIN_BEATS = 3


@dataclass
class Stroke:
    """One planned stroke: it ends (speed minimum) at `beat_s` on `shape`, scaled by `amplitude`."""

    beat_s: float
    amplitude: float
    shape: GestureShape
    alternatives: list[GestureShape]  # shapes to try, in order, when this one cannot be made safe
    stroke_s: float
    hold_s: float
    sweep_sign: float
    rebound: float  # fraction of the way back toward the preparation pose during the hold
    relax_hold: float  # pull of the hold toward rest: > 0 when a pause follows before the next stroke
    nod: float  # head pitch at the beat (down positive), 0 for none
    window: tuple[float, float] = (0.0, 0.0)  # time span its knots influence (set when knots are built)


@dataclass
class Unit:
    """A gesture unit: consecutive strokes on the same arm(s), from rest to rest."""

    strokes: list[Stroke]
    prep_s: float
    retract_s: float
    relax: float  # how relaxed the rest after this unit is, 0 (home) .. 1
    head_yaw: float
    echo: float  # one-handed units: amplitude of the idle arm's small mirrored echo (0: it rests)
    rolling: bool  # True: the hands circle once per beat, slowest on each beat; False: separate strokes

    @property
    def rolls(self) -> bool:
        """Rolling, and still with enough beats for it (repairs may have dropped some)."""
        return self.rolling and len(self.strokes) >= LOOP_MIN_BEATS


@dataclass(frozen=True)
class GestureTrack:
    """What `ProceduralGestureGenerator.plan` produced: the motion and how it came about."""

    q: np.ndarray  # (T, nq) float64, float32-exact
    fps: float
    beats_s: np.ndarray  # beat times (s, audio time) of the strokes that were kept
    shapes: tuple[str, ...]  # their shapes
    amplitudes: np.ndarray
    candidate_peaks: int
    pauses: int
    units: int
    rolling_units: int
    min_clearance_m: float  # over all frames, capped at `clearance_cap_m`
    repair_rounds: int
