"""Requests the robot cannot carry out are declined honestly, in words taken from the request.

The embedded 135M model answered "Can you bring me a glass of water?" with "I've brought you a glass of
water." A robot must never claim an action it cannot perform, so a turn that asks it to handle something
(bring, fetch, open, clean, …) or to sense something (see, look at, watch, …) that it has no means for is
answered with one deterministic line before the model is asked: "I can't bring you a glass of water: I can
talk, gesture with my arms, tell you the weather and the time, set timers and play music." What it can and
cannot do is the persona's (`dialogue.capabilities`, configs/persona.yaml).

What counts as such a request:

- one of the `cannot` phrases right after a request's form ("can you", "could you please", "I need you to",
  …), anywhere in the turn ("Hey MIRA, can you open the window?");
- one opening a clause with an object after it, as an order ("Bring me my keys.", "Look at this!");
  "Close enough." or "Watch out!" has none, so it is no order;
- a sensing question about the person's things ("What am I holding?", "What colour is my shirt?"); "What
  colour is the sky?" needs no eyes and is left to the model.

An action on the robot itself ("Can you open your hands?", "See you later!") is left to the model too.
The action is said back with the pronouns turned ("bring me" → "bring you"); a sensing question becomes
what the robot cannot see ("I can't see what you are holding").
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from mira_common.config import CapabilitiesConfig, MiraConfig

CLAUSE_END = re.compile(r"[,.;:!?]+")
WORD = re.compile(r"[\w']+")
REQUEST_FORMS = (
    "can you",
    "could you",
    "would you",
    "will you",
    "can u",
    "would you mind",
    "are you able to",
    "i need you to",
    "i want you to",
    "i'd like you to",
    "i would like you to",
    "please",
)  # fmt: skip  (not "do you": "do you see what I mean?")
FILLERS = {"please", "just", "quickly", "maybe", "kindly", "also", "go", "and", "come"}  # "could you go and fetch"
OBJECTS = {
    "the", "a", "an", "my", "this", "that", "these", "those", "me", "it", "some", "them", "us", "him", "her", "our",
    "what", "something", "anything", "everything",
}  # fmt: skip
ROBOT_ITSELF = {"you", "yourself", "your", "ya", "out", "on", "over"}  # "see you", "watch out", "hold on"
DEICTIC = {"i", "i'm", "my", "me", "this", "that", "these", "those", "here"}  # about what is in front of the robot
SWAP = {
    "i": "you", "me": "you", "my": "your", "mine": "yours", "myself": "yourself", "i'm": "you're", "i've": "you've",
    "i'll": "you'll", "i'd": "you'd", "we": "you", "us": "you", "our": "your", "ours": "yours", "you": "me",
    "your": "my", "yours": "mine", "yourself": "myself",
}  # fmt: skip
CONTRACTIONS = {"what's": ("what", "is"), "i'm": ("i", "am"), "who's": ("who", "is"), "how's": ("how", "is")}
AUXILIARIES = {"am", "is", "are", "was", "were", "do", "does", "did"}
PREPOSITIONS = {"in", "on", "at", "under", "behind", "inside", "near", "next"}
WH = {"what", "which", "who", "how", "where"}
MAX_ACTION_WORDS = 10
MAX_WH_WORDS = 3


@dataclass(frozen=True)
class Inability:
    kind: str  # the `cannot` list it falls under: "handle", "sense", …
    action: str  # what was asked, as the robot says it: "bring you a glass of water"


def uses_capability_guard(config: MiraConfig) -> bool:
    guard = config.dialogue.capabilities.guard
    return guard == "on" or (guard == "auto" and config.llm.backend == "llama_cpp")


def cannot_do(text: str, config: CapabilitiesConfig) -> Inability | None:
    """What the turn asks the robot to do that it cannot, or None."""
    phrases = sorted(
        ((phrase.lower().split(), kind) for kind, listed in config.cannot.items() for phrase in listed),
        key=lambda item: len(item[0]),
        reverse=True,  # "pick up" before "pick"
    )
    for clause in CLAUSE_END.split(text.lower().replace("’", "'")):
        words = WORD.findall(clause)
        for start in _request_starts(words):
            found = _action_at(words, start, phrases, ordered=False)
            if found is not None:
                return found
        found = _action_at(words, 0, phrases, ordered=True)
        if found is not None:
            return found
        question = _sensing_question(words, config)
        if question is not None:
            return question
    return None


def reply(inability: Inability, config: CapabilitiesConfig) -> str:
    """The persona's honest answer: what it cannot do, then what it can."""
    can = list(config.can)
    abilities = can[0] if len(can) == 1 else ", ".join(can[:-1]) + " and " + can[-1]
    return config.reply.replace("{action}", inability.action).replace("{abilities}", abilities)


def _request_starts(words: list[str]) -> list[int]:
    """Where the words after each request form begin."""
    starts = []
    for form in REQUEST_FORMS:
        head = form.split()
        for i in range(len(words) - len(head) + 1):
            if words[i : i + len(head)] == head:
                starts.append(i + len(head))
    return sorted(set(starts))


def _action_at(words: list[str], start: int, phrases: list[tuple[list[str], str]], ordered: bool) -> Inability | None:
    """The action beginning at `start` (after any fillers), if it is one the robot cannot do.

    `ordered`: the clause's first words, an order only with an object after the phrase ("Open the window").
    """
    while start < len(words) and words[start] in FILLERS:
        start += 1
    for phrase, kind in phrases:
        end = start + len(phrase)
        if words[start:end] != phrase:
            continue
        following = words[end] if end < len(words) else None
        if following in ROBOT_ITSELF or (ordered and following not in OBJECTS):
            return None
        action = words[start : start + MAX_ACTION_WORDS]
        while action and action[-1] in FILLERS:  # "…for me please"
            action.pop()
        return Inability(kind, " ".join(SWAP.get(word, word) for word in action))
    return None


def _sensing_question(words: list[str], config: CapabilitiesConfig) -> Inability | None:
    said = " ".join(words)
    for question in config.sensing_questions:
        at = re.search(rf"\b{re.escape(question.lower())}\b", said)
        if at is None:
            continue
        asked = said[at.start() :].split()
        if not DEICTIC & set(asked):
            return None  # "what colour is the sky" asks nothing of the robot's eyes
        seen = _indirect(asked)
        return Inability("sense", f"{config.sense_verb} {seen}" if seen else config.sense_verb)
    return None


def _indirect(question: list[str]) -> str | None:
    """A wh-question as the robot would say it back: "what am I holding" → "what you are holding",
    "what colour is my shirt" → "what colour your shirt is", "how do I look" → "how you look"."""
    words = [part for word in question for part in CONTRACTIONS.get(word, (word,))]
    if not words or words[0] not in WH:
        return None
    aux = next((i for i, word in enumerate(words[: MAX_WH_WORDS + 1]) if word in AUXILIARIES), None)
    if aux is None or aux + 1 >= len(words):
        return None
    wh, verb, rest = words[:aux], words[aux], words[aux + 1 :]
    if rest[0] in ("you", "your"):
        return None  # about the robot itself
    if verb in ("do", "does", "did"):
        said = [*wh, *rest]  # "how do I look" → "how I look"
    elif rest[0] in PREPOSITIONS:
        said = [*wh, verb, *rest]  # "what is in my hand"
    elif rest[0] == "i":
        said = [*wh, "i", "are" if verb == "am" else verb, *rest[1:]]  # "what am I holding" → "what you are holding"
    else:
        said = [*wh, *rest, verb]  # "what colour is my shirt" → "what colour my shirt is"
    return " ".join(SWAP.get(word, word) for word in said)
