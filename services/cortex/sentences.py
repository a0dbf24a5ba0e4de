"""Split streamed reply text into sentences for incremental TTS (paper section 3.2: speech starts before the
whole reply exists).

A sentence ends at `.`, `!`, `?` or `…` (with any closing quotes or brackets) followed by whitespace, except
after a known abbreviation or a single initial. A sentence longer than `max_chars` is cut at its last
clause boundary (`,` `;` `:` `—`) before the limit, or its last space, so a run-on reply cannot starve TTS.

With `first_words`, a response's first piece leaves early: at its first sentence end or clause boundary,
or at a phrase boundary after `first_words` words (any word boundary a few words later), whichever comes
first, so speech starts before the model has finished the first sentence (later pieces stay whole
sentences: the voice's prosody is built per piece). A phrase boundary is taken to be a word a phrase
starts with after a content word ("cloudy | in Berlin"): the cut never falls inside a number ("three |
hundred") or after a word that cannot end a phrase ("the | moon").
"""

from __future__ import annotations

import re

from services.cortex.spoken_numbers import WORD_VALUES

END = re.compile(r"[.!?…]+[\"')\]]*(?=\s)")
CLAUSE = re.compile(r"[,;:—–](?=\s)")
ABBREVIATIONS = {"mr", "mrs", "ms", "dr", "prof", "st", "vs", "etc", "e.g", "i.e", "approx", "no", "jr", "sr"}
COMPLETE_WORD = re.compile(r"\S+(?=\s)")
LAST_WORD_CUT = 5  # words past `first_words` after which any boundary after a content word will do
NUMBER_WORDS = set(WORD_VALUES) | {"hundred", "thousand", "million", "billion", "point", "and"}
# Words a phrase often starts with, and (with the rest) words a phrase does not end on.
PHRASE_STARTS = {
    "a", "an", "the", "this", "these", "those", "my", "your", "his", "our", "their", "to", "of", "in", "on",
    "at", "by", "for", "with", "from", "into", "about", "and", "or", "but", "so", "if", "as", "than", "because",
    "when", "while", "is", "are", "was", "were", "will", "would", "can", "could", "should", "that", "which",
    "who", "where", "after", "before", "since", "until", "like", "around", "over", "under", "through", "during",
    "without", "between", "near",
}  # fmt: skip
# Object pronouns ("help you | with that") may end a phrase; these may not.
FUNCTION_WORDS = PHRASE_STARTS | {
    "its", "be", "been", "am", "do", "does", "did", "has", "have", "had", "not", "very", "more", "most", "some",
    "any", "no", "every", "each", "i", "we", "they", "he", "she", "i'm", "you're", "we're", "they're", "it's",
    "there", "what",
}  # fmt: skip


class SentenceSplitter:
    def __init__(self, max_chars: int, first_words: int = 0) -> None:
        self.max_chars = max_chars
        self.first_words = first_words  # 0: the first piece is a whole sentence too
        self.first_is_partial = False  # the first piece was cut before its sentence ended
        self._first_pending = first_words > 0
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
        if self._first_pending:
            return self._first_cut()
        return self._sentence_cut()

    def _first_cut(self) -> int | None:
        sentence = self._sentence_cut()
        clause = next((m.end() for m in CLAUSE.finditer(self._buffer)), None)
        candidates = [cut for cut in (sentence, clause, self._word_cut()) if cut is not None]
        if not candidates:
            return None
        cut = min(candidates)
        self._first_pending = False
        self.first_is_partial = cut != sentence
        return cut

    def _word_cut(self) -> int | None:
        """The first phrase boundary after `first_words` words; failing one by `LAST_WORD_CUT` words more, the
        first boundary after a content word outside a number (the next word must be complete to judge)."""
        words = [(m.end(), _bare(m.group())) for m in COMPLETE_WORD.finditer(self._buffer)]
        for index in range(self.first_words - 1, len(words) - 1):
            end, word = words[index]
            following = words[index + 1][1]
            content = word not in FUNCTION_WORDS and not _numeric(word)
            late = index + 1 >= self.first_words + LAST_WORD_CUT
            if content and (following in PHRASE_STARTS or (late and not _numeric(following))):
                return end
        return None

    def _sentence_cut(self) -> int | None:
        for match in END.finditer(self._buffer):
            if not self._is_abbreviation(match.start()):
                if len(self._buffer[: match.end()].strip()) <= self.max_chars:
                    return match.end()
                break  # a sentence too long even where it ends: cut as if its end had not arrived yet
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


def _bare(word: str) -> str:
    return word.lower().strip("\"'()[]“”‘’")


def _numeric(word: str) -> bool:
    return word in NUMBER_WORDS or any(c.isdigit() for c in word)
