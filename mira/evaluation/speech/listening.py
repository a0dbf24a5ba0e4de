"""A listener for the robot's answers: the text through CORTEX's sentence pieces and its TTS, then its ASR.

The pieces are cut as CORTEX cuts a reply (a short first piece, then sentences) and synthesized one by one,
as CORTEX sends them; the client plays them back to back, so they are joined without gaps, with a little
silence around the whole, and transcribed once, as the final decode of an utterance.

Whisper writes a spoken time in figures: "two fifty-five in the morning" comes back as "2.55", "2:55" or
"255 in the morning". `heard_states` reads those as the hour and the minute a listener heard.
"""

from __future__ import annotations

import re

import numpy as np

from mira_common.audio import pcm16_to_float, resample
from mira_common.config import MiraConfig
from services.cortex.backends.asr import build_recognizer
from services.cortex.backends.base import SpeechSynthesizer
from services.cortex.backends.tts import build_synthesizer
from services.cortex.sentences import SentenceSplitter
from services.cortex.verbalizer import Statement, states

ASR_RATE_HZ = 16_000
MARGIN_S = 0.3
DAY_PARTS = r"(?:in the (?:morning|afternoon|evening)|at night|o'clock|a\.?m\.?|p\.?m\.?)"
CLOCK_FIGURES = re.compile(r"\b(\d{1,2})[.:](\d{2})(?!\d)")
RUN_ON_CLOCK = re.compile(rf"\b(\d{{1,2}})([0-5]\d)(?=\s*,?\s*{DAY_PARTS})", re.IGNORECASE)


def heard_states(heard: str, statement: Statement) -> bool:
    """Whether the transcript states the statement's facts, whisper's figures for a time read as said."""
    spoken = RUN_ON_CLOCK.sub(r"\1 \2", CLOCK_FIGURES.sub(r"\1 \2", heard))
    return states(spoken, statement)


class Listener:
    def __init__(self, config: MiraConfig) -> None:
        self.config = config
        self.synthesizer: SpeechSynthesizer = build_synthesizer(config)
        self.recognizer = build_recognizer(config)

    def audio(self, text: str) -> np.ndarray:
        """The text as CORTEX speaks it, at the recognizer's rate."""
        dialogue = self.config.dialogue
        splitter = SentenceSplitter(dialogue.sentence_max_chars, dialogue.first_piece_words)
        pcm = b"".join(
            chunk for piece in splitter.feed(text) + splitter.flush() for chunk in self.synthesizer.synthesize(piece)
        )
        speech = resample(pcm16_to_float(pcm), self.synthesizer.sample_rate_hz, ASR_RATE_HZ)
        margin = np.zeros(int(MARGIN_S * ASR_RATE_HZ), dtype=np.float32)
        return np.concatenate([margin, speech.astype(np.float32), margin])

    def hear(self, text: str) -> str:
        return self.recognizer.transcribe(self.audio(text), final=True)
