"""Silero VAD (v6, the ONNX model bundled in the silero-vad wheel) run directly on onnxruntime.

The wheel's own wrapper round-trips every chunk through torch tensors; this runs the same graph with the
same 64-sample context and recurrent state in numpy (identical probabilities), so the CORTEX process needs
no torch for its 31 chunks a second. Nothing is downloaded: the model file ships inside the package.
"""

from __future__ import annotations

from importlib.util import find_spec
from pathlib import Path

import numpy as np
import onnxruntime

SAMPLE_RATE_HZ = 16_000
CHUNK_SAMPLES = 512  # the only chunk the 16 kHz model takes (32 ms)
CONTEXT_SAMPLES = 64  # the tail of the previous chunk, prepended as the model was trained
STATE_SHAPE = (2, 1, 128)  # LSTM (h, c) for batch 1


def bundled_model_path() -> Path:
    """The wheel's ONNX file, found without importing `silero_vad` (whose `__init__` imports torch)."""
    spec = find_spec("silero_vad")
    if spec is None or spec.origin is None:
        raise RuntimeError("the silero-vad package is not installed")
    return Path(spec.origin).parent / "data" / "silero_vad.onnx"


class SileroVad:
    """Speech probability per 32 ms chunk; the recurrent state spans chunks until `reset()`."""

    name = "silero"

    def __init__(self, chunk_samples: int = CHUNK_SAMPLES) -> None:
        if chunk_samples != CHUNK_SAMPLES:
            raise ValueError(f"silero VAD at 16 kHz takes {CHUNK_SAMPLES}-sample chunks, not {chunk_samples}")
        self.chunk_samples = chunk_samples
        options = onnxruntime.SessionOptions()
        options.intra_op_num_threads = 1  # a second thread only contends on a 2-core machine
        options.inter_op_num_threads = 1
        self._session = onnxruntime.InferenceSession(
            str(bundled_model_path()), sess_options=options, providers=["CPUExecutionProvider"]
        )
        self._sample_rate = np.array(SAMPLE_RATE_HZ, dtype=np.int64)
        self.reset()

    def reset(self) -> None:
        """Forget the previous audio: call at the start of every session."""
        self._state = np.zeros(STATE_SHAPE, dtype=np.float32)
        self._context = np.zeros((1, CONTEXT_SAMPLES), dtype=np.float32)

    def probability(self, chunk: np.ndarray) -> float:
        samples = np.asarray(chunk, dtype=np.float32)
        if samples.shape != (self.chunk_samples,):
            raise ValueError(f"expected a chunk of {self.chunk_samples} mono samples, got shape {samples.shape}")
        window = np.concatenate([self._context, samples[np.newaxis]], axis=1)
        inputs = {"input": window, "state": self._state, "sr": self._sample_rate}
        output, self._state = self._session.run(None, inputs)
        self._context = window[:, -CONTEXT_SAMPLES:]
        return float(output[0, 0])
