"""What the client's listener heard of an interrupted reply, and whether its continuation said the rest word for word.

Built only on what the client received: the reply's words (`text_delta`), each sentence's words with where its
audio begins (`tts_segment`), and the client's own playhead. The sentence under the playhead when the audio
stopped is the one being heard; the word within it is estimated from the playhead's share of that sentence's
audio, proportional to characters. The continuation keeps every word when, after the bridge phrase, it says
the interrupted reply's text word for word from some word on — no later than the word being heard (nothing
skipped), no earlier than the start of its sentence (or of the sentence before, when the playhead had only just
crossed into a new one) — up to its last word; words the model wrote after that may follow. `played` gives the
words heard as written, for checks of what the listener was told (the demo's content checks).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

WORD = re.compile(r"[\w']+")


def words(text: str) -> list[str]:
    return WORD.findall(text.lower())


@dataclass(frozen=True)
class Heard:
    words: int  # words of the reply heard in full
    sentence_start: int  # the first word of the sentence that the earliest acceptable resume point may lie in


def _reached(segments: list[dict[str, Any]], played_s: float, received_s: float) -> list[tuple[str, float | None]]:
    """Each sentence the playhead reached, in order, with the character position it got to in it (None: all of it).
    Only the last one may be heard in part: the one under the playhead."""
    ordered = sorted(segments, key=lambda segment: segment["segment"])
    if not ordered:  # a reply with no audio: nothing was heard
        return []
    ends = [segment["audio_ms"] / 1e3 for segment in ordered[1:]] + [received_s]
    reached: list[tuple[str, float | None]] = []
    for segment, end in zip(ordered, ends, strict=True):
        text, start = segment["text"], segment["audio_ms"] / 1e3
        if played_s >= end:
            reached.append((text, None))
            continue
        reached.append((text, max(0.0, played_s - start) / (end - start) * len(text) if end > start else 0.0))
        break
    return reached


def _heard_ends(text: str, position: float | None) -> list[int]:
    """Where each word of the sentence heard in full ends."""
    return [match.end() for match in WORD.finditer(text) if position is None or match.end() <= position]


def heard(segments: list[dict[str, Any]], played_s: float, received_s: float) -> Heard:
    """How far into a reply's words its listener got: `segments` are its `tts_segment` events."""
    reached = _reached(segments, played_s, received_s)
    count, starts = 0, []
    for text, position in reached:
        starts.append(count)
        count += len(_heard_ends(text, position))
    if not reached or reached[-1][1] is None:
        starts.append(count)  # every sentence played out: the next one would begin here
    previous = max(0, count - 1)  # the sentence of the word before: the server's playhead may lag a little
    sentence_start = max((start for start in starts if start <= previous), default=0)
    return Heard(count, sentence_start)


def played(segments: list[dict[str, Any]], played_s: float, received_s: float) -> str:
    """The words of a reply its listener heard, as written: every sentence played out, then the one under the
    playhead up to its last word heard in full. Words the client received but never played are not in it."""
    parts = []
    for text, position in _reached(segments, played_s, received_s):
        ends = _heard_ends(text, position)
        parts.append(text.strip() if position is None else text[: ends[-1]].strip() if ends else "")
    return " ".join(part for part in parts if part)


@dataclass(frozen=True)
class Continuity:
    ok: bool
    what: str


def continuity(interrupted: str, continued: str, bridge: str, listener: Heard) -> Continuity:
    """Whether `continued` is `bridge` + the rest of `interrupted` from a point the listener allows."""
    before, after, opening = words(interrupted), words(continued), words(bridge)
    if after[: len(opening)] != opening:
        return Continuity(False, f"the continuation opens with the bridge phrase {bridge!r}")
    rest = after[len(opening) :]
    for start in range(min(listener.words, len(before)), listener.sentence_start - 1, -1):
        remainder = before[start:]
        if rest[: len(remainder)] == remainder:
            new = len(rest) - len(remainder)
            return Continuity(
                True,
                f"the continuation said the rest word for word: words {start + 1}–{len(before)} of {len(before)} "
                f"(heard {listener.words})" + (f", then {new} new" if new else ""),
            )
    return Continuity(
        False,
        f"the continuation {' '.join(rest[:12])!r}… is not the rest of the reply after word {listener.words} "
        f"of {len(before)}: {' '.join(before[listener.words : listener.words + 12])!r}…",
    )
