"""The bridge's session gate: only the open (session_id, response_id) moves the robot; closed responses stay closed."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mira_common.protocol.bridge import MotionKind
from mira_common.rejection import Rejection
from mira_common.udp import Packet, PacketKind
from services.bridge.session_gate import SessionGate

S1, S2 = bytes(16), bytes(range(16))
Q = np.zeros(32, dtype=np.float32)


def frame(response: int, seq: int, session: bytes = S1, kind: PacketKind = PacketKind.FRAME) -> Packet:
    joints = Q if kind is PacketKind.FRAME else np.zeros(0)
    return Packet(kind, session, response, seq, 0, -1, joints)


def reason(result: Packet | Rejection) -> str:
    return result.reason if isinstance(result, Rejection) else "accepted"


def test_only_the_open_response_is_admitted_in_order() -> None:
    gate = SessionGate()
    assert reason(gate.admit(frame(1, 0))) == "not_active"
    assert gate.open(S1, 1, MotionKind.SPEAK).ok
    assert reason(gate.admit(frame(1, 0))) == "accepted"
    assert reason(gate.admit(frame(1, 0))) == "duplicate"
    assert reason(gate.admit(frame(1, 2))) == "accepted"
    assert reason(gate.admit(frame(1, 1))) == "out_of_order"
    assert reason(gate.admit(frame(2, 3))) == "not_active"
    assert reason(gate.admit(frame(1, 4, session=S2))) == "not_active"
    assert reason(gate.admit(frame(1, 5, kind=PacketKind.MOVE_TO))) == "unexpected_kind"
    assert gate.accepted == 2
    assert sum(gate.rejected.values()) == 6


def test_abort_invalidates_at_once_and_forever() -> None:
    gate = SessionGate()
    gate.open(S1, 3, MotionKind.SPEAK)
    result = gate.abort(S1, 3)
    assert result.ok and result.closed is not None and result.closed.response_id == 3
    for seq in range(100):
        assert reason(gate.admit(frame(3, 10 + seq))) == "stale_response"
    assert gate.rejected["stale_response"] == 100
    assert not gate.open(S1, 3, MotionKind.SPEAK).ok  # a closed response cannot be reopened
    assert not gate.open(S1, 2, MotionKind.SPEAK).ok  # nor an older one


def test_abort_that_overtakes_its_open_still_wins() -> None:
    gate = SessionGate()
    assert gate.abort(S1, 5).ok
    assert not gate.open(S1, 5, MotionKind.BEHAVIOR).ok
    assert reason(gate.admit(frame(5, 0))) == "stale_response"
    assert gate.open(S1, 6, MotionKind.BEHAVIOR).ok


def test_opening_a_new_response_ends_the_previous_one() -> None:
    gate = SessionGate()
    gate.open(S1, 1, MotionKind.SPEAK)
    result = gate.open(S1, 2, MotionKind.BEHAVIOR)
    assert result.closed is not None and result.closed.response_id == 1
    assert reason(gate.admit(frame(1, 9))) == "stale_response"
    assert reason(gate.admit(frame(2, 0))) == "accepted"


def test_pause_resume_and_end_of_stream() -> None:
    gate = SessionGate()
    gate.open(S1, 1, MotionKind.SPEAK)
    assert gate.pause(S1, 1, paused=True).ok
    assert reason(gate.admit(frame(1, 0))) == "paused"
    assert gate.pause(S1, 1, paused=False).ok
    assert reason(gate.admit(frame(1, 1))) == "accepted"
    assert reason(gate.admit(frame(1, 2, kind=PacketKind.END))) == "accepted"
    assert reason(gate.admit(frame(1, 3))) == "after_end"
    assert not gate.pause(S1, 9, paused=True).ok
    assert gate.end(S1, 1).ok and gate.active is None


def test_floors_are_bounded() -> None:
    gate = SessionGate(max_sessions=4)
    for i in range(10):
        gate.abort(bytes([i]) * 16, 1)
    assert len(gate._floors) == 4


@given(
    st.lists(
        st.tuples(
            st.sampled_from(["open", "end", "abort", "pause", "resume", "frame"]),
            st.integers(1, 4),
            st.integers(0, 6),
        ),
        max_size=60,
    )
)
def test_no_frame_of_a_closed_response_is_ever_admitted(ops: list[tuple[str, int, int]]) -> None:
    gate = SessionGate()
    closed: set[int] = set()
    for op, response, seq in ops:
        if op == "open":
            result = gate.open(S1, response, MotionKind.SPEAK)
            if result.closed is not None:
                closed.add(result.closed.response_id)
        elif op in ("end", "abort"):
            if getattr(gate, op)(S1, response).ok:
                closed.add(response)
        elif op in ("pause", "resume"):
            gate.pause(S1, response, paused=op == "pause")
        else:
            verdict = gate.admit(frame(response, seq))
            if not isinstance(verdict, Rejection):
                assert response > max(closed, default=0), "admitted a frame of a closed (or older) response"
                assert gate.active is not None and gate.active.response_id == response
    assert gate.accepted + sum(gate.rejected.values()) == sum(op == "frame" for op, _, _ in ops)


@pytest.mark.parametrize("kind", [MotionKind.SPEAK, MotionKind.BEHAVIOR])
def test_active_response_records_its_kind(kind: MotionKind) -> None:
    gate = SessionGate()
    gate.open(S2, 1, kind)
    assert gate.active is not None and gate.active.kind is kind


# --- plausible floors and sequence numbers (issue 32) ---------------------------------------------------


def test_a_sequence_number_far_ahead_is_rejected_not_adopted() -> None:
    """Probe: one signed frame with seq 2³²−1 made every later frame of the producer `out_of_order`."""
    gate = SessionGate(max_seq_jump=100)
    gate.open(S1, 1, MotionKind.SPEAK)
    assert [reason(gate.admit(frame(1, seq))) for seq in (1, 2)] == ["accepted", "accepted"]
    assert reason(gate.admit(frame(1, 2**32 - 1))) == "seq_jump"
    assert reason(gate.admit(frame(1, 103))) == "seq_jump"  # the window is counted from the last accepted
    assert [reason(gate.admit(frame(1, seq))) for seq in (3, 102)] == ["accepted", "accepted"]
    assert gate.rejected["seq_jump"] == 2


def test_the_first_datagram_of_a_response_is_judged_from_zero() -> None:
    gate = SessionGate(max_seq_jump=100)
    gate.open(S1, 1, MotionKind.SPEAK)
    assert reason(gate.admit(frame(1, 2**32 - 1))) == "seq_jump"
    assert reason(gate.admit(frame(1, 1))) == "accepted"


def test_an_abort_far_beyond_the_session_cannot_raise_its_floor() -> None:
    """Probe: `bridge_abort` with response_id 2⁶⁴−1 froze the live response and refused every later one."""
    gate = SessionGate(max_response_id_jump=1000)
    assert gate.open(S1, 3, MotionKind.SPEAK).ok
    result = gate.abort(S1, 2**64 - 1)
    assert not result.ok and "implausible" in result.reason
    assert gate.rejected_control["implausible_response_id"] == 1
    assert reason(gate.admit(frame(3, 1))) == "accepted"  # the live response plays on
    assert gate.floor(S1) == -1
    assert gate.open(S1, 4, MotionKind.SPEAK).ok  # and the next one opens
    assert gate.abort(S1, 1004).ok  # within the window of the newest response (4): invalidated in advance
    assert not gate.open(S1, 2010, MotionKind.SPEAK).ok  # beyond the window of the floor (1004)
    assert gate.open(S1, 2004, MotionKind.SPEAK).ok


def test_a_new_session_starts_within_the_window() -> None:
    gate = SessionGate(max_response_id_jump=1000)
    assert not gate.open(S2, 5000, MotionKind.SPEAK).ok
    assert not gate.abort(S2, 5000).ok
    assert gate.floor(S2) == -1 and gate.active is None
    assert gate.open(S2, 1, MotionKind.SPEAK).ok


@given(
    st.lists(
        st.tuples(
            st.sampled_from(["open", "end", "abort", "frame"]),
            st.one_of(st.integers(1, 6), st.integers(10**6, 2**64 - 1)),
            st.one_of(st.integers(0, 20), st.integers(10**6, 2**32 - 1)),
        ),
        max_size=60,
    )
)
def test_implausible_ids_never_move_a_floor_or_a_sequence(ops: list[tuple[str, int, int]]) -> None:
    gate = SessionGate(max_response_id_jump=1000, max_seq_jump=1000)
    for op, response, seq in ops:
        if op == "open":
            gate.open(S1, response, MotionKind.SPEAK)
        elif op in ("end", "abort"):
            getattr(gate, op)(S1, response)
        else:
            gate.admit(frame(response, seq))
        assert gate.floor(S1) <= 6
        assert gate.active is None or (gate.active.response_id <= 6 and gate.active.last_seq <= 20)


def test_only_the_connection_that_opened_a_response_may_end_abort_or_pause_it() -> None:
    gate = SessionGate()
    assert gate.open(S1, 1, MotionKind.SPEAK, owner=7).ok
    for command in (lambda o: gate.pause(S1, 1, True, o), lambda o: gate.end(S1, 1, o), lambda o: gate.abort(S1, 1, o)):
        refused = command(8)
        assert not refused.ok and refused.refused == "not_owner" and refused.closed is None
    assert gate.is_active(S1, 1) and gate.active is not None and not gate.active.paused
    assert gate.rejected_control["not_owner"] == 3
    assert gate.pause(S1, 1, True, 7).ok and gate.abort(S1, 1, 7).closed is not None


def test_another_connection_cannot_replace_a_sessions_open_response() -> None:
    """Probe (issue 32): a `bridge_open` from any connection replaced the response another had open."""
    gate = SessionGate()
    assert gate.open(S1, 1, MotionKind.SPEAK, owner=7).ok
    for response_id in (1, 2):
        refused = gate.open(S1, response_id, MotionKind.SPEAK, owner=8)
        assert not refused.ok and refused.refused == "not_owner" and refused.closed is None
    assert gate.is_active(S1, 1) and gate.active is not None and gate.active.owner == 7
    assert reason(gate.admit(frame(1, 1))) == "accepted"  # its frames still pass
    barge_in = gate.open(S1, 2, MotionKind.SPEAK, owner=7)  # the owner's newer response preempts its own
    assert barge_in.ok and barge_in.closed is not None and barge_in.closed.response_id == 1
    other_session = gate.open(S2, 1, MotionKind.SPEAK, owner=8)  # one robot: the session that spoke last moves it
    assert other_session.ok and gate.is_active(S2, 1)


def test_a_closed_connection_releases_its_response_and_a_reconnected_owner_opens_the_next() -> None:
    gate = SessionGate()
    gate.open(S1, 3, MotionKind.SPEAK, owner=7)
    assert gate.release(8) is None and gate.is_active(S1, 3)  # not its response
    released = gate.release(7)
    assert released is not None and released.response_id == 3 and gate.active is None
    assert reason(gate.admit(frame(3, 1))) == "stale_response"  # like an abort: it never plays again
    assert gate.open(S1, 4, MotionKind.SPEAK, owner=9).ok  # CORTEX's new link
