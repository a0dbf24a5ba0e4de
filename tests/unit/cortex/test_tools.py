"""Dialogue tools: local data only, validated arguments, errors as results."""

from __future__ import annotations

from datetime import UTC, datetime

import pytest

from mira_common.config import load_config
from services.cortex.tools import ToolRegistry

NOON_UTC = datetime(2026, 12, 14, 12, 0, tzinfo=UTC)


@pytest.fixture
def registry() -> ToolRegistry:
    return ToolRegistry(load_config().tools, lambda: NOON_UTC)


def test_schemas_are_openai_function_tools(registry: ToolRegistry) -> None:
    schemas = {s["function"]["name"]: s for s in registry.schemas()}
    assert set(schemas) == {"get_weather", "get_time", "play_music", "set_timer"}
    timer = schemas["set_timer"]["function"]["parameters"]
    assert timer["required"] == ["seconds"] and timer["properties"]["seconds"]["type"] == "number"


def test_weather_reports_the_months_climate_and_says_it_is_not_live(registry: ToolRegistry) -> None:
    result = registry.call("get_weather", {"city": "berlin", "day": "tomorrow"})
    december = load_config().tools.climate["Berlin"][11]
    assert (result["city"], result["date"], result["high_c"]) == ("Berlin", "2026-12-15", december.high_c)
    assert "not a live forecast" in result["source"]
    assert "error" in registry.call("get_weather", {"city": "Atlantis"})


def test_time_uses_the_configured_zone(registry: ToolRegistry) -> None:
    assert registry.call("get_time", {}) == {
        "time": "13:00",
        "weekday": "Monday",
        "date": "2026-12-14",
        "timezone": "Europe/Berlin",
    }
    assert registry.call("get_time", {"timezone": "Asia/Shanghai"})["time"] == "20:00"
    assert "error" in registry.call("get_time", {"timezone": "Mars/Olympus"})


def test_time_in_a_city_uses_its_zone(registry: ToolRegistry) -> None:
    """Keyword routing passes the place asked about ("What time is it in Tokyo?")."""
    assert registry.call("get_time", {"timezone": "Tokyo"})["timezone"] == "Asia/Tokyo"
    assert registry.call("get_time", {"timezone": "new york"})["time"] == "07:00"
    assert registry.call("get_time", {"timezone": "Springfield"}) == {"error": "unknown time zone 'Springfield'"}


def test_weather_without_a_city_is_the_home_citys_or_an_error_without_one() -> None:
    tools = load_config().tools
    assert ToolRegistry(tools, lambda: NOON_UTC).call("get_weather", {})["city"] == "Berlin"
    homeless = ToolRegistry(tools.model_copy(update={"home_city": None}), lambda: NOON_UTC)
    assert "error" in homeless.call("get_weather", {})


def test_music_and_timer(registry: ToolRegistry) -> None:
    assert registry.call("play_music", {"query": "joplin"})["playing"] == "The Entertainer"
    assert "available" in registry.call("play_music", {"query": "heavy metal"})
    assert registry.call("set_timer", {"seconds": 90, "label": "eggs"}) == {"timer": "eggs", "seconds": 90.0}
    too_long = registry.call("set_timer", {"seconds": 10**6})
    assert "error" in too_long and too_long["max_seconds"] == load_config().tools.max_timer_s


@pytest.mark.parametrize(
    ("name", "arguments"),
    [("set_timer", {}), ("set_timer", {"seconds": -1}), ("get_time", {"zone": "UTC"}), ("launch", {})],
)
def test_bad_calls_come_back_as_errors(registry: ToolRegistry, name: str, arguments: dict) -> None:
    assert "error" in registry.call(name, arguments)
