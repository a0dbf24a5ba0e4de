"""ROSCO's decisions: co-speech sessions, when each RHPC step runs, and what leaves for the bridge.

Pure and synchronous with the time passed in (host-monotonic ns); the denoising itself runs in the
shell, batched over every session that is due (`due` → sample → `on_windows`). Policy:

- `cospeech_open(response_id)` starts a session from a zero prefix; a newer response on the same
  connection ends the older one. A response belongs to the connection that opened it: another connection's
  commands for it are refused (`not_owner`), and so is another connection's open of any response of a session
  that has one open (the session's CORTEX link owns it; when that link closes, its responses end, so a
  reconnected link opens the next). The response's audio (16 kHz) streams in; causal features are
  extracted incrementally.
- Audio clock: `cospeech_clock` says when the response's sample 0 plays (host ns); frame k plays at
  `audio_start_ns + k / fps`, and every datagram carries that play time. CORTEX sends the clock with
  the response's first audio (first TTS audio + a playout delay) and again when the client's playhead
  disagrees. A clock more than `max_clock_ahead_s` after or `max_clock_behind_s` before now is refused with
  a `bad_clock` error (counted) and not adopted: every play time ROSCO sends stays a valid int64 near now.
- A step is due when its committed frames have audio (RHPC needs no more), the clock is known, and its
  first frame plays within `max_lead_s`: motion is generated just ahead of playback, not all at once.
  A commit whose first frame plays sooner than `deadline_margin_s` after it is ready missed its
  deadline: counted and reported; the bridge moves late frames later, smoothly.
- After `cospeech_audio_end`, steps cover the rest of the audio, the motion settles to rest, and an
  END datagram closes the stream. `cospeech_abort` (or a dropped connection) ends the response at once:
  results of denoising still in flight for it are discarded, so no datagram of the response leaves
  after the abort.
- Each response moves the robot its open names (`robot`; none: the first of `robots`), resolved against the
  configured names: its datagrams go to that robot's bridge (the shell's, by name). An unknown name refuses
  the open (`unknown_robot`, counted).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import torch

from mira_common.fleet import DEFAULT_ROBOT, resolve_robot
from mira_common.protocol.audio_frame import AudioFrame
from mira_common.protocol.base import ErrorMessage, session_id_bytes
from mira_common.protocol.rosco import (
    CoSpeechAbort,
    CoSpeechAudioEnd,
    CoSpeechClock,
    CoSpeechClosed,
    CoSpeechOpen,
    CoSpeechOpened,
    MotionCommitted,
    ToRosco,
)
from mira_common.rejection import Rejection
from mira_common.tracing import EventName, Trace
from mira_common.udp import Packet, PacketKind, PacketSequencer
from models.rosco.features import StreamingFeatureExtractor
from models.rosco.rhpc import Commit, RecedingHorizon, WindowRequest

Key = tuple[str, int]  # (session_id, response_id)


@dataclass(frozen=True)
class ToBridge:
    packet: Packet
    robot: str  # whose bridge: a configured name, never an address


@dataclass(frozen=True)
class ToCortex:
    connection: int
    message: CoSpeechOpened | MotionCommitted | CoSpeechClosed | ErrorMessage


Command = ToBridge | ToCortex | Trace


@dataclass(frozen=True)
class Due:
    key: Key
    request: WindowRequest
    step: int


@dataclass
class CoSpeechSession:
    connection: int
    session_id: str
    response_id: int
    horizon: RecedingHorizon
    features: StreamingFeatureExtractor
    robot: str
    audio_start_ns: int | None = None
    in_flight: bool = False
    sent_frames: bool = False
    deadline_misses: int = 0


class RoscoCore:
    def __init__(
        self,
        new_horizon: Callable[[str, int], RecedingHorizon],
        new_features: Callable[[], StreamingFeatureExtractor],
        source_rate_hz: float,
        audio_rate_hz: int,
        max_lead_s: float,
        deadline_margin_s: float,
        max_clock_ahead_s: float,
        max_clock_behind_s: float,
        robots: Sequence[str] = (DEFAULT_ROBOT,),
    ) -> None:
        self.new_horizon = new_horizon
        self.new_features = new_features
        self.fps = source_rate_hz
        self.audio_rate_hz = audio_rate_hz
        self.max_lead_ns = int(max_lead_s * 1e9)
        self.deadline_margin_ns = int(deadline_margin_s * 1e9)
        self.max_clock_ahead_ns = round(max_clock_ahead_s * 1e9)
        self.max_clock_behind_ns = round(max_clock_behind_s * 1e9)
        self.robots = tuple(robots)
        self.sessions: dict[Key, CoSpeechSession] = {}
        self.active: dict[int, Key] = {}  # connection → its current response (binary frames carry only response_id)
        self.counters: Counter[str] = Counter()
        self._sequencer = PacketSequencer()

    # --- control and audio ---------------------------------------------------------------------

    def on_control(self, message: ToRosco, connection: int, now_ns: int) -> list[Command]:
        if isinstance(message, ErrorMessage):
            self.counters["peer_errors"] += 1
            return []
        key = (message.session_id, message.response_id)
        if isinstance(message, CoSpeechOpen):
            return self._open(message, key, connection, now_ns)
        session = self.sessions.get(key)
        if session is None:
            self.counters[f"stale_{message.type}"] += 1
            return []
        if session.connection != connection:  # a response answers only to the connection that opened it
            self.counters[f"not_owner_{message.type}"] += 1
            detail = f"`{message.type}` for a response opened by another connection; ignored"
            return [ToCortex(connection, self._error("not_owner", detail, key))]
        if isinstance(message, CoSpeechClock):
            start = message.audio_start_ns
            if not (max(0, now_ns - self.max_clock_behind_ns) <= start <= now_ns + self.max_clock_ahead_ns):
                self.counters["bad_clock"] += 1
                offset_s = (start - now_ns) / 1e9
                detail = f"audio_start_ns {start} is {offset_s:+.3g} s from now; the clock is not adopted"
                return [ToCortex(connection, self._error("bad_clock", detail, key))]
            session.audio_start_ns = start
        elif isinstance(message, CoSpeechAudioEnd):
            session.horizon.end_audio()
        elif isinstance(message, CoSpeechAbort):
            return self._close(key, "aborted", now_ns)
        return []

    def on_audio(self, frame: AudioFrame, connection: int, now_ns: int) -> list[Command]:
        key = self.active.get(connection)
        session = self.sessions.get(key) if key is not None else None
        if session is None or frame.response_id != session.response_id or session.horizon.audio_ended:
            self.counters["stale_audio"] += 1
            return []
        if frame.sample_rate != self.audio_rate_hz:
            self.counters["bad_audio_rate"] += 1
            return [ToCortex(connection, self._error("bad_audio_format", f"{frame.sample_rate} Hz", key))]
        session.horizon.push_features(session.features.push(frame.samples()))
        return []

    def on_disconnect(self, connection: int, now_ns: int) -> list[Command]:
        commands: list[Command] = []
        for key in [k for k, s in self.sessions.items() if s.connection == connection]:
            commands += self._close(key, "aborted", now_ns, notify=False)
        self.active.pop(connection, None)
        return commands

    def _open(self, message: CoSpeechOpen, key: Key, connection: int, now_ns: int) -> list[Command]:
        commands: list[Command] = []
        if message.sample_rate_hz != self.audio_rate_hz:
            return [ToCortex(connection, self._error("bad_audio_format", f"send {self.audio_rate_hz} Hz", key))]
        others = (s for s in self.sessions.values() if s.session_id == key[0] and s.connection != connection)
        if (foreign := next(others, None)) is not None:
            self.counters["not_owner_cospeech_open"] += 1
            detail = f"the session's response {foreign.response_id} is open on another connection; this open is refused"
            return [ToCortex(connection, self._error("not_owner", detail, key))]
        previous = self.active.get(connection)
        if previous is not None and previous in self.sessions:
            commands += self._close(previous, "aborted", now_ns)  # superseded by a newer response
        if key in self.sessions:
            self.counters["duplicate_open"] += 1
            return commands
        robot = resolve_robot(self.robots, message.robot)
        if isinstance(robot, Rejection):
            self.counters["unknown_robot"] += 1
            return [*commands, ToCortex(connection, self._error(robot.reason, robot.detail, key))]
        horizon, features = self.new_horizon(*key), self.new_features()
        self.sessions[key] = CoSpeechSession(connection, key[0], key[1], horizon, features, robot)
        self.active[connection] = key
        return [*commands, ToCortex(connection, CoSpeechOpened(session_id=key[0], response_id=key[1]))]

    # --- the RHPC schedule ---------------------------------------------------------------------

    def play_ns(self, session: CoSpeechSession, frame: int) -> int:
        assert session.audio_start_ns is not None
        return session.audio_start_ns + round(frame * 1e9 / self.fps)

    def due(self, now_ns: int) -> tuple[list[Due], list[Command]]:
        """Windows to denoise now, and the commands of steps that need no model (the settle at the end)."""
        due: list[Due] = []
        commands: list[Command] = []
        for key, session in list(self.sessions.items()):
            horizon = session.horizon
            if session.in_flight or session.audio_start_ns is None or not horizon.ready():
                continue
            if self.play_ns(session, horizon.next_frame) - now_ns > self.max_lead_ns:
                continue  # far enough ahead of playback
            request = horizon.request()
            if request is None:
                commands += self._commit(session, horizon.step(), now_ns, generation_ns=0)
                continue
            session.in_flight = True
            step = horizon.steps
            due.append(Due(key, request, step))
            commands.append(Trace(EventName.PCM_RECEIVED, now_ns, key[0], key[1], {"step": step}))
        return due, commands

    def on_windows(self, results: list[tuple[Due, torch.Tensor]], started_ns: int, now_ns: int) -> list[Command]:
        commands: list[Command] = []
        for item, window in results:
            session = self.sessions.get(item.key)
            if session is None:
                self.counters["discarded_after_abort"] += 1  # the response was aborted while its window was denoised
                continue
            session.in_flight = False
            commit = session.horizon.accept(window)
            commands += self._commit(session, commit, now_ns, generation_ns=now_ns - started_ns)
        return commands

    def fail_all(self, reason: str, now_ns: int) -> list[Command]:
        """The scheduler crashed: close every session as failed (CORTEX hears why) and start clean.

        A crash can leave any session half-stepped (a window in flight that never comes back), and the
        session that caused it would cause it again; responses opened after this are unaffected."""
        commands: list[Command] = []
        for key in list(self.sessions):
            self.counters["sessions_failed_by_crash"] += 1
            commands += self._close(key, "failed", now_ns, reason=reason)
        return commands

    def _commit(self, session: CoSpeechSession, commit: Commit, now_ns: int, generation_ns: int) -> list[Command]:
        key = (session.session_id, session.response_id)
        sid = session_id_bytes(session.session_id)
        first_play_ns = self.play_ns(session, commit.first_frame)
        missed = not commit.settling and first_play_ns - now_ns < self.deadline_margin_ns
        commands: list[Command] = []
        if not commit.settling:
            commands.append(Trace(EventName.MOTION_READY, now_ns, key[0], key[1], {"step": commit.step}))
        if missed:
            session.deadline_misses += 1
            self.counters["deadline_missed"] += 1
            commands.append(Trace(EventName.DEADLINE_MISSED, now_ns, key[0], key[1], {"step": commit.step}))
        for offset, q in enumerate(np.asarray(commit.q, dtype=np.float32)):
            play_ns = self.play_ns(session, commit.first_frame + offset)
            packet = self._sequencer.packet(PacketKind.FRAME, sid, session.response_id, now_ns, play_ns, q)
            commands.append(ToBridge(packet, session.robot))
        if not session.sent_frames and len(commit.q):
            session.sent_frames = True
            commands.append(Trace(EventName.FIRST_MOTION_UDP, now_ns, key[0], key[1]))
        self.counters["frames_sent"] += len(commit.q)
        commands.append(
            ToCortex(
                session.connection,
                MotionCommitted(
                    session_id=key[0],
                    response_id=key[1],
                    step=commit.step,
                    first_frame=commit.first_frame,
                    num_frames=len(commit.q),
                    generation_ms=generation_ns / 1e6,
                    deadline_missed=missed,
                ),
            )
        )
        if commit.settling:
            end = self._sequencer.packet(PacketKind.END, sid, session.response_id, now_ns)
            commands.append(ToBridge(end, session.robot))
            commands += self._close(key, "completed", now_ns)
        return commands

    def _close(self, key: Key, status: str, now_ns: int, notify: bool = True, reason: str = "") -> list[Command]:
        session = self.sessions.pop(key)
        if self.active.get(session.connection) == key:
            del self.active[session.connection]
        self.counters[f"sessions_{status}"] += 1
        if not notify:
            return []
        closed = CoSpeechClosed(
            session_id=key[0],
            response_id=key[1],
            status=status,  # type: ignore[arg-type]
            steps=session.horizon.steps,
            deadline_misses=session.deadline_misses,
            reason=reason,
        )
        return [ToCortex(session.connection, closed)]

    @staticmethod
    def _error(code: str, message: str, key: Key) -> ErrorMessage:
        return ErrorMessage(code=code, message=message, session_id=key[0], response_id=key[1])
