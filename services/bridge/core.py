"""The execution bridge's decisions: control commands, motion datagrams and controller state in; commands out.

Pure and synchronous with the time passed in (host-monotonic seconds). Policy:

- Only datagrams of the open (session_id, response_id) pass the session gate; everything else is
  rejected with a counted reason, and a closed response stays closed (see `session_gate.py`).
- Every accepted frame goes through the safety projector (limits, velocity, self-collision) from the
  last safe frame; what reaches the controller is always the projector's output. A frame the
  projector holds is replaced by the last safe pose, so the controller never interpolates through it.
  The projector also shortens each frame until the path the controller will execute to it, at its control
  rate and by its own streaming law, keeps the clearance and the speed budget (`executed_path.py`).
- The first frame of a response (and the first after a resume) starts a minimum-jerk cross-fade
  from the robot's pose (measured; where it will come to rest if it is still stopping) into the
  response's frames, fading out the offset to the first frame under them, lasting `move_to_s` (longer
  when velocity limits need it), timed on its audio clock: motion starts with its speech instead of after a
  separate move. The straight path to the first frame is checked for self-collision first; every
  blended frame goes through the projector. Late frames play `sync_catch_up` faster until they
  are back on the response's audio clock.
- Frames carry their intended play time; a frame without one gets `jitter_buffer_s` of lead, a late
  frame is moved to `min_lead_s` from now and counted. When frames run dry the controller holds.
- `abort(response_id)`: the response is invalidated at once, the controller is told to decelerate to a
  hold, and `motion_halted` is reported once every joint is slower than `halted_speed_rad_s`.
- A response belongs to the control connection that opened it: its acks go to the connection that sent each
  command, its events (`motion_started`, `fallback_hold`, `motion_halted`, `motion_finished`) only to its owner;
  another connection can neither command nor replace it (`session_gate.py`), and it halts when its owner's
  connection closes.
- Plausibility: a frame whose play time is more than `max_play_ahead_s` ahead or `max_play_late_s` behind
  now is rejected before the gate sees it (its seq is not adopted), so every play time the bridge computes
  and sends stays a valid int64; control naming a response far beyond the session's is refused (the gate).
  A command the codec still cannot encode is counted (`unsendable_<reason>`), never raised.
"""

from __future__ import annotations

from collections import Counter, deque
from dataclasses import dataclass

import numpy as np

from mira_common.blend import min_jerk
from mira_common.config import BridgeConfig, MotionConfig, SimConfig
from mira_common.protocol.base import session_id_bytes
from mira_common.protocol.bridge import (
    BridgeAbort,
    BridgeAck,
    BridgeEnd,
    BridgeEvent,
    BridgeEventName,
    BridgeOpen,
    BridgePause,
    BridgeResume,
    ToBridge,
)
from mira_common.rejection import Rejection
from mira_common.robot import RobotDescription
from mira_common.safety.executed_path import ExecutedPath
from mira_common.safety.projector import Outcome, SafetyProjector
from mira_common.tracing import EventName, Trace
from mira_common.udp import NO_PLAY_TIME, Packet, PacketKind, PacketSequencer, UdpCodec
from services.bridge.session_gate import SessionGate

MIN_JERK_PEAK = 1.875  # peak / mean speed of a minimum-jerk move
SYNC_TRACE_EVERY = 30  # forwarded frames between motion_sync traces (1 s at 30 Hz)


@dataclass(frozen=True)
class ToSim:
    packet: Packet


@dataclass(frozen=True)
class ToCortex:
    message: BridgeAck | BridgeEvent
    # An event goes only to the control connection that opened its response (no other peer hears of it);
    # None: an ack, to the connection whose command it answers.
    owner: int | None = None


Command = ToSim | ToCortex | Trace


@dataclass(frozen=True)
class StartBlend:
    """The start of a response: the offset from the robot's pose to the response's first frame, faded out
    (minimum-jerk) under its frames. The frames' own motion plays unchanged; fading the frames themselves in
    from the pose would hold their motion back and then rush it (measured: a head shake starting at the
    robot's pose went from 0.75 to 0.92 of the speed budget)."""

    offset: np.ndarray  # the robot's pose minus the first frame
    begin_ns: int  # the response's clock time at which the fade begins (its first frame's)
    duration_ns: int

    def at(self, clock_ns: int, frame: np.ndarray) -> tuple[np.ndarray, bool]:
        """The pose to play for `frame` at `clock_ns`, and whether the fade is over."""
        weight = float(min_jerk((clock_ns - self.begin_ns) / max(1, self.duration_ns)))
        return frame + (1.0 - weight) * self.offset, weight >= 1.0


@dataclass
class ResponseTimeline:
    """Per-response execution state the gate does not keep."""

    session_hex: str
    owner: int  # the control connection that opened the response: its events go there
    needs_transition: bool = True
    blend: StartBlend | None = None
    delay_ns: int = 0  # how far behind its audio clock the response plays, as of audio-clock time `delay_at_ns`
    delay_at_ns: int = 0
    motion_started: bool = False
    frames: int = 0  # frames forwarded to the controller
    last_play_ns: int = 0
    starved: bool = False
    ended: bool = False


class BridgeCore:
    def __init__(
        self,
        robot: RobotDescription,
        config: BridgeConfig,
        codec: UdpCodec,
        source_rate_hz: float,
        controller_codec: UdpCodec | None = None,
        control_rate_hz: float = MotionConfig().control_rate_hz,
        hold_decel_s: float = SimConfig().hold_decel_s,
    ) -> None:
        self.robot = robot
        self.config = config
        self.codec = codec  # the producers' motion datagrams
        # Commands to and state from the controller, under the controller link key (mira_common/udp.py), so
        # that no producer can command the controller past the projection; None: the motion codec (unit tests).
        self.controller_codec = controller_codec or codec
        self.gate = SessionGate(max_response_id_jump=config.max_response_id_jump, max_seq_jump=config.max_seq_jump)
        self._max_ahead_ns = round(config.max_play_ahead_s * 1e9)
        self._max_late_ns = round(config.max_play_late_s * 1e9)
        self.projector = SafetyProjector(robot, config.safety, 1.0 / source_rate_hz)
        # The controller's plan as it will execute it (its rates and its hold's deceleration: sim config).
        self.execution = ExecutedPath(robot, config.safety, control_rate_hz, source_rate_hz, hold_decel_s)
        self._source_ns = round(1e9 / source_rate_hz)
        self.measured = robot.home.copy()
        self.measured_speed = np.zeros(robot.nq)
        self._last_state: Packet | None = None
        self.timeline: ResponseTimeline | None = None
        # (response_id, session, abort time, owner) awaiting motion_halted; (…, last play time, owner) awaiting its end
        self.halting: tuple[int, str, int, int] | None = None
        self.finishing: tuple[int, str, int, int] | None = None
        self.counters: Counter[str] = Counter()
        self.projection_s: deque[float] = deque(maxlen=10_000)  # recent per-frame projection latencies
        self._sequencer = PacketSequencer()

    # --- control channel ---------------------------------------------------------------------

    def on_control(self, message: ToBridge, now_ns: int, owner: int = 0) -> list[Command]:
        """`owner` names the control connection: a response answers only to the one that opened it."""
        if not isinstance(message, BridgeOpen | BridgeEnd | BridgeAbort | BridgePause | BridgeResume):
            return []
        session = session_id_bytes(message.session_id)
        response_id = message.response_id
        commands: list[Command] = []
        if isinstance(message, BridgeOpen):
            result = self.gate.open(session, response_id, message.kind, owner)
            if result.ok:
                if result.closed is not None:  # superseded: its queued motion must not play on
                    self.counters["superseded"] += 1
                    closed = result.closed
                    commands.append(self._to_sim(PacketKind.ABORT, closed.session_id, closed.response_id, now_ns))
                self.timeline = ResponseTimeline(message.session_id, owner)  # its first frame restarts the projector
        elif isinstance(message, BridgeEnd):
            result = self.gate.end(session, response_id, owner)
            if result.closed is not None:
                commands.append(self._to_sim(PacketKind.END, session, response_id, now_ns))
                self._finish(response_id, owner)
        elif isinstance(message, BridgeAbort):
            result = self.gate.abort(session, response_id, owner)
            commands.append(Trace(EventName.ABORT_CMD_RECEIVED, now_ns, message.session_id, response_id))
            if result.closed is not None:
                commands += self._halt(session, response_id, message.session_id, now_ns, owner)
        else:
            paused = isinstance(message, BridgePause)
            result = self.gate.pause(session, response_id, paused, owner)
            if result.ok and paused:
                commands.append(self._to_sim(PacketKind.HOLD, session, response_id, now_ns))
            elif result.ok and self.timeline is not None:
                self.timeline.needs_transition = True
        if result.refused:
            self.counters[f"control_{result.refused}"] += 1
        ack = BridgeAck(
            session_id=message.session_id,
            response_id=response_id,
            command=message.type,
            ok=result.ok,
            reason=result.reason,
        )
        return [ToCortex(ack), *commands]

    def on_disconnect(self, owner: int, now_ns: int) -> list[Command]:
        """The control connection `owner` closed: the response it had open halts, as after an abort (its motion must
        not play on with nobody left to stop it), and a reconnected CORTEX can open the session's next one."""
        closed = self.gate.release(owner)
        if closed is None:
            return []
        self.counters["aborted_owner_gone"] += 1
        session_hex = closed.session_id.hex()
        return self._halt(closed.session_id, closed.response_id, session_hex, now_ns, owner)

    def _restart_stream(self, now_ns: int) -> np.ndarray:
        """Project from where the robot will be at rest (where it is, if it is at rest: measured); if that pose
        is itself unsafe, from the last safe frame sent."""
        pose = self.execution.take_over(self.robot.clip(self.measured), now_ns / 1e9)
        try:
            self.projector.reset(pose)
        except ValueError:
            self.counters["unsafe_measured_pose"] += 1
        return self.projector.last_safe

    def _finish(self, response_id: int, owner: int) -> None:
        """The response's stream is complete: report `motion_finished` once its last frame has played."""
        if self.timeline is not None and not self.timeline.ended:
            self.timeline.ended = True  # a finished stream running dry is not starvation
            self.finishing = (response_id, self.timeline.session_hex, self.timeline.last_play_ns, owner)

    def _halt(self, session: bytes, response_id: int, session_hex: str, now_ns: int, owner: int) -> list[Command]:
        self.timeline = None
        self.finishing = None
        self.halting = (response_id, session_hex, now_ns, owner)
        return [
            self._to_sim(PacketKind.ABORT, session, response_id, now_ns),
            Trace(EventName.HOLD_STARTED, now_ns, session_hex, response_id),
        ]

    # --- motion datagrams --------------------------------------------------------------------

    def on_motion(self, data: bytes, now_ns: int) -> list[Command]:
        decoded = self.codec.decode(data)
        if isinstance(decoded, Rejection):
            self.counters[f"rejected_{decoded.reason}"] += 1
            return []
        if decoded.play_ns != NO_PLAY_TIME and not (
            now_ns - self._max_late_ns <= decoded.play_ns <= now_ns + self._max_ahead_ns
        ):
            self.counters["rejected_implausible_play_time"] += 1
            return []
        verdict = self.gate.admit(decoded)
        if isinstance(verdict, Rejection):
            self.counters[f"rejected_{verdict.reason}"] += 1
            if verdict.reason == "stale_response":
                self.counters["stale_rejected"] += 1
            return []
        if verdict.kind is PacketKind.HEARTBEAT:
            return []
        timeline = self.timeline
        assert timeline is not None, "an admitted datagram belongs to the open response"
        if verdict.kind is PacketKind.END:
            self._finish(verdict.response_id, timeline.owner)
            return [self._to_sim(PacketKind.END, verdict.session_id, verdict.response_id, now_ns)]
        return self._on_frame(verdict, timeline, now_ns)

    def _on_frame(self, packet: Packet, timeline: ResponseTimeline, now_ns: int) -> list[Command]:
        commands: list[Command] = []
        session, response_id = packet.session_id, packet.response_id
        target_q = packet.joints.astype(np.float64)
        clock_ns = packet.play_ns if packet.play_ns != NO_PLAY_TIME else now_ns  # the response's audio clock, if any
        if timeline.needs_transition:
            start = self._restart_stream(now_ns)
            timeline.needs_transition = False
            target = self.projector.validate_pose(target_q)
            if target is not None and self.projector.transition_is_safe(start, target):
                # Cross-fade from where the robot is into the stream, on the response's own clock: frame 0
                # plays with its audio instead of after a separate move (which made motion start late).
                timeline.blend = StartBlend(start - target_q, clock_ns, int(self._transition_s(start, target) * 1e9))
            else:
                # No safe straight transition to this frame: approach it frame by frame, projected.
                self.counters["transition_refused"] += 1
        fading = timeline.blend is not None
        if timeline.blend is not None:
            target_q, finished = timeline.blend.at(clock_ns, target_q)
            if finished:
                timeline.blend = None
        delay_before = timeline.delay_ns
        play_ns = self._play_time(packet, timeline, now_ns)
        play_s, now_s = play_ns / 1e9, now_ns / 1e9
        result = self.projector.project(target_q, self.execution.check(play_s, now_s))
        self.execution.commit(result.q, play_s, now_s)
        # Fade frames are the bridge's own blend, counted apart from the stream's own frames.
        self.counters[f"{'fade_' if fading else ''}frames_{result.outcome.value}"] += 1
        self.projection_s.append(result.elapsed_s)
        if result.outcome is Outcome.PROJECTED:
            self.counters[f"projected_{result.reason}"] += 1
        if result.outcome is Outcome.HELD:
            self.counters[f"held_{result.reason}"] += 1
            commands.append(self._event("fallback_hold", timeline, response_id, now_ns))
        if timeline.delay_ns != delay_before:
            commands.append(self._delay_trace(timeline, response_id, now_ns, "late frame"))
        timeline.starved = False
        commands.append(self._to_sim(PacketKind.FRAME, session, response_id, now_ns, play_ns, result.q))
        if packet.play_ns != NO_PLAY_TIME and timeline.frames % SYNC_TRACE_EVERY == 0:
            sync = {"audio_ns": packet.play_ns, "play_ns": play_ns}
            commands.append(Trace(EventName.MOTION_SYNC, now_ns, timeline.session_hex, response_id, sync))
        timeline.frames += 1
        if not timeline.motion_started:
            timeline.motion_started = True
            commands.append(self._event("motion_started", timeline, response_id, now_ns))
        self.counters["frames_forwarded"] += 1
        return commands

    def _delay(self, timeline: ResponseTimeline, audio_ns: int) -> int:
        """The delay at audio-clock time `audio_ns`: it shrinks by `sync_catch_up` per unit of audio time."""
        caught_up = int(self.config.sync_catch_up * max(0, audio_ns - timeline.delay_at_ns))
        return max(0, timeline.delay_ns - caught_up)

    @staticmethod
    def _delay_trace(timeline: ResponseTimeline, response_id: int, now_ns: int, reason: str) -> Trace:
        delay_ms = round(timeline.delay_ns / 1e6, 1)
        return Trace(
            EventName.MOTION_DELAY, now_ns, timeline.session_hex, response_id, {"delay_ms": delay_ms, "reason": reason}
        )

    def _transition_s(self, start: np.ndarray, target: np.ndarray) -> float:
        """`move_to_s`, or longer when the minimum-jerk fade's peak speed (1.875 × mean) would exceed a limit."""
        limit = self.robot.velocity_limit * self.config.safety.velocity_scale
        needed = MIN_JERK_PEAK * float(np.max(np.abs(target - start) / limit))
        return max(self.config.move_to_s, needed)

    def _play_time(self, packet: Packet, timeline: ResponseTimeline, now_ns: int) -> int:
        """The frame's play time on the controller's clock, never earlier than `min_lead_s` from now and
        always after the previous frame; a late frame stretches the rest of the response by its lateness."""
        if packet.play_ns == NO_PLAY_TIME:
            play_ns = max(now_ns + int(self.config.jitter_buffer_s * 1e9), timeline.last_play_ns + self._source_ns)
        else:
            play_ns = packet.play_ns + self._delay(timeline, packet.play_ns)
        earliest = max(now_ns + int(self.config.min_lead_s * 1e9), timeline.last_play_ns + 1)
        if play_ns < earliest:
            self.counters["late_frames"] += 1
            if packet.play_ns != NO_PLAY_TIME:
                timeline.delay_ns, timeline.delay_at_ns = earliest - packet.play_ns, packet.play_ns
            play_ns = earliest
        timeline.last_play_ns = play_ns
        return play_ns

    # --- controller state ----------------------------------------------------------------------

    def on_state(self, data: bytes, now_ns: int) -> list[Command]:
        decoded = self.controller_codec.decode(data)
        if isinstance(decoded, Rejection) or decoded.kind is not PacketKind.STATE:
            self.counters["state_rejected"] += 1
            return []
        previous, self._last_state = self._last_state, decoded
        self.measured = decoded.joints.astype(np.float64)
        if previous is not None and decoded.emit_ns > previous.emit_ns:
            span = (decoded.emit_ns - previous.emit_ns) / 1e9
            self.measured_speed = np.abs(decoded.joints - previous.joints).astype(np.float64) / span
        return self._check_halted(now_ns)

    def _check_halted(self, now_ns: int) -> list[Command]:
        if self.halting is None or self._last_state is None:
            return []
        response_id, session_hex, abort_ns, owner = self.halting
        if self._last_state.emit_ns <= abort_ns or float(np.max(self.measured_speed)) >= self.config.halted_speed_rad_s:
            return []  # only a state measured after the abort, and slow enough, counts
        self.halting = None
        event = BridgeEvent(session_id=session_hex, response_id=response_id, event="motion_halted", at_ns=now_ns)
        return [ToCortex(event, owner), Trace(EventName.MOTION_HALTED, now_ns, session_hex, response_id)]

    # --- time ------------------------------------------------------------------------------------

    def on_tick(self, now_ns: int) -> list[Command]:
        """Periodic: count starvation (the stream ran dry before it ended) and report finished motion."""
        commands: list[Command] = []
        timeline = self.timeline
        if (
            timeline is not None
            and timeline.motion_started
            and not (timeline.ended or timeline.starved)
            and now_ns > timeline.last_play_ns + self._source_ns
        ):
            timeline.starved = True
            self.counters["starved"] += 1
        if self.finishing is not None and now_ns >= self.finishing[2]:
            response_id, session_hex, _, owner = self.finishing
            self.finishing = None
            event = BridgeEvent(session_id=session_hex, response_id=response_id, event="motion_finished", at_ns=now_ns)
            commands.append(ToCortex(event, owner))
        return commands

    # --- helpers -----------------------------------------------------------------------------

    def encode_for_sim(self, packet: Packet) -> bytes | None:
        """The datagram for the controller, or None, counted, when the codec refuses it (never `struct.error`)."""
        data = self.controller_codec.try_encode(packet)
        if isinstance(data, Rejection):
            self.counters[f"unsendable_{data.reason}"] += 1
            return None
        return data

    def _event(self, name: BridgeEventName, timeline: ResponseTimeline, response_id: int, now_ns: int) -> ToCortex:
        event = BridgeEvent(session_id=timeline.session_hex, response_id=response_id, event=name, at_ns=now_ns)
        return ToCortex(event, timeline.owner)

    def _to_sim(
        self,
        kind: PacketKind,
        session: bytes,
        response_id: int,
        now_ns: int,
        play_ns: int = NO_PLAY_TIME,
        joints: np.ndarray | None = None,
    ) -> ToSim:
        if kind in (PacketKind.HOLD, PacketKind.ABORT):
            self.execution.hold(now_ns / 1e9)  # the controller stops along its plan
        return ToSim(self._sequencer.packet(kind, session, response_id, now_ns, play_ns, joints))
