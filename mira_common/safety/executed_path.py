"""The path the controller will execute through the frames the bridge sends, checked at the control rate.

The projector checks each source-rate frame and the straight path to it; the controller plays a quintic
through the frames at its own rate, which bulges off that chord and peaks above the frame-to-frame speed
(measured on the 60 s adversarial replay through both cores: 1.1 mm against a 20 mm clearance, 0.87× the
velocity limits against a 0.5× budget). So the bridge keeps a model of the controller's plan, built with the
controller's own code (``mira_common.motion``: the streaming law, the stop along the path), and checks what
a candidate frame changes at every control tick: the segment into the previous frame and the one into the
candidate, which comes to rest on it a source period later if nothing follows. Every joint's speed must stay
within ``velocity_scale`` × its limit (a bound over each tick, whatever the controller's tick phase) and the
clearance no less than the projector's floor. The speed budget must also hold had the next frame nearly
repeated the candidate, the gentlest way on short of a stop: otherwise, at the budget's edge, the next frame
could only keep the speed or stop, and the robot would stop and go. A repeated frame counts as the stream's
last, reached at rest on the path already checked, so falling back to the last frame sent keeps it all.

Modelled as the controller does it: the replan when a frame arrives (at the send time here, at the next
tick there: it matters only for a frame sent after the one before it began to play), a hold or abort
stopping along the plan and running to rest before new frames are followed, and a stream taking over from
whatever the controller is doing. A robot found at rest starts from its measured pose.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from mira_common.collision import SelfCollisionChecker
from mira_common.config.bridge import SafetyConfig
from mira_common.motion.knots import Knot, KnotQueue, through
from mira_common.motion.path_stop import PathStop
from mira_common.motion.quintic import JointState, Quintic, Segment
from mira_common.robot import RobotDescription

SPEED_TOLERANCE = 1e-9  # rad/s: rounding in the speed bound of a segment exactly at the budget


class ExecutedPath:
    """The controller's plan as of the last command sent, and the check of the next frame against it."""

    def __init__(
        self,
        robot: RobotDescription,
        config: SafetyConfig,
        control_rate_hz: float,
        source_rate_hz: float,
        hold_decel_s: float,
    ) -> None:
        self._dt = 1.0 / control_rate_hz
        self._source_dt = 1.0 / source_rate_hz
        self._hold_decel_s = hold_decel_s
        self._queue = KnotQueue(self._dt, self._source_dt)
        self._segment: Segment | None = None  # the one the controller is on; None: at rest at `_rest`
        self._rest = JointState.at_rest(robot.home)
        self._speed_limit = config.velocity_scale * robot.velocity_limit
        self._floor = config.min_clearance_m  # what every frame the projector sends keeps
        self._checker = SelfCollisionChecker(robot.load_model(), robot)

    def take_over(self, measured: np.ndarray, now: float) -> np.ndarray:
        """A new stream starts (the controller drops the frames it has queued): the pose it will be at rest at
        if nothing follows, to start the stream from: the measured pose if it is at rest already."""
        self._advance(now)
        if self._segment is None:
            self._rest = JointState.at_rest(measured)
            pose = self._rest.q
        else:
            end = self._queue.follow(self._segment, math.inf)[-1]
            pose = end.state(end.t1).q
        self._queue.clear()
        return pose

    def hold(self, now: float) -> None:
        """The controller was told to hold or abort: it stops along its plan, as ``ControllerCore.hold`` does."""
        self._advance(now)
        if isinstance(self._segment, Quintic):
            path = self._queue.follow(self._segment, now + self._hold_decel_s / 2)
            self._segment = PathStop(path, now, self._hold_decel_s)
        self._queue.clear()

    def check(self, t: float, now: float) -> Callable[[np.ndarray], bool]:
        """The test a frame to play at ``t`` (seconds), sent at ``now``, must pass: whether the path the
        controller will execute to it keeps the speed budget and the clearance at every tick."""
        self._advance(now)
        base = self._queue.copy()
        # A candidate changes only the segments into the last frame sent and into itself: from the frame
        # before the last one on, or from now if that one is already being played towards; after a stop in
        # progress (`_advance` leaves no finished one), from its end.
        if isinstance(self._segment, PathStop):
            since, start = self._segment.t1, self._segment.state(self._segment.t1)
        elif len(base.knots) >= 2:
            since = base.knots[-2].t
            start = base.follow(self._segment, since)[-1].state(since)
        else:
            since = now
            start = self._segment.state(now) if self._segment is not None else self._rest
        # Up to where a stream ending with the candidate comes to rest on it, a period after it; the control
        # ticks counted from now.
        end = max(t, since) + self._source_dt
        ticks = now + self._dt * np.arange(math.ceil((since - now) / self._dt), math.floor((end - now) / self._dt) + 1)
        ticks = np.unique(np.append(ticks[ticks >= since], end))
        # No closer than where the changed path starts, where that is already inside the floor.
        floor = min(self._floor, self._clearance(start.q))

        def executable(q: np.ndarray) -> bool:
            queue = base.copy()
            knot = Knot(t, _as_sent(q))
            queue.add(knot)
            pieces = queue.follow(queue.next_segment(since, start), end)
            if not all(self._within_budget(piece, since, end, ticks) for piece in pieces):
                return False  # cheap, so before any clearance
            slowing = self._slowing(pieces[-1], queue.last, knot)
            if slowing is not None and not self._within_budget(slowing, since, t, ticks):
                return False
            poses = [piece.positions(ticks[(ticks >= piece.t0) & (ticks <= piece.t1)]) for piece in pieces]
            return all(self._clearance(pose) >= floor for pose in np.concatenate(poses))

        return executable

    def _within_budget(self, piece: Segment, since: float, end: float, ticks: np.ndarray) -> bool:
        """Whether every joint stays within the speed budget on ``piece`` between ``since`` and ``end``."""
        assert isinstance(piece, Quintic), "planned from knots"
        a, b = max(piece.t0, since), min(piece.t1, end)
        if b <= a:
            return True
        edges = np.concatenate(([a], ticks[(ticks > a) & (ticks < b)], [b]))
        return bool(np.all(piece.speed_bounds(edges) <= self._speed_limit + SPEED_TOLERANCE))

    def _slowing(self, into: Segment, before: Knot | None, knot: Knot) -> Quintic | None:
        """The segment into ``knot`` (``into`` is it, stopping there) had the next frame been nearly ``knot``
        again: the slowest the stream can go on after it short of a stop; None for a repeated or late frame.

        Within the budget, a frame that decelerates (a shortened one) can follow; at the budget's edge only one
        that keeps the speed could, and the robot would stop and go.
        """
        assert before is not None, "set by next_segment"
        if knot.t <= max(into.t0, before.t) or np.array_equal(before.q, knot.q):
            return None
        end = through(before, knot, Knot(knot.t + self._source_dt, knot.q))
        return Quintic.between(into.state(into.t0), end, into.t0, knot.t)

    def commit(self, q: np.ndarray, t: float, now: float) -> None:
        """The frame ``q`` to play at ``t`` was sent at ``now``: the controller queues it and replans, unless
        it is stopping."""
        self._advance(now)
        self._queue.add(Knot(t, _as_sent(q)))
        if not isinstance(self._segment, PathStop):  # a stop in progress (after _advance) runs to rest first
            state = self._segment.state(now) if self._segment is not None else self._rest
            self._segment = self._queue.next_segment(now, state)

    def _advance(self, now: float) -> None:
        """Follow the plan to ``now``: at each segment's end the controller plans the next one from there."""
        while self._segment is not None and self._segment.t1 <= now:
            end = self._segment.state(self._segment.t1)
            self._segment = self._queue.next_segment(self._segment.t1, end)
            if self._segment is None:
                self._rest = JointState.at_rest(end.q)  # the last knot is reached at rest

    def _clearance(self, q: np.ndarray) -> float:
        return self._checker.min_clearance(q, distmax=self._floor)[0]


def _as_sent(q: np.ndarray) -> np.ndarray:
    """The frame as the controller gets it: joints travel as float32."""
    return np.asarray(q, dtype=np.float32).astype(np.float64)
