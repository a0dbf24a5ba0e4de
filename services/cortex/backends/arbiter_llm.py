"""The turn arbiter's model backend (paper section 3.2): one short, non-streaming query to the dialogue model.

The query shows the transcript, the voice's affect, recent history, whether the robot is speaking, what it
is saying (or said last) and what the rules alone would have decided; the answer is one label. The embedded
llama.cpp model is held to the three labels by a GBNF grammar; any other model's reply is searched for the
first label it contains. No label at all is an error, which `TurnArbiter` turns into its safe fallback.
"""

from __future__ import annotations

import re

from mira_common.config import ArbiterConfig
from mira_common.protocol.client import Decision
from services.cortex.arbiter import TurnContext
from services.cortex.backends.base import DialogueModel
from services.cortex.backends.llm import LlamaCppModel
from services.cortex.dialogue import ChatMessage, GenerationRequest

LABELS = (Decision.IGNORE, Decision.REPLY, Decision.INTERRUPT_AND_REPLY)
LABEL_GRAMMAR = "root ::= " + " | ".join(f'"{label.value}"' for label in LABELS) + "\n"
# INTERRUPT_AND_REPLY is tried first so that its REPLY is not taken alone; spaces for underscores are accepted.
LABEL = re.compile(r"\b(INTERRUPT[ _]AND[ _]REPLY|IGNORE|REPLY)\b", re.IGNORECASE)
MAX_TOKENS = 12  # the longest label is a few tokens

INSTRUCTION = (
    "You are the turn arbiter of {name}, a companion robot that listens while it talks. Decide what {name} "
    "does with the latest thing heard. Answer with exactly one label and nothing else:\n"
    "IGNORE: not meant for {name} (talk to someone else, a phone call, background speech) or needs no answer.\n"
    "REPLY: meant for {name}, who is silent now and should answer.\n"
    "INTERRUPT_AND_REPLY: meant for {name} while it is speaking: it should stop and answer."
)


class LlmArbiter:
    """An `ArbiterBackend` that asks the dialogue model for IGNORE / REPLY / INTERRUPT_AND_REPLY."""

    name = "llm"

    def __init__(self, model: DialogueModel, config: ArbiterConfig) -> None:
        self.model = model
        self.config = config
        self.system = INSTRUCTION.format(name=config.robot_name)

    def classify(self, context: TurnContext, preliminary: Decision) -> tuple[Decision, str]:
        prompt = query(context, preliminary)
        request = GenerationRequest((ChatMessage("system", self.system), ChatMessage("user", prompt)))
        if isinstance(self.model, LlamaCppModel):
            answer = self.model.complete(request, MAX_TOKENS, grammar=LABEL_GRAMMAR)
        else:
            answer = self.model.complete(request, MAX_TOKENS)
        decision = parse_label(answer)
        return decision, f"llm: {decision.value}"


def query(context: TurnContext, preliminary: Decision) -> str:
    """The case as the model reads it, the latest utterance last, right before the label is due."""
    lines = []
    if context.history:
        lines.append("Recent conversation:")
        lines += [f"{'robot' if turn.role == 'assistant' else 'user'}: {turn.text}" for turn in context.history]
    if context.playback_active:
        lines.append(f'The robot is speaking now: "{context.robot_utterance}"')
    elif context.robot_utterance:
        lines.append(f'The robot is silent now. It last said: "{context.robot_utterance}"')
    else:
        lines.append("The robot is silent now.")
    if context.affect:
        lines.append(f"The speaker's voice sounds {context.affect}.")
    lines.append(f"The rules alone would say: {preliminary.value}")
    lines.append(f'Just heard: "{context.transcript}"')
    lines.append("Label:")
    return "\n".join(lines)


def parse_label(answer: str) -> Decision:
    match = LABEL.search(answer)
    if match is None:
        raise ValueError(f"no decision label in the model's answer {answer[:80]!r}")
    return Decision(re.sub(r"[ _]+", "_", match.group(1).upper()))
