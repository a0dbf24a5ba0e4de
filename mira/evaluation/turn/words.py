"""Word timestamps from faster-whisper on the bundled model: BEAT's transcripts, whose punctuation labels each
pause (±0.1-0.25 s: good enough to find the word before a pause, not to cut between two words)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

LABEL_BEAM = 5  # offline labelling, not the live decode: a wider beam punctuates a long take better


@dataclass(frozen=True)
class Word:
    text: str  # as whisper writes it, punctuation attached ("Berlin.")
    start_s: float
    end_s: float

    @property
    def midpoint_s(self) -> float:
        return (self.start_s + self.end_s) / 2

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


class WordTimer:
    """faster-whisper with word timestamps, deterministic (temperature 0, no conditioning on earlier text)."""

    def __init__(self, model: str = "bundled", cpu_threads: int = 1) -> None:
        from faster_whisper import WhisperModel

        from services.cortex.backends.asr import whisper_model_dir

        self._model = WhisperModel(
            str(whisper_model_dir(model)), device="cpu", compute_type="int8", cpu_threads=cpu_threads, num_workers=1
        )

    def words(self, audio: np.ndarray) -> list[Word]:
        segments, _ = self._model.transcribe(
            np.asarray(audio, dtype=np.float32),
            language="en",
            beam_size=LABEL_BEAM,
            temperature=0.0,
            word_timestamps=True,
            condition_on_previous_text=False,
            vad_filter=False,
        )
        return [
            Word(w.word.strip(), round(w.start, 3), round(w.end, 3))
            for segment in segments
            for w in segment.words or []
            if w.word.strip()
        ]
