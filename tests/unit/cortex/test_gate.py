"""The Fast Interruption Gate on a virtual clock, with VAD reporting every voiced 32 ms chunk."""

from __future__ import annotations

import pytest

from mira_common.config import load_config
from services.cortex.gate import EarlyAbort, InterruptionGate

CHUNK = 0.032  # silero-vad chunk at 16 kHz
THRESHOLD = load_config().interruption.threshold_ms / 1000


def speak(gate: InterruptionGate, start: float, duration: float, handled_every: float = CHUNK) -> list[EarlyAbort]:
    """The user speaks for `duration` seconds of audio from `start`, each chunk handled `handled_every`
    seconds after the previous one (the chunk length in real time); returns every time the gate fired."""
    fired = [gate.on_speech_start(start, start, now=start)]
    audio, now = start, start
    while audio + CHUNK <= start + duration + 1e-9:
        audio, now = audio + CHUNK, now + handled_every
        fired.append(gate.on_speech(audio, now))
    gate.on_speech_end()
    return [f for f in fired if f is not None]


def playing_gate() -> InterruptionGate:
    gate = InterruptionGate(THRESHOLD)
    gate.on_playback(True, 0.0)
    return gate


def test_the_paper_threshold_is_450_ms() -> None:
    assert pytest.approx(0.45) == THRESHOLD


def test_sustained_speech_during_playback_fires_once_at_the_threshold() -> None:
    gate = playing_gate()
    [abort] = speak(gate, start=1.0, duration=1.5)
    assert THRESHOLD <= abort.sustained_s < THRESHOLD + CHUNK
    assert abort.fired_at == pytest.approx(1.0 + abort.sustained_s)


@pytest.mark.parametrize("duration", [0.1, 0.3, 0.41])
def test_a_filler_or_cough_does_nothing(duration: float) -> None:
    assert speak(playing_gate(), start=1.0, duration=duration) == []


def test_speech_is_measured_on_the_audio_clock_so_a_processing_stall_never_stretches_a_filler() -> None:
    # A 0.3 s filler whose chunks are handled 0.1 s apart (the loop stalled): 0.9 s of wall clock.
    assert speak(playing_gate(), start=1.0, duration=0.3, handled_every=0.1) == []
    # Real sustained speech handled in a burst after a stall still fires, at its 450 ms of audio.
    [abort] = speak(playing_gate(), start=1.0, duration=1.0, handled_every=0.001)
    assert THRESHOLD <= abort.sustained_s < THRESHOLD + CHUNK


def test_each_segment_is_measured_on_its_own() -> None:
    gate = playing_gate()
    assert speak(gate, 1.0, 0.3) == [] and speak(gate, 1.35, 0.3) == []  # two fillers never add up
    assert len(speak(gate, 2.0, 0.6)) == 1


def test_no_playback_or_listening_mode_disarms_it() -> None:
    idle = InterruptionGate(THRESHOLD)
    assert speak(idle, 1.0, 2.0) == []
    listening = playing_gate()
    listening.set_listening(True)
    assert speak(listening, 1.0, 2.0) == []
    listening.set_listening(False)
    assert len(speak(listening, 4.0, 1.0)) == 1


def test_speech_that_began_before_playback_counts_from_playback_start() -> None:
    gate = InterruptionGate(THRESHOLD)
    assert gate.on_speech_start(0.0, 0.0, now=0.0) is None
    t = 0.0
    for _ in range(20):  # 0.64 s of speech before the robot talks
        t += CHUNK
        assert gate.on_speech(t, t) is None
    assert gate.on_playback(True, t) is None
    fired: list[EarlyAbort] = []
    while not fired and t < 5:
        t += CHUNK
        fired = [f for f in [gate.on_speech(t, t)] if f is not None]
    assert THRESHOLD <= t - 0.64 < THRESHOLD + 2 * CHUNK
    assert fired[0].sustained_s == pytest.approx(t - 0.64)


def test_playback_ending_mid_speech_disarms_it() -> None:
    gate = playing_gate()
    gate.on_speech_start(1.0, 1.0, now=1.0)
    assert gate.on_speech(1.2, 1.2) is None
    gate.on_playback(False, 1.25)
    assert gate.on_speech(1.6, 1.6) is None
