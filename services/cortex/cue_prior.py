"""Dialogue-act cue prior: which embodiment cues fit a reply to this user turn.

The embedded 135M dialogue model follows the cue grammar but not the cue's meaning (it opened every
reply with the same cue). The prior narrows the grammar per turn by the user's dialogue act — a
greeting is answered with a greeting cue, a question with speech — and leaves the choice within the
allowed set to the model. Acts are read from the words, with the turn arbiter's word lists; a turn
with no clear act keeps the whole vocabulary. `cues.prior` turns it on or off (auto: the embedded model).
"""

from __future__ import annotations

import re

from mira_common.config import CuesConfig, MiraConfig
from services.cortex.arbiter import GREETINGS, NEGATIONS, OBJECTION_OPENERS, QUESTION_WORDS, REQUESTS
from services.cortex.story import asks_for_story

GREETING_PHRASES = ("nice to meet you", "good to see you", "pleased to meet you")
THANKS = ("thank", "thanks", "great job", "well done", "congratulations", "i passed", "i got the", "i won")


def uses_cue_prior(config: MiraConfig) -> bool:
    prior = config.cues.prior
    return prior == "on" or (prior == "auto" and config.llm.backend == "llama_cpp")


def dialogue_act(text: str) -> str | None:
    """greeting | thanks | objection | question, or None when the turn is none of these clearly."""
    said = " ".join(re.findall(r"[\w']+", text.lower()))
    words = said.split()
    if not words:
        return None
    if any(said.startswith(opener) for opener in OBJECTION_OPENERS) and NEGATIONS & set(words):
        return "objection"
    if any(phrase in said for phrase in THANKS):
        return "thanks"
    # A request for a story is answered in speech, as a question is ("I'd like to hear a story …" opened a
    # story with the listening cue, which turns the interruption gate off).
    if text.strip().endswith("?") or words[0] in QUESTION_WORDS or words[0] in REQUESTS or asks_for_story(text):
        return "question"
    if any(said == g or said.startswith(g + " ") for g in GREETINGS) or any(p in said for p in GREETING_PHRASES):
        return "greeting"
    return None


class CuePrior:
    def __init__(self, config: CuesConfig) -> None:
        self.acts = config.prior_acts

    def allowed(self, text: str) -> tuple[str, ...]:
        """The cues a reply to `text` may open with; () means any."""
        act = dialogue_act(text)
        return self.acts.get(act, ()) if act is not None else ()
