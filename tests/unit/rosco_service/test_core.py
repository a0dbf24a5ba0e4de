"""The ROSCO server's core on a virtual clock: pacing, play times, settle and END, abort semantics."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from mira_common.config import load_config
from mira_common.protocol.audio_frame import AudioFrame
from mira_common.protocol.base import ErrorMessage
from mira_common.protocol.rosco import CoSpeechAbort, CoSpeechAudioEnd, CoSpeechClock, CoSpeechClosed, CoSpeechOpen
from mira_common.udp import PacketKind, UdpCodec
from models.rosco.features import StreamingFeatureExtractor
from models.rosco.rhpc import RecedingHorizon
from services.rosco.core import Command, RoscoCore, ToBridge, ToCortex
from tests.unit.rosco.test_rhpc import CONFIG, NQ, decode, sampler

SESSION = "ab" * 16
RATE = 16_000
FPS = 30.0
config = load_config()


def new_core(robots: tuple[str, ...] = ("s1",)) -> RoscoCore:
    def horizon(session_id: str, response_id: int) -> RecedingHorizon:
        return RecedingHorizon(
            sampler, decode, config.rhpc, CONFIG.motion_dim, CONFIG.audio_dim, np.zeros(NQ), response_id
        )

    return RoscoCore(
        horizon,
        StreamingFeatureExtractor,
        FPS,
        RATE,
        max_lead_s=1.0,
        deadline_margin_s=0.05,
        max_clock_ahead_s=config.rosco.max_clock_ahead_s,
        max_clock_behind_s=config.rosco.max_clock_behind_s,
        robots=robots,
    )


def run(core: RoscoCore, now_ns: int) -> list[Command]:
    """One scheduling round: denoise whatever is due (in one batch), as the shell would."""
    due, commands = core.due(now_ns)
    if due:
        windows = [sampler(d.request.prefix, d.request.audio, d.request.generator) for d in due]
        commands += core.on_windows(list(zip(due, windows, strict=True)), now_ns, now_ns + 5_000_000)
    return commands


def frames(commands: list[Command], kind: PacketKind = PacketKind.FRAME) -> list:
    return [c.packet for c in commands if isinstance(c, ToBridge) and c.packet.kind is kind]


def open_session(core: RoscoCore, response_id: int, start_ns: int) -> None:
    ids = {"session_id": SESSION, "response_id": response_id}
    core.on_control(CoSpeechOpen(**ids, sample_rate_hz=RATE), 1, 0)
    core.on_control(CoSpeechClock(**ids, audio_start_ns=start_ns), 1, 0)


def stream(core: RoscoCore, response_id: int, seconds: float, until_s: float, end: bool = True) -> list[Command]:
    """The response's audio arrives at once (TTS runs far ahead of playback); the scheduler runs every 20 ms."""
    audio = np.random.default_rng(response_id).normal(0, 0.1, int(seconds * RATE)).astype(np.float32)
    commands: list[Command] = []
    for index, start in enumerate(range(0, len(audio), 1600)):
        commands += core.on_audio(AudioFrame.from_samples(audio[start : start + 1600], RATE, response_id, index), 1, 0)
    if end:
        commands += core.on_control(CoSpeechAudioEnd(session_id=SESSION, response_id=response_id), 1, 0)
    for tick in range(int(until_s / 0.02)):
        commands += run(core, tick * 20_000_000)
    return commands


def test_frames_are_contiguous_on_the_audio_clock_paced_ahead_of_playback_then_settle_and_end() -> None:
    core = new_core()
    start_ns = 200_000_000
    open_session(core, 1, start_ns)
    commands = stream(core, 1, seconds=3.0, until_s=5.0)
    sent = frames(commands)
    play = np.array([p.play_ns for p in sent])
    assert np.allclose(np.diff(play), 1e9 / FPS, atol=1)  # one frame every 1/30 s, no gaps
    assert play[0] == start_ns
    commits = -(-91 // 15)  # 3 s of audio = 91 feature frames
    assert len(sent) == commits * 15 + config.rosco.settle_frames
    assert len(frames(commands, PacketKind.END)) == 1
    closed = [c.message for c in commands if isinstance(c, ToCortex) and isinstance(c.message, CoSpeechClosed)]
    assert [m.status for m in closed] == ["completed"]
    # Paced: no generated frame was sent more than max_lead_s (+ one commit) ahead of its play time.
    emit = np.array([p.emit_ns for p in sent])
    generated = slice(0, commits * 15)
    assert (play - emit)[generated].max() <= 1.0e9 + 15 / FPS * 1e9
    assert core.counters["deadline_missed"] == 0


def test_abort_discards_windows_in_flight_and_a_new_response_starts_from_zero() -> None:
    core = new_core()
    open_session(core, 1, 0)
    stream(core, 1, seconds=2.0, until_s=0.3, end=False)
    now_ns = 300_000_000
    while not (due := core.due(now_ns)[0]):
        now_ns += 20_000_000
    core.on_control(CoSpeechAbort(session_id=SESSION, response_id=1), 1, now_ns + 1)
    late = core.on_windows([(d, sampler(d.request.prefix, d.request.audio, d.request.generator)) for d in due], 0, 0)
    assert frames(late) == [] and core.counters["discarded_after_abort"] == 1
    assert core.on_audio(AudioFrame.from_samples(np.zeros(1600, np.float32), RATE, 1, 99), 1, 0) == []
    open_session(core, 2, 1_000_000_000)
    assert torch.equal(core.sessions[(SESSION, 2)].horizon.prefix, torch.zeros(10, CONFIG.motion_dim))


def test_a_newer_response_on_the_connection_supersedes_the_older() -> None:
    core = new_core()
    open_session(core, 1, 0)
    commands = core.on_control(CoSpeechOpen(session_id=SESSION, response_id=2, sample_rate_hz=RATE), 1, 0)
    closed = [c.message for c in commands if isinstance(c, ToCortex) and isinstance(c.message, CoSpeechClosed)]
    assert [(m.response_id, m.status) for m in closed] == [(1, "aborted")]
    assert list(core.sessions) == [(SESSION, 2)]


def test_another_connection_cannot_open_a_response_of_a_session_that_has_one_open() -> None:
    """Probe (issue 32): a second connection's open must not take a session's co-speech from its CORTEX link; the
    session's next response opens once the link that owned it has closed (a reconnected CORTEX)."""
    core = new_core()
    open_session(core, 1, 0)  # on connection 1
    for response_id in (1, 2):  # the same response, or the session's next one
        open_it = CoSpeechOpen(session_id=SESSION, response_id=response_id, sample_rate_hz=RATE)
        [refused] = core.on_control(open_it, 2, 0)
        assert refused.connection == 2 and isinstance(refused.message, ErrorMessage)
        assert refused.message.code == "not_owner" and refused.message.response_id == response_id
    assert list(core.sessions) == [(SESSION, 1)] and core.sessions[(SESSION, 1)].connection == 1
    assert core.counters["not_owner_cospeech_open"] == 2
    other = core.on_control(CoSpeechOpen(session_id="cd" * 16, response_id=1, sample_rate_hz=RATE), 2, 0)
    assert [type(c.message).__name__ for c in other if isinstance(c, ToCortex)] == ["CoSpeechOpened"]  # its own
    core.on_disconnect(1, 0)
    reopened = core.on_control(CoSpeechOpen(session_id=SESSION, response_id=2, sample_rate_hz=RATE), 3, 0)
    assert [type(c.message).__name__ for c in reopened if isinstance(c, ToCortex)] == ["CoSpeechOpened"]


# --- bounded inputs (issue 32) ----------------------------------------------------------------------


@pytest.mark.parametrize("start_ns", [2**63 - 1, 10**18, -(10**19)])
def test_an_audio_clock_far_from_now_is_refused_and_the_next_one_is_taken(start_ns: int) -> None:
    """Probe: a clock beyond int64 (from played_ms = 1e13) killed the scheduler on struct.error, unwatched."""
    core = new_core()
    ids = {"session_id": SESSION, "response_id": 1}
    core.on_control(CoSpeechOpen(**ids, sample_rate_hz=RATE), 1, 0)
    clock = CoSpeechClock.model_construct(**ids, audio_start_ns=start_ns)  # as if the protocol had let it through
    [refused] = core.on_control(clock, 1, 5 * 10**9)
    assert isinstance(refused, ToCortex) and isinstance(refused.message, ErrorMessage)
    assert refused.message.code == "bad_clock" and refused.message.response_id == 1
    assert core.counters["bad_clock"] == 1
    assert frames(stream(core, 1, seconds=1.0, until_s=0.5, end=False)) == []  # no clock adopted: nothing due
    assert core.on_control(CoSpeechClock(**ids, audio_start_ns=200_000_000), 1, 0) == []
    commands = core.on_control(CoSpeechAudioEnd(**ids), 1, 0)
    for tick in range(150):
        commands += run(core, tick * 20_000_000)
    sent = frames(commands)
    assert len(sent) == 3 * 15 + config.rosco.settle_frames and sent[0].play_ns == 200_000_000  # 1 s: 31 frames
    codec = UdpCodec(b"unit-test-key", NQ)
    assert all(codec.decode(codec.encode(packet)) == packet for packet in sent)


def test_after_a_scheduler_crash_every_open_session_is_closed_as_failed_and_new_ones_start_clean() -> None:
    core = new_core()
    open_session(core, 1, 200_000_000)
    commands = core.fail_all("the scheduler crashed: error: argument out of range", 10**9)
    [closed] = [c.message for c in commands if isinstance(c, ToCortex)]
    assert isinstance(closed, CoSpeechClosed) and closed.status == "failed" and "crashed" in closed.reason
    assert core.sessions == {} and core.counters["sessions_failed_by_crash"] == 1
    open_session(core, 2, 200_000_000)
    assert frames(stream(core, 2, seconds=1.0, until_s=3.0))  # the next response moves


def test_a_response_moves_the_robot_its_open_names_and_an_unknown_robot_is_refused() -> None:
    core = new_core(robots=("a", "b"))
    ids = {"session_id": SESSION, "response_id": 1}
    [refused] = core.on_control(CoSpeechOpen(**ids, sample_rate_hz=RATE, robot="c"), 1, 0)
    assert isinstance(refused, ToCortex) and isinstance(refused.message, ErrorMessage)
    assert refused.message.code == "unknown_robot" and not core.sessions and core.counters["unknown_robot"] == 1
    core.on_control(CoSpeechOpen(**ids, sample_rate_hz=RATE, robot="b"), 1, 0)
    core.on_control(CoSpeechClock(**ids, audio_start_ns=200_000_000), 1, 0)
    sent = [c for c in stream(core, 1, seconds=1.0, until_s=3.0) if isinstance(c, ToBridge)]
    assert sent and {c.robot for c in sent} == {"b"}
    core.on_control(CoSpeechOpen(session_id=SESSION, response_id=2, sample_rate_hz=RATE), 1, 0)
    assert core.sessions[(SESSION, 2)].robot == "a"  # none named: the first robot
