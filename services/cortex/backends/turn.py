"""End of turn: Smart Turn v3.2 (BSD-2, ~8M parameters) judges whether the utterance so far is complete.

The model is a whisper-tiny encoder with a classifier head over the utterance's last 8 s, quantized for the CPU;
it hears prosody as well as words, so "what is the weather in" ends differently from "what is the weather".
Its ONNX file ships inside the pipecat-ai wheel (installed with --no-deps: pipecat itself is never imported, its
dependencies are not installed). Pre-processing is the reference's (`pipecat.audio.turn.smart_turn.
local_smart_turn_v3`): keep the last 8 s, zeros in front of a shorter utterance, zero-mean unit-variance
waveform, then whisper's 80-bin log-mel (faster-whisper's extractor, equal to pipecat's vendored one to ~5e-6).
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, distribution
from pathlib import Path

import numpy as np
import onnxruntime

from mira_common.config import MiraConfig, TurnConfig
from services.cortex.backends.base import TurnDetector

SAMPLE_RATE_HZ = 16_000
MODEL_WINDOW_S = 8  # the model's fixed input: 800 mel frames of 10 ms
MODEL_FILE = "smart-turn-v3.2-cpu.onnx"
MODEL_DISTRIBUTION = "pipecat-ai"
NORMALIZE_EPS = 1e-7  # the variance floor of transformers' do_normalize, which the model was trained with


class TurnDetectorError(RuntimeError):
    """The end-of-turn model cannot be loaded or run, or was given audio it cannot take."""


def bundled_model_path() -> Path:
    """The ONNX file inside the pipecat-ai wheel, found from the wheel's file list (importing pipecat needs loguru
    and more, which are not installed)."""
    try:
        files = distribution(MODEL_DISTRIBUTION).files or []
    except PackageNotFoundError:
        raise TurnDetectorError(
            f"{MODEL_DISTRIBUTION} is not installed (make venv installs it with --no-deps for {MODEL_FILE})"
        ) from None
    for file in files:
        if file.name == MODEL_FILE:
            return Path(str(file.locate()))
    raise TurnDetectorError(f"{MODEL_DISTRIBUTION} does not ship {MODEL_FILE}")


def turn_model_path(model: str) -> Path:
    path = bundled_model_path() if model == "bundled" else Path(model).expanduser()
    if not path.is_file():
        raise TurnDetectorError(f"end-of-turn model {path} does not exist (turn.model: {model!r})")
    return path


class SmartTurnDetector:
    """One probability per call, ~80 ms on one core; stateless, so one instance serves every session in turn."""

    name = "smart_turn"

    def __init__(self, config: TurnConfig) -> None:
        from faster_whisper.feature_extractor import FeatureExtractor  # heavy import: only when the model is used

        path = turn_model_path(config.model)
        options = onnxruntime.SessionOptions()
        options.execution_mode = onnxruntime.ExecutionMode.ORT_SEQUENTIAL
        options.inter_op_num_threads = 1
        options.intra_op_num_threads = config.cpu_threads
        try:
            self._session = onnxruntime.InferenceSession(
                str(path), sess_options=options, providers=["CPUExecutionProvider"]
            )
        except Exception as exc:
            raise TurnDetectorError(f"cannot load the end-of-turn model {path}: {exc}") from exc
        self._window_samples = round(config.window_s * SAMPLE_RATE_HZ)
        self._extractor = FeatureExtractor(feature_size=80, sampling_rate=SAMPLE_RATE_HZ, chunk_length=MODEL_WINDOW_S)

    def features(self, audio: np.ndarray) -> np.ndarray:
        """(80, 800) log-mel of the utterance's last `window_s` seconds, as the model was trained on."""
        samples = np.asarray(audio, dtype=np.float32)
        if samples.ndim != 1:
            raise TurnDetectorError(f"audio must be 1-D 16 kHz mono samples, got shape {samples.shape}")
        samples = samples[-self._window_samples :]
        window = np.zeros(MODEL_WINDOW_S * SAMPLE_RATE_HZ, dtype=np.float32)
        window[window.size - samples.size :] = samples  # zeros in front, as the model was trained
        window = (window - window.mean()) / np.sqrt(window.var() + NORMALIZE_EPS)
        # padding=0: the window is exactly 8 s, so the extractor's 801st frame is the one whisper drops.
        return self._extractor(window, padding=0).astype(np.float32)

    def complete_probability(self, audio: np.ndarray) -> float:
        features = self.features(audio)
        try:
            (probability,) = self._session.run(None, {"input_features": features[np.newaxis]})
        except Exception as exc:
            raise TurnDetectorError(f"the end-of-turn model failed: {exc}") from exc
        return float(probability[0, 0])  # the graph ends in a sigmoid


def build_turn_detector(config: MiraConfig) -> TurnDetector | None:
    """The model `turn.detector` names; None when no model judges (`transcript`, `silence`)."""
    if config.turn.detector != "smart_turn":
        return None
    return SmartTurnDetector(config.turn)
