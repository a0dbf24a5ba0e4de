"""The streaming law: a response's frames are knots with play times, joined by quintic segments.

The controller executes it; the bridge runs the same law on the frames it is about to send, so the path
it checks is the path that will be executed. A segment runs from the controller's state to the next knot
and ends with the finite-difference velocity and acceleration through that knot's neighbours when its
successor is known (consecutive segments then join in position, velocity and acceleration), at rest
otherwise: the law never extrapolates past the last known frame. The last known frame is reached one source
period after its play time, slowing down at about the pace it came in at: stopping within a period would
peak at 1.5× the speed it came in at (a stream that merely pauses catches up with its next frame). A frame
repeated next (a held frame) counts as the last: the robot stops on it instead of carrying through, so
resending the last frame always yields the path already checked up to it. A knot equal to its predecessor
(after a hold) is left from rest.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

import numpy as np

from mira_common.motion.quintic import JointState, Quintic, Segment

LATE_KNOT_RAD = 1e-9  # a passed last knot further than this from the state is still gone to


@dataclass(frozen=True, order=True)
class Knot:
    t: float
    q: np.ndarray = field(compare=False)


class KnotQueue:
    """Knots not yet reached, in play-time order, and the segment to the next one."""

    def __init__(self, control_dt: float, source_dt: float) -> None:
        self.control_dt = control_dt
        self.source_dt = source_dt
        self.knots: list[Knot] = []
        # The knot the next segment comes from: the last one reached, or the state the stream started from.
        self.last: Knot | None = None

    def add(self, knot: Knot) -> None:
        bisect.insort(self.knots, knot)

    def clear(self) -> None:
        self.knots.clear()
        self.last = None

    def copy(self) -> KnotQueue:
        twin = KnotQueue(self.control_dt, self.source_dt)
        twin.knots, twin.last = list(self.knots), self.last
        return twin

    def next_segment(self, t0: float, start: JointState) -> Quintic | None:
        """The segment from ``start`` at ``t0`` to the next knot not yet passed; None when none is left."""
        if self.last is None:
            # The stream's first knot comes from where the robot was when it began, fixed once: replanning
            # from the moving state at every arrival would make its velocity depend on when frames arrive.
            self.last = Knot(t0, start.q)
        self._drop_passed(t0, start)
        if not self.knots:
            return None
        target = self.knots[0]
        last = len(self.knots) < 2 or np.array_equal(self.knots[1].q, target.q)
        arrive = target.t + self.source_dt if last else target.t
        if arrive <= t0 + self.control_dt / 2:
            arrive = t0 + self.source_dt  # a late frame: go there over one source period
        return Quintic.between(start, JointState.at_rest(target.q) if last else self._knot_state(), t0, arrive)

    def follow(self, segment: Segment | None, until: float) -> list[Segment]:
        """``segment`` and the segments after it, each planned at the previous one's end as the controller
        does, until one reaches ``until`` or the knots run out (the last then ends at rest); uses the queue up."""
        pieces: list[Segment] = []
        while segment is not None:
            pieces.append(segment)
            if segment.t1 >= until:
                break
            segment = self.next_segment(segment.t1, segment.state(segment.t1))
        return pieces

    def _drop_passed(self, t0: float, start: JointState) -> None:
        while self.knots and self.knots[0].t <= t0 + self.control_dt / 2:
            if len(self.knots) == 1 and bool(np.max(np.abs(self.knots[0].q - start.q)) > LATE_KNOT_RAD):
                return  # a late frame with nothing after it: still go there (over one source period)
            self.last = self.knots.pop(0)

    def _knot_state(self) -> JointState:
        """The end state at a knot that has a different successor."""
        target, after, before = self.knots[0], self.knots[1], self.last
        assert before is not None, "set by next_segment"
        if target.t <= before.t or after.t <= target.t or np.array_equal(before.q, target.q):
            return JointState.at_rest(target.q)
        return through(before, target, after)


def through(before: Knot, target: Knot, after: Knot) -> JointState:
    """The state at ``target`` between its neighbours: finite-difference velocity and acceleration."""
    h0, h1 = target.t - before.t, after.t - target.t
    slope0, slope1 = (target.q - before.q) / h0, (after.q - target.q) / h1
    velocity = (after.q - before.q) / (h0 + h1)
    acceleration = 2 * (slope1 - slope0) / (h0 + h1)
    return JointState(target.q, velocity, acceleration)
