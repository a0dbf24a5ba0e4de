"""A reply's first sentence, held back and judged before anyone hears it.

Three screens, one for a round of the dialogue model:

- `StatesFacts`: the round after a tool result. The first sentence must state the result's key facts
  (verbalizer.states); a reply that opens without them is replaced by the verbalizer's sentence.
  Judging the first sentence, not the whole reply, keeps the model's latency: it is what the person
  hears first, and a model that has not said the result by then is not trusted to say it later.
- `Recalls`: a question about the last turn ("What did I just ask you?", recall.py). The first sentence
  must say what that turn named and one word of its topic, else that turn said back replaces it.
- `Answers`: a turn a bare refusal can never answer (refusal.answerable_act). The first sentence must
  not be one, and must mention one of `mentions` when the act has any (the greeting, the robot's name,
  an ability: refusal.mentions); if it fails, the controller speaks the persona's introduction to a
  greeting or a question about the robot, and retries anything else once with a stronger instruction
  (`retried` after the retry).

Holding one sentence costs nothing a person notices: TTS takes whole sentences anyway.
"""

from __future__ import annotations

from dataclasses import dataclass

from services.cortex.recall import Recollection
from services.cortex.refusal import Act, is_bare_refusal, mentions_any
from services.cortex.verbalizer import Statement, states


@dataclass(frozen=True)
class StatesFacts:
    statement: Statement


@dataclass(frozen=True)
class Recalls:
    recollection: Recollection


@dataclass(frozen=True)
class Answers:
    act: Act
    mentions: tuple[str, ...] = ()  # one of these must be said; () = any reply that is no bare refusal
    retried: bool = False


Screen = StatesFacts | Recalls | Answers


def passes(screen: Screen, sentence: str) -> bool:
    match screen:
        case StatesFacts(statement):
            return states(sentence, statement)
        case Recalls(Recollection(statement, topics)):
            return states(sentence, statement) and (not topics or mentions_any(sentence, topics))
        case Answers(_, mentions):
            if not sentence.strip():
                return True  # no words at all is the paper's idle reply, neither a refusal nor a miss
            return not is_bare_refusal(sentence) and (not mentions or mentions_any(sentence, mentions))
