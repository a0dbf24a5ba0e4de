"""Quintic joint-space segments: the one primitive behind streaming, move_to and hold.

Every segment starts from the controller's actual state (position, velocity, acceleration), so
replanning at any tick keeps position, velocity and acceleration continuous.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class JointState:
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray

    @classmethod
    def at_rest(cls, q: np.ndarray) -> JointState:
        q = np.asarray(q, dtype=np.float64).copy()
        return cls(q, np.zeros_like(q), np.zeros_like(q))


@dataclass(frozen=True)
class Quintic:
    """q(t) for t in [t0, t1] (seconds) matching position, velocity and acceleration at both ends."""

    t0: float
    t1: float
    coeffs: np.ndarray  # (6, n): q(t0 + s) = sum_k coeffs[k] * s**k

    @classmethod
    def between(cls, start: JointState, end: JointState, t0: float, t1: float) -> Quintic:
        duration = t1 - t0
        if duration <= 0:
            raise ValueError("segment duration must be positive")
        d = duration
        c0, c1, c2 = start.q, start.v, start.a / 2
        # Solve the remaining three coefficients from the end conditions (closed form).
        dq = end.q - (c0 + c1 * d + c2 * d**2)
        dv = end.v - (c1 + 2 * c2 * d)
        da = end.a - 2 * c2
        c3 = (10 * dq - 4 * dv * d + 0.5 * da * d**2) / d**3
        c4 = (-15 * dq + 7 * dv * d - da * d**2) / d**4
        c5 = (6 * dq - 3 * dv * d + 0.5 * da * d**2) / d**5
        return cls(t0, t1, np.stack([c0, c1, c2, c3, c4, c5]))

    def state(self, t: float) -> JointState:
        s = min(max(t, self.t0), self.t1) - self.t0
        c = self.coeffs
        q = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))
        v = c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])))
        a = 2 * c[2] + s * (6 * c[3] + s * (12 * c[4] + s * 20 * c[5]))
        return JointState(q, v, a)

    def done(self, t: float) -> bool:
        return t >= self.t1


def stopping_segment(start: JointState, t0: float, duration: float, lower: np.ndarray, upper: np.ndarray) -> Quintic:
    """Decelerate to rest within `duration`, coasting about half the distance a constant stop would take."""
    target = np.clip(start.q + start.v * duration / 2, lower, upper)
    return Quintic.between(start, JointState.at_rest(target), t0, t0 + duration)
