"""Replies that do not answer: a bare refusal, or a reply to a greeting or a question about the robot that misses
what it was asked.

The embedded 135M model answers a fair share of ordinary turns — a greeting, "who are you?", a story —
that way. A bare refusal is a reply made only of refusal words with at least one marker among them
(no, not, can't, sorry, …); a reason or an offer ("I can't fetch things, but I can tell you the time")
brings other words and is not bare. It is judged only for turns it can never fit (`answerable_act`):
a greeting, a question about the robot itself, any other question or request. An objection ("No,
wait…") may well be answered with "I'm sorry.", and so may a sad remark.

Some acts also say what their answer must mention (`mentions`): a greeting is greeted back, "what is your
name?" (or "who are you?") is answered with the robot's name, "what can you do?" with one of its abilities.
The model answered them "is a simple way to say "help" …" and "I can do a lot."; the persona's introduction
says all of it.
"""

from __future__ import annotations

import re
from typing import Literal

from mira_common.config import MiraConfig
from services.cortex.arbiter import GREETINGS
from services.cortex.cue_prior import GREETING_PHRASES, dialogue_act

MARKERS = {
    "no", "not", "can't", "cannot", "sorry", "won't", "nope", "afraid", "unfortunately", "unable", "don't",
    "couldn't", "apologize", "apologise",
}  # fmt: skip
REFUSAL_WORDS = MARKERS | {
    "i", "i'm", "im", "am", "i'll", "i'd", "me", "you", "it", "that", "this", "that's", "it's", "can", "could", "do",
    "will", "would", "be", "to", "with", "help", "really", "so", "very", "but", "able", "know", "sure", "oh",
    "well", "thank", "thanks", "there", "is", "nothing", "anything", "please",
}  # fmt: skip
ABOUT_NAME = re.compile(
    r"\bwho are you\b|\byour name\b|\babout yourself\b|\bintroduce yourself\b|\bwhat are you called\b"
    r"|\bwhat should i call you\b"
)
ABOUT_ABILITIES = re.compile(
    r"\bwhat (?:else )?can you do\b|\bwhat are you able\b|\bwhat are you good at\b|\bhow can you help\b"
    r"|\bwhat do you do\b|\byour (?:abilities|skills)\b"
)
ABOUT_SELF = re.compile(r"\bwhat are you\b|\bare you a robot\b")
GREETED = (*sorted(GREETINGS), *GREETING_PHRASES, "greetings", "welcome", "nice to see you", "howdy")
# Words of the abilities that say nothing alone ("tell you the weather" → weather).
NOT_ABILITIES = {"tell", "you", "the", "and", "with", "my", "set", "play", "a", "of", "to", "your", "me"}

Act = Literal["greeting", "name", "abilities", "self", "question"]


def uses_refusal_guard(config: MiraConfig) -> bool:
    guard = config.dialogue.refusal_guard
    return guard == "on" or (guard == "auto" and config.llm.backend == "llama_cpp")


def is_bare_refusal(text: str) -> bool:
    """A reply that is nothing but a refusal. An empty one is not: no words is the paper's idle reply."""
    words = set(re.findall(r"[\w']+", text.lower().replace("’", "'")))
    return bool(words & MARKERS) and words <= REFUSAL_WORDS


def answerable_act(text: str) -> Act | None:
    """The user turn's act when a bare refusal can never answer it, else None."""
    said = " ".join(re.findall(r"[\w']+", text.lower()))
    if ABOUT_NAME.search(said):
        return "name"
    if ABOUT_ABILITIES.search(said):
        return "abilities"
    if ABOUT_SELF.search(said):
        return "self"
    act = dialogue_act(text)
    return act if act in ("greeting", "question") else None


def mentions(act: Act, config: MiraConfig) -> tuple[str, ...]:
    """What an answer to `act` must mention, one of them at least: () when any answer that is no refusal will do."""
    match act:
        case "greeting":
            return GREETED
        case "name":
            return (config.arbiter.robot_name,)
        case "abilities":
            words = [w for ability in config.dialogue.capabilities.can for w in re.findall(r"[\w']+", ability.lower())]
            return tuple(dict.fromkeys(w for w in words if w not in NOT_ABILITIES))
        case _:
            return ()


def mentions_any(text: str, phrases: tuple[str, ...]) -> bool:
    """Whether `text` says one of the phrases (whole words, any case; a plural counts: "timer" in "timers")."""
    said = " ".join(re.findall(r"[\w']+", text.lower().replace("’", "'")))
    stems = (p.lower().removesuffix("s") if " " not in p and len(p) > 3 else p.lower() for p in phrases)
    return any(re.search(rf"\b{re.escape(stem)}s?\b", said) for stem in stems)
