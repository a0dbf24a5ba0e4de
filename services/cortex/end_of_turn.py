"""Is the utterance so far a finished turn? A rule on the transcript of its pause decode.

Complete when whisper's transcript ends a sentence (".", "?" or "!", not the "..." it writes for a
trail-off) on a word a sentence can end with, not an article, preposition, conjunction or auxiliary
("Can you tell me about?" is not finished, whatever the punctuation); an unpunctuated transcript of
four words or more is judged by that last word alone. Measured by `mira eval turn` on
labelled pauses (docs/latency.md): this rule cut off 26 % of mid-sentence pauses and delayed 1 % of
finished turns to the longest silence; Smart Turn v3.2 (`turn.detector: smart_turn`) cut off 68 % on the
same synthesized voices, and a fixed 320 ms of silence 85 %.
"""

from __future__ import annotations

import re

# Words an English sentence rarely ends with: after one of these the speaker is not done.
DANGLING_WORDS = frozenset((
    "a", "an", "the", "my", "your", "his", "her", "its", "our", "their", "this", "these", "those", "every",
    "and", "or", "but", "nor", "because", "if", "when", "while", "whether", "although", "though", "unless", "until",
    "than", "which", "whose", "of", "to", "in", "on", "at", "for", "with", "from", "by", "about", "into", "onto",
    "under", "between", "through", "during", "without", "is", "are", "was", "were", "am", "be", "been", "being",
    "will", "would", "can", "could", "should", "shall", "may", "might", "must", "do", "does", "did", "have", "has",
    "had", "i", "we", "they", "he", "she", "um", "uh", "er",
))  # fmt: skip
_LAST_WORD = re.compile(r"([a-z']+)\W*$")
_PUNCTUATION = re.compile(r"[.,;:!?…]")
# Whisper leaves a word or two of a fragment unpunctuated ("Hello," heard alone came back as "below"): a
# shorter unpunctuated transcript waits; a longer one is an ASR that does not punctuate.
UNPUNCTUATED_MIN_WORDS = 4


def transcript_is_complete(text: str) -> bool:
    """Whisper's punctuation and the last word; a transcript with no punctuation at all (an ASR that does not
    punctuate) is judged by its last word alone, when it has `UNPUNCTUATED_MIN_WORDS`."""
    text = text.rstrip()
    last = _LAST_WORD.search(text.lower())
    if last is None or last.group(1) in DANGLING_WORDS:
        return False
    if not _PUNCTUATION.search(text):
        return len(text.split()) >= UNPUNCTUATED_MIN_WORDS
    return text.endswith((".", "?", "!")) and not text.endswith(("...", "…"))
