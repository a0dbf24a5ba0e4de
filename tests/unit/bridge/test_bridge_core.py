"""The bridge core on a virtual clock: what reaches the controller, and when."""

from __future__ import annotations

import numpy as np

from mira_common.config import BridgeConfig
from mira_common.protocol.base import new_session_id, session_id_bytes
from mira_common.protocol.bridge import BridgeAbort, BridgeAck, BridgeEnd, BridgeEvent, BridgeOpen, MotionKind
from mira_common.robot import RobotDescription
from mira_common.udp import NO_PLAY_TIME, Packet, PacketKind, UdpCodec
from services.bridge.core import BridgeCore, ToCortex, ToSim, Trace

KEY = b"unit-test-key"
MS = 1_000_000
SOURCE_NS = round(1e9 / 30)


class Rig:
    def __init__(self, robot: RobotDescription) -> None:
        self.robot = robot
        self.codec = UdpCodec(KEY, robot.nq)
        self.core = BridgeCore(robot, BridgeConfig(), self.codec, 30.0)
        self.session = new_session_id()
        self.now = 10_000 * MS
        self.seq = 0
        self.state_seq = 0

    def control(self, message: object, owner: int = 0) -> list:
        return self.core.on_control(message, self.now, owner)  # type: ignore[arg-type]

    def open(self, response_id: int = 1, owner: int = 0) -> list:
        message = BridgeOpen(session_id=self.session, response_id=response_id, kind=MotionKind.SPEAK)
        return self.control(message, owner)

    def frame(self, q: np.ndarray, response_id: int = 1, play_ns: int = NO_PLAY_TIME) -> list:
        self.seq += 1
        packet = Packet(PacketKind.FRAME, session_id_bytes(self.session), response_id, self.seq, self.now, play_ns, q)
        return self.core.on_motion(self.codec.encode(packet), self.now)

    def state(self, q: np.ndarray) -> list:
        self.state_seq += 1
        packet = Packet(PacketKind.STATE, bytes(16), 0, self.state_seq, self.now, NO_PLAY_TIME, q)
        return self.core.on_state(self.codec.encode(packet), self.now)


def to_sim(commands: list) -> list[Packet]:
    return [c.packet for c in commands if isinstance(c, ToSim)]


def events(commands: list) -> list[str]:
    return [c.message.event for c in commands if isinstance(c, ToCortex) and isinstance(c.message, BridgeEvent)]


def nudged(robot: RobotDescription, delta: float) -> np.ndarray:
    q = robot.home.copy()
    q[22] += delta  # right elbow
    return q


def test_a_response_fades_in_from_the_measured_pose_on_its_audio_clock(robot: RobotDescription) -> None:
    rig = Rig(robot)
    acks = [c.message for c in rig.open() if isinstance(c, ToCortex)]
    assert isinstance(acks[0], BridgeAck) and acks[0].ok
    play0 = rig.now + 40 * MS
    target = nudged(robot, 0.3)
    first = rig.frame(target, play_ns=play0)
    [frame0] = to_sim(first)
    assert frame0.kind is PacketKind.FRAME and frame0.play_ns == play0  # on time: no separate move first
    assert np.allclose(frame0.joints, robot.home, atol=1e-6)  # the fade starts where the robot is
    assert "motion_started" in events(first)
    plays, elbow = [frame0.play_ns], [float(frame0.joints[22])]
    for k in range(1, 30):  # 1 s of frames; the fade lasts move_to_s (0.3 s)
        rig.now += SOURCE_NS
        [frame] = to_sim(rig.frame(target, play_ns=play0 + k * SOURCE_NS))
        plays.append(frame.play_ns)
        elbow.append(float(frame.joints[22]))
    assert plays == [play0 + k * SOURCE_NS for k in range(30)]  # every frame with its audio
    assert np.all(np.diff(elbow) >= -1e-6)  # a monotone fade, no jump
    fade = round(rig.core.config.move_to_s * 30)
    assert elbow[fade // 2] < target[22] - 0.05 and np.allclose(elbow[fade + 1 :], target[22], atol=1e-5)


def test_late_frames_are_delayed_then_catch_up_with_their_audio_clock(robot: RobotDescription) -> None:
    rig = Rig(robot)
    rig.open()
    play0 = rig.now - 200 * MS  # the first frame arrives 200 ms after its audio began
    [first] = to_sim(rig.frame(robot.home, play_ns=play0))
    delay = first.play_ns - play0
    assert delay >= 200 * MS and rig.core.counters["late_frames"] == 1
    catch_up = rig.core.config.sync_catch_up
    plays = [first.play_ns]
    for k in range(1, 150):  # 5 s of frames, committed ahead of time as ROSCO does
        [later] = to_sim(rig.frame(nudged(robot, 0.01), play_ns=play0 + k * SOURCE_NS))
        plays.append(later.play_ns)
    spacing = np.diff(plays)
    assert plays[1] == play0 + SOURCE_NS + delay - int(catch_up * SOURCE_NS)  # behind, catching up
    assert spacing.min() >= (1 - catch_up) * SOURCE_NS - 1  # never faster than the catch-up rate
    assert plays[-1] == play0 + 149 * SOURCE_NS  # back on the audio clock


def test_only_the_open_response_reaches_the_controller(robot: RobotDescription) -> None:
    rig = Rig(robot)
    assert to_sim(rig.frame(robot.home)) == []
    rig.open(response_id=2)
    assert to_sim(rig.frame(robot.home, response_id=1)) == []
    assert rig.core.counters["rejected_stale_response"] + rig.core.counters["rejected_not_active"] == 2
    assert rig.core.codec.decode(b"junk").reason == "too_short"
    assert rig.core.on_motion(b"junk", rig.now) == []
    assert rig.core.counters["rejected_too_short"] == 1


def test_abort_halts_and_rejects_everything_after(robot: RobotDescription) -> None:
    rig = Rig(robot)
    rig.open()
    for k in range(5):
        rig.frame(nudged(robot, 0.01 * k))
        rig.now += SOURCE_NS
    rig.state(nudged(robot, 0.0))
    commands = rig.control(BridgeAbort(session_id=rig.session, response_id=1))
    assert [p.kind for p in to_sim(commands)] == [PacketKind.ABORT]
    assert {c.name for c in commands if isinstance(c, Trace)} == {"abort_cmd_received", "hold_started"}
    for _ in range(20):
        assert to_sim(rig.frame(nudged(robot, 0.2))) == []
    assert rig.core.counters["stale_rejected"] == 20
    # Still moving after the abort: not halted yet; then slower than the threshold: halted, once.
    rig.now += 10 * MS
    assert events(rig.state(nudged(robot, 0.01))) == []
    rig.now += 10 * MS
    assert events(rig.state(nudged(robot, 0.0101))) == ["motion_halted"]
    rig.now += 10 * MS
    assert events(rig.state(nudged(robot, 0.0101))) == []


def test_opening_a_new_response_aborts_the_previous_one_at_the_controller(robot: RobotDescription) -> None:
    rig = Rig(robot)
    rig.open(response_id=1)
    rig.frame(nudged(robot, 0.02))
    commands = rig.open(response_id=2)
    [abort] = to_sim(commands)
    assert abort.kind is PacketKind.ABORT and abort.response_id == 1


def test_an_unsafe_first_frame_is_refused_and_nothing_moves(robot: RobotDescription) -> None:
    rig = Rig(robot)
    rig.open()
    crossed = robot.home.copy()
    crossed[[6, 19]] = [1.2, -1.2]
    crossed[[9, 22]] = [2.2, 2.2]
    commands = rig.frame(crossed)
    moves = to_sim(commands)
    if moves:  # the projector may move the target to a safe pose instead of refusing
        assert moves[0].kind is PacketKind.FRAME and rig.core.projector.transition_is_safe(robot.home, moves[0].joints)
    else:
        assert events(commands) == ["fallback_hold"]
        assert rig.core.counters["transition_refused"] == 1


def test_late_frames_are_moved_later_and_starvation_and_finish_are_reported(robot: RobotDescription) -> None:
    rig = Rig(robot)
    rig.open()
    rig.frame(robot.home)
    rig.now += SOURCE_NS
    [late] = to_sim(rig.frame(nudged(robot, 0.01), play_ns=rig.now - 500 * MS))
    assert late.play_ns >= rig.now + int(rig.core.config.min_lead_s * 1e9)  # moved later, never into the past
    assert rig.core.counters["late_frames"] == 1
    rig.now += SOURCE_NS
    [next_frame] = to_sim(rig.frame(nudged(robot, 0.012), play_ns=rig.now - 500 * MS))
    catch_up = int(rig.core.config.sync_catch_up * SOURCE_NS)
    assert next_frame.play_ns == late.play_ns + SOURCE_NS - catch_up  # delayed, then catching up with the clock
    rig.now = next_frame.play_ns + 2 * SOURCE_NS
    rig.core.on_tick(rig.now)
    assert rig.core.counters["starved"] == 1
    rig.frame(nudged(robot, 0.02))
    end = rig.control(BridgeEnd(session_id=rig.session, response_id=1))
    assert [p.kind for p in to_sim(end)] == [PacketKind.END]
    rig.now += 200 * MS
    assert events(rig.core.on_tick(rig.now)) == ["motion_finished"]
    assert rig.core.counters["starved"] == 1


# --- bounded inputs (issue 32) ----------------------------------------------------------------------


def test_a_play_time_beyond_the_window_is_rejected_and_the_response_plays_on(robot: RobotDescription) -> None:
    """Probe: play_ns = int64 max raised struct.error in the UDP callback and killed the response's motion."""
    rig = Rig(robot)
    rig.now = 7200 * 10**9  # two hours after boot
    rig.open()
    for bad in (2**63 - 1, rig.now + 3600 * 10**9, rig.now - 3600 * 10**9):
        assert rig.frame(robot.home, play_ns=bad) == []
    assert rig.core.counters["rejected_implausible_play_time"] == 3
    play0 = rig.now + 40 * MS
    for k in range(3):  # the response's own frames still reach the controller, on its clock
        [packet] = to_sim(rig.frame(robot.home, play_ns=play0 + k * SOURCE_NS))
        assert packet.play_ns == play0 + k * SOURCE_NS
        assert rig.codec.decode(rig.codec.encode(packet)) == packet


def test_an_implausible_abort_is_refused_and_counted(robot: RobotDescription) -> None:
    rig = Rig(robot)
    rig.open()
    [ack] = [c.message for c in rig.control(BridgeAbort(session_id=rig.session, response_id=2**64 - 1))
             if isinstance(c, ToCortex)]  # fmt: skip
    assert isinstance(ack, BridgeAck) and not ack.ok and "implausible" in ack.reason
    assert rig.core.counters["control_implausible_response_id"] == 1
    assert to_sim(rig.frame(robot.home))  # the live response is not frozen


def test_a_command_the_codec_cannot_encode_is_counted_not_raised(robot: RobotDescription) -> None:
    rig = Rig(robot)
    packet = Packet(PacketKind.HOLD, bytes(16), 1, 2**32, rig.now)
    assert isinstance(rig.core.encode_for_sim(packet), type(None))
    assert rig.core.counters["unsendable_out_of_range"] == 1


# --- ownership (issue 32) ---------------------------------------------------------------------------


def to_cortex(commands: list) -> list[ToCortex]:
    return [c for c in commands if isinstance(c, ToCortex)]


def test_a_responses_events_go_to_its_owner_and_acks_to_the_sender(robot: RobotDescription) -> None:
    """Probe (issue 32): the bridge broadcast every response's events to every control connection."""
    rig = Rig(robot)
    [ack] = to_cortex(rig.open(owner=4))
    assert ack.owner is None  # an ack: to the connection that sent the command
    [started] = to_cortex(rig.frame(robot.home))
    assert isinstance(started.message, BridgeEvent) and started.message.event == "motion_started"
    assert started.owner == 4
    refused = rig.open(response_id=2, owner=5)
    [refusal] = to_cortex(refused)
    assert isinstance(refusal.message, BridgeAck) and not refusal.message.ok and refusal.owner is None
    assert to_sim(refused) == [] and rig.core.counters["control_not_owner"] == 1
    rig.now += SOURCE_NS
    assert to_sim(rig.frame(robot.home))  # the owner's response plays on
    rig.control(BridgeEnd(session_id=rig.session, response_id=1), owner=4)
    rig.now += 500 * MS
    assert [c.owner for c in to_cortex(rig.core.on_tick(rig.now))] == [4]  # motion_finished, to the owner only


def test_a_response_halts_when_its_owners_connection_closes(robot: RobotDescription) -> None:
    rig = Rig(robot)
    rig.open(owner=4)
    rig.frame(nudged(robot, 0.02))
    assert rig.core.on_disconnect(5, rig.now) == []  # another connection: nothing changes
    halted = rig.core.on_disconnect(4, rig.now)
    assert [p.kind for p in to_sim(halted)] == [PacketKind.ABORT] and rig.core.counters["aborted_owner_gone"] == 1
    assert to_sim(rig.frame(nudged(robot, 0.03))) == []  # nothing of it plays any more
    [reopened] = to_cortex(rig.open(response_id=2, owner=6))  # CORTEX's reconnected link
    assert isinstance(reopened.message, BridgeAck) and reopened.message.ok
