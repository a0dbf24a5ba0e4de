"""Whisper on a window fitted to the utterance instead of the fixed 30 s one.

faster-whisper pads every decode to 30 s, and the encoder's cost is that window's, not the speech's: on
this CPU tiny.en spends ~660 ms encoding 30 s whatever was said, which alone is most of the robot's
answer time. CTranslate2's encoder takes shorter inputs (the technique whisper.cpp calls `audio_ctx`),
so the utterance is encoded with `tail_s` of silence after it (~100 ms for a 6 s window).

A model trained on 30 s windows does not expect the audio to end: after the real words it repeats them.
The decode therefore runs with timestamps, and every segment that starts at or after the end of the
real audio is dropped; the silent tail gives the model room to place those timestamps correctly (with
2 s, long utterances came back empty; with 4 s, WER matched the 30 s decode, docs/latency.md). A decode
that loops inside one segment until its length bound is not trusted: it returns nothing.
"""

from __future__ import annotations

from typing import Any

import ctranslate2
import numpy as np
from faster_whisper.tokenizer import Tokenizer

SAMPLE_RATE_HZ = 16_000
FULL_WINDOW_S = 30.0  # what the model was trained on: a longer window is not possible
SECONDS_PER_TIMESTAMP = 0.02
TOKENS_PER_S = 12  # a generous bound on speech (~4 text tokens a second) that cuts off a repetition loop
MIN_TOKENS = 16


class FittedWindowDecoder:
    """Greedy transcription of one utterance by a faster-whisper model's CTranslate2 encoder and decoder."""

    def __init__(self, model: Any, tail_s: float) -> None:  # a faster_whisper.WhisperModel
        self._whisper: ctranslate2.models.Whisper = model.model
        self._features = model.feature_extractor  # the model's own log-mel (run without its 30 s padding)
        self._tokenizer = Tokenizer(model.hf_tokenizer, self._whisper.is_multilingual, task="transcribe", language="en")
        self.tail_s = tail_s
        self.max_audio_s = FULL_WINDOW_S - tail_s

    def transcribe(self, samples: np.ndarray) -> str:
        """The words of `samples` (16 kHz float32 mono, at most `max_audio_s`)."""
        audio_s = samples.size / SAMPLE_RATE_HZ
        if audio_s > self.max_audio_s:
            raise ValueError(f"{audio_s:.1f} s is longer than the fitted window's {self.max_audio_s:.1f} s")
        padded = np.concatenate([samples, np.zeros(round(self.tail_s * SAMPLE_RATE_HZ), dtype=np.float32)])
        features = self._features(padded, padding=0)
        frames = features.shape[-1] // 2 * 2  # the encoder's convolution halves the frames
        encoded = self._whisper.encode(
            ctranslate2.StorageView.from_array(np.ascontiguousarray(features[None, :, :frames], dtype=np.float32))
        )
        result = self._whisper.generate(
            encoded,
            [list(self._tokenizer.sot_sequence)],
            beam_size=1,
            max_length=MIN_TOKENS + round(TOKENS_PER_S * audio_s),
            suppress_blank=True,
            suppress_tokens=[-1],
        )
        return " ".join(self._tokenizer.decode(self._spoken(result[0].sequences_ids[0], audio_s)).split())

    def _spoken(self, tokens: list[int], audio_s: float) -> list[int]:
        """The text tokens of the segments that start inside the real audio (timestamp pairs bound segments).

        A segment the decode never closed ran out of length: a repetition loop, so nothing of this decode
        is trusted (the caller falls back to the 30 s window)."""
        first_timestamp, end_of_text = self._tokenizer.timestamp_begin, self._tokenizer.eot
        kept: list[int] = []
        segment: list[int] = []
        start_s: float | None = None
        for token in tokens:
            if token >= first_timestamp:
                if start_s is None:
                    start_s = (token - first_timestamp) * SECONDS_PER_TIMESTAMP
                    if start_s >= audio_s:
                        return kept
                else:
                    kept += segment
                    segment, start_s = [], None
            elif token < end_of_text:
                segment.append(token)
        return [] if start_s is not None else kept
