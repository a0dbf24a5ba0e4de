"""The robot's tool answers, spoken by the default voice and heard back by the project's ASR, still state the
facts (a sample of what `mira eval speech` runs in full)."""

from __future__ import annotations

import pytest

from mira.evaluation.speech.listening import Listener, heard_states
from mira.evaluation.speech.statements import statements
from mira_common.config import load_config


@pytest.fixture(scope="module")
def listener() -> Listener:
    return Listener(load_config())


def test_tool_answers_are_heard_with_their_facts(listener: Listener) -> None:
    said = statements(listener.config.tools, time_step_min=97)
    # Berlin's and Beijing's winter (negative lows), a morning and an evening time, a short and a long timer.
    sample = [
        s
        for s in said
        if any(p in s.statement.sentence for p in ("minus", "a.m.", "p.m.", "seconds", "hour"))
        and s.tool in ("get_weather", "get_time", "set_timer")
    ][::3]
    assert {s.tool for s in sample} == {"get_weather", "get_time", "set_timer"}
    misheard = [
        (s.statement.sentence, heard)
        for s in sample
        if not heard_states(heard := listener.hear(s.statement.sentence), s.statement)
    ]
    assert not misheard, misheard
