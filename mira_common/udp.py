"""Sans-I/O codec for motion and control datagrams (ROSCO/behavior → bridge → sim, and sim state back).

Layout, little-endian, no padding::

    offset size field
    0      4    magic        b"MIRU"
    4      1    version      PROTOCOL_VERSION
    5      1    kind         PacketKind
    6      2    flags        reserved, must be 0
    8      16   session_id   UUID bytes
    24     8    response_id  u64
    32     4    seq          sequence number within the sender's stream for this response, from 1, u32
    36     8    emit_ns      sender's time.monotonic_ns() at send
    44     8    play_ns      intended play time, monotonic ns on the audio clock; NO_PLAY_TIME if none
    52     2    joint_count  n (frames and state carry the robot's joints; control kinds carry 0)
    54     4n   joints       float32 joint vector in robot.yaml order
    54+4n  16   tag          HMAC-SHA256(key, bytes[0 : 54+4n]) truncated to 16 bytes

`decode` never raises: it returns a `Packet` or a `Rejection` whose reason is one of `REJECTION_REASONS`.
The tag is checked before any field that only an authentic sender could make meaningful, so an
unauthenticated datagram is always reported as `bad_tag`, whatever else is wrong with it. Times are
host-monotonic, so never negative: `emit_ns` >= 0, `play_ns` >= 0 or NO_PLAY_TIME (`bad_time`). How far a
time may be from now, and how far `seq` may jump, the receivers judge (they know now and the stream).

`try_encode` never raises either: a value the header cannot hold (`struct.pack` would raise) or a time
a receiver would reject is a `Rejection` with a reason in `ENCODE_REJECTIONS`, for the sender to count;
`encode` raises it as `EncodeError`, for senders whose packets are their own.

Two keys per deployment: the motion key (`udp.key`, held by every producer: ROSCO, behavior, the bridge)
and the controller link key (`controller_key`, derived from it), under which only the bridge and the
controller talk. A producer's datagram sent straight to the controller fails there as `bad_tag`, so the
controller moves only to what the bridge's safety projection let through.
"""

from __future__ import annotations

import hashlib
import hmac
import struct
from collections import OrderedDict
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from mira_common.rejection import Rejection

MAGIC = b"MIRU"
PROTOCOL_VERSION = 1
HEADER = struct.Struct("<4sBBH16sQIqqH")
TAG_BYTES = 16
NO_PLAY_TIME = -1
MAX_JOINTS = 256

REJECTION_REASONS = (
    "too_short",
    "bad_magic",
    "bad_version",
    "bad_length",
    "bad_tag",
    "bad_kind",
    "bad_flags",
    "joint_count",
    "non_finite",
    "bad_time",
)
ENCODE_REJECTIONS = ("joint_count", "out_of_range", "bad_time")
CONTROLLER_KEY_LABEL = b"mira-sim-command/1"  # versioned: a new derivation gets a new label
U32_MAX = 2**32 - 1
U64_MAX = 2**64 - 1
I64_MAX = 2**63 - 1


class EncodeError(ValueError):
    """A packet the codec will not encode; `rejection` says why (the field and its value)."""

    def __init__(self, rejection: Rejection) -> None:
        super().__init__(str(rejection))
        self.rejection = rejection


class PacketKind(IntEnum):
    FRAME = 1  # one source-rate joint target
    HOLD = 2  # hold the current pose
    ABORT = 3  # the response is aborted: stop at once, safely
    END = 4  # the response finished normally
    HEARTBEAT = 5  # liveness, no payload
    STATE = 6  # controller state (measured joint positions)
    MOVE_TO = 7  # minimum-jerk move to the joints, arriving at play_ns


CARRIES_JOINTS = frozenset({PacketKind.FRAME, PacketKind.STATE, PacketKind.MOVE_TO})


@dataclass(frozen=True, slots=True, eq=False)
class Packet:
    kind: PacketKind
    session_id: bytes  # 16 bytes (uuid.UUID(...).bytes)
    response_id: int
    seq: int
    emit_ns: int
    play_ns: int = NO_PLAY_TIME
    joints: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.float32))

    def __post_init__(self) -> None:
        if len(self.session_id) != 16:
            raise ValueError("session_id must be 16 bytes")
        object.__setattr__(self, "joints", np.ascontiguousarray(self.joints, dtype="<f4"))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Packet):
            return NotImplemented
        return (
            (self.kind, self.session_id, self.response_id, self.seq, self.emit_ns, self.play_ns)
            == (other.kind, other.session_id, other.response_id, other.seq, other.emit_ns, other.play_ns)
            and self.joints.shape == other.joints.shape
            and bool(np.array_equal(self.joints, other.joints, equal_nan=True))
        )


class UdpCodec:
    """Encodes and authenticates datagrams for one deployment key and one robot joint count."""

    def __init__(self, key: bytes, joint_count: int) -> None:
        if not 0 < joint_count <= MAX_JOINTS:
            raise ValueError(f"joint_count must be in 1..{MAX_JOINTS}")
        self._mac = hmac.new(key, digestmod=hashlib.sha256)
        self.joint_count = joint_count

    def _tag(self, body: bytes | memoryview) -> bytes:
        mac = self._mac.copy()
        mac.update(body)
        return mac.digest()[:TAG_BYTES]

    def check(self, packet: Packet) -> Rejection | None:
        """Why `packet` cannot be encoded, or None: every field fits its header slot and would be accepted."""
        expected = self.joint_count if packet.kind in CARRIES_JOINTS else 0
        if packet.joints.size != expected:
            return Rejection("joint_count", f"{packet.kind.name} carries {expected} joints, got {packet.joints.size}")
        if not 0 <= packet.response_id <= U64_MAX:
            return Rejection("out_of_range", f"response_id {packet.response_id} is not a u64")
        if not 0 <= packet.seq <= U32_MAX:
            return Rejection("out_of_range", f"seq {packet.seq} is not a u32")
        if not 0 <= packet.emit_ns <= I64_MAX:
            return Rejection("bad_time", f"emit_ns {packet.emit_ns} is not a monotonic time")
        if packet.play_ns != NO_PLAY_TIME and not 0 <= packet.play_ns <= I64_MAX:
            return Rejection("bad_time", f"play_ns {packet.play_ns} is neither a monotonic time nor NO_PLAY_TIME")
        return None  # non-finite joints encode (a buggy producer's bytes); every receiver rejects them

    def try_encode(self, packet: Packet) -> bytes | Rejection:
        """The datagram, or why not: what a service shell sends with, counting each rejection."""
        rejection = self.check(packet)
        return rejection if rejection is not None else self._encode(packet)

    def encode(self, packet: Packet) -> bytes:
        """The datagram; raises `EncodeError` (a ValueError) for a packet `check` rejects."""
        rejection = self.check(packet)
        if rejection is not None:
            raise EncodeError(rejection)
        return self._encode(packet)

    def _encode(self, packet: Packet) -> bytes:
        body = (
            HEADER.pack(
                MAGIC,
                PROTOCOL_VERSION,
                packet.kind,
                0,
                packet.session_id,
                packet.response_id,
                packet.seq,
                packet.emit_ns,
                packet.play_ns,
                packet.joints.size,
            )
            + packet.joints.tobytes()
        )
        return body + self._tag(body)

    def decode(self, data: bytes) -> Packet | Rejection:
        if len(data) < HEADER.size + TAG_BYTES:
            return Rejection("too_short", f"{len(data)} bytes")
        magic, version, kind, flags, session, response, seq, emit_ns, play_ns, count = HEADER.unpack_from(data)
        if magic != MAGIC:
            return Rejection("bad_magic", repr(magic))
        if version != PROTOCOL_VERSION:
            return Rejection("bad_version", f"version {version}, expected {PROTOCOL_VERSION}")
        if len(data) != HEADER.size + 4 * count + TAG_BYTES:
            return Rejection("bad_length", f"{len(data)} bytes for {count} joints")
        view = memoryview(data)
        if not hmac.compare_digest(self._tag(view[:-TAG_BYTES]), data[-TAG_BYTES:]):
            return Rejection("bad_tag")
        if kind not in PacketKind._value2member_map_:
            return Rejection("bad_kind", f"kind {kind}")
        packet_kind = PacketKind(kind)
        if flags != 0:
            return Rejection("bad_flags", f"flags {flags:#06x}")
        expected = self.joint_count if packet_kind in CARRIES_JOINTS else 0
        if count != expected:
            return Rejection("joint_count", f"{packet_kind.name} with {count} joints, expected {expected}")
        joints = np.frombuffer(data, dtype="<f4", count=count, offset=HEADER.size)
        if not np.isfinite(joints).all():
            return Rejection("non_finite", f"{int((~np.isfinite(joints)).sum())} non-finite joint values")
        if emit_ns < 0 or play_ns < NO_PLAY_TIME:
            return Rejection("bad_time", f"emit_ns {emit_ns}, play_ns {play_ns}: monotonic times are never negative")
        return Packet(packet_kind, session, response, seq, emit_ns, play_ns, joints.copy())


def controller_key(motion_key: bytes) -> bytes:
    """The bridge↔controller key: HMAC(motion key, label), so both ends derive it and no producer holds it."""
    return hmac.new(motion_key, CONTROLLER_KEY_LABEL, hashlib.sha256).digest()


def max_datagram_size(joint_count: int) -> int:
    return HEADER.size + 4 * joint_count + TAG_BYTES


class PacketSequencer:
    """Stamps a sender's packets with a sequence number per response: 1 for its first datagram, then +1.

    Per response, not per sender, so that a receiver can judge a response's first datagram too: its seq
    must be near 1 (`bridge.max_seq_jump`), which a forged seq of 2**32 - 1 is not. A sender keeps the
    counters of its `max_streams` most recent responses (a response older than that has long ended).
    """

    def __init__(self, max_streams: int = 4096) -> None:
        self.max_streams = max_streams
        self._next: OrderedDict[tuple[bytes, int], int] = OrderedDict()

    def packet(
        self,
        kind: PacketKind,
        session_id: bytes,
        response_id: int,
        emit_ns: int,
        play_ns: int = NO_PLAY_TIME,
        joints: np.ndarray | None = None,
    ) -> Packet:
        key = (session_id, response_id)
        seq = self._next.get(key, 0) + 1
        self._next[key] = seq
        self._next.move_to_end(key)
        while len(self._next) > self.max_streams:
            self._next.popitem(last=False)
        payload = np.zeros(0, dtype=np.float32) if joints is None else joints
        return Packet(kind, session_id, response_id, seq, emit_ns, play_ns, payload)
