"""The behavior core on a virtual clock: clip choice, frame timing, stop and replace."""

from __future__ import annotations

import itertools

import numpy as np

from mira_common.config import BehaviorConfig
from mira_common.protocol.base import ErrorMessage, new_session_id
from mira_common.protocol.behavior import BehaviorFinished, BehaviorStarted
from mira_common.robot import RobotDescription
from mira_common.udp import PacketKind
from services.behavior.clip import Clip
from services.behavior.core import BehaviorCore, ToBridge, ToCortex

MS = 1_000_000
SESSION = new_session_id()


def clip(robot: RobotDescription, name: str, family: str, frames: int = 30) -> Clip:
    q = np.repeat(robot.home[None], frames, axis=0)
    q[:, 4] += np.linspace(0, 0.2, frames)
    return Clip(name, family, 30, "test clip", q, (frames - 1) / 30)


def library(robot: RobotDescription) -> dict[str, tuple[Clip, ...]]:
    return {
        "nod": tuple(clip(robot, f"nod_{i}", "nod") for i in range(3)),
        "wave": (clip(robot, "wave_only", "wave", frames=10),),
    }


def packets(commands: list) -> list:
    return [c.packet for c in commands if isinstance(c, ToBridge)]


def messages(commands: list) -> list:
    return [c.message for c in commands if isinstance(c, ToCortex)]


def test_no_clip_repeats_immediately_and_the_choice_is_seeded(robot: RobotDescription) -> None:
    core = BehaviorCore(library(robot), BehaviorConfig(seed=1))
    names = [core.choose("nod").name for _ in range(50)]
    assert all(a != b for a, b in itertools.pairwise(names))
    assert len(set(names)) == 3
    again = BehaviorCore(library(robot), BehaviorConfig(seed=1))
    assert [again.choose("nod").name for _ in range(50)] == names
    assert {core.choose("wave").name for _ in range(3)} == {"wave_only"}  # a one-clip family still plays


def test_frames_leave_ahead_of_their_play_time_then_end(robot: RobotDescription) -> None:
    core = BehaviorCore(library(robot), BehaviorConfig(lead_s=0.15))
    now = 1_000 * MS
    [started] = messages(core.play("wave", SESSION, 4, now))
    assert isinstance(started, BehaviorStarted) and started.clip == "wave_only"
    sent = []
    finished = []
    for _ in range(200):
        now += 5 * MS
        commands = core.on_tick(now)
        for packet in packets(commands):
            if packet.kind is PacketKind.FRAME:
                assert 0 <= packet.play_ns - now <= 150 * MS  # never later than the lead, never in the past
            sent.append(packet)
        finished += messages(commands)
    frames = [p for p in sent if p.kind is PacketKind.FRAME]
    assert len(frames) == 10 and sent[-1].kind is PacketKind.END
    assert all(p.response_id == 4 for p in sent)
    assert [p.seq for p in sent] == sorted({p.seq for p in sent})
    gaps = np.diff([p.play_ns for p in frames])
    assert np.allclose(gaps, 1e9 / 30, atol=1)
    assert np.allclose(frames[-1].joints, library(robot)["wave"][0].frames[-1], atol=1e-6)
    assert [m.status for m in finished if isinstance(m, BehaviorFinished)] == ["completed"]


def test_stop_and_replace(robot: RobotDescription) -> None:
    core = BehaviorCore(library(robot), BehaviorConfig())
    now = 0
    core.play("nod", SESSION, 1, now)
    core.on_tick(now + 100 * MS)
    assert core.stop(SESSION, 2, now) == []  # not the playing response
    replaced = core.play("wave", SESSION, 2, now + 200 * MS)
    statuses = [m.status for m in messages(replaced) if isinstance(m, BehaviorFinished)]
    assert statuses == ["stopped"] and packets(replaced)[0].kind is PacketKind.END
    stopped = core.stop(SESSION, 2, now + 300 * MS)
    assert [m.status for m in messages(stopped)] == ["stopped"]
    assert core.on_tick(now + 400 * MS) == []


def test_unknown_cue_is_an_error_message(robot: RobotDescription) -> None:
    core = BehaviorCore(library(robot), BehaviorConfig())
    [error] = messages(core.play("moonwalk", SESSION, 1, 0))
    assert isinstance(error, ErrorMessage) and error.code == "unknown_cue" and "nod" in error.message
    assert not core.playing


def test_listen_holds_its_attentive_pose_until_stopped_then_returns(robot: RobotDescription) -> None:
    lean = clip(robot, "listen_lean", "listen", frames=31)
    lean.frames[:, 4] = robot.home[4] + 0.2 * np.sin(np.linspace(0, np.pi, 31))  # out and back: peak at frame 15
    core = BehaviorCore({"listen": (lean,)}, BehaviorConfig(hold_families=("listen",)))
    now = 0
    core.play("listen", SESSION, 1, now)
    sent = []
    for _ in range(400):  # 2 s of the user speaking: far longer than the clip
        now += 5 * MS
        sent += packets(core.on_tick(now))
    assert len(sent) == 16 and np.allclose(sent[-1].joints, lean.frames[15], atol=1e-6)  # holding at the peak
    assert core.stop(SESSION, 1, now) == []  # releases the hold: the clip goes on, back to neutral
    finished = []
    for _ in range(200):
        now += 5 * MS
        commands = core.on_tick(now)
        sent += packets(commands)
        finished += messages(commands)
    frames = [p for p in sent if p.kind is PacketKind.FRAME]
    assert len(frames) == 31 and np.allclose(frames[-1].joints, lean.frames[-1], atol=1e-6)
    assert frames[16].play_ns - now < 0 and frames[16].play_ns > frames[15].play_ns
    assert [m.status for m in finished if isinstance(m, BehaviorFinished)] == ["completed"]


def test_after_a_clock_crash_the_playing_clip_ends_as_failed(robot: RobotDescription) -> None:
    core = BehaviorCore(library(robot), BehaviorConfig())
    assert core.fail(0) == []  # nothing playing: nothing to end
    core.play("nod", SESSION, 1, 0)
    core.on_tick(100 * MS)
    failed = core.fail(150 * MS)
    assert [m.status for m in messages(failed) if isinstance(m, BehaviorFinished)] == ["failed"]
    assert packets(failed)[0].kind is PacketKind.END and not core.playing
    assert packets(core.play("wave", SESSION, 2, 200 * MS) + core.on_tick(300 * MS))  # the next clip plays


def test_only_the_connection_that_asked_for_a_clip_may_stop_it(robot: RobotDescription) -> None:
    core = BehaviorCore(library(robot), BehaviorConfig())
    core.play("nod", SESSION, 1, 0, owner=1)
    refused = messages(core.stop(SESSION, 1, 10 * MS, owner=2))
    assert [m.code for m in refused if isinstance(m, ErrorMessage)] == ["not_owner"]
    assert core.playing and core.counters["stop_not_owner"] == 1  # it plays on
    assert [m.status for m in messages(core.stop(SESSION, 1, 20 * MS, owner=1))] == ["stopped"]


def test_another_connection_cannot_replace_a_sessions_clip_and_each_hears_only_its_own(robot: RobotDescription) -> None:
    """Probe (issue 32): any peer's play replaced the clip a session's CORTEX had asked for, and every peer heard
    every clip's events."""
    core = BehaviorCore(library(robot), BehaviorConfig())
    [started] = core.play("nod", SESSION, 1, 0, owner=1)
    assert isinstance(started, ToCortex) and started.connection == 1
    [refused] = core.play("wave", SESSION, 2, 10 * MS, owner=2)
    assert refused.connection == 2 and isinstance(refused.message, ErrorMessage)
    assert refused.message.code == "not_owner" and refused.message.response_id == 2
    assert core.playing["s1"].response_id == 1 and core.counters["play_not_owner"] == 1
    own = core.play("wave", SESSION, 2, 20 * MS, owner=1)  # the owner's newer response replaces its own clip
    assert [(c.connection, type(c.message)) for c in own if isinstance(c, ToCortex)] == [
        (1, BehaviorFinished),
        (1, BehaviorStarted),
    ]
    other_session = core.play("nod", new_session_id(), 1, 30 * MS, owner=2)  # one robot: the newest session's plays
    assert [c.connection for c in other_session if isinstance(c, ToCortex)] == [1, 2]  # each told of its own clip
    finished = [c for c in core.on_tick(10**10) if isinstance(c, ToCortex)]
    assert [c.connection for c in finished] == [2]


def test_a_clip_stops_when_its_owners_connection_closes(robot: RobotDescription) -> None:
    core = BehaviorCore(library(robot), BehaviorConfig(hold_families=("nod",)))
    core.play("nod", SESSION, 1, 0, owner=1)  # held until stopped: nobody would release it
    assert core.disconnect(2, 10 * MS) == [] and core.playing  # another connection's close: nothing
    closed = core.disconnect(1, 20 * MS)
    assert [p.kind for p in packets(closed)] == [PacketKind.END] and not core.playing
    assert [m.status for m in messages(closed)] == ["stopped"] and core.counters["stopped_owner_gone"] == 1
    assert packets(core.play("wave", SESSION, 2, 30 * MS, owner=3) + core.on_tick(200 * MS))  # a new peer plays


def test_each_robot_plays_its_own_clip_to_its_own_bridge(robot: RobotDescription) -> None:
    core = BehaviorCore(library(robot), BehaviorConfig(lead_s=0.0), robots=("a", "b"))
    other = new_session_id()
    core.play("wave", SESSION, 1, 0, owner=1, robot="b")
    core.play("nod", other, 1, 0, owner=2)  # no robot named: the first one
    assert set(core.playing) == {"a", "b"}  # neither play replaced the other robot's clip
    sent = [c for c in core.on_tick(200 * MS) if isinstance(c, ToBridge)]
    by_robot = {c.robot: {p.session_id for p in packets([c])} for c in sent}
    assert by_robot == {"a": {bytes.fromhex(other)}, "b": {bytes.fromhex(SESSION)}}
    [finished] = messages(core.stop(SESSION, 1, 300 * MS, owner=1))
    assert isinstance(finished, BehaviorFinished) and set(core.playing) == {"a"}


def test_a_play_for_an_unknown_robot_is_refused_and_counted(robot: RobotDescription) -> None:
    core = BehaviorCore(library(robot), BehaviorConfig(), robots=("a",))
    [refused] = core.play("wave", SESSION, 1, 0, owner=3, robot="elsewhere")
    assert isinstance(refused, ToCortex) and refused.connection == 3
    assert isinstance(refused.message, ErrorMessage) and refused.message.code == "unknown_robot"
    assert not core.playing and core.counters["unknown_robot"] == 1 and core.on_tick(MS) == []
