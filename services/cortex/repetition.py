"""Loop guard on the dialogue model's streamed text: a degenerate repetition is cut before it is spoken.

The embedded 135M model can fall into a loop ("5-5-5-5-…", "I am a robot. I am a robot. …"). A run
of `repeats` consecutive copies of the same unit of one to `max_words` words (numbers count as words)
is a loop: only its first copy is kept, and `looped` tells the caller to stop the generation. Streaming
without speaking a copy too many: text is released only up to a complete word, and from the end of a
unit that the following words begin to repeat it is held until the run breaks (then released) or
reaches `repeats` copies (then dropped). Two copies ("very, very") are ordinary speech; a loop needs
three by default. Holding costs a word or two of delay at most, and the sentence splitter after the
guard waits for a sentence's end anyway.
"""

from __future__ import annotations

import re

WORD = re.compile(r"[\w']+")
SENTENCE_END = re.compile(r"[.!?…]+")


def _periodic_tail(words: list[str], size: int) -> int:
    """How many of the last words repeat the words `size` before them: the copies after the first, in words."""
    run = 0
    while run < len(words) - size and words[-1 - run] == words[-1 - run - size]:
        run += 1
    return run


class RepetitionGuard:
    def __init__(self, repeats: int, max_words: int) -> None:
        self.repeats = repeats
        self.max_words = max_words
        self.looped = False
        self._text = ""  # everything fed
        self._released = 0  # characters of it passed on
        self._checked = 0  # words of it checked for a loop

    def feed(self, text: str) -> str:
        """The part of the text so far that can be spoken now."""
        if self.looped:
            return ""
        self._text += text
        return self._release(final=False)

    def finish(self) -> str:
        """The end of the text: whatever is held and not a loop."""
        if self.looped:
            return ""
        return self._release(final=True)

    def _release(self, final: bool) -> str:
        matches = list(WORD.finditer(self._text))
        if matches and not final and matches[-1].end() == len(self._text):
            matches.pop()  # the last word may still be growing ("5" → "55")
        words = [match.group().lower() for match in matches]
        # Up to the last complete word: a separator after it ("5-") waits for the word that follows.
        upto = len(self._text) if final else (matches[-1].end() if matches else 0)
        for count in range(self._checked + 1, len(words) + 1):  # each new word may complete a loop
            for size in range(1, self.max_words + 1):
                run = _periodic_tail(words[:count], size)
                if run >= (self.repeats - 1) * size:
                    self.looped = True
                    # The first copy with its sentence end ("I like you."), without a separator ("5-").
                    first_end = matches[count - run - 1].end()
                    stop = SENTENCE_END.match(self._text, first_end)
                    return self._emit(stop.end() if stop else first_end)
        self._checked = len(words)
        for size in range(1, self.max_words + 1):
            run = _periodic_tail(words, size)
            if run and not final:
                upto = min(upto, matches[len(words) - run - 1].end())  # a copy may be beginning: wait
        return self._emit(upto)

    def _emit(self, upto: int) -> str:
        upto = max(upto, self._released)
        out, self._released = self._text[self._released : upto], upto
        return out
