"""What the robot says must answer the person: tool results, questions for missing arguments, no bare
refusals, no loops — the InteractionController on a virtual clock, with a scripted model."""

from __future__ import annotations

import pytest

from mira_common.config import load_config
from mira_common.protocol.client import CueEvent, ResponseEnd, TextDelta, ToolCall
from services.cortex.backends.base import ToolCallPiece
from services.cortex.commands import CancelGeneration, Generate, RunTool, Synthesize
from tests.unit.cortex.scripted import Harness, ScriptedModel


def chunked(text: str, size: int = 5) -> list[str]:
    return [text[i : i + size] for i in range(0, len(text), size)]


def spoken(harness: Harness, response_id: int) -> str:
    return " ".join(s.text for _, s in harness.commands(Synthesize, response_id))


def end_status(harness: Harness, response_id: int) -> str:
    return harness.first(ResponseEnd, response_id)[1].status


# --- tool results ------------------------------------------------------------------------------------------


def test_keyword_routing_runs_the_tool_and_speaks_its_result_without_the_model() -> None:
    model = ScriptedModel([chunked("<motion:speak> I'm sorry, no.")])
    harness = Harness(model=model, keyword_tools=True)
    harness.type(0.0, "What's the weather like in London tomorrow?")
    harness.run(12.0)
    run = harness.first(RunTool, 1)[1]
    assert (run.name, run.arguments) == ("get_weather", {"city": "London", "day": "tomorrow"})
    assert not harness.commands(Generate, 1) and not model.requests  # the model's "I'm sorry, no." is never said
    spoken = " ".join(s.text for _, s in harness.commands(Synthesize, 1))
    # December in London (climate normals): rainy, 8 / 3 °C.
    assert spoken == "Tomorrow in London it is usually rainy, between 3 and 8 degrees."
    assert harness.first(CueEvent, 1)[1].cue == "speak"
    messages = harness.controller.history.messages
    assert [m.role for m in messages] == ["user", "assistant", "tool", "assistant"]
    assert messages[-1].content == spoken
    result = harness.commands(ToolCall, 1)[-1][1].result
    assert result["city"] == "London" and "not a live forecast" in result["source"]
    assert harness.controller.counters["tool_results_verbalized"] == 1
    assert end_status(harness, 1) == "completed"


def test_a_city_without_weather_data_gets_an_honest_answer_never_another_citys() -> None:
    harness = Harness(keyword_tools=True)
    harness.type(0.0, "What's the weather like in Madrid today?")
    harness.run(12.0)
    assert harness.first(RunTool, 1)[1].arguments == {"city": "Madrid", "day": "today"}
    spoken = " ".join(s.text for _, s in harness.commands(Synthesize, 1))
    assert spoken.startswith("I could not get the weather for Madrid")
    assert "degrees" not in spoken


def test_a_model_that_ignores_the_tool_result_is_replaced_by_the_verbalizer() -> None:
    """A model that calls tools itself words the result, unless its first sentence misses the facts."""
    call = ToolCallPiece("call-1", "get_time", {})
    model = ScriptedModel([["<motion:speak> ", call], chunked("<motion:speak> I'm sorry, no. It is 2026-12-23.")])
    harness = Harness(model=model)
    harness.type(0.0, "What time is it right now?")
    harness.run(10.0)
    assert len(model.requests) == 2  # the model had its round after the result
    spoken = " ".join(s.text for _, s in harness.commands(Synthesize, 1))
    assert spoken == "It is 1 p.m., on Monday."  # the harness clock: 12:00 UTC, Berlin's 13:00
    shown = "".join(d.text for _, d in harness.commands(TextDelta, 1))
    assert "sorry" not in shown and "2026" not in shown  # the client never sees the replaced words either
    assert harness.controller.counters["tool_result_verbalized"] == 1
    assert end_status(harness, 1) == "completed"


def test_a_model_reply_that_states_the_tool_facts_is_spoken_as_it_is() -> None:
    call = ToolCallPiece("call-1", "set_timer", {"seconds": 180})
    reply = "<motion:nod> Okay, your timer is set for 3 minutes. I will tell you when it rings."
    harness = Harness(model=ScriptedModel([["<motion:speak> ", call], chunked(reply)]))
    harness.type(0.0, "Set a timer for three minutes")
    harness.run(10.0)
    spoken = " ".join(s.text for _, s in harness.commands(Synthesize, 1))
    assert spoken == reply.removeprefix("<motion:nod> ")
    assert harness.controller.counters["tool_result_verbalized"] == 0


def test_a_missing_timer_duration_is_asked_for_and_the_answer_sets_the_timer() -> None:
    harness = Harness(keyword_tools=True)
    harness.type(0.0, "Set a timer.")
    harness.run(4.0)
    assert not harness.commands(RunTool, 1) and not harness.commands(Generate, 1)
    assert [s.text for _, s in harness.commands(Synthesize, 1)] == ["For how long?"]
    assert end_status(harness, 1) == "completed"
    harness.type(4.0, "Three minutes.")
    harness.run(10.0)
    assert harness.first(RunTool, 2)[1].arguments == {"seconds": 180.0}
    assert spoken(harness, 2) == "Your timer is set for three minutes."
    assert harness.controller.timers[0].due == pytest.approx(harness.first(RunTool, 2)[0] + 180.0, abs=0.1)


def test_a_tool_result_stays_in_the_history_for_a_follow_up() -> None:
    model = ScriptedModel([chunked("<motion:speak> Yes, it stays cold.")])
    harness = Harness(model=model, keyword_tools=True)
    harness.type(0.0, "What's the weather like in Berlin?")
    harness.run(8.0)
    harness.type(8.0, "Is that cold?")
    harness.run(14.0)
    follow_up = model.requests[0].messages
    tool = next(m for m in follow_up if m.role == "tool")
    assert '"city": "Berlin"' in tool.content and '"high_c": 4.0' in tool.content
    assert [m.role for m in follow_up[1:]] == ["user", "assistant", "tool", "assistant", "user"]


def test_an_elliptical_follow_up_repeats_the_last_routed_call_with_what_it_names() -> None:
    model = ScriptedModel([chunked("<motion:speak> Tomorrow is rainy too, 8 and 3.")])
    harness = Harness(model=model, keyword_tools=True)
    harness.type(0.0, "What's the weather like in London?")
    harness.run(8.0)
    harness.type(8.0, "And tomorrow?")
    harness.run(16.0)
    assert harness.first(RunTool, 2)[1].arguments == {"day": "tomorrow", "city": "London"}
    assert not model.requests  # the model never guesses tomorrow's numbers
    assert spoken(harness, 2).startswith("Tomorrow in London it is usually")
    harness.type(16.0, "What about Paris?")  # a follow-up of the follow-up
    harness.run(24.0)
    assert harness.first(RunTool, 3)[1].arguments == {"day": "tomorrow", "city": "Paris"}
    assert spoken(harness, 3).startswith("I could not get the weather for Paris")


def test_a_follow_up_of_the_time_asks_for_the_time_there() -> None:
    harness = Harness(keyword_tools=True)
    harness.type(0.0, "What time is it?")
    harness.run(6.0)
    harness.type(6.0, "And in Tokyo?")
    harness.run(12.0)
    assert harness.first(RunTool, 2)[1].arguments == {"timezone": "Tokyo"}
    assert spoken(harness, 2) == "In Tokyo it is 9 p.m., on Monday."  # 12:00 UTC is 21:00 there


def test_a_follow_up_leans_only_on_the_turn_right_before_it() -> None:
    model = ScriptedModel([chunked("<motion:speak> I'm fine, thanks."), chunked("<motion:speak> Sure, tomorrow.")])
    harness = Harness(model=model, keyword_tools=True)
    harness.type(0.0, "What's the weather like in London?")
    harness.run(8.0)
    harness.type(8.0, "How are you?")
    harness.run(12.0)
    harness.type(12.0, "And tomorrow?")
    harness.run(18.0)
    assert not harness.commands(RunTool, 3)  # a model turn came between: no tool turn to lean on
    assert len(model.requests) == 2


def test_a_cancelled_tool_call_still_has_an_answer_in_the_history() -> None:
    """A chat endpoint refuses a history whose tool call has no tool message: the abort leaves one."""
    model = ScriptedModel([["<motion:speak> ", ToolCallPiece("call-1", "get_time", {})]])
    harness = Harness(model=model, tool_s=2.0)
    harness.type(0.0, "What time is it?")
    harness.run(0.5)
    harness.say(0.6, 0.3, "Stop.")
    harness.run(4.0)
    messages = harness.controller.history.messages
    calls = [m for m in messages if m.tool_calls]
    answers = [m for m in messages if m.role == "tool"]
    assert len(calls) == 1 and [m.tool_call_id for m in answers] == ["call-1"]
    assert "cancelled" in answers[0].content


# --- bare refusals -------------------------------------------------------------------------------------------


def test_who_are_you_answered_by_a_bare_refusal_gets_the_persona_introduction() -> None:
    model = ScriptedModel([chunked("<motion:speak> I'm sorry, no.")])
    harness = Harness(model=model)
    harness.type(0.0, "Who are you?")
    harness.run(12.0)
    assert spoken(harness, 1) == harness.config.dialogue.introduction
    assert "sorry" not in "".join(d.text for _, d in harness.commands(TextDelta, 1))
    assert len(model.requests) == 1  # no retry: the introduction is the answer
    assert harness.controller.counters["bare_refusal_introduction"] == 1
    assert end_status(harness, 1) == "completed"


@pytest.mark.parametrize(
    ("turn", "reply"),
    [
        ("What is your name?", '<motion:speak> is a simple way to say "help" in a foreign language.'),
        ("What can you do?", "<motion:speak> I can do a lot."),
        ("Good evening.", "<motion:wave> Yes. You're right, it's a language of the gods."),
    ],
)
def test_a_reply_that_misses_what_a_question_about_the_robot_asks_gets_the_introduction(turn: str, reply: str) -> None:
    model = ScriptedModel([chunked(reply)])
    harness = Harness(model=model)
    harness.type(0.0, turn)
    harness.run(12.0)
    assert spoken(harness, 1) == harness.config.dialogue.introduction
    assert len(model.requests) == 1
    assert harness.controller.counters["introductions"] == 1
    assert harness.controller.counters["bare_refusals"] == 0  # not a refusal: a reply that misses the question


@pytest.mark.parametrize(
    ("turn", "reply"),
    [
        ("What's your name, robot?", "<motion:speak> My name is MIRA, and I'm happy to meet you."),
        ("What can you do?", "<motion:speak> I can tell you the weather and play music for you."),
        ("Good evening.", "<motion:wave> Good evening to you too!"),
    ],
)
def test_a_reply_that_answers_a_question_about_the_robot_is_spoken(turn: str, reply: str) -> None:
    harness = Harness(model=ScriptedModel([chunked(reply)]))
    harness.type(0.0, turn)
    harness.run(12.0)
    assert spoken(harness, 1) == reply.split("> ", 1)[1]
    assert harness.controller.counters["introductions"] == 0


def test_a_story_request_answered_by_a_bare_refusal_is_retried_with_a_stronger_instruction() -> None:
    story = "<motion:speak> Once upon a time, a small dragon learned to fly over the sea."
    model = ScriptedModel([chunked("<motion:speak> I'm sorry, I can't."), chunked(story)])
    harness = Harness(model=model)
    harness.type(0.0, "Can you tell me a story about a dragon?")
    harness.run(12.0)
    assert spoken(harness, 1) == story.removeprefix("<motion:speak> ")
    retry = model.requests[1]
    assert retry.messages[-1].role == "system"
    assert retry.messages[-1].content == harness.config.dialogue.refusal_instruction
    assert harness.controller.counters["bare_refusal_retries"] == 1
    assert [m.content for m in harness.controller.history.messages if m.role == "assistant"] == [spoken(harness, 1)]


def test_a_retry_that_refuses_again_gets_the_persona_fallback() -> None:
    model = ScriptedModel([chunked("<motion:speak> No."), chunked("<motion:speak> Sorry, I cannot do that.")])
    harness = Harness(model=model)
    harness.type(0.0, "Can you tell me a joke?")
    harness.run(12.0)
    assert spoken(harness, 1) == harness.config.dialogue.refusal_reply
    assert len(model.requests) == 2
    assert harness.controller.counters["bare_refusals"] == 2


def test_an_apology_to_an_objection_is_not_screened() -> None:
    model = ScriptedModel([chunked("<motion:apologize> I'm sorry.")])
    harness = Harness(model=model)
    harness.type(0.0, "No, wait, that is not what I asked about.")
    harness.run(6.0)
    assert spoken(harness, 1) == "I'm sorry."
    assert harness.controller.counters["bare_refusals"] == 0


def test_the_refusal_guard_can_be_turned_off() -> None:
    config = load_config()
    config = config.model_copy(update={"dialogue": config.dialogue.model_copy(update={"refusal_guard": "off"})})
    harness = Harness(config=config, model=ScriptedModel([chunked("<motion:speak> I'm sorry, no.")]))
    harness.type(0.0, "Who are you?")
    harness.run(6.0)
    assert spoken(harness, 1) == "I'm sorry, no."


# --- loops ---------------------------------------------------------------------------------------------------


def test_a_number_loop_is_cut_and_the_generation_stopped() -> None:
    loop = "<motion:speak> The answer is 5-5-5-5-5-5-5-5-5-5-5-5-5-5-5-5-5-5-5-5-5-5"
    harness = Harness(model=ScriptedModel([chunked(loop, 2)]), straggle_s=0.1)
    harness.type(0.0, "Tell me something.")
    harness.run(8.0)
    assert spoken(harness, 1) == "The answer is 5"
    cancel_t, _ = harness.first(CancelGeneration, 1)
    assert harness.controller.counters["repetition_cut"] == 1
    assert harness.controller.counters["stale_llm_delta"] > 0  # the model's last pieces arrive and are dropped
    assert all(t <= cancel_t for t, _ in harness.commands(TextDelta, 1))
    assert end_status(harness, 1) == "completed"


def test_a_phrase_loop_is_spoken_once() -> None:
    loop = "<motion:speak> I like you. I like you. I like you. I like you. I like you."
    harness = Harness(model=ScriptedModel([chunked(loop)]))
    harness.type(0.0, "I had a long day at work")
    harness.run(8.0)
    assert spoken(harness, 1) == "I like you."


def test_cue_of_a_tool_answer_follows_the_cue_prior() -> None:
    harness = Harness(keyword_tools=True)
    harness.type(0.0, "What time is it?")
    harness.run(6.0)
    assert harness.first(CueEvent, 1)[1].cue == "speak"
    assert [c.name for _, c in harness.commands(ToolCall, 1)] == ["get_time", "get_time"]  # the call, its result
    assert not harness.commands(Generate, 1)


@pytest.mark.parametrize("result_speech", ["verbalizer", "model"])
def test_result_speech_can_be_chosen(result_speech: str) -> None:
    config = load_config()
    config = config.model_copy(update={"tools": config.tools.model_copy(update={"result_speech": result_speech})})
    model = ScriptedModel([chunked("<motion:speak> It is 1 o'clock.")])
    harness = Harness(config=config, model=model, keyword_tools=True)
    harness.type(0.0, "What time is it?")
    harness.run(8.0)
    assert bool(model.requests) == (result_speech == "model")
    expected = "It is 1 p.m., on Monday." if result_speech == "verbalizer" else "It is 1 o'clock."
    assert spoken(harness, 1) == expected
