"""Every tool answer the robot can speak from its offline data, as the real tools and the verbalizer make it.

Weather: each city for each month of the year, today or tomorrow in turn; time: a clock sampled every
`time_step_min` minutes through one day, in the robot's zone and, every third one, asked for Tokyo; timers:
durations people ask for, seconds to hours; music: every track by its title; and each tool's failure. The
tools run on a wall clock set for each case (the weather tool reads the month from it), so a change to the
tools' results or to the verbalizer's wording is heard here.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from typing import Any

from mira_common.config import ToolsConfig
from services.cortex.tools import ToolRegistry
from services.cortex.verbalizer import Statement, verbalize

TIMER_S = (20, 45, 90, 120, 180, 300, 420, 600, 900, 1500, 1800, 2700, 3600, 5400, 7200, 8100)
YEAR = 2026


@dataclass(frozen=True)
class Said:
    tool: str
    statement: Statement


def _said(tools: ToolsConfig, at: datetime, name: str, arguments: dict[str, Any]) -> Said:
    result = ToolRegistry(tools, lambda: at).call(name, arguments)
    return Said(name, verbalize(name, arguments, result))


def weather(tools: ToolsConfig) -> list[Said]:
    said = [
        _said(tools, datetime(YEAR, month, 15, 12, tzinfo=UTC), "get_weather", {"city": city, "day": day})
        for city in tools.climate
        for month in range(1, 13)
        for day in [("today", "tomorrow")[month % 2]]
    ]
    return [*said, _said(tools, datetime(YEAR, 1, 15, tzinfo=UTC), "get_weather", {"city": "Atlantis"})]


def times(tools: ToolsConfig, time_step_min: int) -> list[Said]:
    start = datetime(YEAR, 3, 2, tzinfo=UTC)  # a Monday; each case a day later, so every weekday is said
    said = [
        _said(
            tools,
            start + timedelta(days=index, minutes=minutes),
            "get_time",
            {"timezone": "Tokyo"} if index % 3 == 2 else {},
        )
        for index, minutes in enumerate(range(0, 24 * 60, time_step_min))
    ]
    return [*said, _said(tools, start, "get_time", {"timezone": "Mars/Olympus_Mons"})]  # a zone that is none


def timers(tools: ToolsConfig) -> list[Said]:
    at = datetime(YEAR, 1, 15, tzinfo=UTC)
    asked = [*TIMER_S, 2 * tools.max_timer_s]  # the last one is more than a timer may run: its failure
    return [_said(tools, at, "set_timer", {"seconds": seconds}) for seconds in asked]


def music(tools: ToolsConfig) -> list[Said]:
    at = datetime(YEAR, 1, 15, tzinfo=UTC)
    queries = [*(track.title for track in tools.music), "heavy metal"]  # the last one is not in the list
    return [_said(tools, at, "play_music", {"query": query}) for query in queries]


def statements(tools: ToolsConfig, time_step_min: int) -> list[Said]:
    return [*weather(tools), *times(tools, time_step_min), *timers(tools), *music(tools)]
