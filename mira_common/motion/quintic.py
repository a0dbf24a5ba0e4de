"""Quintic joint-space segments: the one primitive behind streaming, move_to and hold.

Every segment starts from the controller's actual state (position, velocity, acceleration), so
replanning at any tick keeps position, velocity and acceleration continuous.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb
from typing import Protocol

import numpy as np

_POWERS = np.arange(6)
# For the velocity quartic: Bernstein coefficients on [0, 1] from power ones, b_i = sum_j C(i, j) / C(4, j) e_j,
# and the Taylor shift of power coefficients to a span's start (row j, column k: C(k, j) s0^(k-j) h^j).
_TO_BERNSTEIN = np.array([[comb(i, j) / comb(4, j) for j in range(5)] for i in range(5)])
_ROW, _COLUMN = np.indices((5, 5))
_SHIFT_BINOMIAL = np.array([[comb(k, j) for k in range(5)] for j in range(5)], dtype=np.float64)
_SHIFT_POWER = np.maximum(_COLUMN - _ROW, 0)


@dataclass(frozen=True)
class JointState:
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray

    @classmethod
    def at_rest(cls, q: np.ndarray) -> JointState:
        q = np.asarray(q, dtype=np.float64).copy()
        return cls(q, np.zeros_like(q), np.zeros_like(q))


class Segment(Protocol):
    """A piece of the controller's plan from ``t0`` to ``t1``: a quintic, or a stop along quintics."""

    t0: float
    t1: float

    def state(self, t: float) -> JointState: ...

    def done(self, t: float) -> bool: ...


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

    def positions(self, times: np.ndarray) -> np.ndarray:
        """(len(times), n): q at each of ``times`` (clamped to the segment), in one product."""
        s = np.clip(np.asarray(times, dtype=np.float64), self.t0, self.t1) - self.t0
        return (s[:, None] ** _POWERS) @ self.coeffs

    def speed_bounds(self, edges: np.ndarray) -> np.ndarray:
        """(len(edges) - 1, n): an upper bound of every joint's |velocity| between consecutive times in ``edges``.

        The largest Bernstein coefficient of the velocity quartic on each span: never below the true peak
        wherever it falls between samples (so it bounds every tick's step, whatever the tick phase), exact
        at the span's ends and within a few percent over one control tick.
        """
        edges = np.asarray(edges, dtype=np.float64)
        start, length = edges[:-1, None, None] - self.t0, np.diff(edges)[:, None, None]
        # Taylor coefficients at each span's start, for u in [0, 1]: e_j = h^j sum_k C(k, j) s0^(k-j) v_k.
        shift = _SHIFT_BINOMIAL * start**_SHIFT_POWER * length**_ROW
        velocity = self.coeffs[1:] * np.arange(1, 6)[:, None]  # (5, n): v(s) = sum_k velocity[k] s^k
        return np.abs((_TO_BERNSTEIN @ shift) @ velocity).max(axis=1)
