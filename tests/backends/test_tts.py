"""TTS backends: real espeak-ng subprocesses and the bundled Piper voice, no stand-ins."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest

from mira_common.audio import frame_bytes, pcm16_to_float
from mira_common.config import MiraConfig, TtsConfig
from mira_common.voices import SynthesizerError
from services.cortex.backends.tts import EspeakSynthesizer, PiperSynthesizer, build_synthesizer

SENTENCE = "The weather in Berlin is mild today, with a little rain in the afternoon."
PARAGRAPH = " ".join(
    [
        "Once upon a time there was a small robot who loved to talk with the people around it.",
        "Every morning it greeted the children, told them about the weather, and played their favourite songs.",
    ]
    * 15
)


def _espeak_children() -> list[tuple[int, str]]:
    """(pid, state) of every espeak-ng process whose parent is this test process, zombies included."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:
            continue
        comm = text[text.index("(") + 1 : text.rindex(")")]
        state, ppid = text[text.rindex(")") + 2 :].split()[:2]
        if comm == "espeak-ng" and int(ppid) == os.getpid():
            found.append((int(stat.parent.name), state))
    return found


def _words(text: str) -> int:
    return len(text.split())


@pytest.fixture(scope="module")
def espeak() -> EspeakSynthesizer:
    return EspeakSynthesizer(TtsConfig(chunk_ms=40.0))


@pytest.fixture(scope="module")
def piper() -> PiperSynthesizer:
    return PiperSynthesizer(TtsConfig(backend="piper", chunk_ms=40.0))


def test_espeak_sample_rate_is_read_from_its_header(espeak: EspeakSynthesizer) -> None:
    assert espeak.name == "espeak"
    assert espeak.sample_rate_hz == 22_050  # espeak-ng 1.5x writes 22.05 kHz


def test_espeak_duration_is_plausible_and_chunks_are_chunk_ms(espeak: EspeakSynthesizer) -> None:
    chunks = list(espeak.synthesize(SENTENCE))
    size = frame_bytes(espeak.sample_rate_hz, 40.0)
    assert len(chunks) > 10
    assert all(len(c) == size for c in chunks[:-1])
    assert 0 < len(chunks[-1]) <= size and len(chunks[-1]) % 2 == 0
    audio = pcm16_to_float(b"".join(chunks))
    seconds = len(audio) / espeak.sample_rate_hz
    assert 0.2 * _words(SENTENCE) <= seconds <= 0.8 * _words(SENTENCE)
    assert np.sqrt(np.mean(audio**2)) > 0.02


def test_espeak_rate_setting_changes_duration() -> None:
    durations = []
    for wpm in (120, 300):
        synth = EspeakSynthesizer(TtsConfig(rate_wpm=wpm))
        durations.append(sum(len(c) for c in synth.synthesize(SENTENCE)) / 2 / synth.sample_rate_hz)
    assert durations[0] > 1.8 * durations[1]


def test_espeak_streams_before_the_process_finishes(espeak: EspeakSynthesizer) -> None:
    start = time.perf_counter()
    stream = espeak.synthesize(PARAGRAPH)
    next(stream)
    first = time.perf_counter() - start
    total_bytes = sum(len(c) for c in stream)
    total = time.perf_counter() - start
    audio_s = total_bytes / 2 / espeak.sample_rate_hz
    assert audio_s > 60
    assert first < 0.3 * total, f"first chunk after {first:.3f} s of {total:.3f} s"


def test_closing_the_stream_early_kills_espeak(espeak: EspeakSynthesizer) -> None:
    stream = espeak.synthesize(PARAGRAPH)
    next(stream)
    # With a paragraph's worth of audio left, espeak is still alive, blocked on the full pipe.
    [(_, state)] = _espeak_children()
    assert state != "Z"
    stream.close()
    assert _espeak_children() == []


def test_finished_stream_leaves_no_process(espeak: EspeakSynthesizer) -> None:
    assert sum(len(c) for c in espeak.synthesize("Short one.")) > 0
    assert _espeak_children() == []


@pytest.mark.parametrize("text", ["", "   ", "\n\t"])
def test_espeak_empty_text_yields_nothing(espeak: EspeakSynthesizer, text: str) -> None:
    assert list(espeak.synthesize(text)) == []


def test_espeak_text_starting_with_a_dash_is_spoken(espeak: EspeakSynthesizer) -> None:
    audio = pcm16_to_float(b"".join(espeak.synthesize("--help me, minus five degrees")))
    assert len(audio) / espeak.sample_rate_hz > 1.0


def test_espeak_unknown_voice_fails_at_construction() -> None:
    with pytest.raises(SynthesizerError, match="voice does not exist"):
        EspeakSynthesizer(TtsConfig(voice="xx-nonexistent"))


def test_espeak_missing_binary_fails_at_construction(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(SynthesizerError, match="espeak-ng is not installed"):
        EspeakSynthesizer(TtsConfig())


def test_piper_speaks_non_silent_audio_at_its_rate(piper: PiperSynthesizer) -> None:
    assert piper.name == "piper"
    assert piper.sample_rate_hz == 22_050  # en_US-joe-medium
    chunks = list(piper.synthesize(SENTENCE))
    size = frame_bytes(piper.sample_rate_hz, 40.0)
    assert all(len(c) == size for c in chunks[:-1])
    assert 0 < len(chunks[-1]) <= size
    audio = pcm16_to_float(b"".join(chunks))
    assert 0.2 * _words(SENTENCE) <= len(audio) / piper.sample_rate_hz <= 0.8 * _words(SENTENCE)
    assert np.sqrt(np.mean(audio**2)) > 0.03


def test_piper_chunks_run_on_across_its_sentences(piper: PiperSynthesizer) -> None:
    chunks = list(piper.synthesize("Hello there. How are you today? I am fine."))
    size = frame_bytes(piper.sample_rate_hz, 40.0)
    assert len(chunks) > 10
    assert all(len(c) == size for c in chunks[:-1])


@pytest.mark.parametrize("text", ["", "  "])
def test_piper_empty_text_yields_nothing(piper: PiperSynthesizer, text: str) -> None:
    assert list(piper.synthesize(text)) == []


def test_piper_missing_model_fails_at_construction(tmp_path: Path) -> None:
    with pytest.raises(SynthesizerError, match="does not exist"):
        PiperSynthesizer(TtsConfig(backend="piper", piper_model=str(tmp_path / "none.onnx")))


def test_build_synthesizer_follows_the_configured_backend() -> None:
    espeak = build_synthesizer(MiraConfig(tts=TtsConfig(backend="espeak")))
    assert isinstance(espeak, EspeakSynthesizer)
    piper = build_synthesizer(MiraConfig(tts=TtsConfig(backend="piper")))
    assert isinstance(piper, PiperSynthesizer)
