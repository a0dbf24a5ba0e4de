"""The simulated S1 joint-position controller's decisions: commands in, one joint target per tick out.

Pure and synchronous; the caller passes the time (seconds on the host monotonic clock, or a virtual
clock in tests). Policy:

- Stream frames are knots with intended play times. Each tick follows a quintic segment planned from
  the controller's actual state to the next knot by the streaming law the bridge checks before it sends
  a frame (`mira_common.motion.knots`): a finite-difference velocity at the knot when the one after it is
  known; at rest otherwise (a source period after its play time, slowing down gently) or when a frame
  repeats its neighbour. It never extrapolates past the last known frame, and replanning from the actual
  state keeps velocity continuous at frame boundaries.
- `move_to(q, at)` is a minimum-jerk segment to rest at `q`; `hold`/`abort` decelerate to rest within
  `hold_decel_s` and drop every queued frame, slowing down along the planned path (the one the bridge
  checked) rather than coasting off it, and come to rest before following new frames; only a controller
  off its plan (step-limited) stops from its state.
- Every tick's step is scaled down (direction kept) to the joint velocity limits (times
  `step_limit_scale`) and the result clamped to the joint limits. An optional guard checks each
  command for self-collision; a command that fails it stops the robot dead where it is. The bridge
  upstream should make both of these never trigger; they are the last line of defence.
- The first tick at or past the play time of a response's first frame is reported (`first_motion_played`):
  when the robot, not the bridge, begins the response's motion, for latency measured at the robot.
- Frames of an aborted or ended response, and non-increasing sequence numbers, are dropped and counted;
  so are a seq more than `max_seq_jump` past its response's last (the bridge numbers each response from 1,
  so a forged 2**32 - 1 would lock the real commands out) and a play time outside `max_play_late_s` /
  `max_play_ahead_s` of now. Neither is adopted.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from mira_common.config import SimConfig
from mira_common.motion.knots import Knot, KnotQueue
from mira_common.motion.path_stop import PathStop
from mira_common.motion.quintic import JointState, Quintic
from mira_common.robot import RobotDescription
from mira_common.tracing import EventName, Trace
from mira_common.udp import NO_PLAY_TIME, Packet, PacketKind
from services.sim.trajectory import stopping_segment

REST_SPEED = 1e-6  # rad/s: below this the controller is at rest and needs no stopping segment


class Mode(StrEnum):
    HOLD = "hold"
    STREAM = "stream"
    MOVE_TO = "move_to"


@dataclass
class TickResult:
    q: np.ndarray
    step_limited: bool
    max_step_ratio: float  # largest |Δq| / per-tick limit over joints (<= 1 by construction)
    trace: Trace | None = None  # `first_motion_played`, on the tick that plays a response's first frame


class ControllerCore:
    def __init__(
        self,
        robot: RobotDescription,
        config: SimConfig,
        control_rate_hz: float,
        source_rate_hz: float,
        now: float,
        q0: np.ndarray | None = None,
        guard: Callable[[np.ndarray], bool] | None = None,
    ) -> None:
        self.robot = robot
        self.config = config
        self.dt = 1.0 / control_rate_hz
        self.source_dt = 1.0 / source_rate_hz
        self.step_limit = robot.velocity_limit * self.dt * config.step_limit_scale
        self.guard = guard  # True when a command is free of self-collision
        start = robot.home if q0 is None else robot.clip(np.asarray(q0, dtype=np.float64))
        self.state = JointState.at_rest(start)
        self._hold_q = self.state.q  # the pose held while no segment is active
        self.mode = Mode.HOLD
        self.segment: Quintic | PathStop | None = None
        self.queue = KnotQueue(self.dt, self.source_dt)
        self.active: tuple[bytes, int] | None = None
        self._first_frame_t: float | None = None  # play time of the active response's first queued frame, unplayed
        self._motion_played = False  # a frame of the active response has played
        self.closed: set[tuple[bytes, int]] = set()
        self.last_seq: dict[tuple[bytes, int], int] = {}
        self.counters: Counter[str] = Counter()
        self._replan = False
        self._diverged = False

    # --- inputs --------------------------------------------------------------------------------

    def on_packet(self, packet: Packet, now: float) -> None:
        """Apply one authenticated command from the bridge."""
        key = (packet.session_id, packet.response_id)
        if packet.kind in (PacketKind.HEARTBEAT, PacketKind.STATE):
            self.counters[f"{packet.kind.name.lower()}_received"] += 1
            return
        if key in self.closed and packet.kind in (PacketKind.FRAME, PacketKind.MOVE_TO):
            self.counters["stale_dropped"] += 1
            return
        if packet.play_ns != NO_PLAY_TIME and not (
            now - self.config.max_play_late_s <= packet.play_ns / 1e9 <= now + self.config.max_play_ahead_s
        ):
            self.counters["implausible_play_time_dropped"] += 1
            return
        last = self.last_seq.get(key, -1)
        if packet.seq <= last:
            self.counters["out_of_order_dropped"] += 1
            return
        if packet.seq - last > self.config.max_seq_jump:
            self.counters["seq_jump_dropped"] += 1
            return
        self.last_seq[key] = packet.seq
        if packet.kind is PacketKind.FRAME:
            self._on_frame(key, packet, now)
        elif packet.kind is PacketKind.MOVE_TO:
            self._on_move_to(key, packet, now)
        elif packet.kind is PacketKind.HOLD:
            self.hold(now)
        elif packet.kind is PacketKind.ABORT:
            self.closed.add(key)
            self.hold(now)
        elif packet.kind is PacketKind.END:
            self.closed.add(key)  # play out what is queued; nothing new of this response is accepted
        self.counters[f"{packet.kind.name.lower()}_accepted"] += 1

    def _take_over(self, key: tuple[bytes, int]) -> None:
        if self.active != key:
            self.queue.clear()
            self.active = key
            self._first_frame_t = None
            self._motion_played = False

    def _on_frame(self, key: tuple[bytes, int], packet: Packet, now: float) -> None:
        self._take_over(key)
        t = packet.play_ns / 1e9 if packet.play_ns != NO_PLAY_TIME else now + self.source_dt
        if t <= now:
            self.counters["late_frames"] += 1
        if len(self.queue.knots) >= self.config.max_queued_frames:
            self.counters["queue_full_dropped"] += 1
            return
        self.queue.add(Knot(t, self.robot.clip(packet.joints.astype(np.float64))))
        if not self._motion_played and (self._first_frame_t is None or t < self._first_frame_t):
            self._first_frame_t = t
        if self.mode is not Mode.MOVE_TO:
            self._replan = True

    def _on_move_to(self, key: tuple[bytes, int], packet: Packet, now: float) -> None:
        self._take_over(key)
        arrive = packet.play_ns / 1e9 if packet.play_ns != NO_PLAY_TIME else now
        self.move_to(packet.joints.astype(np.float64), max(arrive - now, self.config.min_move_s), now)

    def move_to(self, q: np.ndarray, duration: float, now: float) -> None:
        t0, start = self._plan_origin(now)
        target = JointState.at_rest(self.robot.clip(q))
        self.segment = Quintic.between(start, target, t0, now + max(duration, self.dt))
        self.mode = Mode.MOVE_TO
        self._replan = False

    def hold(self, now: float) -> None:
        if self.segment is None or self.segment.done(now) or self._replan:
            self._plan(now)  # what the next tick would do: the plan to stop along includes every frame so far
        if isinstance(self.segment, Quintic) and not self._diverged:
            path = self.queue.follow(self.segment, now + self.config.hold_decel_s / 2)
            self.segment = PathStop(path, now, self.config.hold_decel_s)
        elif not isinstance(self.segment, PathStop):  # off any plan (or at rest): stop from the actual state
            self.segment = self._stop(*self._plan_origin(now))
        self.queue.clear()
        self._first_frame_t = None  # dropped unplayed: the response's next accepted frame is its first to play
        self.mode = Mode.HOLD
        self._replan = False

    # --- the tick ------------------------------------------------------------------------------

    def tick(self, now: float) -> TickResult:
        if self.segment is None or self.segment.done(now) or self._replan:
            self._plan(now)
        desired = self.segment.state(now) if self.segment is not None else JointState.at_rest(self._hold_q)
        previous = self.state.q
        step = desired.q - previous
        scale = float(np.min(self.step_limit / np.maximum(np.abs(step), 1e-300)))
        limited = scale < 1.0
        if limited:
            # Slow down along the same direction: the path is kept, only time stretches.
            step = step * scale
            self.counters["step_limited_ticks"] += 1
        q = self.robot.clip(previous + step)
        if self.guard is not None and not self.guard(q):
            return self._guard_stop(previous)
        if limited:
            # The plan was not followed: continue from what was actually commanded.
            self.state = JointState(q, (q - previous) / self.dt, np.zeros_like(q))
            self._replan = self._diverged = True
        elif self.segment is None:
            self.state = JointState.at_rest(q)
        else:
            self.state = JointState(q, desired.v, desired.a)
        ratio = float(np.max(np.abs(q - previous) / self.step_limit))
        return TickResult(q, limited, ratio, self._first_played(now))

    def _first_played(self, now: float) -> Trace | None:
        if self._first_frame_t is None or self.active is None or now < self._first_frame_t:
            return None
        (session, response_id), frame_ns = self.active, round(self._first_frame_t * 1e9)
        self._first_frame_t, self._motion_played = None, True
        return Trace(
            EventName.FIRST_MOTION_PLAYED, round(now * 1e9), session.hex(), response_id, {"frame_ns": frame_ns}
        )

    def _guard_stop(self, previous: np.ndarray) -> TickResult:
        """The command would self-collide: stop dead at the last commanded pose (an emergency stop)."""
        if self.mode is not Mode.HOLD or self.segment is not None:
            self.counters["guard_stops"] += 1  # episodes, not the ticks spent stopped
        self.queue.clear()
        self._first_frame_t = None
        self.segment = None
        self.mode = Mode.HOLD
        self._hold_q = previous
        self.state = JointState.at_rest(previous)
        return TickResult(previous.copy(), True, 0.0)

    def _plan(self, now: float) -> None:
        self._replan = False
        if self.mode is Mode.MOVE_TO and self.segment is not None and not self.segment.done(now):
            return
        if isinstance(self.segment, PathStop) and not self.segment.done(now):
            return  # a stop runs to rest before new frames are followed: its path is the one the bridge checked
        t0, start = self._plan_origin(now)
        segment = self.queue.next_segment(t0, start)
        if segment is None:
            self.mode = Mode.HOLD
            self.segment = self._stop(t0, start)
            return
        self.mode = Mode.STREAM
        self.segment = segment

    def _plan_origin(self, now: float) -> tuple[float, JointState]:
        """Where a new segment starts: on the current plan, so that position and velocity stay continuous.

        A finished segment hands over at its own end time (not at this tick, which is up to one tick
        later); after a step-limited tick the plan was not followed, so start from the commanded state.
        """
        if self.segment is None or self._diverged:
            self._diverged = False
            return now, self.state
        t0 = min(now, self.segment.t1)
        return t0, self.segment.state(t0)

    def _stop(self, t0: float, start: JointState) -> Quintic | None:
        """A segment to rest, or None (and rest exactly where the plan ends) when already still."""
        if float(np.max(np.abs(start.v))) < REST_SPEED:
            self._hold_q = start.q
            return None
        return stopping_segment(start, t0, self.config.hold_decel_s, self.robot.lower, self.robot.upper)
