"""Deliberative Turn Arbiter (paper section 3.2): IGNORE / REPLY / INTERRUPT_AND_REPLY for a final transcript.

Deterministic rules decide the unambiguous cases (empty, filler, laughter, a backchannel or no content word
("the", "M-A-M.") during playback, stop commands, the wake word, an echo of the robot's own speech, someone
else named as the one spoken to);
everything else goes to a backend — the addressivity classifier (backends/arbiter_learned.py), a language
model, or the keyword `LexicalClassifier` — given the transcript, playback state, the
robot's current or last utterance, recent history and the preliminary rule outcome. A backend error
or timeout falls back to a safe decision: do not interrupt playback (IGNORE, so the response carries
on), reply when the robot is idle (REPLY: better to answer a bystander than to ignore the user).
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

from mira_common.config import ArbiterConfig
from mira_common.protocol.client import Decision
from mira_common.words import phrase, words
from services.cortex.backchannels import Backchannels
from services.cortex.hold import HoldPhrases
from services.cortex.self_echo import echo_share


@dataclass(frozen=True)
class Turn:
    role: str  # "user" or "assistant"
    text: str


@dataclass(frozen=True)
class TurnContext:
    transcript: str
    playback_active: bool
    robot_utterance: str = ""  # what the robot is saying now, or said last
    # What its audio played in the last `arbiter.echo_window_s` (by the playhead); empty where no playhead is
    # known (an eval file, typed input): the echo rule then compares with `robot_utterance`.
    robot_played: str = ""
    history: tuple[Turn, ...] = ()
    affect: str | None = None


@dataclass(frozen=True)
class ArbiterDecision:
    decision: Decision
    basis: str  # "rule", "model" or "fallback"
    rule: str | None
    reason: str
    latency_ms: float


class ArbiterBackend(Protocol):
    """Decides the ambiguous cases; `preliminary` is what the rules alone would have said."""

    name: str

    def classify(self, context: TurnContext, preliminary: Decision) -> tuple[Decision, str]: ...


class TurnArbiter:
    def __init__(
        self, config: ArbiterConfig, backend: ArbiterBackend, clock: Callable[[], float] = time.perf_counter
    ) -> None:
        self.config = config
        self.backend = backend
        self.clock = clock
        self._fillers = {phrase(p) for p in config.fillers}
        self._laughter = {phrase(p) for p in config.laughter}
        self._backchannels = {phrase(p) for p in config.backchannels}
        self._stops = HoldPhrases(config)
        self._listener_sounds = Backchannels(config)
        self._wake = sorted({phrase(p) for p in config.wake_words}, key=len, reverse=True)
        self._name = set(words(config.robot_name))
        # Words whisper capitalises before a comma that name nobody ("Hmm, …", "Yeah, …", "Honestly, …").
        self._no_names = {*self._fillers, *self._backchannels, *map(phrase, config.laughter), *DISCOURSE_MARKERS}
        self._no_names |= self._name

    def decide(self, context: TurnContext) -> ArbiterDecision:
        start = self.clock()
        ruled = self.rule(context)
        if ruled is not None:
            rule, decision, reason = ruled
            return ArbiterDecision(decision, "rule", rule, reason, (self.clock() - start) * 1e3)
        preliminary = Decision.INTERRUPT_AND_REPLY if context.playback_active else Decision.REPLY
        try:
            decision, reason = self.backend.classify(context, preliminary)
            basis = "model"
        except Exception as exc:  # any backend failure: the documented safe decision
            decision = Decision.IGNORE if context.playback_active else Decision.REPLY
            basis, reason = "fallback", f"{self.backend.name} failed: {type(exc).__name__}: {exc}"
        elapsed_ms = (self.clock() - start) * 1e3
        if basis == "model" and elapsed_ms > self.config.backend_timeout_ms:
            decision = Decision.IGNORE if context.playback_active else Decision.REPLY
            basis, reason = "fallback", f"{self.backend.name} took {elapsed_ms:.0f} ms"
        return ArbiterDecision(decision, basis, None, reason, elapsed_ms)

    def _is_echo(self, said: str, tokens: list[str], played: list[str]) -> bool:
        """Mostly the robot's words, and no command it did not say: its name or a stop command's words heard but
        never played are the person's ("Mira, set a timer for five minutes" while it says "I've set a timer for
        ten minutes"; "that's enough, thanks" while it says "more than a thousand")."""
        if echo_share(tokens, played, self.config.echo_word_similarity) < self.config.echo_overlap:
            return False
        commands = (set(tokens) & self._name) | self._stops.command_words(said)
        return commands <= set(played)

    def rule(self, context: TurnContext) -> tuple[str, Decision, str] | None:
        """The deterministic rules, in order; None when the case needs the backend."""
        said = phrase(context.transcript)
        interrupt = Decision.INTERRUPT_AND_REPLY if context.playback_active else Decision.REPLY
        if not said:
            return "empty", Decision.IGNORE, "no words"
        tokens = said.split()
        if all(token in self._fillers for token in tokens):
            return "filler", Decision.IGNORE, "hesitation only"
        if said in self._laughter or all(token in self._laughter for token in tokens):
            return "laughter", Decision.IGNORE, "laughter only"
        if context.playback_active and self._listener_sounds.only(said):
            return "backchannel", Decision.IGNORE, "listener feedback while the robot speaks"
        if context.playback_active and self._listener_sounds.says_nothing(said):
            return "no_content", Decision.IGNORE, "no word that asks anything, while the robot speaks"
        # Before the stop and wake-word rules: the robot's own "…, stop" or "I'm MIRA" heard back is no command.
        if context.playback_active and len(tokens) >= self.config.echo_min_words:
            played = words(context.robot_played or context.robot_utterance)
            if self._is_echo(said, tokens, played):
                return "self_echo", Decision.IGNORE, "the robot's own words picked up"
        if self._stops.is_stop(said):
            return "stop_command", interrupt, "explicit stop"
        for wake in self._wake:
            if said == wake or said.startswith(wake + " ") or said.endswith(" " + wake):
                return "wake_word", interrupt, f"addressed by name ({self.config.robot_name})"
        if (someone := other_addressee(context.transcript, self._no_names)) is not None:
            return "other_addressee", Decision.IGNORE, f"addressed to {someone}"
        return None


# --- the words the rules and the keyword backend look for ---------------------------------------

SECOND_PERSON = {"you", "your", "you're", "yours", "yourself"}
FIRST_PERSON = {"i", "me", "my", "i'm", "i've", "i'll", "we", "us", "our"}
THIRD_PARTY = {"them", "him", "her", "they", "he", "she", "their", "his"}
ENDEARMENTS = {
    "honey", "sweetie", "sweetheart", "dear", "darling", "babe", "kids", "guys", "mom", "mum", "dad", "buddy", "kiddo",
}  # fmt: skip
OBJECTION_OPENERS = ("no", "wait", "hold on", "hang on", "actually", "but", "sorry", "excuse me", "nope")
NEGATIONS = {"not", "don't", "doesn't", "won't", "can't", "isn't", "wrong", "never", "no"}
QUESTION_WORDS = {"what", "which", "when", "where", "why", "how", "who", "can", "could", "would", "will", "do", "is"}
REQUESTS = {"tell", "show", "play", "set", "make", "give", "read", "explain", "stop", "repeat", "speak", "help"}
PHONE = ("call you back", "talk later", "talk to you later", "bye", "see you")
GREETINGS = {"hello", "hi", "hey", "good morning", "good evening", "good afternoon"}
# Openers that are discourse markers, not a vocative naming a person ("No, …", "Sorry, …").
DISCOURSE_MARKERS = {
    "no", "wait", "actually", "sorry", "yes", "yeah", "yep", "nope", "okay", "ok", "well", "so", "thanks",
    "please", "hello", "hi", "hey", "oh", "ah", "wow", "great", "sure", "right", "alright", "cool", "nice",
    "good", "fine", "perfect", "listen", "look", "anyway", "honestly", "seriously", "now", "then", "also",
    "huh", "whoa", "oops", "gosh", "ugh", "hmmm", "basically", "exactly", "true", "maybe", "plus", "besides",
    "still", "first", "today", "tomorrow", "tonight", "yesterday", "obviously", "apparently", "anyhow", "thank",
}  # fmt: skip
STOP_WORDS = {"the", "a", "an", "to", "of", "and", "is", "it", "that", "this", "so", "for", "in", "on", "with"}


def other_addressee(text: str, no_names: set[str]) -> str | None:
    """Whom an utterance names as the one spoken to, if not the robot: "John, …", "Hey John, …", "…, honey?".

    `no_names`: lower-case words that open a sentence before a comma without naming anyone (the robot's name,
    fillers, backchannels, discourse markers).
    """
    tokens = words(text)
    # "John, …" or, after an interjection, "Hey John, …" / "Oh Anna, …": a capitalised word, set off by a comma.
    lead = re.match(r"^\s*(?:(?:hey|hi|hello|oh|okay|ok|so)\s+)?([A-Z][a-z]+),", text, re.IGNORECASE)
    if lead and lead.group(1)[0].isupper():
        name = lead.group(1).lower()
        if name not in no_names:
            return lead.group(1)
    if tokens and tokens[-1] in ENDEARMENTS and re.search(r",\s*\w+[?.!]*\s*$", text):
        return f"someone ({tokens[-1]})"
    if tokens and tokens[0] in ENDEARMENTS and text.split(",")[0].strip().lower() == tokens[0]:
        return f"someone ({tokens[0]})"
    return None


@dataclass
class LexicalClassifier:
    """A fast, explainable addressivity classifier: who is this utterance for, and does it redirect us?

    Signals (after the rules, which take a vocative naming someone else): phone-call closings, talk about
    third parties, second-person address, questions and requests, objection openers and negations,
    content words shared with what the robot is saying, and whether the robot just asked a question.
    """

    robot_name: str
    name: str = "lexical"
    _robot: str = field(init=False)

    def __post_init__(self) -> None:
        self._robot = self.robot_name.lower()

    def classify(self, context: TurnContext, preliminary: Decision) -> tuple[Decision, str]:
        text = context.transcript.strip()
        tokens = words(text)
        said = " ".join(tokens)
        if any(closing in said for closing in PHONE) and not set(tokens) & {self._robot}:
            return Decision.IGNORE, "a phone-call closing"
        to_us = bool(set(tokens) & SECOND_PERSON) or tokens[0] in QUESTION_WORDS | REQUESTS or text.endswith("?")
        objection = said.startswith(OBJECTION_OPENERS) or bool(set(tokens) & NEGATIONS)
        about_ours = self._shares_content(tokens, context.robot_utterance)
        third_party = bool(set(tokens) & THIRD_PARTY) and not set(tokens) & (SECOND_PERSON | FIRST_PERSON)
        if context.playback_active:
            if objection or to_us or (about_ours and set(tokens) & FIRST_PERSON):
                return Decision.INTERRUPT_AND_REPLY, "addressed to the robot while it speaks"
            return Decision.IGNORE, "not addressed to the robot"
        if third_party:
            return Decision.IGNORE, "talk about third parties"
        if context.robot_utterance.strip().endswith("?"):
            return Decision.REPLY, "an answer to the robot's question"
        greeting = said in GREETINGS or tokens[0] in GREETINGS
        if to_us or greeting or set(tokens) & FIRST_PERSON or objection:
            return Decision.REPLY, "addressed to the robot"
        return Decision.REPLY, "a statement in an open conversation"

    @staticmethod
    def _shares_content(tokens: list[str], robot_utterance: str) -> bool:
        ours = set(words(robot_utterance)) - STOP_WORDS
        return bool(ours and (set(tokens) - STOP_WORDS) & ours)
