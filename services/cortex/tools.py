"""Dialogue tools (paper section 3.2: "registered functions, such as weather lookup and music playback").

Each tool is a function with a pydantic arguments model, whose JSON schema is what the LLM sees. Calls
are validated against that model; any failure comes back as `{"error": …}` for the model to read, never
as an exception. All data is local (configs/tools.yaml): the weather tool reports typical weather for
the month (climate normals) and says so, the music tool picks from a local list, the time tool reads
the injected wall clock. A timer's expiry is the controller's business: `set_timer` only validates.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timedelta
from functools import cache
from typing import Any, Literal
from zoneinfo import ZoneInfo, ZoneInfoNotFoundError, available_timezones

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from mira_common.config import ToolsConfig

WallClock = Callable[[], datetime]


class Arguments(BaseModel):
    model_config = ConfigDict(extra="forbid")


class WeatherArguments(Arguments):
    city: str | None = Field(None, description="City name; the robot's home city when omitted")
    day: Literal["today", "tomorrow"] = "today"


class TimeArguments(Arguments):
    timezone: str | None = Field(None, description="IANA time zone (Europe/Berlin) or a city in one (Tokyo)")


class MusicArguments(Arguments):
    query: str = Field("", description="Title, artist or genre; anything when empty")


class TimerArguments(Arguments):
    seconds: float = Field(gt=0, description="Duration in seconds")
    label: str = Field("timer", max_length=60)


@dataclass(frozen=True)
class Tool:
    name: str
    description: str
    arguments: type[Arguments]
    run: Callable[[Any], dict[str, Any]]

    def schema(self) -> dict[str, Any]:
        parameters = self.arguments.model_json_schema()
        parameters.pop("title", None)
        return {
            "type": "function",
            "function": {"name": self.name, "description": self.description, "parameters": parameters},
        }


class ToolRegistry:
    def __init__(self, config: ToolsConfig, wall_clock: WallClock) -> None:
        self.config = config
        self.wall_clock = wall_clock
        self.tools = {
            tool.name: tool
            for tool in (
                Tool("get_weather", "Typical weather for a city today or tomorrow.", WeatherArguments, self._weather),
                Tool("get_time", "The current local date and time.", TimeArguments, self._time),
                Tool("play_music", "Play a song from the robot's music list.", MusicArguments, self._music),
                Tool("set_timer", "Set a timer; the robot says when it goes off.", TimerArguments, self._timer),
            )
        }

    def schemas(self) -> tuple[dict[str, Any], ...]:
        return tuple(tool.schema() for tool in self.tools.values())

    def call(self, name: str, arguments: dict[str, Any]) -> dict[str, Any]:
        tool = self.tools.get(name)
        if tool is None:
            return {"error": f"unknown tool {name!r}; available: {sorted(self.tools)}"}
        try:
            parsed = tool.arguments.model_validate(arguments)
        except ValidationError as exc:
            return {"error": f"invalid arguments for {name}: {exc.errors(include_url=False)}"}
        return tool.run(parsed)

    # --- the tools -------------------------------------------------------------------------------

    def _zone(self, name: str | None) -> ZoneInfo:
        """The robot's zone, an IANA zone, or the zone named after a city (keyword routing passes "Tokyo")."""
        if name is None:
            return ZoneInfo(self.config.timezone)
        return ZoneInfo(zone_of_city(name) or name)

    def _weather(self, args: WeatherArguments) -> dict[str, Any]:
        city = args.city or self.config.home_city
        if city is None:
            return {"error": "no city given and no home city configured", "cities": sorted(self.config.climate)}
        known = {name.lower(): name for name in self.config.climate}
        if city.lower() not in known:
            return {"error": f"no local weather data for {city!r}", "cities": sorted(self.config.climate)}
        city = known[city.lower()]
        day = self.wall_clock().astimezone(self._zone(None)) + timedelta(days=args.day == "tomorrow")
        climate = self.config.climate[city][day.month - 1]
        return {
            "city": city,
            "day": args.day,
            "date": day.date().isoformat(),
            "condition": climate.condition,
            "high_c": climate.high_c,
            "low_c": climate.low_c,
            "source": "typical weather for the month (offline climate normals), not a live forecast",
        }

    def _time(self, args: TimeArguments) -> dict[str, Any]:
        try:
            zone = self._zone(args.timezone)
        except (ZoneInfoNotFoundError, ValueError):
            return {"error": f"unknown time zone {args.timezone!r}"}
        now = self.wall_clock().astimezone(zone)
        return {
            "time": now.strftime("%H:%M"),
            "weekday": now.strftime("%A"),
            "date": now.date().isoformat(),
            "timezone": str(zone),
        }

    def _music(self, args: MusicArguments) -> dict[str, Any]:
        query = args.query.lower().strip()
        for track in self.config.music:
            if not query or query in f"{track.title} {track.artist} {track.genre}".lower():
                return {"playing": track.title, "artist": track.artist, "path": track.path}
        return {"error": f"nothing matches {args.query!r}", "available": [t.title for t in self.config.music]}

    def _timer(self, args: TimerArguments) -> dict[str, Any]:
        if args.seconds > self.config.max_timer_s:
            return {
                "error": f"timers are limited to {self.config.max_timer_s:.0f} s",
                "max_seconds": self.config.max_timer_s,
            }
        return {"timer": args.label, "seconds": args.seconds}


def zone_of_city(city: str) -> str | None:
    """The IANA zone named after a city ("Tokyo", "new york" → "America/New_York"), else None."""
    return _zones_by_city().get(city.strip().lower().replace(" ", "_"))


@cache
def _zones_by_city() -> dict[str, str]:
    """City → zone, "tokyo" → "Asia/Tokyo": the last part of an IANA zone's name is a city (or region) in it."""
    return {zone.rsplit("/", 1)[-1].lower(): zone for zone in sorted(available_timezones()) if "/" in zone}
