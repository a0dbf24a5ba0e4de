"""`mira eval speech`'s cases and its reading of what whisper wrote down."""

from __future__ import annotations

import pytest

from mira.evaluation.speech.listening import heard_states
from mira.evaluation.speech.statements import statements
from mira_common.config import load_config
from services.cortex.verbalizer import Statement, verbalize


def clock(hhmm: str) -> Statement:
    return verbalize("get_time", {}, {"time": hhmm, "weekday": "Friday"})


@pytest.mark.parametrize(
    ("heard", "hhmm", "ok"),
    [
        ("It is 12.06pm on Friday.", "12:06", True),
        ("It is 3 48 pm on Thursday.", "15:48", True),
        ("It is 901AM on Sunday.", "09:01", True),
        ("It is 10:58 p.m. on Sunday.", "22:58", True),
        ("It is 1058 at night on Sunday.", "22:58", True),
        ("In Tokyo it is 156 km on Tuesday.", "13:56", False),  # no day part after it: a number, not a time
        ("It is 6.30.5 pm on Sunday.", "18:39", False),
    ],
)
def test_whispers_figures_for_a_time_are_read_as_the_hour_and_minute(heard: str, hhmm: str, ok: bool) -> None:
    assert heard_states(heard, clock(hhmm)) is ok


def test_the_cases_cover_every_tool_its_data_and_its_failures() -> None:
    tools = load_config().tools
    said = statements(tools, time_step_min=60)
    by_tool = {tool: [s.statement for s in said if s.tool == tool] for tool in dict.fromkeys(s.tool for s in said)}
    assert len(by_tool["get_weather"]) == 12 * len(tools.climate) + 1
    assert len(by_tool["get_time"]) == 24 + 1
    assert len(by_tool["play_music"]) == len(tools.music) + 1
    for statements_of_a_tool in by_tool.values():
        assert sum(s.failed for s in statements_of_a_tool) == 1  # each tool's failure is said once
    july = next(s for s in by_tool["get_weather"] if "Berlin" in s.sentence and "25" in s.sentence)
    assert july.numbers == (frozenset({25}), frozenset({14}))  # the month comes from the case's wall clock
