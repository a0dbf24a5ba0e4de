"""Continuing an interrupted response word for word: where its listener stopped hearing it, and what it had left.

TTS speaks a response sentence by sentence (its segments) and the playhead says how much of its audio has
played, so the segment under the playhead is the sentence being heard. The word within it is estimated from
the playhead's share of the segment's audio, proportional to characters (the speech rate is roughly even
within a sentence, and a long word takes longer than a short one). The continuation resumes at the start of
that word — or, with `dialogue.continuation_resume: clause`, at the start of its clause — so no word is
skipped: at worst a word (or clause) heard in part is said again.

The remainder is everything after that point, exactly as it was written: the rest of the segment, the
segments not heard yet, and the text generated past the last whole sentence. The model only writes more
when it had not finished, and then only what comes after the remainder.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

from mira_common.config import MiraConfig

ResumeAt = Literal["word", "clause"]

WORD = re.compile(r"\S+")
CLAUSE_END = re.compile(r"[,;:—–.!?…][\"')\]]*$")  # a word that closes a clause (or a sentence)
PARTIAL_WORD = re.compile(r"\S+$")


@dataclass(frozen=True)
class Resumption:
    """An interrupted response's saved context, split at the resume point."""

    heard: str  # its text up to the resume point
    remainder: str  # its text from there on: unheard audio, text not yet synthesized, text not yet a sentence
    generation_done: bool  # the model had finished: the remainder is all it was going to say


def resume_index(text: str, share: float, resume_at: ResumeAt) -> int:
    """Where in one segment's `text` the continuation resumes, once `share` of its audio has played.

    `len(text)` when every word was heard; otherwise the start of the word being heard (one whose last
    character the playhead has not passed), or of its clause.
    """
    spans = [match.span() for match in WORD.finditer(text)]
    position = min(1.0, max(0.0, share)) * len(text)
    heard = sum(1 for _, end in spans if end <= position)
    if heard == len(spans):
        return len(text)
    if resume_at == "clause":
        while heard > 0 and not CLAUSE_END.search(text[spans[heard - 1][0] : spans[heard - 1][1]]):
            heard -= 1
    return spans[heard][0]


def whole_words(pending: str) -> str:
    """Generated text past the last sentence, without a word the model may still have been writing."""
    return PARTIAL_WORD.sub("", pending)


def without_bridge(heard: str, remainder: str, bridge: str) -> str:
    """The remainder of a continuation interrupted in turn, less the unheard rest of its own bridge phrase: the
    next continuation opens with the bridge once."""
    bridge = bridge.strip()
    if len(heard) < len(bridge) and bridge.startswith(heard):
        unheard = bridge[len(heard) :].strip()
        if remainder.startswith(unheard):
            return remainder[len(unheard) :].lstrip()
    return remainder


def own_words(heard: str, bridge: str) -> str:
    """What was heard of a continuation's own words: its heard text less the bridge phrase it opened with."""
    bridge = bridge.strip()
    if heard.startswith(bridge):
        return heard[len(bridge) :].lstrip()
    return "" if bridge.startswith(heard) else heard


def uses_prefix_continuation(config: MiraConfig) -> bool:
    mode = config.dialogue.continuation_generation
    return mode == "prefix" or (mode == "auto" and config.llm.backend == "llama_cpp" and config.llm.grammar)


def continuation_text(bridge: str, remainder: str) -> str:
    """What the continuation says before anything new: the bridge phrase (may be empty), then the remainder."""
    return " ".join(part for part in (bridge.strip(), remainder) if part)
