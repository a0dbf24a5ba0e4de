"""The end-of-turn model: Smart Turn v3.2 from the pipecat-ai wheel on real synthesized speech, no stand-ins."""

from __future__ import annotations

import importlib.util
import sys
from importlib.metadata import distribution
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from mira.evaluation.turn.speakers import PiperSpeaker, Spoken
from mira_common.config import MiraConfig, TurnConfig
from services.cortex.backends.turn import (
    SAMPLE_RATE_HZ,
    SmartTurnDetector,
    TurnDetectorError,
    build_turn_detector,
    bundled_model_path,
)

# Its cut ("… when the") is judged incomplete with a wide margin under any faint noise floor. (The model is
# touchy on short TTS utterances: "Can you tell me what the" swings from 0.30 to 0.88 with a -60 dBFS floor.)
SENTENCE = "Let me know when the laundry is finished."
CUT_AFTER = 5  # words: "Let me know when the"
PAUSE_S = 0.192  # turn.pause_ms: the silence the listener has heard when it asks


@pytest.fixture(scope="module")
def detector() -> SmartTurnDetector:
    return SmartTurnDetector(TurnConfig())


@pytest.fixture(scope="module")
def spoken() -> Spoken:
    return PiperSpeaker().speak(SENTENCE, length_scale=1.0)


def _then_pause(speech: np.ndarray) -> np.ndarray:
    return np.concatenate([speech, np.zeros(round(PAUSE_S * SAMPLE_RATE_HZ), dtype=np.float32)])


def _pipecat_features() -> ModuleType:
    """pipecat's vendored, numpy-only whisper features, loaded by path: importing pipecat needs loguru & co."""
    [file] = [f for f in distribution("pipecat-ai").files or [] if f.name == "_whisper_features.py"]
    spec = importlib.util.spec_from_file_location("pipecat_whisper_features", Path(str(file.locate())))
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_bundled_model_is_found_without_importing_pipecat() -> None:
    assert bundled_model_path().name == "smart-turn-v3.2-cpu.onnx"
    assert bundled_model_path().stat().st_size > 1_000_000
    assert "pipecat" not in sys.modules


def test_features_equal_the_reference_preprocessing(detector: SmartTurnDetector, spoken: Spoken) -> None:
    """faster-whisper's log-mel after the waveform normalisation = pipecat's `compute_whisper_log_mel_features`."""
    reference = _pipecat_features().compute_whisper_log_mel_features
    speech = _then_pause(spoken.audio)
    longer = np.tile(speech, 5)  # > 8 s: only the last 8 s count
    for audio in (speech, longer):
        window = np.zeros(8 * SAMPLE_RATE_HZ, dtype=np.float32)
        kept = audio[-window.size :]
        window[window.size - kept.size :] = kept
        expected = reference(window, do_normalize=True)
        assert detector.features(audio).shape == (80, 800)
        np.testing.assert_allclose(detector.features(audio), expected, atol=1e-4)


def test_a_complete_sentence_ends_the_turn_and_its_cut_does_not(detector: SmartTurnDetector, spoken: Spoken) -> None:
    threshold = TurnConfig().complete_threshold
    whole = detector.complete_probability(_then_pause(spoken.audio))
    cut = spoken.audio[: round(spoken.cuts_s[CUT_AFTER] * SAMPLE_RATE_HZ)]
    partial = detector.complete_probability(_then_pause(cut))
    assert whole > 0.9 > threshold
    assert partial < 0.3 < threshold


def test_a_shorter_window_hears_only_the_utterance_end(detector: SmartTurnDetector, spoken: Spoken) -> None:
    audio = _then_pause(spoken.audio)
    short = SmartTurnDetector(TurnConfig(window_s=1.0))
    np.testing.assert_array_equal(short.features(audio), detector.features(audio[-SAMPLE_RATE_HZ:]))
    assert not np.array_equal(short.features(audio), detector.features(audio))


def test_empty_audio_gets_a_probability(detector: SmartTurnDetector) -> None:
    assert 0.0 <= detector.complete_probability(np.zeros(0, dtype=np.float32)) <= 1.0


def test_audio_that_is_not_mono_samples_is_refused(detector: SmartTurnDetector) -> None:
    with pytest.raises(TurnDetectorError, match="1-D"):
        detector.complete_probability(np.zeros((2, 16_000), dtype=np.float32))


def test_a_missing_model_file_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(TurnDetectorError, match="does not exist"):
        SmartTurnDetector(TurnConfig(model=str(tmp_path / "absent.onnx")))


def test_a_broken_model_file_is_a_clear_error(tmp_path: Path) -> None:
    broken = tmp_path / "broken.onnx"
    broken.write_bytes(b"not a model")
    with pytest.raises(TurnDetectorError, match="cannot load"):
        SmartTurnDetector(TurnConfig(model=str(broken)))


def test_the_silence_detector_builds_no_model() -> None:
    assert build_turn_detector(MiraConfig(turn=TurnConfig(detector="silence"))) is None
    built = build_turn_detector(MiraConfig(turn=TurnConfig(detector="smart_turn")))
    assert isinstance(built, SmartTurnDetector) and built.name == "smart_turn"
