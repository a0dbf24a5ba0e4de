"""The audio front end: VAD segmentation, the echo guard, and what goes to ASR."""

from __future__ import annotations

import numpy as np
import pytest

from mira_common.config import load_config
from services.cortex.echo import EchoGuard, best_correlation
from services.cortex.events import SpeechContinues, SpeechEnded, SpeechStarted
from services.cortex.listener import JudgeTurn, Listener, Transcribe
from services.cortex.segmenter import Closed, Opened, Paused, VadSegmenter

RATE = 16_000
CONFIG = load_config(turn={"detector": "silence"})  # a fixed silence ends each utterance
JUDGED = load_config()  # an end-of-turn model is asked at each pause
rng = np.random.default_rng(0)


class EnergyVad:
    """A VoiceActivityDetector for tests: speech probability from chunk loudness."""

    name = "energy"
    chunk_samples = 512

    def probability(self, chunk: np.ndarray) -> float:
        if len(chunk) != self.chunk_samples:
            raise ValueError("wrong chunk length")
        return float(np.clip((20 * np.log10(np.sqrt(np.mean(chunk**2)) + 1e-9) + 50) / 30, 0, 1))

    def reset(self) -> None:
        pass


def voice(seconds: float, level: float = 0.1, f0_hz: float = 140.0) -> np.ndarray:
    """A voiced, speech-like signal: a jittered harmonic tone with syllable-rate amplitude modulation."""
    t = np.arange(round(seconds * RATE)) / RATE
    f0 = f0_hz + 20 * np.sin(2 * np.pi * 0.7 * t) + rng.normal(0, 2, len(t)).cumsum() / 200
    phase = 2 * np.pi * np.cumsum(f0) / RATE
    tone = sum(np.sin(k * phase) / k for k in range(1, 8))
    return (level * tone * (0.6 + 0.4 * np.sin(2 * np.pi * 4 * t) ** 2)).astype(np.float32)


def silence(seconds: float) -> np.ndarray:
    return np.zeros(round(seconds * RATE), dtype=np.float32)


def listen(listener: Listener, audio: np.ndarray, start: float = 0.0) -> list:
    outputs = []
    for i in range(0, len(audio), 320):  # 20 ms client frames
        frame = audio[i : i + 320]
        outputs += listener.feed(frame, start + (i + len(frame)) / RATE)
    return outputs


def test_segmenter_needs_stabilization_and_a_long_enough_silence() -> None:
    segmenter = VadSegmenter(CONFIG.vad, 0.032)
    probabilities = [0.9] + [0.1] * 20 + [0.9] * 10 + [0.4] * 5 + [0.1] * 12
    events = [(i, e) for i, p in enumerate(probabilities) for e in segmenter.push(p, i * 0.032)]
    opened = [(i, e) for i, e in events if isinstance(e, Opened)]
    closed = [(i, e) for i, e in events if isinstance(e, Closed)]
    assert [i for i, _ in opened] == [22]  # a single speech chunk is not an utterance; two are (64 ms)
    assert opened[0][1].speech_from_s == pytest.approx(21 * 0.032)
    assert [i for i, _ in closed] == [45]  # 0.4 is above end_threshold; 10 silent chunks (320 ms) close
    assert closed[0][1].speech_until_s == pytest.approx(36 * 0.032)


def test_an_utterance_goes_to_asr_with_pre_roll_partials_and_a_final() -> None:
    listener = Listener(CONFIG, EnergyVad(), EchoGuard(CONFIG.echo, RATE))
    outputs = listen(listener, np.concatenate([silence(1.0), voice(1.6), silence(0.6)]))
    kinds = [type(o) for o in outputs]
    assert kinds.count(SpeechStarted) == 1 and kinds.count(SpeechEnded) == 1
    start = next(o for o in outputs if isinstance(o, SpeechStarted))
    assert start.audio_ms == pytest.approx(1000, abs=40)
    transcripts = [o for o in outputs if isinstance(o, Transcribe)]
    # Every 500 ms of audio, once more when the voice pauses, then the final one.
    assert [t.final for t in transcripts] == [False, False, False, False, True]
    assert transcripts[-2].voiced_until_s == transcripts[-1].voiced_until_s  # the pause's decode can be final
    assert transcripts[-1].voiced_until_s == pytest.approx(1.0 + 1.6, abs=0.04)
    final = transcripts[-1].audio
    expected_s = CONFIG.vad.pre_roll_ms / 1000 + 1.6 + CONFIG.vad.min_silence_ms / 1000  # pre-roll, speech, silence
    assert len(final) / RATE == pytest.approx(expected_s, abs=0.05)
    assert kinds.index(SpeechEnded) < kinds.index(Transcribe, kinds.index(SpeechEnded))
    assert SpeechContinues in kinds


def test_the_speech_so_far_is_decoded_at_once_when_asked_and_only_for_the_open_utterance() -> None:
    listener = Listener(CONFIG, EnergyVad(), EchoGuard(CONFIG.echo, RATE))
    listen(listener, np.concatenate([silence(1.0), voice(0.5)]))
    ((now,),) = [listener.transcribe_now(1)]
    assert isinstance(now, Transcribe) and not now.final and now.utterance_id == 1
    assert len(now.audio) / RATE == pytest.approx(CONFIG.vad.pre_roll_ms / 1000 + 0.5, abs=0.07)
    assert listener.transcribe_now(2) == []  # not the open one
    listen(listener, silence(0.8), start=1.5)
    assert listener.transcribe_now(1) == []  # closed since


def test_speech_at_the_very_start_of_the_stream_gets_silence_for_its_pre_roll() -> None:
    listener = Listener(CONFIG, EnergyVad(), EchoGuard(CONFIG.echo, RATE))
    speech = voice(1.2)
    final = [o for o in listen(listener, np.concatenate([speech, silence(0.6)])) if isinstance(o, Transcribe)][-1]
    lead_in = round(CONFIG.vad.pre_roll_ms / 1000 * RATE)
    assert not final.audio[:lead_in].any()  # what whisper would have heard before the speech, had there been time
    np.testing.assert_array_equal(final.audio[lead_in : lead_in + RATE], speech[:RATE])


def test_the_robots_own_voice_is_not_speech_but_a_person_over_it_is() -> None:
    guard = EchoGuard(CONFIG.echo, RATE)
    listener = Listener(CONFIG, EnergyVad(), guard)
    robot = voice(3.0, level=0.3)
    guard.played(robot, starts_at=0.0)
    echo = 0.4 * np.concatenate([silence(0.12), robot])[: len(robot)]  # the room: 120 ms later, attenuated
    outputs = listen(listener, echo)
    assert not any(isinstance(o, SpeechStarted) for o in outputs)
    assert listener.counters["echo_chunks"] > 50

    person = voice(1.5, level=0.15, f0_hz=230.0)  # another voice, about as loud as the echo, over it
    mixed = echo.copy()
    mixed[RATE : RATE + len(person)] += person
    guard_2 = EchoGuard(CONFIG.echo, RATE)
    guard_2.played(robot, starts_at=10.0)
    barge_in = Listener(CONFIG, EnergyVad(), guard_2)
    assert any(isinstance(o, SpeechStarted) for o in listen(barge_in, mixed, start=10.0))


def test_echo_between_a_persons_words_is_not_voice_the_gate_counts() -> None:
    guard = EchoGuard(CONFIG.echo, RATE)
    robot = voice(3.0, level=0.3)
    guard.played(robot, starts_at=10.0)
    mic = 0.4 * np.concatenate([silence(0.12), robot])[: len(robot)]  # the robot's echo throughout
    for start in (1.0, 1.5):  # the person: two 0.3 s words, the robot's echo alone in the 0.2 s between them
        mic[round(start * RATE) : round((start + 0.3) * RATE)] += voice(0.3, level=0.15, f0_hz=230.0)
    listener = Listener(CONFIG, EnergyVad(), guard)
    outputs = listen(listener, mic, start=10.0)
    voiced = [o.voiced_ms for o in outputs if isinstance(o, SpeechStarted | SpeechContinues)]
    assert sum(isinstance(o, SpeechStarted) for o in outputs) == 1  # one utterance: the echo gap is a pause
    assert voiced[-1] == pytest.approx(600, abs=3 * 32)  # the two words, not the 800 ms from onset to the end


def test_after_a_stop_the_reference_no_longer_explains_the_microphone() -> None:
    guard = EchoGuard(CONFIG.echo, RATE)
    robot = voice(2.0, 0.3)
    guard.played(robot, starts_at=0.0)
    chunk = robot[RATE : RATE + 512]
    assert guard.is_echo(chunk, captured_until=(RATE + 512) / RATE)
    guard.stop(at=0.5)
    assert not guard.is_echo(chunk, captured_until=(RATE + 512) / RATE)


def test_best_correlation_finds_a_delayed_copy() -> None:
    reference = rng.normal(size=4000).astype(np.float32)
    assert best_correlation(reference[1234:1746] * 0.2, reference) == pytest.approx(1.0, abs=1e-3)
    assert best_correlation(rng.normal(size=512).astype(np.float32), reference) < 0.3


def test_the_silence_that_ends_a_filler_does_not_count_as_speech() -> None:
    listener = Listener(CONFIG, EnergyVad(), EchoGuard(CONFIG.echo, RATE))
    outputs = listen(listener, np.concatenate([silence(0.5), voice(0.3), silence(0.8)]), start=0.0)
    starts = [i for i, o in enumerate(outputs) if isinstance(o, SpeechStarted)]
    continues = [o for o in outputs[starts[0] :] if isinstance(o, SpeechContinues)]
    assert len(continues) <= round(0.3 / 0.032)  # voiced chunks only, not the 320 ms that close it
    # The gate measures on the audio clock: the voiced time the listener reports is the filler's own.
    start = outputs[starts[0]]
    assert isinstance(start, SpeechStarted) and start.voiced_ms > 0
    assert continues[-1].voiced_ms == pytest.approx(300, abs=2 * 32)


def test_speech_positions_are_the_audio_clocks_however_late_the_audio_is_fed() -> None:
    audio = np.concatenate([silence(0.5), voice(0.3), silence(0.8)])
    on_time = listen(Listener(CONFIG, EnergyVad(), EchoGuard(CONFIG.echo, RATE)), audio)
    late = Listener(CONFIG, EnergyVad(), EchoGuard(CONFIG.echo, RATE))
    stalled = []
    for i in range(0, len(audio), 320):  # each 20 ms frame handled 100 ms after the last: a stalled loop
        stalled += late.feed(audio[i : i + 320], 10.0 + i / 320 * 0.1)
    positions = [(type(o).__name__, getattr(o, "voiced_ms", None)) for o in on_time if not isinstance(o, Transcribe)]
    assert positions == [
        (type(o).__name__, getattr(o, "voiced_ms", None)) for o in stalled if not isinstance(o, Transcribe)
    ]


# --- end of turn by the end-of-turn model -------------------------------------------------------------


def test_a_pause_asks_the_model_and_only_the_longest_silence_closes_unasked() -> None:
    turn = JUDGED.turn
    segmenter = VadSegmenter(JUDGED.vad, 0.032, turn.pause_ms / 1000, turn.max_silence_ms / 1000)
    probabilities = [0.9] * 10 + [0.1] * 8 + [0.9] * 5 + [0.1] * 40
    events = [(i, e) for i, p in enumerate(probabilities) for e in segmenter.push(p, i * 0.032)]
    paused = [(i, e) for i, e in events if isinstance(e, Paused)]
    closed = [i for i, e in events if isinstance(e, Closed)]
    # 6 silent chunks are 192 ms: each pause is reported once, at its sixth silent chunk.
    assert [i for i, _ in paused] == [15, 28]
    assert [e.voiced_until_s for _, e in paused] == pytest.approx([10 * 0.032, 23 * 0.032])
    assert closed == [23 + round(turn.max_silence_ms / 32) - 1]  # 1.2 s of silence, unasked


def judged_listener() -> tuple[Listener, list]:
    listener = Listener(JUDGED, EnergyVad(), EchoGuard(JUDGED.echo, RATE))
    return listener, listen(listener, np.concatenate([silence(1.0), voice(1.6), silence(0.5)]))


def test_a_complete_verdict_ends_the_turn_at_the_pause() -> None:
    listener, outputs = judged_listener()
    asks = [o for o in outputs if isinstance(o, JudgeTurn)]
    assert len(asks) == 1 and not any(isinstance(o, SpeechEnded) for o in outputs)
    ask = asks[0]
    assert ask.voiced_until_s == pytest.approx(2.6, abs=0.04)
    assert len(ask.audio) / RATE == pytest.approx(JUDGED.vad.pre_roll_ms / 1000 + 1.6 + 0.192, abs=0.04)
    pause_decode = [o for o in outputs if isinstance(o, Transcribe)][-1]
    ended = listener.judged(ask.utterance_id, ask.voiced_until_s, complete=True)
    assert [type(o) for o in ended] == [SpeechEnded, Transcribe]
    assert ended[1].final and ended[1].voiced_until_s == pause_decode.voiced_until_s  # the pause decode serves
    assert listener.counters["turn_complete"] == 1
    assert listener.judged(ask.utterance_id, ask.voiced_until_s, True) == []  # already ended: stale


def test_an_incomplete_verdict_waits_for_more_speech() -> None:
    listener, outputs = judged_listener()
    ask = next(o for o in outputs if isinstance(o, JudgeTurn))
    assert listener.judged(ask.utterance_id, ask.voiced_until_s, complete=False) == []
    assert listener.counters["turn_incomplete"] == 1
    more = listen(listener, np.concatenate([voice(0.8), silence(0.3)]), start=3.1)
    assert not any(isinstance(o, SpeechEnded) for o in more)  # the same utterance goes on
    second = [o for o in more if isinstance(o, JudgeTurn)]
    assert len(second) == 1 and second[0].utterance_id == ask.utterance_id
    # A verdict on the first pause, arriving after the speech resumed, is stale.
    assert listener.judged(ask.utterance_id, ask.voiced_until_s, True) == []
    assert listener.counters["turn_verdict_stale"] == 1
    # Nobody answers: 1.2 s of silence ends it anyway.
    rest = listen(listener, silence(1.0), start=4.2)
    assert [type(o) for o in rest[-2:]] == [SpeechEnded, Transcribe] and rest[-1].final


def test_an_utterance_left_open_when_the_audio_stops_ends_after_the_longest_silence() -> None:
    listener = Listener(JUDGED, EnergyVad(), EchoGuard(JUDGED.echo, RATE))
    outputs = listen(listener, np.concatenate([silence(0.5), voice(1.0)]))  # the client stops mid-speech
    assert not any(isinstance(o, SpeechEnded) for o in outputs)
    fed_until = 1.5
    assert listener.idle(fed_until + JUDGED.turn.max_silence_ms / 1000 - 0.1) == []
    ended = listener.idle(fed_until + JUDGED.turn.max_silence_ms / 1000 + 0.01)
    assert [type(o) for o in ended] == [SpeechEnded, Transcribe] and ended[1].final
    assert listener.idle(fed_until + 10) == []  # nothing open any more
