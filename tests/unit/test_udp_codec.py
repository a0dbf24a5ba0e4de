"""The UDP datagram codec: round trips, and no random or mutated datagram is ever accepted or crashes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mira_common.rejection import Rejection
from mira_common.udp import (
    CARRIES_JOINTS,
    ENCODE_REJECTIONS,
    HEADER,
    REJECTION_REASONS,
    TAG_BYTES,
    EncodeError,
    Packet,
    PacketKind,
    PacketSequencer,
    UdpCodec,
)

KEY = b"test-deployment-key"
JOINTS = 32
CODEC = UdpCodec(KEY, JOINTS)

finite_f32 = st.floats(allow_nan=False, allow_infinity=False, width=32)


@st.composite
def packets(draw: st.DrawFn) -> Packet:
    kind = draw(st.sampled_from(list(PacketKind)))
    count = JOINTS if kind in CARRIES_JOINTS else 0
    joints = np.array(draw(st.lists(finite_f32, min_size=count, max_size=count)), dtype=np.float32)
    return Packet(
        kind=kind,
        session_id=draw(st.binary(min_size=16, max_size=16)),
        response_id=draw(st.integers(0, 2**64 - 1)),
        seq=draw(st.integers(0, 2**32 - 1)),
        emit_ns=draw(st.integers(0, 2**63 - 1)),
        play_ns=draw(st.one_of(st.just(-1), st.integers(0, 2**63 - 1))),  # a time, or NO_PLAY_TIME
        joints=joints,
    )


def assert_rejected(result: Packet | Rejection) -> Rejection:
    assert isinstance(result, Rejection), f"accepted a bad datagram: {result}"
    assert result.reason in REJECTION_REASONS
    return result


@given(packets())
def test_round_trip(packet: Packet) -> None:
    data = CODEC.encode(packet)
    assert len(data) == HEADER.size + 4 * packet.joints.size + TAG_BYTES
    assert CODEC.decode(data) == packet


@given(st.binary(max_size=400))
def test_random_bytes_are_rejected(data: bytes) -> None:
    assert_rejected(CODEC.decode(data))


@given(packets(), st.data())
@settings(max_examples=300)
def test_any_mutation_is_rejected(packet: Packet, data: st.DataObject) -> None:
    encoded = bytearray(CODEC.encode(packet))
    index = data.draw(st.integers(0, len(encoded) - 1))
    flip = data.draw(st.integers(1, 255))
    encoded[index] ^= flip
    assert_rejected(CODEC.decode(bytes(encoded)))


@given(packets(), st.data())
def test_truncation_and_extension_are_rejected(packet: Packet, data: st.DataObject) -> None:
    encoded = CODEC.encode(packet)
    cut = data.draw(st.integers(0, len(encoded) - 1))
    assert_rejected(CODEC.decode(encoded[:cut]))
    extra = data.draw(st.binary(min_size=1, max_size=64))
    assert_rejected(CODEC.decode(encoded + extra))


@given(packets())
def test_other_key_is_rejected_as_bad_tag(packet: Packet) -> None:
    forged = UdpCodec(b"another-key-entirely", JOINTS).encode(packet)
    assert assert_rejected(CODEC.decode(forged)).reason == "bad_tag"


def _resign(body: bytes) -> bytes:
    """Authentic tag over a crafted body: what a sender holding the key but sending nonsense produces."""
    return body + CODEC._tag(body)


def _body(kind: int = PacketKind.FRAME, flags: int = 0, values: np.ndarray | None = None) -> bytes:
    joints = np.zeros(JOINTS, dtype="<f4") if values is None else values.astype("<f4")
    header = HEADER.pack(b"MIRU", 1, kind, flags, bytes(16), 1, 1, 0, -1, joints.size)
    return header + joints.tobytes()


@pytest.mark.parametrize(
    ("body", "reason"),
    [
        (_body(kind=9), "bad_kind"),
        (_body(flags=1), "bad_flags"),
        (_body(values=np.zeros(JOINTS - 1)), "joint_count"),
        (_body(kind=PacketKind.ABORT), "joint_count"),
        (_body(values=np.r_[np.zeros(JOINTS - 1), np.nan]), "non_finite"),
        (_body(values=np.r_[np.inf, np.zeros(JOINTS - 1)]), "non_finite"),
    ],
)
def test_authentic_but_invalid_content_is_rejected_with_reason(body: bytes, reason: str) -> None:
    assert assert_rejected(CODEC.decode(_resign(body))).reason == reason


def test_version_and_magic_reasons() -> None:
    good = bytearray(CODEC.encode(Packet(PacketKind.HEARTBEAT, bytes(16), 0, 0, 0)))
    bad_magic, bad_version = bytearray(good), bytearray(good)
    bad_magic[0:4] = b"XXXX"
    bad_version[4] = 2
    assert assert_rejected(CODEC.decode(bytes(bad_magic))).reason == "bad_magic"
    assert assert_rejected(CODEC.decode(bytes(bad_version))).reason == "bad_version"


def test_encoder_refuses_wrong_joint_count() -> None:
    with pytest.raises(ValueError, match="carries 32 joints"):
        CODEC.encode(Packet(PacketKind.FRAME, bytes(16), 1, 1, 0, joints=np.zeros(3)))


# --- bounded values (issue 32) ----------------------------------------------------------------------

any_int = st.one_of(st.integers(-(2**70), 2**70), st.sampled_from([-(2**63) - 1, -2, -1, 0, 2**32, 2**63, 2**64]))


@given(packets(), any_int, st.sampled_from(["response_id", "seq", "emit_ns", "play_ns"]))
def test_try_encode_never_raises_and_what_it_encodes_decodes_to_itself(packet: Packet, value: int, name: str) -> None:
    fields = {f: getattr(packet, f) for f in ("kind", "session_id", "response_id", "seq", "emit_ns", "play_ns")}
    candidate = Packet(**{**fields, name: value}, joints=packet.joints)  # type: ignore[arg-type]
    result = CODEC.try_encode(candidate)
    if isinstance(result, Rejection):
        assert result.reason in ENCODE_REJECTIONS
        with pytest.raises(EncodeError):
            CODEC.encode(candidate)
    else:
        assert CODEC.decode(result) == candidate


@pytest.mark.parametrize(
    ("field", "value", "reason"),
    [
        ("seq", 2**32, "out_of_range"),
        ("seq", -1, "out_of_range"),
        ("response_id", 2**64, "out_of_range"),
        ("play_ns", 2**63, "bad_time"),  # int64 max + 1: what the bridge made of play_ns = int64 max
        ("play_ns", -2, "bad_time"),
        ("emit_ns", -1, "bad_time"),
    ],
)
def test_the_encoder_rejects_what_its_header_cannot_hold_instead_of_raising_struct_error(
    field: str, value: int, reason: str
) -> None:
    fields = {"kind": PacketKind.HEARTBEAT, "session_id": bytes(16), "response_id": 1, "seq": 1, "emit_ns": 0}
    packet = Packet(**{**fields, field: value})  # type: ignore[arg-type]
    result = CODEC.try_encode(packet)
    assert isinstance(result, Rejection) and result.reason == reason
    with pytest.raises(EncodeError, match=field):
        CODEC.encode(packet)


def test_non_finite_joints_encode_as_a_buggy_producer_sends_them_and_are_rejected_on_receipt() -> None:
    joints = np.r_[np.zeros(JOINTS - 1), np.nan]
    data = CODEC.try_encode(Packet(PacketKind.FRAME, bytes(16), 1, 1, 0, joints=joints))
    assert isinstance(data, bytes) and assert_rejected(CODEC.decode(data)).reason == "non_finite"


@pytest.mark.parametrize(("emit_ns", "play_ns"), [(-1, -1), (0, -2), (0, -(2**63))])
def test_authentic_datagrams_with_impossible_times_are_rejected(emit_ns: int, play_ns: int) -> None:
    header = HEADER.pack(b"MIRU", 1, PacketKind.HEARTBEAT, 0, bytes(16), 1, 1, emit_ns, play_ns, 0)
    assert assert_rejected(CODEC.decode(_resign(header))).reason == "bad_time"


def test_a_sender_numbers_each_response_from_one() -> None:
    sequencer = PacketSequencer(max_streams=2)
    a, b, c = bytes(16), bytes(range(16)), bytes([7]) * 16
    assert [sequencer.packet(PacketKind.FRAME, a, 1, 0).seq for _ in range(3)] == [1, 2, 3]
    assert sequencer.packet(PacketKind.END, a, 2, 0).seq == 1  # a new response: numbered from 1
    assert sequencer.packet(PacketKind.END, b, 1, 0).seq == 1
    assert sequencer.packet(PacketKind.FRAME, a, 2, 0).seq == 2
    sequencer.packet(PacketKind.FRAME, c, 1, 0)
    assert len(sequencer._next) == 2  # memory stays bounded: the oldest stream is forgotten
