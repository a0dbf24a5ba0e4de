"""The UDP datagram codec: round trips, and no random or mutated datagram is ever accepted or crashes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mira_common.rejection import Rejection
from mira_common.udp import (
    CARRIES_JOINTS,
    HEADER,
    REJECTION_REASONS,
    TAG_BYTES,
    Packet,
    PacketKind,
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
        emit_ns=draw(st.integers(-(2**63), 2**63 - 1)),
        play_ns=draw(st.integers(-(2**63), 2**63 - 1)),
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
