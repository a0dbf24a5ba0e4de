"""Is the utterance so far a finished turn? A rule on the transcript of its pause decode.

Complete when whisper's transcript ends a sentence (".", "?" or "!", not the "..." it writes for a
trail-off) on a word a sentence can end with, not an article, preposition, conjunction or auxiliary
("Can you tell me about?" is not finished, whatever the punctuation). Whisper leaves fragments it is
unsure of unpunctuated ("Hello," heard alone came back as "below"), so an unpunctuated transcript waits;
with an ASR that never punctuates every turn waits `turn.max_silence_ms` (use `turn.detector: silence`
then). Judging unpunctuated transcripts of 4+ words by their last word raised false cut-offs 32 → 38 %.
Measured by `mira eval turn` on 208 labelled pauses (docs/latency.md): this rule cut off 32 % of
mid-sentence pauses and delayed 1 % of finished turns to the longest silence; Smart Turn v3.2
(`turn.detector: smart_turn`) cut off 68 %, a fixed 320 ms of silence 85 %.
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


def transcript_is_complete(text: str) -> bool:
    text = text.rstrip()
    last = _LAST_WORD.search(text.lower())
    if last is None or last.group(1) in DANGLING_WORDS:
        return False
    return text.endswith((".", "?", "!")) and not text.endswith(("...", "…"))
