"""Is a transcript the robot's own speech heard back? Fuzzy, in-order word overlap with what it played.

Echo transcripts rarely repeat the robot exactly: ASR drops, adds and mishears words ("top" for "stop").
The transcript is aligned, word by word and in order, with the best-matching stretch of the robot's words
(an approximate substring search at word level: a dropped, added or replaced word costs one; two words at
least `similarity` alike by their letters, sharing their first letter or last two, count as the same). Its
echo share is the part of the transcript that alignment explains. Echo explains nearly all of it; a person
who reuses a few of the robot's words ("tell me more about the fox") adds words of their own, and their
shared words are rarely in one stretch of the robot's speech.
"""

from __future__ import annotations

from difflib import SequenceMatcher
from functools import lru_cache


@lru_cache(maxsize=4096)
def _alike(a: str, b: str, similarity: float) -> bool:
    if a == b:
        return True
    shorter, total = min(len(a), len(b)), len(a) + len(b)
    # Cheap tests first (a decision has a few milliseconds): 2·shorter/total bounds the ratio, and a misheard
    # word keeps its start or its ending ("forrest" for "forest", "top" for "stop").
    if shorter < 3 or 2 * shorter / total < similarity or (a[0] != b[0] and a[-2:] != b[-2:]):
        return False
    return SequenceMatcher(None, a, b).ratio() >= similarity


def echo_share(said: list[str], played: list[str], similarity: float) -> float:
    """The share of `said` explained by an in-order alignment with one stretch of `played` (0 to 1)."""
    if not said or not played:
        return 0.0
    # Sellers' algorithm at word level: row j holds the least cost of aligning said[:i] so that it ends at
    # played[j - 1], starting anywhere in `played` (the first row is free).
    previous = [0] * (len(played) + 1)
    for i, word in enumerate(said, 1):
        current = [i] + [0] * len(played)
        for j, heard in enumerate(played, 1):
            replaced = previous[j - 1] + (0 if _alike(word, heard, similarity) else 1)
            current[j] = min(replaced, previous[j] + 1, current[j - 1] + 1)
        previous = current
    return max(0.0, 1 - min(previous) / len(said))
