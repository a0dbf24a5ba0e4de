"""One labelled pause: the speech before it, the silence itself, how long the speaker really stayed silent,
and whether the utterance before it was a finished turn."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

SAMPLE_RATE_HZ = 16_000


def samples(ms: float) -> int:
    return round(ms * SAMPLE_RATE_HZ / 1000)


@dataclass(frozen=True)
class Pause:
    source: str  # "piper", "espeak" (synthetic) or "beat" (real speech)
    item: str  # which utterance or take, and where in it
    complete: bool  # the label: the words before the pause end the speaker's turn
    audio: np.ndarray  # 16 kHz: the speech before the pause, then the pause's own audio
    start: int  # the sample of `audio` where the pause begins
    length_ms: float  # how long the silence really lasted (inf: the speaker had finished)
    words: str  # the last words before the pause, for people reading the report

    def heard(self, after_ms: float) -> np.ndarray:
        """What a listener has when the pause is `after_ms` old: everything up to that moment."""
        return self.audio[: self.start + samples(after_ms)]

    def as_dict(self) -> dict[str, Any]:
        length = None if np.isinf(self.length_ms) else round(self.length_ms, 1)
        return {
            "source": self.source,
            "item": self.item,
            "complete": self.complete,
            "length_ms": length,
            "words": self.words,
        }
