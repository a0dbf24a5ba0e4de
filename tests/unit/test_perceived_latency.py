"""Voice-to-voice and voice-to-motion on synthetic client records and traces (no stack)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from mira.bench.e2e import rows_by_label
from mira.bench.perceived import (
    Answered,
    answered,
    last_voiced_sample,
    motion_after_sound_ms,
    voice_to_motion_ms,
    voice_to_voice_ms,
)
from mira.client import Playback, Streamed
from mira_common.tracing import EventName, TraceEvent, WindowSummary

RATE = 16_000
FRAME = 320  # 20 ms
SID = "a" * 32


def utterance(voiced_s: float, silence_s: float = 1.0, amplitude: float = 0.3) -> np.ndarray:
    t = np.arange(round(voiced_s * RATE)) / RATE
    voice = amplitude * np.sin(2 * np.pi * 220 * t)
    return np.concatenate([voice, np.zeros(round(silence_s * RATE))]).astype(np.float32)


def streamed(samples: np.ndarray, start_s: float) -> Streamed:
    frames = -(-len(samples) // FRAME)
    return Streamed(samples, RATE, FRAME, tuple(start_s + k * FRAME / RATE for k in range(frames)))


def start(t: float, response_id: int, continuation: bool = False) -> tuple[float, dict[str, Any]]:
    return t, {"type": "response_start", "response_id": response_id, "continuation": continuation}


def test_the_last_voiced_sample_is_the_end_of_the_voice_not_of_the_audio() -> None:
    samples = utterance(0.5)
    last = last_voiced_sample(samples, RATE)
    assert last is not None and 0.5 * RATE - 40 <= last < 0.5 * RATE  # the sine's last loud sample
    assert last_voiced_sample(np.zeros(RATE, np.float32), RATE) is None
    assert last_voiced_sample(np.zeros(0, np.float32), RATE) is None


def test_a_quiet_tail_counts_down_to_40_db_below_the_loudest_window() -> None:
    audible = np.concatenate([utterance(0.5, 0.0), utterance(0.2, 1.0, amplitude=0.3 * 10 ** (-35 / 20))])
    inaudible = np.concatenate([utterance(0.5, 0.0), utterance(0.2, 1.0, amplitude=0.3 * 10 ** (-50 / 20))])
    assert last_voiced_sample(audible, RATE) > 0.65 * RATE
    assert last_voiced_sample(inaudible, RATE) < 0.5 * RATE


def test_each_utterance_pairs_with_the_first_new_reply_before_the_next_utterance() -> None:
    question, remark, stop = utterance(0.5), utterance(0.4), utterance(0.2)
    sent = [streamed(question, 10.0), streamed(remark, 20.0), streamed(stop, 30.0)]
    events = [
        start(12.0, 1),
        start(13.0, 2),  # not the first after the question
        (21.0, {"type": "decision", "decision": "IGNORE"}),
        start(22.0, 3, continuation=True),  # the remark was ignored: the answer continues, no reply of its own
        (31.0, {"type": "tts_stop", "response_id": 3}),  # the stop command: no reply
    ]
    [turn] = answered(sent, events)
    assert turn.response_id == 1
    # The sine's last loud sample is in the frame holding sample 8000 - 1, sent 24 frames after the first.
    assert turn.voice_end_s == pytest.approx(10.0 + 24 * FRAME / RATE)


def test_voice_to_voice_ends_when_the_playhead_starts_the_reply() -> None:
    turns = [Answered(10.0, 1), Answered(20.0, 2), Answered(30.0, 3)]
    playback = {
        1: Playback(received_s=2.0, started=10.85),
        2: Playback(received_s=0.0, started=20.5),  # stopped before any audio came: never heard
    }  # response 3 sent no audio at all
    assert voice_to_voice_ms(turns, playback) == [pytest.approx(850.0)]


def test_voice_to_motion_ends_when_the_controller_plays_the_replys_first_frame() -> None:
    turns = [Answered(10.0, 1), Answered(20.0, 2)]
    events = [
        TraceEvent(
            name=EventName.FIRST_MOTION_PLAYED, t_ns=11_200_000_000, service="sim", session_id=SID, response_id=1
        ),
        TraceEvent(
            name=EventName.FIRST_MOTION_UDP, t_ns=20_100_000_000, service="rosco", session_id=SID, response_id=2
        ),
    ]  # response 2's motion was sent but never played
    assert voice_to_motion_ms(turns, events) == [pytest.approx(1200.0)]


def test_json_rows_map_each_label_to_its_percentiles_and_count() -> None:
    rows = [
        WindowSummary("Voice-to-voice", "w", "g", 9, 850.0, 1200.0),
        WindowSummary("Emission RTF", "w", "g", 4, 0.3, 0.4, "x"),
        WindowSummary("Motion halted", "w", "g", 0, None, None),
    ]
    assert rows_by_label(rows) == {
        "Voice-to-voice": {"p50_ms": 850.0, "p90_ms": 1200.0, "n": 9},
        "Emission RTF": {"p50": 0.3, "p90": 0.4, "n": 4},
        "Motion halted": {"p50_ms": None, "p90_ms": None, "n": 0},
    }


def test_the_playhead_says_when_an_audio_instant_was_heard_after_a_gap() -> None:
    playback = Playback(received_s=2.0, started=10.0)
    # 1 s played, then 0.5 s waiting for audio that had not come, then the next second.
    playback.playhead = [(10.0, 0.0), (10.5, 0.5), (11.0, 1.0), (11.5, 1.0), (12.0, 1.5), (12.5, 2.0)]
    assert playback.played_at(0.0) == 10.0
    assert playback.played_at(0.25) == pytest.approx(10.25)
    assert playback.played_at(1.25) == pytest.approx(11.75)  # not 11.25: the gap came before it
    assert playback.played_at(2.5) is None


def test_motion_after_sound_is_the_first_frame_played_after_the_first_audio_heard() -> None:
    turns = [Answered(10.0, 1), Answered(20.0, 2)]
    playback = {1: Playback(received_s=2.0, started=10.85), 2: Playback(received_s=1.0, started=20.9)}
    events = [
        TraceEvent(
            name=EventName.FIRST_MOTION_PLAYED, t_ns=10_950_000_000, service="sim", session_id=SID, response_id=1
        )
    ]  # response 2 never moved
    assert motion_after_sound_ms(turns, playback, events) == [pytest.approx(100.0)]
