"""The InteractionController on a virtual clock: the paper's cases A–D (section 5.4) and the response lifecycle."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mira_common.config import load_config
from mira_common.protocol.behavior import BehaviorPlay, BehaviorStop
from mira_common.protocol.bridge import BridgeAbort, BridgeOpen, BridgePause, BridgeResume, MotionKind
from mira_common.protocol.client import (
    CueEvent,
    Decision,
    DecisionEvent,
    PlaybackProgress,
    ResponseEnd,
    ResponseStart,
    TextDelta,
    ToolCall,
    TtsPause,
    TtsResume,
    TtsStop,
)
from mira_common.protocol.rosco import CoSpeechAbort, CoSpeechClock, CoSpeechOpen
from mira_common.tracing import EventName
from services.cortex.backends.base import ToolCallPiece
from services.cortex.commands import ClientAudio, Generate, RoscoAudio, RunTool, Synthesize
from tests.unit.cortex.scripted import SESSION, Harness, ScriptedModel
from tests.unit.cortex.test_cues import chunked as chunked_randomly
from tests.unit.cortex.test_cues import noisy_text

PROPOSAL = (
    "<motion:speak> Our proposal is to move the team meeting to Thursday afternoon. We would split the agenda "
    "into two parts. The first part covers the budget, and the second part covers hiring for the spring."
)
THRESHOLD_S = load_config().interruption.threshold_ms / 1000
PAPER_GATE = load_config(interruption={"confirm_with_words": False})  # the paper's gate: voiced time alone


def chunked(text: str, size: int = 5) -> list[str]:
    return [text[i : i + size] for i in range(0, len(text), size)]


def presenting(*later_replies: str, **harness_options) -> Harness:
    """The user asks for the plan at t=0; the robot presents PROPOSAL (about 9 s of speech)."""
    model = ScriptedModel([chunked(PROPOSAL), *(chunked(reply) for reply in later_replies)])
    harness = Harness(model=model, **harness_options)
    harness.type(0.0, "Can you present the plan for next week?")
    harness.run(2.5)
    assert harness.controller.playback_active, "the robot should be speaking by now"
    return harness


def decision(harness: Harness, utterance: int) -> DecisionEvent:
    return next(d for _, d in harness.commands(DecisionEvent) if d.utterance_id == utterance)


def end_status(harness: Harness, response_id: int) -> str:
    return harness.first(ResponseEnd, response_id)[1].status


# --- the paper's cases ----------------------------------------------------------------------------------


def test_case_a_bystander_early_abort_then_ignore_then_continuation() -> None:
    harness = presenting(config=PAPER_GATE)
    utterance = harness.say(3.0, 1.4, "Just sent the location to them")
    harness.run(25.0)

    ((abort_t, abort),) = harness.traces(EventName.EARLY_BARGE_IN_ABORT)
    assert 3.0 + THRESHOLD_S <= abort_t <= 3.0 + THRESHOLD_S + 0.033  # within one VAD chunk of 450 ms
    assert abort.response_id == 1
    user_turn_t = next(
        t for t, trace in harness.traces(EventName.USER_TURN) if trace.attrs["utterance_id"] == utterance
    )
    assert abort_t < user_turn_t  # physical preemption does not wait for ASR or the arbiter
    for kind in (TtsStop, BridgeAbort, CoSpeechAbort):
        assert harness.first(kind, 1)[0] == abort_t
    assert end_status(harness, 1) == "aborted"

    verdict = decision(harness, utterance)
    assert (verdict.decision, verdict.basis) == (Decision.IGNORE, "model")
    start_t, start = harness.first(ResponseStart, 2)
    assert start.continuation and start_t > user_turn_t
    assert len(harness.model.requests) == 1  # the model had finished: the rest is said again, not regenerated
    said = "".join(delta.text for _, delta in harness.commands(TextDelta, 2))
    assert said.startswith(harness.config.dialogue.continuation_bridge) and said.endswith("hiring for the spring.")
    assert end_status(harness, 2) == "completed"
    user_turns = [m.content for m in harness.controller.history.messages if m.role == "user"]
    assert user_turns == ["Can you present the plan for next week?"]  # IGNORE admits nothing


def test_case_b_objection_early_abort_then_interrupt_and_reply() -> None:
    harness = presenting("<motion:apologize> Sorry. What would work better for you?")
    utterance = harness.say(3.0, 1.2, "No, that will not work")
    harness.run(20.0)

    ((abort_t, _),) = harness.traces(EventName.EARLY_BARGE_IN_ABORT)
    verdict_t = next(t for t, d in harness.commands(DecisionEvent) if d.utterance_id == utterance)
    assert abort_t < verdict_t
    assert decision(harness, utterance).decision is Decision.INTERRUPT_AND_REPLY
    start = harness.first(ResponseStart, 2)[1]
    assert not start.continuation
    assert harness.controller.history.messages[-2].content == "No, that will not work"
    assert harness.first(CueEvent, 2)[1].cue == "apologize"
    assert end_status(harness, 1) == "aborted" and end_status(harness, 2) == "completed"
    heard = [m for m in harness.controller.history.messages if m.interrupted]
    assert heard and PROPOSAL.split("> ")[1].startswith(heard[0].content)  # what was heard, and no more


def test_case_c_short_filler_neither_aborts_nor_disturbs_playback() -> None:
    harness = presenting()
    utterance = harness.say(3.0, 0.3, "Um.")
    harness.run(20.0)

    assert harness.traces(EventName.EARLY_BARGE_IN_ABORT) == []
    assert harness.commands(TtsStop) == [] and harness.commands(BridgeAbort) == []
    verdict = decision(harness, utterance)
    assert (verdict.decision, verdict.basis, verdict.rule) == (Decision.IGNORE, "rule", "filler")
    latency = next(
        t.attrs["latency_ms"] for _, t in harness.traces(EventName.DECISION) if t.attrs["utterance_id"] == utterance
    )
    assert latency < 10
    assert end_status(harness, 1) == "completed"
    assert [s.response_id for _, s in harness.commands(ResponseStart)] == [1]


def test_case_d_wake_word_aborts_at_the_gate_and_interrupts_by_rule() -> None:
    harness = presenting("<motion:listen> Yes? I'm listening.", config=PAPER_GATE)
    utterance = harness.say(3.0, 0.6, "MIRA")
    harness.run(20.0)

    ((abort_t, _),) = harness.traces(EventName.EARLY_BARGE_IN_ABORT)
    assert abort_t == pytest.approx(3.0 + THRESHOLD_S, abs=0.033)
    verdict = decision(harness, utterance)
    assert (verdict.decision, verdict.rule) == (Decision.INTERRUPT_AND_REPLY, "wake_word")
    assert harness.first(ResponseStart, 2)[1].continuation is False
    assert harness.first(BehaviorPlay, 2)[1].cue == "listen"


# --- nothing of an aborted response after its abort--------------------------------------------------


EFFECTS = (
    ClientAudio,
    RoscoAudio,
    Synthesize,
    RunTool,
    TextDelta,
    BehaviorPlay,
    CoSpeechOpen,
    CoSpeechClock,
    BridgeOpen,
)


def assert_silent_after_abort(harness: Harness, response_id: int) -> None:
    abort_t = harness.first(BridgeAbort, response_id)[0]
    late = [(t, type(c).__name__) for kind in EFFECTS for t, c in harness.commands(kind, response_id) if t > abort_t]
    late += [
        (t, "tool result") for t, c in harness.commands(ToolCall, response_id) if t > abort_t and c.result is not None
    ]
    assert late == [], f"response {response_id} still produced {late}"


def test_no_audio_motion_or_text_of_an_aborted_response_after_the_abort() -> None:
    # Synthesis barely faster than real time: the response's audio is still being produced when the user cuts in.
    harness = presenting("<motion:speak> Sure, what would you like instead?", straggle_s=0.2, tts_speedup=1.5)
    harness.say(3.0, 1.0, "Wait, hold on a second")
    harness.run(15.0)
    assert_silent_after_abort(harness, 1)
    stale = {k: v for k, v in harness.controller.counters.items() if k.startswith("stale_")}
    assert stale.get("stale_tts_audio", 0) > 0, (
        f"in-flight audio of the aborted response should arrive and be dropped: {stale}"
    )


def test_a_tool_call_of_an_aborted_response_is_cancelled_and_its_result_never_acted_on() -> None:
    reply = ["<motion:speak> Let me set that. ", ToolCallPiece("call-1", "set_timer", {"seconds": 2, "label": "tea"})]
    model = ScriptedModel([reply, chunked("<motion:speak> Done, your tea timer is set."), chunked(PROPOSAL)])
    harness = Harness(model=model, tool_s=1.0, straggle_s=2.0)  # a slow tool whose result still arrives
    harness.type(0.0, "Set a tea timer for two seconds")
    harness.run(0.45)  # the call is running now
    assert harness.commands(RunTool, 1)
    harness.type(0.5, "Actually, no, present the plan instead")
    harness.run(10.0)
    assert end_status(harness, 1) == "aborted"
    assert_silent_after_abort(harness, 1)
    assert harness.controller.counters["stale_tool_result"] == 1
    assert harness.controller.timers == []  # the timer of the aborted response was never set
    assert len([g for _, g in harness.commands(Generate) if g.response_id == 1]) == 1  # no second round


# --- listening mode and the resume option -------------------------------------------------------------


def test_listening_mode_disables_the_gate() -> None:
    model = ScriptedModel([chunked("<motion:listen> Go on, tell me everything about your day, I am listening.")])
    harness = Harness(model=model)
    harness.type(0.0, "I have to tell you about my day")
    harness.run(1.5)
    assert harness.controller.playback_active
    harness.say(1.6, 1.5, "So this morning I went to the market and")
    harness.run(3.2)  # the user has spoken 1.5 s over the robot; the transcript is not final yet
    assert harness.traces(EventName.EARLY_BARGE_IN_ABORT) == []
    assert harness.commands(TtsStop) == [] and harness.controller.playback_active


@pytest.mark.parametrize("said", ["Mhm.", "Okay, okay.", "Uh-huh, yeah."])
def test_a_backchannel_as_long_as_the_gate_does_not_stop_the_robot(said: str) -> None:
    harness = presenting()
    utterance = harness.say(3.0, 0.65, said)
    harness.run(20.0)
    assert harness.controller.counters["gate_words_decoded_ahead"] == 1  # its words, decoded ahead, said nothing
    assert harness.controller.counters["gate_waits_for_words"] == 1  # the gate fired, on voiced time
    assert harness.traces(EventName.EARLY_BARGE_IN_ABORT) == []
    assert harness.commands(TtsStop) == [] and harness.commands(BridgeAbort) == []
    verdict = decision(harness, utterance)
    assert verdict.decision is Decision.IGNORE and verdict.rule in {"filler", "backchannel"}
    assert end_status(harness, 1) == "completed"
    assert [s.response_id for _, s in harness.commands(ResponseStart)] == [1]


def test_the_words_decoded_ahead_of_the_gate_stop_the_robot_when_it_fires() -> None:
    harness = presenting("<motion:apologize> Sorry. What would work better for you?")
    utterance = harness.say(3.0, 1.2, "No, that will not work")
    harness.run(20.0)
    ((abort_t, abort),) = harness.traces(EventName.EARLY_BARGE_IN_ABORT)
    lead_s = harness.config.interruption.words_lead_ms / 1e3
    assert lead_s > harness.asr_partial_s and harness.controller.counters["gate_words_decoded_ahead"] == 1
    assert 3.0 + THRESHOLD_S <= abort_t <= 3.0 + THRESHOLD_S + 0.033  # on voiced time: no decode waited for
    assert "words_ms" not in abort.attrs and harness.controller.counters["gate_waits_for_words"] == 0
    assert harness.first(TtsStop, 1)[0] == abort_t
    assert decision(harness, utterance).decision is Decision.INTERRUPT_AND_REPLY


def test_without_a_lead_the_gate_stops_the_robot_on_the_decode_it_asks_for() -> None:
    config = load_config(interruption={"words_lead_ms": 0})
    harness = presenting("<motion:apologize> Sorry. What would work better for you?", config=config)
    utterance = harness.say(3.0, 1.2, "No, that will not work")
    harness.run(20.0)
    ((abort_t, abort),) = harness.traces(EventName.EARLY_BARGE_IN_ABORT)
    decoded = 3.0 + THRESHOLD_S + harness.asr_partial_s
    assert decoded <= abort_t <= decoded + 0.033  # the decode the gate asked for, not the final transcript
    assert abort.attrs["words_ms"] == pytest.approx(harness.asr_partial_s * 1e3, abs=33)
    assert harness.first(TtsStop, 1)[0] == abort_t
    assert decision(harness, utterance).decision is Decision.INTERRUPT_AND_REPLY


def test_a_filler_first_stops_the_robot_when_words_follow() -> None:
    harness = presenting("<motion:apologize> Sorry. What would work better for you?")
    text = "Um um um, actually that will not work"
    harness.say(3.0, 2.0, text, partial=(1.2, "Um um um, actually that"))  # "Um um" when the gate fires
    harness.run(20.0)
    ((abort_t, _),) = harness.traces(EventName.EARLY_BARGE_IN_ABORT)
    assert harness.controller.counters["gate_kept_on_no_words"] == 1
    assert abort_t == pytest.approx(3.0 + 1.2, abs=0.033)  # on the later partial, before speech ends


def test_resume_option_pauses_and_resumes_without_regenerating() -> None:
    config = load_config(interruption={"false_interruption": "resume"})
    harness = presenting(config=config)
    utterance = harness.say(3.0, 1.4, "Just sent the location to them")
    harness.run(25.0)

    ((pause_t, _),) = harness.commands(TtsPause, 1)
    assert harness.first(BridgePause, 1)[0] == pause_t
    assert decision(harness, utterance).decision is Decision.IGNORE
    resume_t = harness.first(TtsResume, 1)[0]
    assert harness.first(BridgeResume, 1)[0] == resume_t > pause_t
    assert harness.commands(BridgeAbort) == [] and harness.commands(TtsStop) == []
    assert len(harness.model.requests) == 1  # nothing regenerated
    clocks = [(t, c.audio_start_ns / 1e9) for t, c in harness.commands(CoSpeechClock, 1)]
    before = [anchor for t, anchor in clocks if t < pause_t][-1]
    after = next(anchor for t, anchor in clocks if t == resume_t)
    assert after - before == pytest.approx(resume_t - pause_t)  # the audio clock stood still while paused
    assert end_status(harness, 1) == "completed"
    assert harness.players[1].played_s == pytest.approx(harness.players[1].received_s)  # every word played


def test_resume_option_aborts_on_interrupt_and_reply() -> None:
    config = load_config(interruption={"false_interruption": "resume"})
    harness = presenting("<motion:speak> Of course, what should change?", config=config)
    harness.say(3.0, 1.2, "No, that will not work")
    harness.run(15.0)
    assert harness.commands(TtsPause, 1) and harness.commands(BridgeAbort, 1)
    assert end_status(harness, 1) == "aborted"
    assert_silent_after_abort(harness, 1)


# --- routing, fallbacks and failures ----------------------------------------------------------------


@pytest.mark.parametrize("reply", ["<motion:speak> Here is the plan.", "<motion:wave> Hello there!"])
def test_the_motion_service_hears_which_robot_the_session_moves(reply: str) -> None:
    harness = Harness(model=ScriptedModel([chunked(reply, 3)]), robot="r2")
    harness.type(0.0, "Tell me the plan.")
    harness.run(6.0)
    starts = [m for _, m in harness.commands(CoSpeechOpen, 1) + harness.commands(BehaviorPlay, 1)]
    assert [m.robot for m in starts] == ["r2"]  # a name only: its address is ROSCO's and behavior's configuration


@pytest.mark.parametrize(
    ("reply", "cue", "fallback", "route"),
    [
        ("<motion:speak> Here is the plan.", "speak", False, "rosco"),
        ("<motion:greeting> Hello there, nice to meet you!", "greeting", False, "behavior"),
        ("Hello without any cue.", "speak", True, "rosco"),
        ("<motion:dance> An unknown cue.", "speak", True, "rosco"),
        ("<motion:speak", "idle", True, "behavior"),
        ("", "idle", True, "behavior"),
    ],
)
def test_cue_routing(reply: str, cue: str, fallback: bool, route: str) -> None:
    harness = Harness(model=ScriptedModel([chunked(reply, 3)]))
    harness.type(0.0, "Tell me the plan.")  # not a greeting: a reply that greets no one is not replaced
    harness.run(6.0)
    event = harness.first(CueEvent, 1)[1]
    assert (event.cue, event.fallback, event.route) == (cue, fallback, route)
    opened = harness.first(BridgeOpen, 1)[1]
    assert opened.kind is (MotionKind.SPEAK if route == "rosco" else MotionKind.BEHAVIOR)
    assert bool(harness.commands(CoSpeechOpen, 1)) == (route == "rosco")
    assert bool(harness.commands(RoscoAudio, 1)) == (route == "rosco")
    assert [p.cue for _, p in harness.commands(BehaviorPlay, 1)] == ([cue] if route == "behavior" else [])
    spoken = " ".join(s.text for _, s in harness.commands(Synthesize, 1))
    assert "<" not in spoken and "motion" not in spoken
    assert end_status(harness, 1) == "completed"


def test_tools_enter_the_history_and_a_timer_speaks_when_due() -> None:
    reply = ["<motion:speak> ", ToolCallPiece("call-1", "set_timer", {"seconds": 3, "label": "tea"})]
    model = ScriptedModel([reply, chunked("<motion:nod> Your tea timer is set."), chunked("<motion:speak> Tea time!")])
    harness = Harness(model=model)
    harness.type(0.0, "Set a tea timer for three seconds")
    harness.run(10.0)
    roles = [m.role for m in harness.controller.history.messages]
    assert roles[:4] == ["user", "assistant", "tool", "assistant"]
    assert harness.controller.history.messages[1].tool_calls[0].name == "set_timer"
    assert [c.result for _, c in harness.commands(ToolCall, 1)] == [None, {"timer": "tea", "seconds": 3.0}]
    timer_start_t, _ = harness.first(ResponseStart, 2)
    assert timer_start_t >= 3.0
    assert "tea" in harness.model.requests[2].messages[-1].content
    assert end_status(harness, 2) == "completed"


def test_a_failing_model_apologises_instead_of_going_silent() -> None:
    from services.cortex.events import LlmFailed

    harness = Harness(model=ScriptedModel([[]]))
    harness.type(0.0, "Hello")
    harness.run(0.1)
    harness.at(0.2, LlmFailed(1, "connection refused"))
    harness.run(8.0)
    assert harness.first(CueEvent, 1)[1].cue == "apologize"
    assert harness.commands(ClientAudio, 1)
    end = harness.first(ResponseEnd, 1)[1]
    assert (end.status, end.reason) == ("failed", "connection refused")


def test_without_playback_reports_the_audio_clock_ends_playback() -> None:
    harness = Harness(
        model=ScriptedModel([chunked("<motion:speak> Two short sentences. That is all.")]), reports_playback=False
    )
    harness.type(0.0, "Tell me something.")
    harness.run(8.0)
    end_t, end = harness.first(ResponseEnd, 1)
    audio_s = harness.players[1].received_s
    assert end.status == "completed"
    assert end_t >= audio_s  # not before the audio could have played
    assert not harness.controller.playback_active


def test_a_new_turn_releases_a_held_listen_behavior() -> None:
    model = ScriptedModel([chunked("<motion:listen> Go on."), chunked("<motion:speak> I see, thanks.")])
    harness = Harness(model=model)
    harness.type(0.0, "Let me tell you something")
    harness.run(4.0)
    assert end_status(harness, 1) == "completed"
    harness.type(4.0, "I got a new job")
    harness.run(8.0)
    assert harness.first(BehaviorStop, 1)[0] == pytest.approx(harness.first(ResponseStart, 2)[0])


@settings(max_examples=40, deadline=None)
@given(noisy_text, st.data())
def test_cue_markup_never_reaches_tts_or_the_client(reply: str, data: st.DataObject) -> None:
    chunks = data.draw(chunked_randomly(reply))
    harness = Harness(model=ScriptedModel([chunks]))
    harness.type(0.0, "Hello")
    harness.run(3.0)
    out = [s.text for _, s in harness.commands(Synthesize, 1)] + [d.text for _, d in harness.commands(TextDelta, 1)]
    assert not any("<motion" in text for text in out)
    assert len(harness.commands(CueEvent, 1)) == 1


def test_a_client_leaving_stops_the_response_and_its_motion() -> None:
    harness = presenting()
    harness._execute(harness.controller.close(harness.now))
    assert harness.first(BridgeAbort, 1)[0] == harness.now
    assert end_status(harness, 1) == "aborted"


def test_keyword_routing_leaves_other_turns_to_the_model() -> None:
    harness = Harness(model=ScriptedModel([chunked("<motion:greet> Hello there!")]), keyword_tools=True)
    harness.type(0.0, "Hello, who are you?")
    harness.run(5.0)
    assert not harness.commands(RunTool) and len(harness.commands(Generate, 1)) == 1


def test_a_stop_command_stops_speech_and_motion_and_starts_no_reply() -> None:
    harness = presenting()
    harness.say(3.0, 0.3, "Stop.")
    harness.run(8.0)
    assert decision(harness, 2).rule == "stop_command"
    assert end_status(harness, 1) == "aborted"
    assert harness.commands(TtsStop, 1) and harness.commands(BridgeAbort, 1)
    assert not harness.commands(ResponseStart, 2)
    assert harness.controller.history.messages[-1].content == "Stop."


@pytest.mark.parametrize("declared_ms", [None, 20.0])
def test_the_audio_clock_starts_when_the_client_says_it_plays_first_audio(declared_ms: float | None) -> None:
    harness = Harness(model=ScriptedModel([chunked(PROPOSAL)]), declared_playout_ms=declared_ms)
    harness.type(0.0, "Can you present the plan for next week?")
    harness.run(1.5)
    first_audio_at = harness.commands(ClientAudio, 1)[0][0]
    (_, clock), *_ = harness.commands(CoSpeechClock, 1)
    expected_ms = declared_ms if declared_ms is not None else harness.config.dialogue.playout_delay_ms
    assert clock.audio_start_ns / 1e9 == pytest.approx(first_audio_at + expected_ms / 1000)


def test_a_playhead_report_delayed_on_its_way_does_not_move_the_audio_clock() -> None:
    harness = presenting()
    response = harness.controller.response
    assert response is not None and response.audio_start is not None
    anchors = len(harness.commands(CoSpeechClock, 1))
    # A report that left the client 100 ms before it arrived implies a start 100 ms later than the real one.
    played_ms = (harness.now - response.audio_start - 0.1) * 1000
    harness.at(harness.now, PlaybackProgress(session_id=SESSION, response_id=1, played_ms=played_ms))
    harness.run(harness.now + 0.05)
    assert len(harness.commands(CoSpeechClock, 1)) == anchors  # the earlier, on-time reports hold the clock
