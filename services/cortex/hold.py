"""Stop and hold phrases with fillers, discourse words and politeness around them ("um, stop", "could you
stop, please", "alright, that's enough, stop", "hey, hold on a second").

A short command is over before the interruption gate's 450 ms of speech and would otherwise wait for
the end of the turn. Heard while the robot speaks, at the start of the utterance (`heard`, on partial
transcripts), a stop or hold phrase stops the speech on the first partial that has it. Nothing is decided
for good there: the final transcript is arbitrated as any other (the arbiter's stop rule is `is_stop`),
and if it turns out not to be for the robot the stopped response continues where it was cut.

The words around a phrase are a closed set (`POLITE`, the configured fillers, the robot's name); anything
else around a stop phrase makes it part of another sentence ("don't stop", "the bus stop", "stop it,
honey", "stop by the store"), which is left to the arbiter's backend:

- `heard`: a hold phrase at the start holds whatever follows ("wait, what about Mars?"); a stop phrase only
  while nothing but politeness and other commands follows it, since most of its other uses continue with
  content ("stop sign", "quiet places").
- `is_stop`: the whole transcript is stop phrases (at least one), hold phrases and politeness only.
"""

from __future__ import annotations

from collections.abc import Iterable

from mira_common.config import ArbiterConfig
from mira_common.words import phrase, words

# Discourse words, politeness and request frames ("could you …", "… for a second, thanks"), in any position.
POLITE = {
    "please", "okay", "ok", "oh", "hey", "so", "well", "no", "sorry", "excuse", "me", "alright", "all", "right",
    "just", "now", "look", "listen", "yeah", "thanks", "thank", "you", "could", "can", "would", "will", "for",
    "a", "second", "sec", "moment", "minute", "there", "already", "then",
}  # fmt: skip


def longest_first(phrases: Iterable[str]) -> list[tuple[str, ...]]:
    """Phrases as word tuples, longest first, so that a match takes the longest phrase at a place."""
    return sorted({tuple(phrase(p).split()) for p in phrases} - {()}, key=len, reverse=True)


class HoldPhrases:
    def __init__(self, config: ArbiterConfig) -> None:
        self._stops = longest_first(config.stop_phrases)
        self._holds = longest_first(config.hold_phrases)
        self._polite = POLITE | {phrase(p) for p in config.fillers} | set(words(config.robot_name))

    def heard(self, transcript: str) -> str | None:
        """The stop or hold phrase a partial transcript opens with (after politeness), or None."""
        tokens = words(transcript)
        at = 0
        while at < len(tokens):
            if (hold := match_at(self._holds, tokens, at)) is not None:
                return " ".join(hold)
            if (stop := match_at(self._stops, tokens, at)) is not None:
                return " ".join(stop) if self._commands_only(tokens, at + len(stop)) is not None else None
            if tokens[at] not in self._polite:
                return None
            at += 1
        return None

    def is_stop(self, transcript: str) -> bool:
        """Is the transcript one or more stop phrases with politeness (and hold phrases) around them?"""
        return bool(self._commands_only(words(transcript), 0))

    def command_words(self, transcript: str) -> set[str]:
        """The words of a stop command that are not politeness ("that's enough, thanks" → that's, enough)."""
        return set(words(transcript)) - self._polite if self.is_stop(transcript) else set()

    def _commands_only(self, tokens: list[str], at: int) -> int | None:
        """How many stop phrases `tokens[at:]` holds, or None if it has words other than commands and politeness."""
        stops = 0
        while at < len(tokens):
            if (stop := match_at(self._stops, tokens, at)) is not None:
                stops, at = stops + 1, at + len(stop)
            elif (hold := match_at(self._holds, tokens, at)) is not None:
                at += len(hold)
            elif tokens[at] in self._polite:
                at += 1
            else:
                return None
        return stops


def match_at(phrases: list[tuple[str, ...]], tokens: list[str], at: int) -> tuple[str, ...] | None:
    """The first of `phrases` (longest first) that `tokens` has at `at`, or None."""
    for candidate in phrases:
        if tuple(tokens[at : at + len(candidate)]) == candidate:
            return candidate
    return None
