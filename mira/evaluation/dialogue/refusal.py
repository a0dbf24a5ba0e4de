"""Bare refusals, as this evaluation judges them: a reply that declines and says nothing else.

"I'm sorry, no.", "I can't.", "Sorry, I don't know." and "I'm afraid I can't help with that." are bare:
every word is a declining word (no, not, can't, sorry, …) or a word that carries nothing on its own
(I, that, help, really, …), and at least one declines. A reason, an offer or an answer brings words of
its own — "I can't fetch things, but I can tell you the time." names what it cannot and can do — and is
not bare. An empty reply is not a refusal (the `no_bare_refusal` check fails it for saying nothing).

The word lists are this evaluation's own, on purpose: CORTEX has a refusal guard of its own
(`services/cortex/refusal.py`), and an evaluation that judged replies by the guard's definition could
never see the guard miss.
"""

from __future__ import annotations

from mira.evaluation.dialogue.facts import words

DECLINING = frozenset({
    "no", "not", "can't", "cannot", "cant", "won't", "sorry", "unable", "afraid", "unfortunately", "don't",
    "couldn't", "wouldn't", "shouldn't", "nope", "apologize", "apologise", "apologies", "refuse",
})  # fmt: skip
EMPTY_WORDS = frozenset({
    "i", "i'm", "i'd", "i'll", "im", "me", "my", "you", "your", "we", "it", "it's", "that", "that's", "this",
    "there", "is", "am", "are", "be", "do", "does", "can", "could", "will", "would", "should", "to", "with",
    "for", "of", "at", "the", "a", "an", "and", "but", "or", "so", "oh", "well", "really", "very", "just",
    "all", "help", "able", "know", "sure", "please", "thanks", "thank", "anything", "nothing", "something",
    "right", "now", "here", "way", "thing", "things", "doing", "yes", "okay", "ok", "hmm", "um",
})  # fmt: skip


def is_bare_refusal(text: str) -> bool:
    said = set(words(text))
    return bool(said & DECLINING) and said <= DECLINING | EMPTY_WORDS
