"""The dialogue-act cue prior narrows the embedded model's cue grammar per turn."""

from __future__ import annotations

import pytest

from mira_common.config import CuesConfig, load_config
from services.cortex.commands import Generate
from services.cortex.cue_prior import CuePrior, dialogue_act
from tests.unit.cortex.scripted import Harness, ScriptedModel


@pytest.mark.parametrize(
    ("text", "act"),
    [
        ("Hello MIRA, nice to meet you!", "greeting"),
        ("hi", "greeting"),
        ("Nice to meet you.", "greeting"),
        ("Hello, who are you?", "question"),
        ("Can you tell me about the moon", "question"),
        ("Tell me a story.", "question"),
        ("I'd like to hear a story about a lighthouse keeper.", "question"),
        ("No, wait, that's not what I meant.", "objection"),
        ("Thank you, that was lovely.", "thanks"),
        ("I'm tired today.", None),
        ("", None),
    ],
)
def test_dialogue_acts(text: str, act: str | None) -> None:
    assert dialogue_act(text) == act


def test_the_configured_prior_allows_only_its_cues() -> None:
    prior = CuePrior(load_config().cues)
    assert prior.allowed("Hi there!") == ("greeting", "wave")
    assert prior.allowed("I'm tired today.") == ()


def test_a_prior_naming_a_cue_outside_the_vocabulary_is_rejected() -> None:
    with pytest.raises(ValueError, match="subset"):
        CuesConfig(prior_acts={"greeting": ("moonwalk",)})


def test_the_controller_passes_the_allowed_cues_to_generation() -> None:
    harness = Harness(model=ScriptedModel([["<motion:wave> Hello!"]]))
    harness.type(0.0, "Hello there!")
    harness.run(3.0)
    assert harness.first(Generate, 1)[1].request.cues == ("greeting", "wave")
