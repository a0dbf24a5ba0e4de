"""A request for a story: the turn a reply must answer with one.

Asked for a story, the embedded 135M model answered with a title ("(robot, dance)"), a number ("4738.1") or a
line about itself half the time; made to open with the story's own first words ("Once upon a time"), it told
one every time (six requests, 28–65 words, each about what was asked). `dialogue.story_opening` holds those
words; a backend with a grammar (llama_cpp) holds the reply to them.
"""

from __future__ import annotations

import re

# "tell me a story", "could you read me a bedtime story", "make up a tale about …", "do you know any stories?"
ASKS = re.compile(
    r"\b(?:tell|read|make up|invent|share|know|have|give)\b(?:\s+\w+){0,4}?\s+"
    r"(?:story|stories|tale|tales|fairy tale|fable)\b"
)
NAMED = re.compile(r"\b(?:bedtime|short|funny|scary|little|quick) (?:story|tale)\b|\bstory about\b")


def asks_for_story(text: str) -> bool:
    said = " ".join(re.findall(r"[\w']+", text.lower()))
    return bool(ASKS.search(said) or NAMED.search(said))
