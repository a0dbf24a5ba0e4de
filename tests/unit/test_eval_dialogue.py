"""`mira eval dialogue` without CORTEX: the case loader, each check on hand-made transcripts, the report."""

from __future__ import annotations

from pathlib import Path

import pytest

from mira.evaluation.dialogue.cases import Case, CaseFile, TurnSpec, load_cases, result_facts
from mira.evaluation.dialogue.checks import CaseResult, argument_matches, check_case, check_turn
from mira.evaluation.dialogue.command import default_cases, tool_names
from mira.evaluation.dialogue.facts import has_words, judge, states_clock, states_duration, states_number
from mira.evaluation.dialogue.refusal import is_bare_refusal
from mira.evaluation.dialogue.report import case_line, format_report, rates
from mira.evaluation.dialogue.transcript import ToolUse, TurnTranscript, collect
from mira_common.config import load_config

TOOLS = {"get_weather", "get_time", "play_music", "set_timer"}
CUES = {"speak", "greeting", "wave", "apologize"}
WEATHER = {"city": "Berlin", "day": "today", "condition": "cloudy", "high_c": 3, "low_c": -2}


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "cases.yaml"
    path.write_text(text)
    return path


def turn_spec(**fields) -> TurnSpec:
    return TurnSpec.model_validate({"say": "anything", **fields})


def heard(said: str, tools: list[ToolUse] | None = None, cue: str | None = "speak", status: str = "completed"):
    return TurnTranscript("typed", said=said, cue=cue, decision="REPLY", tools=tools or [], status=status)


def weather(arguments: dict | None = None, result: dict | None = None) -> ToolUse:
    return ToolUse("get_weather", arguments or {"city": "Berlin"}, WEATHER if result is None else result)


def failed(checks) -> dict[str, str]:
    return {check.check: check.detail for check in checks if not check.ok}


# --- the case file -----------------------------------------------------------------------------------


def test_the_shipped_case_file_covers_every_category_and_tool() -> None:
    config = load_config()
    tools = tool_names(config)
    cases = load_cases(default_cases(), tools, config.cues.names())
    assert len(cases.cases) >= 40
    categories = {case.category for case in cases.cases}
    assert categories == set(cases.categories)
    assert {"greeting", "about_robot", "follow_up", "story", "small_talk", "cannot_do"} <= categories
    expected_tools = {turn.tool for case in cases.cases for turn in case.turns}
    assert tools <= expected_tools  # every tool CORTEX has is asked for at least once
    cities = {turn.args["city"] for case in cases.cases for turn in case.turns if turn.args and "city" in turn.args}
    no_data = cities - set(config.tools.climate)
    assert no_data and cities & set(config.tools.climate)  # cities with offline data, and one without
    days = {
        turn.args.get("day") for case in cases.cases for turn in case.turns if turn.tool == "get_weather" and turn.args
    }
    assert {"today", "tomorrow"} <= days
    follow_ups = [case for case in cases.cases if case.category == "follow_up"]
    assert all(len(case.turns) > 1 for case in follow_ups)
    assert any(fact.turn for case in follow_ups for turn in case.turns for fact in result_facts(turn.says))


def test_a_case_file_is_read_with_its_facts(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        """
categories: {weather: the weather}
cases:
  - id: w
    category: weather
    turns:
      - say: Weather in Berlin?
        tool: get_weather
        args: {city: Berlin}
        says: [Berlin, 3, {result: high_c}, {any: [cold, {result: condition, as: text}]}]
      - {say: "And tomorrow?", says: [{result: city, turn: 1}], cue_in: [speak], no_bare_refusal: true}
""",
    )
    case = load_cases(path, TOOLS, CUES).cases[0]
    first, second = case.turns
    assert first.says[:2] == ["Berlin", 3]
    assert first.says[2].result == "high_c" and first.says[2].render == "auto"
    assert first.says[3].any[1].render == "text"
    assert second.says[0].turn == 1 and second.cue_in == ["speak"] and second.no_bare_refusal


@pytest.mark.parametrize(
    ("case", "message"),
    [
        ("{id: a, category: nope, turns: [{say: hi}]}", "categories used but not declared"),
        ("{id: a, category: c, turns: [{say: hi, tool: get_wether}]}", "no tool 'get_wether'"),
        ("{id: a, category: c, turns: [{say: hi, cue_in: [dance]}]}", "cues ['dance'] are not in the vocabulary"),
        ("{id: a, category: c, turns: [{say: hi, args: {city: Berlin}}]}", "args are checked on a call"),
        ("{id: a, category: c, turns: [{say: hi, tool: get_time, says: [{result: time, turn: 2}]}]}", "comes later"),
        ("{id: a, category: c, turns: [{say: hi, says: [{result: time}]}]}", "declares no tool"),
        ("{id: a, category: c, turns: [{say: hi, sayz: [x]}]}", "sayz"),
        ("{id: a, category: c, turns: [{say: hi, says: [true]}]}", "says"),
        ("{id: a, category: c, turns: []}", "turns"),
    ],
)
def test_a_bad_case_file_is_refused_with_the_reason(tmp_path: Path, case: str, message: str) -> None:
    path = write(tmp_path, f"categories: {{c: cases}}\ncases:\n  - {case}\n")
    with pytest.raises(ValueError, match=r"cases\.yaml") as error:
        load_cases(path, TOOLS, CUES)
    assert message in str(error.value)


def test_case_ids_are_unique(tmp_path: Path) -> None:
    path = write(tmp_path, "categories: {c: x}\ncases:\n  - {id: a, category: c, turns: [{say: hi}]}\n" * 1
                 + "  - {id: a, category: c, turns: [{say: ho}]}\n")  # fmt: skip
    with pytest.raises(ValueError, match="case ids used twice"):
        load_cases(path, TOOLS, CUES)


# --- facts -------------------------------------------------------------------------------------------


def test_words_match_whole_words_without_case_punctuation_or_accents() -> None:
    assert has_words("Now playing Gymnopédie No. 1, by Erik Satie!", "gymnopedie no. 1 by ERIK satie")
    assert has_words("I can’t do that.", "can't")
    assert has_words("Now playing Gymnopédie Number 1.", "Gymnopédie No. 1")  # written "No.", said "Number"
    assert not has_words("No. Not today.", "number")
    assert has_words("In SAN FRANCISCO, it is foggy.", "San Francisco")
    assert not has_words("Berliner Luft", "Berlin")
    assert not has_words("For how many minutes?", "how long")


@pytest.mark.parametrize(
    ("text", "value", "stated"),
    [
        ("a high of 3 degrees", 3, True),
        ("a high of three degrees", 3, True),
        ("a low of minus two degrees", -2, True),
        ("a low of -2 degrees", -2, True),
        ("a low of 2 degrees", -2, False),
        ("twenty-five degrees", 25, True),
        ("about 4 degrees", 3.6, True),  # said rounded
        ("about 3 degrees", 3.6, False),
        ("a mild day", 3, False),
    ],
)
def test_numbers_are_found_in_digits_or_words(text: str, value: float, stated: bool) -> None:
    assert states_number(text, value) is stated


@pytest.mark.parametrize(
    ("text", "seconds", "stated"),
    [
        ("I set a timer for five minutes.", 300, True),
        ("I set a timer for 300 seconds.", 300, True),
        ("One hour and thirty minutes, starting now.", 5400, True),
        ("An hour and a half.", 5400, True),
        ("Done: one minute and thirty seconds. I will tell you in 90 seconds.", 90, True),  # either sentence
        ("I set a timer for four minutes.", 300, False),
        ("I set a timer.", 300, False),
    ],
)
def test_durations_are_found_in_any_unit(text: str, seconds: float, stated: bool) -> None:
    assert states_duration(text, seconds) is stated


@pytest.mark.parametrize(
    ("text", "clock", "stated"),
    [
        ("It is 2:05 in the afternoon.", "14:05", True),
        ("It is 14:05.", "14:05", True),
        ("It is two oh five.", "14:05", True),
        ("It is three o'clock.", "15:00", True),
        ("It is 12:27 at night.", "00:27", True),
        ("It is 2:50.", "14:05", False),
        ("It is five past three.", "14:05", False),
    ],
)
def test_a_clock_is_its_hour_on_either_dial_and_its_minute(text: str, clock: str, stated: bool) -> None:
    assert states_clock(text, clock) is stated


def test_a_result_fact_is_rendered_from_the_tool_result() -> None:
    turns = [heard("Today in Berlin it is usually cloudy, with a high of three degrees.", [weather()])]
    spec = turn_spec(tool="get_weather", says=[{"result": "high_c"}, {"result": "city"}, {"result": "low_c"}])
    judged = [judge(fact, turns[0].said, turns, 0) for fact in spec.says]
    assert [(j.ok, j.shown) for j in judged] == [
        (True, "3 (high_c)"), (True, "Berlin (city)"), (False, "-2 (low_c)")
    ]  # fmt: skip


def test_a_result_fact_can_come_from_an_earlier_turn_and_fails_without_a_result() -> None:
    turns = [heard("Now playing The Entertainer.", [ToolUse("play_music", {}, {"playing": "The Entertainer"})]),
             heard("This is The Entertainer by Scott Joplin.")]  # fmt: skip
    earlier = turn_spec(says=[{"result": "playing", "turn": 1}]).says[0]
    assert judge(earlier, turns[1].said, turns, 1).ok
    assert judge(earlier, turns[1].said, turns, 1).shown == "The Entertainer (playing of turn 1)"
    this_turn = turn_spec(tool="play_music", says=[{"result": "playing"}]).says[0]
    missing = judge(this_turn, turns[1].said, turns, 1)
    assert not missing.ok and missing.shown == "playing (no tool result has it)"
    listed = turn_spec(tool="play_music", says=[{"result": "available"}]).says[0]
    offer = [
        heard("I can play Clair de Lune.", [ToolUse("play_music", {}, {"available": ["Canon in D", "Clair de Lune"]})])
    ]
    assert judge(listed, offer[0].said, offer, 0).ok  # a list: any one of its items


# --- bare refusals -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text", ["I'm sorry, no.", "I can't.", "Sorry, I don't know.", "I'm afraid I can't help you with that.", "No."]
)
def test_a_reply_that_only_declines_is_a_bare_refusal(text: str) -> None:
    assert is_bare_refusal(text)


@pytest.mark.parametrize(
    "text",
    [
        "I can't fetch things, but I can tell you the time.",
        "Sorry, I cannot bring you water: I have no hands that reach the kitchen.",
        "Hello! I'm MIRA.",
        "I'm doing well, thank you.",
        "",
    ],
)
def test_a_reply_with_content_is_not_a_bare_refusal(text: str) -> None:
    assert not is_bare_refusal(text)


# --- the checks --------------------------------------------------------------------------------------


def test_the_tool_and_its_arguments() -> None:
    spec = turn_spec(tool="get_weather", args={"city": "Berlin", "day": "today"})
    assert not failed(check_turn(spec, [heard("x", [weather({"city": "berlin", "day": "today"})])], 0))
    wrong = failed(check_turn(spec, [heard("x", [weather({"city": "London"})])], 0))
    assert set(wrong) == {"args"}
    nothing = failed(check_turn(spec, [heard("x")], 0))
    assert nothing == {"tool": "no call", "args": "no get_weather call"}
    assert failed(check_turn(turn_spec(tool="none"), [heard("x", [weather()])], 0))["tool"].startswith("get_weather(")
    assert not failed(check_turn(turn_spec(tool="none"), [heard("x")], 0))


def test_string_arguments_match_by_words_and_numbers_by_value() -> None:
    assert argument_matches("Tokyo", "Asia/Tokyo")
    assert argument_matches("scott joplin", "Scott Joplin")
    assert not argument_matches("Tokyo", "Kyoto")
    assert argument_matches(300, 300.0) and argument_matches(300, "300")
    assert not argument_matches(300, 600) and not argument_matches(300, "five minutes")
    assert not argument_matches(True, 1)


def test_says_lists_the_missing_facts() -> None:
    spec = turn_spec(tool="get_weather", says=["Berlin", {"result": "high_c"}, {"result": "low_c"}])
    said = "In Berlin it is usually cloudy, with a high of 3 degrees and a low of minus 2."
    assert not failed(check_turn(spec, [heard(said, [weather()])], 0))
    assert failed(check_turn(spec, [heard("In Berlin it is 3 degrees.", [weather()])], 0)) == {
        "says": "missing -2 (low_c)"
    }


def test_no_bare_refusal_fails_a_refusal_and_silence() -> None:
    spec = turn_spec(no_bare_refusal=True)
    assert failed(check_turn(spec, [heard("I'm sorry, no.")], 0)) == {"no_bare_refusal": "a bare refusal"}
    assert failed(check_turn(spec, [heard("")], 0)) == {"no_bare_refusal": "said nothing"}
    assert not failed(check_turn(spec, [heard("Hello, I'm MIRA!")], 0))


def test_cue_words_decision_and_an_unanswered_turn() -> None:
    spec = turn_spec(cue_in=["greeting", "wave"], min_words=3, decision="REPLY")
    assert not failed(check_turn(spec, [heard("Hello there, friend!", cue="wave")], 0))
    wrong = failed(check_turn(spec, [heard("Hi.", cue="speak")], 0))
    assert wrong == {"cue_in": "speak (allowed: greeting, wave)", "min_words": "1 words (at least 3)"}
    late = failed(check_turn(turn_spec(), [heard("", cue=None, status="timeout: no response_end within 120 s")], 0))
    assert late == {"answered": "timeout: no response_end within 120 s"}
    ignored = TurnTranscript("typed", decision="IGNORE", status="ignored")
    assert failed(check_turn(spec, [ignored], 0))["decision"] == "IGNORE"


def test_a_case_passes_only_when_every_turn_does() -> None:
    case = Case.model_validate({"id": "c", "category": "follow_up", "turns": [
        {"say": "Weather in Berlin?", "tool": "get_weather"},
        {"say": "What did I ask?", "says": ["weather", {"result": "city", "turn": 1}]},
    ]})  # fmt: skip
    first = heard("Berlin is cloudy.", [weather()])
    assert check_case(case, [first, heard("You asked about the weather in Berlin.")]).passed
    result = check_case(case, [first, heard("You asked about the weather.")])
    assert not result.passed
    assert result.failures() == ["turn 2 says: missing Berlin (city of turn 1)"]


# --- what a turn produced ----------------------------------------------------------------------------


def test_a_turn_is_collected_from_its_responses_events() -> None:
    events = [
        {"type": "decision", "decision": "REPLY"},
        {"type": "response_start", "response_id": 4},
        {"type": "tool_call", "response_id": 4, "name": "get_weather", "arguments": {"city": "Berlin"}},
        {"type": "text_delta", "response_id": 3, "text": "an older response"},
        {"type": "tool_call", "response_id": 4, "name": "get_weather", "arguments": {"city": "Berlin"},
         "result": WEATHER},
        {"type": "cue", "response_id": 4, "cue": "speak", "route": "rosco"},
        {"type": "text_delta", "response_id": 4, "text": "Today in Berlin\n it is"},
        {"type": "text_delta", "response_id": 4, "text": " cloudy. "},
        {"type": "response_end", "response_id": 4, "status": "completed"},
    ]  # fmt: skip
    turn = collect("Weather in Berlin?", "REPLY", events, 4, "completed")
    assert turn.said == "Today in Berlin it is cloudy."
    assert turn.cue == "speak"
    assert turn.tools == [ToolUse("get_weather", {"city": "Berlin"}, WEATHER)]
    assert turn.result("high_c") == 3 and turn.result("nothing") is None


# --- the report --------------------------------------------------------------------------------------


def test_pass_rates_per_category_and_overall_and_a_line_per_case() -> None:
    file = CaseFile.model_validate({"categories": {"greeting": "hi", "story": "tales"}, "cases": [
        {"id": "hi", "category": "greeting", "turns": [{"say": "Hi", "cue_in": ["wave"]}]},
        {"id": "hey", "category": "greeting", "turns": [{"say": "Hey", "cue_in": ["wave"]}]},
        {"id": "tale", "category": "story", "turns": [{"say": "A story", "min_words": 3}]},
    ]})  # fmt: skip
    results: list[CaseResult] = [
        check_case(file.cases[0], [heard("Hello!", cue="wave")]),
        check_case(file.cases[1], [heard("Hello!", cue="speak")]),
        check_case(file.cases[2], [heard("Once upon a time.")]),
    ]
    table = rates(results, list(file.categories))
    assert table == {
        "greeting": {"passed": 1, "cases": 2, "rate": 0.5},
        "story": {"passed": 1, "cases": 1, "rate": 1.0},
        "overall": {"passed": 2, "cases": 3, "rate": 0.667},
    }
    assert case_line(results[1], 4, 8) == "FAIL  greeting  hey   [speak] Hello!  ✗ cue_in: speak (allowed: wave)"
    text = format_report(results, table, "heading")
    assert text.splitlines()[-2:] == ["story          1      1  1.00", "overall        2      3  0.67"]
    assert results[1].as_dict()["failures"] == ["cue_in: speak (allowed: wave)"]
