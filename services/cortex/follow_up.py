"""Elliptical follow-ups to a tool turn: "And tomorrow?", "What about Paris?", "In Tokyo?".

Someone who has just asked for the weather in London and says "And tomorrow?" means the weather in London
tomorrow; after "What time is it?", "And in Tokyo?" means the time there. The embedded model cannot tell (it
reused today's numbers, and spoke Berlin's time as Tokyo's), so right after a routed tool call the router
reads such a turn as the same call again, with the arguments the turn names changed (tool_router.py).

A turn leans on the previous one when it opens with one of `tools.follow_up_openers` ("and", "what about",
"how about") or, without an opener, is a bare phrase ("Tomorrow?", "In Tokyo?"); either way at most
`tools.follow_up_max_words` words are left after the opener, since a longer sentence stands on its own. This
module finds that fragment and a name in it; which arguments the fragment names is the router's business,
and a fragment that names none ("And you?", "And then what happened?") is no follow-up.
"""

from __future__ import annotations

import re
from collections.abc import Collection, Sequence
from dataclasses import dataclass

WORD = re.compile(r"[\w']+")
# Lower-case words inside a place's name ("Rio de Janeiro", "Stratford upon Avon").
NAME_PARTICLES = {"de", "da", "do", "del", "della", "di", "la", "le", "les", "van", "von", "upon", "on"}
MAX_NAME_WORDS = 3


@dataclass(frozen=True)
class Fragment:
    text: str  # the turn without its opener, as written: capitals kept, since a name after an opener is a place
    opened: bool  # it began with an opener


def fragment(text: str, openers: Sequence[str], max_words: int) -> Fragment | None:
    """The part of `text` that leans on the previous turn, or None for a turn that stands on its own.

    Openers may follow one another ("And what about Paris?"): all of them are taken off.
    """
    words = WORD.findall(text)
    heads = sorted((opener.split() for opener in openers), key=len, reverse=True)  # "and what about" before "and"
    opened = False
    while True:
        lower = [word.lower() for word in words]
        head = next((h for h in heads if h and lower[: len(h)] == h), None)
        if head is None:
            break
        words, opened = words[len(head) :], True
    if not 0 < len(words) <= max_words:
        return None
    return Fragment(" ".join(words), opened)


def proper_name(text: str, not_names: Collection[str]) -> str | None:
    """The first capitalised name in `text` ("what about New York tomorrow" → "New York"), else None.

    A run of capitalised words, with lower-case particles inside it ("Rio de Janeiro"); a word in `not_names`
    (lower case: "I", the days, …) ends it. Only a name after an opener is taken for a place: at the start of a
    sentence every word is capitalised.
    """
    words = WORD.findall(text)
    for start, word in enumerate(words):
        if not _capitalised(word, not_names):
            continue
        run = [word]
        for follower in words[start + 1 :]:
            if len([w for w in run if w.lower() not in NAME_PARTICLES]) >= MAX_NAME_WORDS:
                break
            if _capitalised(follower, not_names) or follower.lower() in NAME_PARTICLES:
                run.append(follower)
            else:
                break
        while run and run[-1].lower() in NAME_PARTICLES:  # "Paris de" is not a name
            run.pop()
        return " ".join(run)
    return None


def _capitalised(word: str, not_names: Collection[str]) -> bool:
    return word[:1].isupper() and word.lower() not in not_names and word.lower() not in NAME_PARTICLES
