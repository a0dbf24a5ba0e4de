"""Trajectory primitives: quintic knots (minimum-jerk, a V-shaped speed on each beat) and rolling units' circles.

Knots at rest are joined by quintic segments; a beat's knot carries the rebound's acceleration, so the speed
there is V-shaped with its minimum exactly on the beat, and a segment may bow as an arc or trace a loop. A rolling
unit's hands instead circle once per beat, their phase slowest on each beat, so speed dips there and nowhere else.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mira_common.blend import min_jerk

LOOP_BEAT_RATE = 0.4  # a rolling unit's phase rate at a beat, relative to its mean: the speed dips to 0.4x

Bow = tuple[np.ndarray, np.ndarray, np.ndarray]  # (arc, loop_u, loop_w) of a segment


@dataclass(frozen=True)
class Loop:
    """A rolling unit's circles on one arm: one per beat interval, added to the arm's beat-to-beat path.

    Offset = A(t)·e(t)·[(1 - cos φ)·up + sin φ·side]: zero on every beat (φ = 2πn), `2·up` midway. The phase
    rate dips to `LOOP_BEAT_RATE` of its mean on each beat, so the hand is slowest, still moving, exactly there;
    A interpolates the beats' amplitudes and e fades the circles in over the first interval and out over the
    last (both minimum-jerk, so the arm stays C2).
    """

    arm: int
    beats_s: np.ndarray
    amplitudes: np.ndarray
    up: np.ndarray
    side: np.ndarray

    def render(self, times: np.ndarray) -> np.ndarray:
        out = np.zeros((len(times), len(self.up)))
        beats = self.beats_s
        inside = np.flatnonzero((times > beats[0]) & (times < beats[-1]))
        t = times[inside]
        n = np.clip(np.searchsorted(beats, t, side="right") - 1, 0, len(beats) - 2)
        tau = (t - beats[n]) / (beats[n + 1] - beats[n])
        phase = 2.0 * np.pi * (tau - (1.0 - LOOP_BEAT_RATE) / (2.0 * np.pi) * np.sin(2.0 * np.pi * tau))
        amplitude = self.amplitudes[n] + (self.amplitudes[n + 1] - self.amplitudes[n]) * min_jerk(tau)
        fade = np.ones_like(t)
        fade[n == 0] = min_jerk(tau[n == 0])
        last = n == len(beats) - 2
        fade[last] *= min_jerk(1.0 - tau[last])
        scale = (amplitude * fade)[:, None]
        out[inside] = scale * ((1.0 - np.cos(phase))[:, None] * self.up + np.sin(phase)[:, None] * self.side)
        return out


class Knots:
    """Time-ordered knots of one channel group, at rest (zero velocity) with a given acceleration (default 0).

    Segments are quintic Hermite: with zero accelerations, minimum-jerk. A beat's knot gets the acceleration of
    its rebound, so the speed there is V-shaped (|a|·|t - t_beat|) instead of flat, and C2 holds across it.
    A segment may also bow (arc) or loop; those terms vanish, with their first two derivatives, at both ends.
    """

    def __init__(self, dim: int) -> None:
        self.times: list[float] = []
        self.values: list[np.ndarray] = []
        self.accelerations: list[np.ndarray] = []
        self.bows: list[Bow | None] = []  # of the segment ending at this knot
        self._dim = dim

    def add(self, t: float, value: np.ndarray, acceleration: np.ndarray | None = None, bow: Bow | None = None) -> None:
        if self.times and t <= self.times[-1] + 1e-9:
            raise ValueError(f"knot at {t:.4f} s is not after {self.times[-1]:.4f} s")
        self.times.append(t)
        self.values.append(np.asarray(value, dtype=np.float64))
        self.accelerations.append(np.zeros(self._dim) if acceleration is None else acceleration)
        self.bows.append(bow)

    def render(self, times: np.ndarray) -> np.ndarray:
        """Values at `times`: held before the first knot and after the last."""
        knots = np.asarray(self.times)
        values, accelerations = np.stack(self.values), np.stack(self.accelerations)
        segment = np.clip(np.searchsorted(knots, times, side="right") - 1, 0, len(knots) - 1)
        out = values[segment].copy()
        inside = np.flatnonzero((times > knots[0]) & (times < knots[-1]))
        seg = segment[inside]
        span = knots[seg + 1] - knots[seg]
        tau = ((times[inside] - knots[seg]) / span)[:, None]
        rise = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)  # minimum-jerk 0 -> 1
        start_acc = 0.5 * tau**2 * (1.0 - tau) ** 3  # Hermite basis of the start acceleration (× span²)
        end_acc = 0.5 * tau**3 * (1.0 - tau) ** 2
        out[inside] = (
            values[seg]
            + (values[seg + 1] - values[seg]) * rise
            + span[:, None] ** 2 * (accelerations[seg] * start_acc + accelerations[seg + 1] * end_acc)
        )
        for k, bow in enumerate(self.bows):
            rows = np.flatnonzero(seg == k - 1)
            if bow is None or len(rows) == 0:
                continue
            arc, loop_u, loop_w = bow
            phase = 2.0 * np.pi * rise[rows]
            out[inside[rows]] += np.sin(0.5 * phase) * arc + (1.0 - np.cos(phase)) * loop_u + np.sin(phase) * loop_w
        return out


@dataclass(frozen=True)
class Drift:
    """A slow circling of one arm while there is speech, so that the hands rarely stop between strokes.

    Offset(t) = e(t) · (cos(2π f t + φ) · u + sin(2π f t + φ) · v), with u ⟂ v of equal size: a circle in joint
    space at a constant rate, so the drift alone never slows down and adds no speed minimum (beat) of its own;
    e (per frame, in [0, 1]) follows the speech, so it is slower in pauses and zero at the clip's ends.
    """

    u: np.ndarray  # (7,) joint offsets
    v: np.ndarray  # (7,) orthogonal to u, as large
    frequency_hz: float
    phase: float
    envelope: np.ndarray  # (T,) one per rendered frame

    def render(self, times: np.ndarray) -> np.ndarray:
        angle = 2.0 * np.pi * self.frequency_hz * times + self.phase
        return self.envelope[:, None] * (np.cos(angle)[:, None] * self.u + np.sin(angle)[:, None] * self.v)
