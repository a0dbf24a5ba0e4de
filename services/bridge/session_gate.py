"""Which motion datagrams may reach the robot: only those of the one open (session_id, response_id), in order.

The response_id increases within a session, so each session keeps a floor: the highest response_id
that was ended or aborted. Anything at or below the floor is stale forever, whatever order control messages and
datagrams arrive in (an abort that overtakes its open still wins). Memory stays bounded: floors are
kept for the most recent `max_sessions` sessions.

Floors and sequence numbers move only on plausible input. Control messages are not authenticated, so a
`bridge_open` / `bridge_abort` may name a response at most `max_response_id_jump` beyond the session's newest
(its floor or its open response): an abort of 2**64 - 1 would otherwise raise the floor above every response
the session will ever have. A datagram's seq may be at most `max_seq_jump` past the last accepted of its
response (about that for its first: producers number each response from 1), so one forged seq of 2**32 - 1
cannot make the producer's next frames `out_of_order`. Either is refused and counted; nothing is adopted.

A response belongs to the control connection that opened it (`owner`): only that connection may end, abort,
pause or resume it, or replace it with a newer response of the same session (CORTEX's barge-in opens σ+1).
Another connection's open for that session is refused (`not_owner`) while it is active; when its owner's
connection closes, the shell aborts it (`release`), so a CORTEX that reconnected can open the next one. Across
sessions the newest open takes the robot, as before: one robot, and the session that spoke last moves it.
"""

from __future__ import annotations

from collections import Counter, OrderedDict
from dataclasses import dataclass

from mira_common.config import BridgeConfig
from mira_common.protocol.bridge import MotionKind
from mira_common.rejection import Rejection
from mira_common.udp import Packet, PacketKind

SessionKey = bytes  # 16-byte session id

# Kinds a motion producer (ROSCO, behavior) may send; control kinds come from CORTEX over the WebSocket.
PRODUCER_KINDS = frozenset({PacketKind.FRAME, PacketKind.END, PacketKind.HEARTBEAT})
_DEFAULTS = BridgeConfig()  # the windows' defaults; the bridge passes its configured ones


@dataclass
class ActiveResponse:
    session_id: SessionKey
    response_id: int
    kind: MotionKind
    owner: int = 0  # the control connection that opened it: only it may end, abort, pause or resume it
    paused: bool = False
    last_seq: int = -1  # none yet; producers number each response from 1
    stream_ended: bool = False


@dataclass(frozen=True)
class ControlResult:
    ok: bool
    reason: str = ""
    closed: ActiveResponse | None = None  # the response this command ended, if any
    refused: str = ""  # a counter's name when the command was refused as implausible


class SessionGate:
    def __init__(
        self,
        max_sessions: int = 1024,
        max_response_id_jump: int = _DEFAULTS.max_response_id_jump,
        max_seq_jump: int = _DEFAULTS.max_seq_jump,
    ) -> None:
        self.active: ActiveResponse | None = None
        self._floors: OrderedDict[SessionKey, int] = OrderedDict()
        self.max_sessions = max_sessions
        self.max_response_id_jump = max_response_id_jump
        self.max_seq_jump = max_seq_jump
        self.rejected: Counter[str] = Counter()  # datagrams, by reason
        self.rejected_control: Counter[str] = Counter()  # control commands, by reason
        self.accepted = 0

    # --- control (from CORTEX) ---------------------------------------------------------------

    def open(self, session_id: SessionKey, response_id: int, kind: MotionKind, owner: int = 0) -> ControlResult:
        if response_id <= self.floor(session_id):
            return ControlResult(False, f"response {response_id} is already closed (stale open)")
        if (implausible := self._implausible(session_id, response_id)) is not None:
            return implausible
        same_session = self.active is not None and self.active.session_id == session_id
        if same_session and (foreign := self._not_owner(owner)) is not None:
            return foreign
        closed = self._close_active() if self.active is not None else None
        self.active = ActiveResponse(session_id, response_id, kind, owner)
        return ControlResult(True, closed=closed)

    def end(self, session_id: SessionKey, response_id: int, owner: int = 0) -> ControlResult:
        return self._close(session_id, response_id, owner)

    def abort(self, session_id: SessionKey, response_id: int, owner: int = 0) -> ControlResult:
        """Invalidate the response now; also works before its open arrives, so a late open is refused."""
        return self._close(session_id, response_id, owner, allow_unknown=True)

    def pause(self, session_id: SessionKey, response_id: int, paused: bool, owner: int = 0) -> ControlResult:
        if not self.is_active(session_id, response_id):
            return ControlResult(False, "not the active response")
        if (foreign := self._not_owner(owner)) is not None:
            return foreign
        assert self.active is not None
        self.active.paused = paused
        return ControlResult(True)

    def _close(
        self, session_id: SessionKey, response_id: int, owner: int, allow_unknown: bool = False
    ) -> ControlResult:
        if self.is_active(session_id, response_id):
            if (foreign := self._not_owner(owner)) is not None:
                return foreign
            return ControlResult(True, closed=self._close_active())
        if response_id <= self.floor(session_id):
            return ControlResult(True, "already closed")
        if allow_unknown:
            if (implausible := self._implausible(session_id, response_id)) is not None:
                return implausible
            self._raise_floor(session_id, response_id)
            return ControlResult(True, "not open yet; invalidated in advance")
        return ControlResult(False, "not the active response")

    def release(self, owner: int) -> ActiveResponse | None:
        """The control connection `owner` closed: its active response, if any, is closed like an abort (the floor
        rises past it); nobody is left who could end or abort it."""
        if self.active is None or self.active.owner != owner:
            return None
        return self._close_active()

    def _not_owner(self, owner: int) -> ControlResult | None:
        """A refusal when the active response was opened by another control connection (it stays as it is)."""
        assert self.active is not None
        if self.active.owner == owner:
            return None
        self.rejected_control["not_owner"] += 1
        reason = f"response {self.active.response_id} of the session was opened by another connection; it plays on"
        return ControlResult(False, reason, refused="not_owner")

    def newest(self, session_id: SessionKey) -> int:
        """The session's newest response the gate knows of: its floor, or its open response (-1: none yet)."""
        active = self.active
        open_id = active.response_id if active is not None and active.session_id == session_id else -1
        return max(self.floor(session_id), open_id)

    def _implausible(self, session_id: SessionKey, response_id: int) -> ControlResult | None:
        """A refusal when `response_id` is too far beyond the session's newest to be its next response."""
        newest = max(0, self.newest(session_id))
        if response_id - newest <= self.max_response_id_jump:
            return None
        self.rejected_control["implausible_response_id"] += 1
        return ControlResult(
            False,
            f"implausible response {response_id}: more than {self.max_response_id_jump} beyond the session's newest "
            f"({newest}); refused, the floor stays",
            refused="implausible_response_id",
        )

    def _close_active(self) -> ActiveResponse:
        assert self.active is not None
        closed, self.active = self.active, None
        self._raise_floor(closed.session_id, closed.response_id)
        return closed

    def _raise_floor(self, session_id: SessionKey, response_id: int) -> None:
        self._floors[session_id] = max(response_id, self._floors.get(session_id, -1))
        self._floors.move_to_end(session_id)
        while len(self._floors) > self.max_sessions:
            self._floors.popitem(last=False)

    # --- datagrams (from motion producers) ---------------------------------------------------

    def floor(self, session_id: SessionKey) -> int:
        return self._floors.get(session_id, -1)

    def is_active(self, session_id: SessionKey, response_id: int) -> bool:
        return (
            self.active is not None and self.active.session_id == session_id and self.active.response_id == response_id
        )

    def admit(self, packet: Packet) -> Packet | Rejection:
        verdict = self._verdict(packet)
        if isinstance(verdict, Rejection):
            self.rejected[verdict.reason] += 1
        else:
            self.accepted += 1
        return verdict

    def _verdict(self, packet: Packet) -> Packet | Rejection:
        if packet.kind not in PRODUCER_KINDS:
            return Rejection("unexpected_kind", f"{packet.kind.name} is not a producer datagram")
        if packet.response_id <= self.floor(packet.session_id):
            return Rejection("stale_response", f"response {packet.response_id} is closed")
        if not self.is_active(packet.session_id, packet.response_id):
            return Rejection("not_active", f"response {packet.response_id} is not open")
        active = self.active
        assert active is not None
        if packet.seq == active.last_seq:
            return Rejection("duplicate", f"seq {packet.seq}")
        if packet.seq < active.last_seq:
            return Rejection("out_of_order", f"seq {packet.seq} after {active.last_seq}")
        if packet.seq - active.last_seq > self.max_seq_jump:
            return Rejection("seq_jump", f"seq {packet.seq} is more than {self.max_seq_jump} past {active.last_seq}")
        if active.stream_ended and packet.kind is PacketKind.FRAME:
            return Rejection("after_end", "the producer ended this stream")
        if active.paused and packet.kind is PacketKind.FRAME:
            return Rejection("paused", "response is paused")
        active.last_seq = packet.seq
        if packet.kind is PacketKind.END:
            active.stream_ended = True
        return packet
