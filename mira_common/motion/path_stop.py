"""A stop along the planned path: the controller's hold and abort, and the bridge's model of them.

The planned path, which the bridge checked at the control rate, is kept and only time slows: the stop
neither leaves it nor moves any joint faster than planned. Plan time runs at rate 1 - min_jerk(s) over
s = (t - t0) / duration in [0, 1], so velocity and acceleration stay continuous where the stop begins, and
the robot is at rest after ``duration``, having played half of that much plan time.
"""

from __future__ import annotations

from mira_common.blend import min_jerk
from mira_common.motion.quintic import JointState, Segment


class PathStop:
    """``path`` (consecutive segments covering ``t0`` to ``t0 + duration / 2``, or ending at rest before)
    played ever slower until rest at ``t0 + duration``."""

    def __init__(self, path: list[Segment], t0: float, duration: float) -> None:
        self.path = path
        self.t0 = t0
        self.t1 = t0 + duration

    def state(self, t: float) -> JointState:
        d = self.t1 - self.t0
        s = min(max((t - self.t0) / d, 0.0), 1.0)
        rate = 1.0 - float(min_jerk(s))
        rate_change = -30.0 * s**2 * (1.0 - s) ** 2 / d  # d(rate)/dt
        plan_t = self.t0 + d * (s - 2.5 * s**4 + 3.0 * s**5 - s**6)  # t0 + the integral of the rate
        on_path = next((piece for piece in self.path if plan_t <= piece.t1), self.path[-1]).state(plan_t)
        return JointState(on_path.q, on_path.v * rate, on_path.a * rate**2 + on_path.v * rate_change)

    def done(self, t: float) -> bool:
        return t >= self.t1
