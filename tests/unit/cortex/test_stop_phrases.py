"""Stop and hold wordings with fillers, discourse words and politeness around them (tests/data/stop_phrases.json).

The tuning list must pass case by case. The held-out list was written before the matcher was tuned and is
only measured: its accuracy is printed (`pytest -s`) and held above a floor, so a regression shows.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mira_common.config import load_config
from services.cortex.arbiter import TurnContext
from services.cortex.backends import build_arbiter
from services.cortex.hold import HoldPhrases

CASES = json.loads((Path(__file__).resolve().parents[2] / "data" / "stop_phrases.json").read_text())
CONFIG = load_config()
HOLDS = HoldPhrases(CONFIG.arbiter)
ARBITER = build_arbiter(CONFIG)
ROBOT = "Tomorrow will be sunny with a high of twenty-two degrees, so it's a good day for a walk."
HELD_OUT_FLOOR = 0.9


def stops_on_partial(said: str) -> bool:
    return HOLDS.heard(said) is not None


def stop_command(said: str) -> bool:
    return ARBITER.decide(TurnContext(said, True, ROBOT)).rule == "stop_command"


@pytest.mark.parametrize(("said", "partial", "final"), CASES["tuning"])
def test_tuning_wordings(said: str, partial: bool, final: bool) -> None:
    assert (stops_on_partial(said), stop_command(said)) == (partial, final)


def test_held_out_wordings() -> None:
    cases = CASES["held_out"]
    partial = [said for said, expected, _ in cases if stops_on_partial(said) != expected]
    final = [said for said, _, expected in cases if stop_command(said) != expected]
    accuracy = 1 - (len(partial) + len(final)) / (2 * len(cases))
    print(
        f"held-out stop phrases: partial {len(cases) - len(partial)}/{len(cases)}, final {len(cases) - len(final)}/"
        f"{len(cases)}, accuracy {accuracy:.3f}; missed on partials {partial}, in finals {final}"
    )
    assert accuracy >= HELD_OUT_FLOOR, (partial, final)
