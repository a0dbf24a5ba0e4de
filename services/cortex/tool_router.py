"""Keyword tool routing, for dialogue models that cannot call tools (the embedded 135M model).

A user turn that contains one of a tool's phrases (`tools.keywords`) calls that tool before the
model speaks, with arguments read from the request itself, never made up:

- weather: the city asked about — one the offline data covers, or any other place named after "in",
  "for" or "at" (the tool then answers that it has no data for it, never with another city's) — and
  "today" or "tomorrow". Without a city the tool uses the configured home city (`tools.home_city`):
  a real product has one, and the spoken answer names the city, so the default is heard, not silent.
  Without a home city, the city is asked for.
- time: a place named after "in" (its time zone), else the robot's own.
- timer: the duration in words or digits ("three minutes", "90 seconds", "an hour and a half").
  Without one it is asked for: a timer is never set for a made-up time.
- music: a title, artist or genre of the music list the request names ("I'd love to hear Clair de
  Lune"), else what follows "play" (or "hear", "put on", …; "something by X" is X).

Two kinds of phrases call a tool. `tools.keywords` are requests on their own ("weather", "set a timer").
`tools.argument_keywords` are words that only make a request together with an argument of the tool and a
request's form (a question, "I'd like…", or the phrase opening the turn): "Will it be cold in Beijing
tomorrow?" asks for the weather, "my coffee is cold" and "a story about the rain" do not; "Remind me in ten
minutes…" sets a timer, "remind me what you said" does not; "put on some Debussy" plays music.

A missing required argument comes back as `Missing`, for the robot to ask ("For how long?"); the
answer to that question (a turn that is only "Three minutes." or "Madrid.") completes the call. Right
after a routed call, an elliptical follow-up ("And tomorrow?", "What about Paris?", follow_up.py) is the
same call with what it names changed. A larger model with native tool calls (`llm.backend: openai`)
decides for itself (`tools.routing`).
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from mira_common.config import MiraConfig, ToolsConfig
from services.cortex.cue_prior import dialogue_act
from services.cortex.follow_up import Fragment, fragment, proper_name
from services.cortex.spoken_numbers import duration_s
from services.cortex.tools import zone_of_city

PREPOSITIONS = ("in", "for", "at")
# Words after "in"/"for"/"at" that are not a place ("in the morning", "for tomorrow", "at the moment").
NOT_PLACES = {
    "the", "a", "an", "my", "your", "our", "his", "her", "their", "this", "that", "these", "those", "it", "me",
    "today", "tomorrow", "tonight", "now", "right", "general", "here", "there", "outside", "home", "like",
    "please", "degrees", "celsius", "fahrenheit", "morning", "afternoon", "evening", "night", "week",
    "weekend", "moment", "and", "or", "is", "be", "will", "going", "to", "of", "what", "how", "time", "weather",
    "some", "any",
}  # fmt: skip
# Nor, in a follow-up without a preposition, a pronoun ("And I?", "What about you?") or an ordinary word that
# also ends a time zone's name (America/North_Dakota/Center, Pacific/Wake, US/Mountain).
NOT_NAMES = NOT_PLACES | {
    "i", "i'm", "i'd", "i'll", "i've", "you", "we", "they", "he", "she", "mira", "north", "south", "east", "west",
    "eastern", "central", "center", "mountain", "pacific", "atlantic", "act", "wake", "oral", "troll", "resolute",
    "virgin", "easter", "midway",
}  # fmt: skip
MAX_PLACE_WORDS = 3
CLAUSE_END = re.compile(r"[,.;:!?]")
DAYS = {"today": "today", "tonight": "today", "tomorrow": "tomorrow"}
MUSIC_VERBS = ("play",)  # besides the play_music argument keywords ("hear", "put on", …)
MUSIC_BY = re.compile(r"^(?:something|anything|music|songs?|a song|some music|a piece)\s+(?:by|from)\s+")
MUSIC_WORDS = {"music", "song", "songs", "tune", "tunes", "something", "anything", "piece", "track"}
ANYTHING = ("", "something", "anything", "music", "song", "songs", "a song", "tune", "a tune", "piece", "a piece")
# Besides a question: the forms of a request that an argument keyword needs ("I'd love to hear …").
REQUEST_FORMS = (
    "i'd like", "i would like", "i'd love", "i would love", "i want", "i wanna", "let's", "please", "can you",
    "could you", "would you", "will you",
)  # fmt: skip


class Call(NamedTuple):
    name: str
    arguments: dict[str, Any]


@dataclass(frozen=True)
class Missing:
    """A tool request without a required argument: the robot asks for it."""

    name: str
    argument: str  # "city" | "seconds"
    arguments: dict[str, Any] = field(default_factory=dict)  # what the request did say


Route = Call | Missing


def uses_keyword_routing(config: MiraConfig) -> bool:
    routing = config.tools.routing
    return routing == "keywords" or (routing == "auto" and config.llm.backend == "llama_cpp")


def _words(text: str) -> list[str]:
    return re.findall(r"[\w']+", text.lower())


def named_place(text: str) -> str | None:
    """A place named after "in"/"for"/"at" ("in San Francisco tomorrow" → "San Francisco"), title-cased."""
    for clause in CLAUSE_END.split(text):
        words = _words(clause)
        for i, word in enumerate(words):
            if word not in PREPOSITIONS:
                continue
            place: list[str] = []
            for follower in words[i + 1 : i + 1 + MAX_PLACE_WORDS]:
                if follower in NOT_PLACES or follower.isdigit():
                    break
                place.append(follower)
            if place:
                return " ".join(w.capitalize() for w in place)
    return None


def _plain(text: str) -> str:
    """Lower case without accents: "Gymnopédie" is what a transcript spells "Gymnopedie"."""
    decomposed = unicodedata.normalize("NFKD", text.lower())
    return "".join(c for c in decomposed if not unicodedata.combining(c))


def _has(said: str, phrase: str) -> bool:
    return re.search(rf"\b{re.escape(phrase)}\b", said) is not None


def _music_names(config: ToolsConfig) -> list[tuple[str, str]]:
    """(the words a request may say, the name to query) for the music list, most specific first: the title (also
    without its number: "Gymnopédie"), the artist (also by surname: "Debussy"), the genre."""
    titles, artists, genres = [], [], []
    for track in config.music:
        titles.append((track.title, track.title))
        numbered = re.sub(r"\s+(?:No\.?\s*)?\d+$", "", track.title)
        if numbered != track.title:
            titles.append((numbered, track.title))
        artists.append((track.artist, track.artist))
        if len(track.artist.split()) > 1:
            artists.append((track.artist.split()[-1], track.artist))
        if track.genre:
            genres.append((track.genre, track.genre))
    return [(" ".join(_words(_plain(said))), name) for said, name in (*titles, *artists, *genres)]


class ToolRouter:
    def __init__(self, config: ToolsConfig, tool_names: set[str]) -> None:
        for field_name in ("keywords", "argument_keywords"):
            unknown = set(getattr(config, field_name)) - tool_names
            if unknown:
                raise ValueError(
                    f"tools.{field_name} names unknown tools {sorted(unknown)}; tools: {sorted(tool_names)}"
                )
        self.config = config
        self.phrases = {name: tuple(p.lower() for p in phrases) for name, phrases in config.keywords.items()}
        self.argument_phrases = {
            name: tuple(p.lower() for p in phrases) for name, phrases in config.argument_keywords.items()
        }
        self.music_names = _music_names(config)
        verbs = (*MUSIC_VERBS, *self.argument_phrases.get("play_music", ()))
        alternatives = "|".join(re.escape(verb) for verb in sorted(set(verbs), key=len, reverse=True))
        self.music_query = re.compile(
            rf"\b(?:{alternatives})\s+(?:me\s+)?(?:(?:some|a|the)\s+)?(.*?)(?:\s+(?:music|song|songs|please|for me))*$"
        )

    def route(self, text: str, asked: Missing | None = None, previous: Call | None = None) -> Route | None:
        """The tool call a turn asks for (or the argument it lacks), else None.

        `asked`: the robot's last turn asked for this argument, so a bare answer ("Ten minutes.") completes it.
        `previous`: the call the last turn was routed to, which an elliptical follow-up ("And tomorrow?") repeats
        with what it names changed.
        """
        said = " ".join(_words(text))
        for name, phrases in self.phrases.items():
            if any(_has(said, phrase) for phrase in phrases):
                return self._arguments(name, text, said)
        for name, phrases in self.argument_phrases.items():
            found = [phrase for phrase in phrases if _has(said, phrase)]
            if found and self._requests(text, said, found) and self._named(name, text, said):
                return self._arguments(name, text, said)
        if asked is not None:
            answer = self._answer(asked, text, said)
            if answer is not None:
                return answer
        if previous is not None:
            return self._follow_up(previous, text)
        return None

    @staticmethod
    def _requests(text: str, said: str, phrases: list[str]) -> bool:
        """Whether the turn is phrased as a request: "It was so hot today" names a day but asks for nothing."""
        if dialogue_act(text) == "question" or any(said.startswith(phrase) for phrase in phrases):
            return True
        return any(_has(said, form) for form in REQUEST_FORMS)

    def _follow_up(self, previous: Call, text: str) -> Call | None:
        """The previous call with what an elliptical follow-up names changed, or None when the turn is none."""
        part = fragment(text, self.config.follow_up_openers, self.config.follow_up_max_words)
        if part is None:
            return None
        named = self._named(previous.name, part.text, " ".join(_words(part.text)), part)
        return Call(previous.name, previous.arguments | named) if named else None

    def _arguments(self, name: str, text: str, said: str) -> Route:
        named = self._named(name, text, said)
        match name:
            case "get_weather":
                arguments: dict[str, Any] = {"day": "today"} | named
                if "city" in arguments:
                    return Call(name, arguments)
                if self.config.home_city is None:
                    return Missing(name, "city", arguments)
                return Call(name, arguments)  # the tool's home city, which the reply names
            case "set_timer":
                return Call(name, named) if "seconds" in named else Missing(name, "seconds")
            case "play_music":
                if "query" in named:
                    return Call(name, named)
                query = self.music_query.search(said)
                words = MUSIC_BY.sub("", query[1].strip()) if query else ""
                return Call(name, {"query": "" if words in ANYTHING else words})
            case _:
                return Call(name, named)

    def _named(self, name: str, text: str, said: str, part: Fragment | None = None) -> dict[str, Any]:
        """The arguments a turn names itself, nothing filled in: {} when it names none.

        `part`: the turn is a follow-up fragment, where a place needs no preposition — a city the time zones
        know ("Tokyo?") or, after an opener, any capitalised name ("What about Paris?") — and, after an
        opener, what is left is a music query ("What about jazz?").
        """
        words = said.split()
        match name:
            case "get_weather":
                named: dict[str, Any] = {}
                day = next((DAYS[word] for word in words if word in DAYS), None)
                if day is not None:
                    named["day"] = day
                city = self._city(text, said) or (self._bare_place(part) if part is not None else None)
                return named | ({"city": city} if city else {})
            case "get_time":
                place = named_place(text) or (self._bare_place(part) if part is not None else None)
                return {"timezone": place} if place else {}
            case "set_timer":
                seconds = duration_s(said)
                return {"seconds": seconds} if seconds else {}
            case "play_music":
                return self._music(said, part)
            case _:
                return {}

    def _city(self, text: str, said: str) -> str | None:
        known = (*self.config.climate, *([self.config.home_city] if self.config.home_city else []))
        city = next((c for c in known if _has(said, c.lower())), None)
        return city or named_place(text)

    def _bare_place(self, part: Fragment) -> str | None:
        """A place a follow-up fragment names without a preposition."""
        words = [word for word in _words(part.text) if word not in NOT_NAMES]
        for size in range(min(MAX_PLACE_WORDS, len(words)), 0, -1):
            for start in range(len(words) - size + 1):
                candidate = " ".join(words[start : start + size])
                if zone_of_city(candidate):
                    return " ".join(w.capitalize() for w in candidate.split())
        return proper_name(part.text, NOT_NAMES) if part.opened else None

    def _music(self, said: str, part: Fragment | None) -> dict[str, Any]:
        """A title, artist or genre of the music list the turn names, or what follows the music verb when that is
        music ("listen to some jazz music"), or an opened fragment's words ("What about ragtime?")."""
        query = self.music_query.search(said)
        if query is not None and query[1].startswith("about"):
            return {}  # "I'd love to hear about Debussy" asks about him, not for his music
        plain = " ".join(_words(_plain(said)))
        library = next((name for words, name in self.music_names if _has(plain, words)), None)
        if library is not None:
            return {"query": library}
        if query is not None and set(_words(query[0])) & MUSIC_WORDS:
            words = MUSIC_BY.sub("", query[1].strip())
            return {"query": "" if words in ANYTHING else words}
        if part is not None and part.opened:
            words = MUSIC_BY.sub("", " ".join(w for w in said.split() if w != "some"))
            return {"query": "" if words in ANYTHING else words}
        return {}

    def _answer(self, asked: Missing, text: str, said: str) -> Route | None:
        """The answer to the robot's question, or None when the turn is about something else."""
        match asked.argument:
            case "seconds":
                seconds = duration_s(said)
                return Call(asked.name, asked.arguments | {"seconds": seconds}) if seconds else None
            case "city":
                words = said.split()
                bare = " ".join(w.capitalize() for w in words) if 0 < len(words) <= MAX_PLACE_WORDS else None
                if bare is not None and set(words) & NOT_PLACES:
                    bare = None
                city = self._city(text, said) or bare
                return Call(asked.name, asked.arguments | {"city": city}) if city else None
            case _:
                return None
