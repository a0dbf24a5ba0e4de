"""While the person speaks to an idle robot, the dialogue model's cache is warmed with what the turn will ask."""

from __future__ import annotations

from services.cortex.commands import Generate, Prefill
from services.cortex.dialogue import ChatMessage
from tests.unit.cortex.scripted import Harness, ScriptedModel
from tests.unit.cortex.test_controller import presenting


def prefills(harness: Harness) -> list[tuple[float, Prefill]]:
    return [(t, command) for t, command in harness.log if isinstance(command, Prefill)]


def test_the_system_prompt_is_prefilled_when_the_session_opens() -> None:
    harness = Harness()
    (prefill,) = harness.controller.open()
    assert isinstance(prefill, Prefill)
    assert [m.role for m in prefill.request.messages] == ["system"]


def test_speech_prefills_the_conversation_then_the_turn_as_heard_so_far() -> None:
    harness = Harness(model=ScriptedModel([["<motion:speak> Mars is red."]]))
    harness.say(1.0, 1.2, "Tell me about Mars.", partial=(0.6, "Tell me about"))
    harness.run(6.0)
    (at_speech, history), (at_partial, heard) = prefills(harness)[:2]
    assert at_speech == 1.0 and [m.role for m in history.request.messages] == ["system"]
    assert at_partial == 1.6 and heard.request.messages[-1] == ChatMessage("user", "Tell me about")
    generated = harness.commands(Generate, 1)[0][1].request
    # The turn's own prompt starts as the prefilled one does, up to the words heard so far.
    assert generated.messages[: len(heard.request.messages) - 1] == heard.request.messages[:-1]
    assert generated.messages[len(heard.request.messages) - 1].content.startswith("Tell me about")


def test_nothing_is_prefilled_while_the_robot_answers() -> None:
    harness = presenting()
    before = len(prefills(harness))
    harness.say(3.0, 1.0, "Wait, what about Mars?", partial=(0.5, "Wait, what"))
    harness.run(3.9)
    assert len(prefills(harness)) == before
