"""Split streamed reply text into sentences for incremental TTS (paper section 3.2: speech starts before the
whole reply exists).

A sentence ends at `.`, `!`, `?` or `…` (with any closing quotes or brackets) followed by whitespace, except
after a known abbreviation or a single initial. A sentence longer than `max_chars` is cut at its last
clause boundary (`,` `;` `:` `—`) before the limit, or its last space, so a run-on reply cannot starve TTS.
"""

from __future__ import annotations

import re

END = re.compile(r"[.!?…]+[\"')\]]*(?=\s)")
CLAUSE = re.compile(r"[,;:—–](?=\s)")
ABBREVIATIONS = {"mr", "mrs", "ms", "dr", "prof", "st", "vs", "etc", "e.g", "i.e", "approx", "no", "jr", "sr"}


class SentenceSplitter:
    def __init__(self, max_chars: int) -> None:
        self.max_chars = max_chars
        self._buffer = ""

    def feed(self, text: str) -> list[str]:
        self._buffer += text
        sentences = []
        while (cut := self._next_cut()) is not None:
            sentence, self._buffer = self._buffer[:cut].strip(), self._buffer[cut:].lstrip()
            if sentence:
                sentences.append(sentence)
        return sentences

    @property
    def pending(self) -> str:
        """Text fed but not yet cut into a sentence (what an interrupted response had generated past its last one)."""
        return self._buffer

    def flush(self) -> list[str]:
        rest, self._buffer = self._buffer.strip(), ""
        return [rest] if rest else []

    def _next_cut(self) -> int | None:
        for match in END.finditer(self._buffer):
            if not self._is_abbreviation(match.start()):
                return match.end()
        if len(self._buffer) <= self.max_chars:
            return None
        clauses = [m.end() for m in CLAUSE.finditer(self._buffer, 0, self.max_chars + 1) if m.end() <= self.max_chars]
        if clauses:
            return clauses[-1]
        space = self._buffer.rfind(" ", 0, self.max_chars)
        return space if space > 0 else self.max_chars

    def _is_abbreviation(self, dot: int) -> bool:
        if self._buffer[dot] != ".":
            return False
        word = re.search(r"([A-Za-z.]+)$", self._buffer[:dot])
        if word is None:
            return False
        token = word.group(1).lower().strip(".")
        return token in ABBREVIATIONS or (len(token) == 1 and word.group(1).isupper())
