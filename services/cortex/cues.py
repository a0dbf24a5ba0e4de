"""Incremental embodiment-cue parser (paper section 3.3): `<motion:m>;response text`, arriving in chunks.

The cue prefix may be split across chunks, malformed, unknown or missing. Policy:

- Leading whitespace is skipped. If the reply starts with `<` and a `>` follows within `MAX_TAG`
  characters, that span is a tag: `<motion:NAME>` with NAME in the vocabulary is the cue; any other tag
  is dropped and the cue falls back. Whitespace and one `;` after the tag are dropped too.
- No valid tag: the cue falls back as soon as the first spoken word is seen — `fallback_nonempty`
  (speak) — or, when the reply ends without one, to `fallback_empty` (idle): the paper's rule.
- `<motion:…>` markup anywhere later in the text is removed as well: cue markup never reaches TTS.
  A trailing `<` that might start such markup is held back until the next chunk decides it.
- A continuation (`resume`) is already decided: the interrupted reply's cue holds, a cue the model writes
  again is markup, and its first words are set off from the text they continue by one space.

The result is the same however the reply is chunked (a property test checks this).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass

MAX_TAG = 40  # longer than any `<motion:cue>`; a `<` without `>` within this is ordinary text
TAG = re.compile(r"^<motion:([a-z][a-z0-9_]*)>$")
MARKUP = "<motion:"


@dataclass(frozen=True)
class CueDecision:
    cue: str
    fallback: bool  # the cue was missing, malformed or unknown
    reason: str = ""


@dataclass(frozen=True)
class TextChunk:
    text: str


ParseEvent = CueDecision | TextChunk


class CueParser:
    def __init__(self, vocabulary: Iterable[str], fallback_nonempty: str, fallback_empty: str) -> None:
        self.vocabulary = frozenset(vocabulary)
        self.fallback_nonempty = fallback_nonempty
        self.fallback_empty = fallback_empty
        self.decision: CueDecision | None = None
        self._head = ""  # undecided start of the reply
        self._skip = ""  # right after a tag: "separator" (whitespace, one ';'), then "space" (whitespace)
        self._tail = ""  # held-back text that may start markup
        self._fallback_reason: str | None = None  # no valid tag (missing/malformed/unknown): decide on real text
        self._lead = ""  # a continuation's first words begin with this instead of their own leading whitespace

    def resume(self, decision: CueDecision, lead: str = " ") -> None:
        """Parse the model's continuation of a reply already spoken in part under `decision`; its first words
        begin with `lead` ("": with their own leading whitespace, for a model that goes on from inside the
        reply's last sentence: ", and Pluto.")."""
        self.decision = decision
        self._lead = lead

    def feed(self, chunk: str) -> list[ParseEvent]:
        if self.decision is not None:
            return self._feed_text(chunk)
        if self._fallback_reason is not None:
            return self._decide_on_text(self._feed_text(chunk))
        return self._feed_head(chunk)

    def _decide_on_text(self, events: list[ParseEvent]) -> list[ParseEvent]:
        """Without a valid tag the fallback depends on whether words follow (speak) or none do (idle)."""
        text = "".join(e.text for e in events if isinstance(e, TextChunk)).lstrip()
        if not text:
            return []  # whitespace before the first word changes nothing that is spoken
        assert self._fallback_reason is not None
        return [*self._decide(self.fallback_nonempty, True, self._fallback_reason), TextChunk(text)]

    def finish(self) -> list[ParseEvent]:
        """End of the reply: decide whatever is still open, release held-back text."""
        if self.decision is not None:
            tail = self._release_tail()
            return [TextChunk(tail)] if tail else []
        head, self._head = self._head.lstrip(), ""  # whitespace only, or a '<' that never closed
        pending = [*self._feed_text(head), TextChunk(self._release_tail())]
        self._fallback_reason = self._fallback_reason or "missing"
        events = self._decide_on_text(pending)
        if events:
            return events
        return self._decide(
            self.fallback_empty, True, "empty" if self._fallback_reason == "missing" else self._fallback_reason
        )

    # --- the undecided head --------------------------------------------------------------------

    def _feed_head(self, chunk: str) -> list[ParseEvent]:
        head = (self._head + chunk).lstrip()
        self._head = head
        if not head:
            return []
        close = head.find(">", 0, MAX_TAG) if head.startswith("<") else -1
        if close < 0:
            if head.startswith("<") and len(head) < MAX_TAG:
                return []  # the tag may still be arriving
            self._head = ""  # no tag: ordinary text (it may still hold markup to strip)
            self._fallback_reason = "missing"
            return self._decide_on_text(self._feed_text(head))
        tag, rest = head[: close + 1], head[close + 1 :]
        self._head = ""
        self._skip = "separator"
        match = TAG.match(tag)
        if match is not None and match.group(1) in self.vocabulary:
            return self._decide(match.group(1), False) + self._feed_text(rest)
        self._fallback_reason = f"malformed tag {tag!r}" if match is None else f"unknown cue {match.group(1)!r}"
        return self._decide_on_text(self._feed_text(rest))

    def _decide(self, cue: str, fallback: bool, reason: str = "") -> list[ParseEvent]:
        self.decision = CueDecision(cue, fallback, reason)
        return [self.decision]

    # --- text after the decision -----------------------------------------------------------------

    def _feed_text(self, chunk: str) -> list[ParseEvent]:
        if self._skip:
            chunk = chunk.lstrip()
            if chunk.startswith(";") and self._skip == "separator":
                chunk = chunk[1:].lstrip()
                self._skip = "space"
            if not chunk:
                return []  # still inside the separator: the next chunk may continue it
            self._skip = ""
        text = self._tail + chunk
        self._tail = ""
        out = []
        while (start := text.find("<")) >= 0:
            out.append(text[:start])
            rest = text[start:]
            if rest.startswith(MARKUP):
                close = rest.find(">", 0, MAX_TAG)
                if close >= 0:
                    text = rest[close + 1 :]  # drop the whole tag
                elif len(rest) < MAX_TAG:
                    self._tail = rest  # the tag may still be arriving
                    text = ""
                else:
                    text = _drop_markup_token(rest)  # never closed: drop what is markup, keep the words
            elif MARKUP.startswith(rest):
                self._tail = rest  # could become markup with the next chunk
                text = ""
            else:
                out.append("<")
                text = rest[1:]
        out.append(text)
        joined = "".join(out)
        if self._lead and joined.strip():
            joined, self._lead = self._lead + joined.lstrip(), ""
        elif self._lead:
            joined = ""  # whitespace before a continuation's first words: the lead stands for it
        return [TextChunk(joined)] if joined else []

    def _release_tail(self) -> str:
        """At the end: held-back markup (even a truncated one) is dropped, anything else is text."""
        tail, self._tail = self._tail, ""
        text = re.sub(r"<motion:[a-z0-9_]*>?", "", tail)
        partial = re.search(r"<[a-z:]*$", text)
        if partial is not None and MARKUP.startswith(partial.group()):
            text = text[: partial.start()]
        return text


def _drop_markup_token(text: str) -> str:
    """Remove a leading `<motion:name` that never closed."""
    return re.sub(r"^<motion:[a-z0-9_]*", "", text)


def parse_reply(
    chunks: Iterable[str], vocabulary: Iterable[str], fallback_nonempty: str, fallback_empty: str
) -> tuple[CueDecision, str]:
    """Parse a whole chunked reply: the cue decision and the text that goes to TTS."""
    parser = CueParser(vocabulary, fallback_nonempty, fallback_empty)
    events = [event for chunk in chunks for event in parser.feed(chunk)] + parser.finish()
    decision = next(event for event in events if isinstance(event, CueDecision))
    return decision, "".join(event.text for event in events if isinstance(event, TextChunk))
