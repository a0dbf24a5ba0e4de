"""The interfaces between CORTEX's shell and its speech and language components.

All are synchronous and streaming where it matters; the shell runs them in worker threads and turns
what they yield into controller events (`services/cortex/events.py`). Closing a stream's iterator
cancels it: an implementation releases its work in the generator's `finally`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from services.cortex.dialogue import GenerationRequest


@dataclass(frozen=True)
class TextPiece:
    text: str


@dataclass(frozen=True)
class ToolCallPiece:
    call_id: str
    name: str
    arguments: dict[str, Any]


LlmPiece = TextPiece | ToolCallPiece


class DialogueModel(Protocol):
    """A chat model: streams replies (text, tool calls) for the generator; short completions for the arbiter."""

    name: str

    def stream(self, request: GenerationRequest) -> Iterator[LlmPiece]: ...

    def complete(self, request: GenerationRequest, max_tokens: int) -> str: ...

    def prefill(self, request: GenerationRequest) -> None:
        """Take in `request`'s prompt ahead of its generation (a prompt cache warmed while the user speaks), so
        that a generation sharing its start begins after the rest only; a no-op where nothing is cached."""
        ...


class SpeechRecognizer(Protocol):
    """Transcribes one utterance so far: 16 kHz float32 mono in [-1, 1]."""

    name: str

    def transcribe(self, audio: np.ndarray, final: bool) -> str: ...


class SpeechSynthesizer(Protocol):
    """Speaks one sentence as s16le mono chunks at `sample_rate_hz`."""

    name: str
    sample_rate_hz: int

    def synthesize(self, text: str) -> Iterator[bytes]: ...


class TurnDetector(Protocol):
    """How likely the utterance so far (16 kHz float32 mono, ending in the pause) is a finished turn, 0–1."""

    name: str

    def complete_probability(self, audio: np.ndarray) -> float: ...


class VoiceActivityDetector(Protocol):
    """Speech probability of one chunk of `chunk_samples` 16 kHz samples; stateful across chunks."""

    name: str
    chunk_samples: int

    def probability(self, chunk: np.ndarray) -> float: ...

    def reset(self) -> None: ...
