"""The Fast Interruption Gate on a virtual clock, with VAD reporting every voiced 32 ms chunk and the segment's
voiced time so far."""

from __future__ import annotations

import numpy as np
import pytest

from mira_common.config import load_config
from mira_common.tracing import EventName
from services.cortex.echo import EchoGuard
from services.cortex.events import SpeechContinues, SpeechEnded, SpeechStarted
from services.cortex.gate import Approaching, EarlyAbort, GateEvent, InterruptionGate
from services.cortex.listener import Listener
from tests.unit.cortex.test_controller import presenting
from tests.unit.cortex.test_listener import CONFIG, RATE, EnergyVad, silence, voice

CHUNK = 0.032  # silero-vad chunk at 16 kHz
THRESHOLD = load_config().interruption.threshold_ms / 1000


def speak(gate: InterruptionGate, start: float, duration: float, handled_every: float = CHUNK) -> list[GateEvent]:
    """The user speaks for `duration` seconds of audio from `start`, each chunk handled `handled_every`
    seconds after the previous one (the chunk length in real time); returns every time the gate fired."""
    fired = [gate.on_speech_start(0.0, now=start)]
    voiced, now = 0.0, start
    while voiced + CHUNK <= duration + 1e-9:
        voiced, now = voiced + CHUNK, now + handled_every
        fired.append(gate.on_speech(voiced, now))
    gate.on_speech_end()
    return [f for f in fired if f is not None]


def playing_gate(lead_s: float = 0.0) -> InterruptionGate:
    gate = InterruptionGate(THRESHOLD, lead_s)
    gate.on_playback(True, 0.0)
    return gate


def test_the_paper_threshold_is_450_ms() -> None:
    assert pytest.approx(0.45) == THRESHOLD


def test_sustained_speech_during_playback_fires_once_at_the_threshold() -> None:
    gate = playing_gate()
    [abort] = speak(gate, start=1.0, duration=1.5)
    assert THRESHOLD <= abort.sustained_s < THRESHOLD + CHUNK
    assert abort.fired_at == pytest.approx(1.0 + abort.sustained_s)


def test_with_a_lead_it_says_once_that_the_threshold_is_near_then_fires() -> None:
    near, abort = speak(playing_gate(lead_s=0.25), start=1.0, duration=1.5)
    assert isinstance(near, Approaching) and isinstance(abort, EarlyAbort)
    assert THRESHOLD - 0.25 <= near.sustained_s < THRESHOLD - 0.25 + CHUNK
    assert speak(playing_gate(lead_s=0.25), start=1.0, duration=0.3) == [near]  # a filler comes near, no more


def test_a_lead_as_long_as_the_threshold_is_refused() -> None:
    with pytest.raises(ValueError, match="lead_s"):
        InterruptionGate(THRESHOLD, THRESHOLD)
    with pytest.raises(ValueError, match="words_lead_ms"):
        load_config(interruption={"words_lead_ms": 450})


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
    assert gate.on_speech_start(0.0, now=0.0) is None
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
    gate.on_speech_start(0.0, now=1.0)
    assert gate.on_speech(0.2, 1.2) is None
    gate.on_playback(False, 1.25)
    assert gate.on_speech(0.6, 1.6) is None


def test_it_counts_voiced_time_not_onset_to_latest_chunk() -> None:
    # Stray chunks (leaked echo) 0.25 s apart keep one segment open for 2 s: 0.35 s of voice in it, no abort.
    gate = playing_gate()
    voiced = 2 * CHUNK  # the stabilization run that opened it
    assert gate.on_speech_start(voiced, now=1.0) is None
    for k in range(1, 9):
        voiced += CHUNK
        assert gate.on_speech(voiced, now=1.0 + 0.25 * k) is None
    # Then the user talks in the same segment: it fires when the voice in it, echo gaps left out, reaches 450 ms.
    now, fired = 3.0, None
    while fired is None:
        voiced, now = voiced + CHUNK, now + CHUNK
        fired = gate.on_speech(voiced, now)
    assert fired.sustained_s == pytest.approx(voiced) and THRESHOLD <= voiced < THRESHOLD + CHUNK


def test_stray_echo_chunks_through_the_listener_never_stop_the_robot() -> None:
    # Echo the guard missed: single voiced 32 ms chunks 224 ms apart (gaps the segmenter bridges) keep one
    # segment open for 1.8 s while the robot speaks. Onset to latest chunk passed 450 ms; the voice is 320 ms.
    chunk = np.zeros(512, dtype=np.float32)
    stray = np.concatenate([voice(0.064), *([chunk] * 6 + [voice(0.032)]) * 8, silence(0.6)])
    listener = Listener(CONFIG, EnergyVad(), EchoGuard(CONFIG.echo, RATE))
    harness = presenting()
    heard = []
    for i in range(0, len(stray), 512):
        for output in listener.feed(stray[i : i + 512], 3.0 + (i + 512) / RATE):
            if isinstance(output, SpeechStarted | SpeechContinues | SpeechEnded):
                harness.at(3.0 + (i + 512) / RATE, output)
                heard.append(type(output))
    assert heard == [SpeechStarted, *[SpeechContinues] * 8, SpeechEnded]  # one segment, all of it
    harness.run(6.0)
    assert harness.traces(EventName.EARLY_BARGE_IN_ABORT) == []
