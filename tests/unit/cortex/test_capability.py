"""Requests the robot cannot carry out: recognised, declined in the request's words, never acted out in words."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from mira_common.config import CapabilitiesConfig, load_config
from services.cortex.capability import Inability, cannot_do, reply, uses_capability_guard
from services.cortex.commands import Generate, Synthesize
from tests.unit.cortex.scripted import Harness, ScriptedModel
from tests.unit.cortex.test_grounded_replies import chunked, end_status, spoken

CAPABILITIES = load_config().dialogue.capabilities


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Can you bring me a glass of water?", Inability("handle", "bring you a glass of water")),
        ("Could you open the window for me?", Inability("handle", "open the window for you")),
        ("Could you fetch my keys?", Inability("handle", "fetch your keys")),
        ("Hey MIRA, could you please turn off the lights?", Inability("handle", "turn off the lights")),
        ("Would you mind picking it up?", None),  # a gerund is no listed phrase: left to the model
        ("Pick up the phone, please.", Inability("handle", "pick up the phone")),  # an order with an object
        ("Can you see what I'm holding?", Inability("sense", "see what you're holding")),
        ("Look at this drawing!", Inability("sense", "look at this drawing")),
        # Sensing questions about what is in front of the robot, said back as what it cannot see.
        ("What am I holding?", Inability("sense", "see what you are holding")),
        ("What colour is my shirt?", Inability("sense", "see what colour your shirt is")),
        ("How do I look?", Inability("sense", "see how you look")),
        ("Can you tell me what is in my hand?", Inability("sense", "see what is in your hand")),
    ],
)
def test_requests_it_cannot_carry_out_are_recognised(text: str, expected: Inability | None) -> None:
    assert cannot_do(text, CAPABILITIES) == expected


@pytest.mark.parametrize(
    "text",
    [
        "See you later!",  # a farewell, not a request to see
        "Watch out!",
        "Close enough.",  # no object: no order
        "Can you open your hands?",  # the robot's own body: it has arms
        "What colour is the sky?",  # needs no eyes
        "Do you see what I mean?",
        "Can you tell me a story?",
        "Can you play some music?",
        "I opened the window this morning.",
    ],
)
def test_other_turns_are_not_taken_for_such_requests(text: str) -> None:
    assert cannot_do(text, CAPABILITIES) is None


def test_the_reply_says_what_it_cannot_do_then_what_it_can() -> None:
    assert reply(Inability("handle", "bring you a glass of water"), CAPABILITIES) == (
        "I can't bring you a glass of water: I can talk, gesture with my arms, tell you the weather and the time, "
        "set timers and play music."
    )


def test_the_lists_are_the_personas() -> None:
    custom = CAPABILITIES.model_copy(update={"can": ("talk",), "cannot": {"move": ("dance",)}})
    assert reply(cannot_do("Can you dance with me?", custom) or Inability("", ""), custom) == (
        "I can't dance with you: I can talk."
    )
    assert cannot_do("Can you bring me a glass of water?", custom) is None


@pytest.mark.parametrize(
    "update",
    [{"reply": "Sorry, I can't."}, {"cannot": {"handle": ("Bring",)}}, {"cannot": {"handle": ()}}, {"can": ()}],
)
def test_capability_lists_are_validated(update: dict[str, object]) -> None:
    with pytest.raises(ValidationError):
        CapabilitiesConfig.model_validate(CAPABILITIES.model_dump() | update)


# --- the controller ------------------------------------------------------------------------------------------


def test_a_request_it_cannot_carry_out_is_declined_without_the_model() -> None:
    model = ScriptedModel([chunked("<motion:speak> I've brought you a glass of water.")])
    harness = Harness(model=model, keyword_tools=True)
    harness.type(0.0, "Can you bring me a glass of water?")
    harness.run(12.0)
    assert not harness.commands(Generate, 1) and not model.requests  # the model's claim is never made
    said = spoken(harness, 1)
    assert said.startswith("I can't bring you a glass of water: I can talk, gesture with my arms")
    assert "brought" not in said
    assert harness.controller.counters["cannot_do"] == 1
    assert harness.controller.counters["cannot_do_handle"] == 1
    assert end_status(harness, 1) == "completed"
    assert harness.controller.history.messages[-1].content == said  # the next turn knows what was said


def test_a_sensing_question_is_declined_too() -> None:
    harness = Harness(keyword_tools=True)
    harness.type(0.0, "Can you see what I'm holding?")
    harness.run(12.0)
    assert spoken(harness, 1).startswith("I can't see what you're holding:")
    assert harness.controller.counters["cannot_do_sense"] == 1


def test_a_tool_request_is_not_taken_for_one_it_cannot_carry_out() -> None:
    harness = Harness(keyword_tools=True)
    harness.type(0.0, "Could you turn on some music?")
    harness.run(12.0)
    assert spoken(harness, 1).startswith("Now playing")
    assert harness.controller.counters["cannot_do"] == 0


def test_the_capability_guard_can_be_turned_off() -> None:
    config = load_config()
    capabilities = config.dialogue.capabilities.model_copy(update={"guard": "off"})
    config = config.model_copy(update={"dialogue": config.dialogue.model_copy(update={"capabilities": capabilities})})
    assert not uses_capability_guard(config)
    model = ScriptedModel([chunked("<motion:speak> I cannot carry things, sorry about that.")])
    harness = Harness(config=config, model=model)
    harness.type(0.0, "Can you bring me a glass of water?")
    harness.run(8.0)
    assert " ".join(s.text for _, s in harness.commands(Synthesize, 1)) == "I cannot carry things, sorry about that."
