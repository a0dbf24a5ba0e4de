"""Fillers, backchannels and laughter: what a listener says while the robot speaks that asks nothing of it.

"Mhm.", "uh-huh, okay", "yeah, yeah", "ha ha": every word belongs to one of the configured phrases
(`arbiter.fillers`, `arbiter.backchannels`, `arbiter.laughter`), matched longest first (`only`). Whisper's
guess at half a second of a hum is often no word at all: a lone "and" or "the", the sound spelled out
letter by letter ("M-A-M.") or held as one word ("Mmmmm"); `says_nothing` takes those too. The arbiter's
rules take either as IGNORE while the robot speaks, and the interruption gate, when it waits for words
(`interruption.confirm_with_words`), does not stop the robot for one.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from mira_common.config import ArbiterConfig
from mira_common.words import words
from services.cortex.hold import longest_first, match_at

# Words that ask nothing alone: articles, conjunctions, prepositions. Not "no", "what", "wait": those do.
FUNCTION_WORDS = frozenset(("the", "a", "an", "and", "or", "of", "to", "in", "on", "at", "for", "with", "then", "so"))
HUM = re.compile(r"[mh]*m[mh]*")  # "mmmm", "hmmm", "mhm": no English word is only m and h


class Backchannels:
    def __init__(self, config: ArbiterConfig) -> None:
        self._phrases = longest_first((*config.fillers, *config.backchannels, *config.laughter))

    def only(self, transcript: str) -> bool:
        """Does the transcript have words, all of them fillers, backchannels and laughter?"""
        tokens = words(transcript)
        return bool(tokens) and self._sounds(tokens, lambda token: False)

    def says_nothing(self, transcript: str) -> bool:
        """No word that asks anything: nothing heard, listener sounds, function words, single letters."""
        return self._sounds(
            words(transcript),
            lambda token: token in FUNCTION_WORDS or len(token) == 1 or HUM.fullmatch(token) is not None,
        )

    def _sounds(self, tokens: list[str], also: Callable[[str], bool]) -> bool:
        at = 0
        while at < len(tokens):
            if (matched := match_at(self._phrases, tokens, at)) is not None:
                at += len(matched)
            elif also(tokens[at]):
                at += 1
            else:
                return False
        return True
