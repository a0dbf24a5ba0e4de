"""Questions about the conversation itself: "What did I just ask you?", "What did you say?".

The answer is in the history, and the prompt shows it (the request, then the robot's spoken answer), yet the
135M model answered "You asked for the weather, and I just got a new one today.": the city it had been asked
about was lost ("Today I said it is today in Beijing." lost the weather). So a question about the last turn
gets a screen (screening.Recalls): that turn said back — "You asked me: What's the weather in Beijing?"
(`dialogue.recall_user_reply`) or "I said: …" (`dialogue.recall_robot_reply`) — with what the turn named: its
proper names and the capitalised arguments of a call routed for it ("Beijing", "Clair de Lune"), all of
which the reply's first sentence must say, and its topic (its other content words: "weather"), one of which
it must say. Otherwise the turn said back replaces it. A turn that named nothing is left to the model.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from mira_common.config import DialogueConfig
from services.cortex.dialogue import ChatMessage
from services.cortex.verbalizer import Statement

ABOUT_USER = re.compile(
    r"\bwhat (?:did|do) i (?:just |last )?(?:ask|say|want|tell)\b|\bwhat was my (?:last )?(?:question|request)\b"
    r"|\bwhat (?:was it|is it) (?:that )?i (?:just )?(?:asked|said)\b"
)
ABOUT_ROBOT = re.compile(
    r"\bwhat did you (?:just )?say\b|\bwhat was your (?:last )?answer\b|\bwhat (?:was it|is it) (?:that )?you "
    r"(?:just )?said\b"
)
WORD = re.compile(r"[\w'’]+|[.!?]")
PRONOUNS = {"i", "i'm", "i'd", "i'll", "i've"}
MIN_TOPIC_CHARS = 4  # shorter words are function words ("the", "for", "can")
NOT_TOPICS = {
    "what's", "what", "that", "that's", "this", "with", "have", "about", "like", "tell", "please", "could", "would",
    "should", "there", "their", "they", "them", "your", "from", "will", "when", "where", "which", "just", "some",
    "much", "many", "does", "doing", "been", "were", "want", "know", "really", "going", "into", "than", "then",
    "also", "very", "okay", "it's", "i'm", "you're", "here", "thanks", "thank",
}  # fmt: skip


@dataclass(frozen=True)
class Recollection:
    statement: Statement  # the turn said back, with the names a reply must all say
    topics: tuple[str, ...]  # the turn's other content words: a reply must say one of them


Target = Literal["user", "assistant"]


def recall_target(text: str) -> Target | None:
    """Whose last turn the question is about: the person's ("what did I ask?") or the robot's, or None."""
    said = " ".join(re.findall(r"[\w']+", text.lower().replace("’", "'")))
    if ABOUT_USER.search(said):
        return "user"
    if ABOUT_ROBOT.search(said):
        return "assistant"
    return None


def proper_names(text: str, not_names: set[str]) -> list[str]:
    """Capitalised words that do not open a sentence ("What's the weather in Beijing?" → ["Beijing"])."""
    names: list[str] = []
    opening = True
    for token in WORD.findall(text):
        if token in ".!?":
            opening = True
            continue
        if not opening and token[:1].isupper() and token.lower() not in PRONOUNS | not_names:
            names.append(token)
        opening = False
    return names


def topics(text: str, names: Sequence[str]) -> tuple[str, ...]:
    """The content words of a turn besides its names ("What's the weather in Beijing?" → ("weather",))."""
    named = {word.lower() for name in names for word in re.findall(r"[\w']+", name)}
    words = re.findall(r"[\w']+", text.lower().replace("’", "'"))
    kept = (w for w in words if len(w) >= MIN_TOPIC_CHARS and w not in NOT_TOPICS and w not in named)
    return tuple(dict.fromkeys(w for w in kept if not w.isdigit()))


def recall(text: str, earlier: Sequence[ChatMessage], config: DialogueConfig, robot_name: str) -> Recollection | None:
    """What a reply to `text` must say of the last turn, or None when `text` asks nothing of it or that turn named
    nothing to check. `earlier`: the history before this turn."""
    target = recall_target(text)
    if target is None:
        return None
    index = next((i for i in range(len(earlier) - 1, -1, -1) if earlier[i].role == target and earlier[i].content), None)
    if index is None:
        return None
    said = earlier[index].content
    names = proper_names(said, {robot_name.lower()})
    if target == "user":
        # The calls routed for it: the router capitalises the places and titles it read from the request.
        arguments = [value for m in earlier[index + 1 :] for call in m.tool_calls for value in call.arguments.values()]
        names += [value for value in arguments if isinstance(value, str) and value[:1].isupper()]
    if not names:
        return None
    template = config.recall_user_reply if target == "user" else config.recall_robot_reply
    statement = Statement(template.replace("{said}", said), tuple(dict.fromkeys(names)))
    return Recollection(statement, topics(said, names) if target == "user" else ())
