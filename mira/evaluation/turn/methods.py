"""The end-of-turn methods compared, each deciding one pause: when, into the silence, it ends the turn.

- `silence`: CORTEX's fixed wait, `vad.min_silence_ms` (320 ms); every pause that long ends the turn.
- `smart_turn`: at `turn.pause_ms` the model hears the utterance so far; p ≥ `turn.complete_threshold` ends the
  turn as soon as it answers, otherwise the turn ends only after `turn.max_silence_ms`.
- `transcript`: the same schedule, but the verdict is a rule on whisper's transcript of the utterance so far
  (`services/cortex/end_of_turn.py`), as CORTEX has it: the pause's decode starts at the pause's first
  silent VAD chunk, so the turn ends at `turn.pause_ms` or when that decode is done, whichever is later.

A method ends the turn when the pause lasts until its end time; the inference time counts in that time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Protocol

from mira.evaluation.turn.pauses import Pause
from mira_common.config import MiraConfig
from services.cortex.backends.asr import WhisperRecognizer
from services.cortex.backends.turn import SmartTurnDetector
from services.cortex.end_of_turn import transcript_is_complete


@dataclass(frozen=True)
class Decision:
    end_ms: float  # how far into the pause the method ends the turn, were the silence to last
    verdict: bool | None = None  # the model's or rule's "complete"; None for a plain wait
    probability: float | None = None
    inference_ms: float | None = None
    heard: str | None = None  # the transcript the rule judged

    def ends(self, pause: Pause) -> bool:
        return pause.length_ms >= self.end_ms

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"end_ms": round(self.end_ms, 1)}
        if self.verdict is not None:
            out["verdict"] = "complete" if self.verdict else "incomplete"
        if self.probability is not None:
            out["probability"] = round(self.probability, 4)
        if self.inference_ms is not None:
            out["inference_ms"] = round(self.inference_ms, 1)
        if self.heard is not None:
            out["heard"] = self.heard
        return out


class Method(Protocol):
    name: str

    def decide(self, pause: Pause) -> Decision: ...


class SilenceMethod:
    name = "silence"

    def __init__(self, config: MiraConfig) -> None:
        self._wait_ms = config.vad.min_silence_ms

    def decide(self, pause: Pause) -> Decision:
        return Decision(self._wait_ms)


class SmartTurnMethod:
    name = "smart_turn"

    def __init__(self, config: MiraConfig) -> None:
        self._turn = config.turn
        self._detector = SmartTurnDetector(config.turn)

    def decide(self, pause: Pause) -> Decision:
        heard = pause.heard(self._turn.pause_ms)
        started = time.perf_counter()
        probability = self._detector.complete_probability(heard)
        inference_ms = (time.perf_counter() - started) * 1000
        complete = probability >= self._turn.complete_threshold
        end_ms = self._turn.pause_ms + inference_ms if complete else self._turn.max_silence_ms
        return Decision(end_ms, complete, probability, inference_ms)


class TranscriptMethod:
    name = "transcript"

    def __init__(self, config: MiraConfig) -> None:
        self._turn = config.turn
        self._chunk_ms = config.audio.vad_chunk_samples / config.audio.sample_rate_hz * 1000
        self._recognizer = WhisperRecognizer(config.asr)

    def decide(self, pause: Pause) -> Decision:
        heard = pause.heard(self._chunk_ms)  # the pause decode's audio: through the first silent chunk
        started = time.perf_counter()
        text = self._recognizer.transcribe(heard, final=False)
        complete = transcript_is_complete(text)
        inference_ms = (time.perf_counter() - started) * 1000
        end_ms = max(self._turn.pause_ms, self._chunk_ms + inference_ms) if complete else self._turn.max_silence_ms
        return Decision(end_ms, complete, inference_ms=inference_ms, heard=text)
