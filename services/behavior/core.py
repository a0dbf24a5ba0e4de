"""The behavior library's decisions: which clip plays for a cue, and when each of its frames leaves.

Pure and synchronous with the time passed in (host-monotonic ns). Policy:

- `play(cue, session_id, response_id)` picks one clip of the cue's family at random (seeded), never the
  clip that family played last, and schedules its frames at the clip's fps from `now + lead_s`. A new
  play replaces whatever was playing (that one is reported `stopped`), except a clip of the same session that
  another connection asked for: that play is refused (`not_owner`) and the clip plays on. Across sessions the
  newest play takes the robot.
- Each robot plays its own clip: a play names its robot (none: the first of `robots`), resolved against the
  configured names, and its frames go to that robot's bridge (the shell's, by name). An unknown name refuses the
  play (`unknown_robot`, counted).
- Frames leave `lead_s` before their play time (the bridge and controller buffer them), tagged with
  the session_id and response_id; after the last frame an END datagram closes the stream.
- `stop(response_id)` stops sending at once; the bridge/controller hold where the robot is. Only the
  connection that asked for the clip (`owner`) may stop it: another gets `not_owner` and the clip plays on.
  When the owner's connection closes (`disconnect`), its clip stops.
- What CORTEX hears goes to one connection (`ToCortex.connection`): a clip's events to its owner, a refusal
  to the connection that sent the refused command; no connection hears of another's clips.
- Families in `hold_families` (listen) play up to their most expressive frame — the one farthest from
  the first — and hold it while the user speaks; `stop(response_id)` then plays the rest, back to
  neutral.
"""

from __future__ import annotations

import random
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from mira_common.config import BehaviorConfig
from mira_common.fleet import DEFAULT_ROBOT, resolve_robot
from mira_common.protocol.base import ErrorMessage, session_id_bytes
from mira_common.protocol.behavior import BehaviorCatalog, BehaviorFinished, BehaviorStarted
from mira_common.rejection import Rejection
from mira_common.udp import NO_PLAY_TIME, Packet, PacketKind, PacketSequencer
from services.behavior.clip import Clip


@dataclass(frozen=True)
class ToBridge:
    packet: Packet
    robot: str  # whose bridge: a configured name, never an address


@dataclass(frozen=True)
class ToCortex:
    connection: int  # the peer it goes to (the shell's connection number)
    message: BehaviorStarted | BehaviorFinished | BehaviorCatalog | ErrorMessage


Command = ToBridge | ToCortex


@dataclass
class Playback:
    session_id: str
    response_id: int
    clip: Clip
    start_ns: int
    robot: str
    owner: int = 0  # the connection that asked for it: only it may stop it
    next_frame: int = 0
    hold_frame: int | None = None  # frames after this wait for stop(response_id)

    def play_ns(self, frame: int) -> int:
        return self.start_ns + round(frame * 1e9 / self.clip.fps)


class BehaviorCore:
    def __init__(
        self, library: dict[str, tuple[Clip, ...]], config: BehaviorConfig, robots: Sequence[str] = (DEFAULT_ROBOT,)
    ) -> None:
        if not library or any(not clips for clips in library.values()):
            raise ValueError("the behavior library needs at least one clip in every family")
        self.library = library
        self.config = config
        self.rng = random.Random(config.seed)
        self.robots = tuple(robots)
        self.last_played: dict[str, str] = {}
        self.playing: dict[str, Playback] = {}  # robot → its clip
        self.counters: Counter[str] = Counter()
        self._sequencer = PacketSequencer()

    def families(self) -> dict[str, tuple[str, ...]]:
        return {family: tuple(clip.name for clip in clips) for family, clips in self.library.items()}

    def choose(self, family: str) -> Clip:
        """A random clip of the family, never the one it played last (when it has another)."""
        clips = self.library[family]
        candidates = [clip for clip in clips if clip.name != self.last_played.get(family)] or list(clips)
        clip = self.rng.choice(candidates)
        self.last_played[family] = clip.name
        return clip

    # --- inputs --------------------------------------------------------------------------------

    def play(
        self, cue: str, session_id: str, response_id: int, now_ns: int, owner: int = 0, robot: str | None = None
    ) -> list[Command]:
        resolved = resolve_robot(self.robots, robot)
        if isinstance(resolved, Rejection):
            self.counters["unknown_robot"] += 1
            error = ErrorMessage(
                code=resolved.reason, message=resolved.detail, session_id=session_id, response_id=response_id
            )
            return [ToCortex(owner, error)]
        if cue not in self.library:
            self.counters["unknown_cue"] += 1
            error = ErrorMessage(
                code="unknown_cue",
                message=f"no behavior family {cue!r}; known: {', '.join(sorted(self.library))}",
                session_id=session_id,
                response_id=response_id,
            )
            return [ToCortex(owner, error)]
        playing = self.playing.get(resolved)
        if playing is not None and playing.session_id == session_id and playing.owner != owner:
            self.counters["play_not_owner"] += 1
            error = ErrorMessage(
                code="not_owner",
                message=f"the session's clip for response {playing.response_id} was asked for by another "
                "connection; it plays on",
                session_id=session_id,
                response_id=response_id,
            )
            return [ToCortex(owner, error)]
        commands = self._finish(playing, "stopped", now_ns) if playing is not None else []
        clip = self.choose(cue)
        hold = (
            int(np.argmax(np.abs(clip.frames - clip.frames[0]).max(axis=1)))
            if cue in self.config.hold_families
            else None
        )
        start_ns = now_ns + round(self.config.lead_s * 1e9)
        self.playing[resolved] = Playback(
            session_id, response_id, clip, start_ns, resolved, owner=owner, hold_frame=hold
        )
        self.counters["plays"] += 1
        started = BehaviorStarted(
            session_id=session_id, response_id=response_id, cue=cue, clip=clip.name, duration_s=clip.duration_s
        )
        return [*commands, ToCortex(owner, started)]

    def stop(self, session_id: str, response_id: int, now_ns: int, owner: int = 0) -> list[Command]:
        mine = (p for p in self.playing.values() if (p.session_id, p.response_id) == (session_id, response_id))
        playing = next(mine, None)
        if playing is None:
            return []
        if playing.owner != owner:
            self.counters["stop_not_owner"] += 1
            error = ErrorMessage(
                code="not_owner",
                message="the clip was asked for by another connection; it plays on",
                session_id=session_id,
                response_id=response_id,
            )
            return [ToCortex(owner, error)]
        if playing.hold_frame is not None:
            # Release the hold: the rest of the clip follows on, one frame period after now + lead.
            frame = playing.hold_frame + 1
            playing.start_ns = now_ns + round(self.config.lead_s * 1e9) - round((frame - 1) * 1e9 / playing.clip.fps)
            playing.hold_frame = None
            return []
        return self._finish(playing, "stopped", now_ns)

    def on_tick(self, now_ns: int) -> list[Command]:
        """Send every robot's frames due within `lead_s`; close a stream after its last one."""
        return [command for playing in list(self.playing.values()) for command in self._frames(playing, now_ns)]

    def disconnect(self, owner: int, now_ns: int) -> list[Command]:
        """The connection `owner` closed: its clips stop (END to the bridge), held ones too, as nobody is left to
        release them."""
        commands: list[Command] = []
        for playing in [p for p in self.playing.values() if p.owner == owner]:
            self.counters["stopped_owner_gone"] += 1
            commands += self._finish(playing, "stopped", now_ns)
        return commands

    def fail(self, now_ns: int) -> list[Command]:
        """The frame clock crashed: end what was playing as failed (END to the bridge, CORTEX told), so the
        clip that may have caused it does not crash the restarted clock too."""
        return [command for p in list(self.playing.values()) for command in self._finish(p, "failed", now_ns)]

    # --- helpers -----------------------------------------------------------------------------

    def _frames(self, playing: Playback, now_ns: int) -> list[Command]:
        lead_ns = round(self.config.lead_s * 1e9)
        commands: list[Command] = []
        frames = playing.clip.frames
        last = len(frames) if playing.hold_frame is None else playing.hold_frame + 1
        while playing.next_frame < last and playing.play_ns(playing.next_frame) <= now_ns + lead_ns:
            k = playing.next_frame
            commands.append(self._datagram(PacketKind.FRAME, playing, now_ns, playing.play_ns(k), frames[k]))
            playing.next_frame += 1
        if playing.next_frame == len(frames) and now_ns >= playing.play_ns(len(frames) - 1):
            commands += self._finish(playing, "completed", now_ns)
        return commands

    def _finish(
        self, playing: Playback, status: Literal["completed", "stopped", "failed"], now_ns: int
    ) -> list[Command]:
        del self.playing[playing.robot]
        self.counters[f"finished_{status}"] += 1
        end = self._datagram(PacketKind.END, playing, now_ns)
        finished = BehaviorFinished(
            session_id=playing.session_id,
            response_id=playing.response_id,
            cue=playing.clip.family,
            clip=playing.clip.name,
            status=status,
        )
        return [end, ToCortex(playing.owner, finished)]

    def _datagram(
        self,
        kind: PacketKind,
        playing: Playback,
        now_ns: int,
        play_ns: int = NO_PLAY_TIME,
        joints: np.ndarray | None = None,
    ) -> ToBridge:
        session = session_id_bytes(playing.session_id)
        return ToBridge(
            self._sequencer.packet(kind, session, playing.response_id, now_ns, play_ns, joints), playing.robot
        )
