"""`mira talk`: the conversation as a person reads it (or as JSON lines), and `--mic` without a sound device."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest

from mira.cli import main
from mira.talk import microphone_problem
from mira.talk_view import JsonLinesView, ReadableView


def test_the_microphone_without_a_sound_device(capsys: pytest.CaptureFixture[str]) -> None:
    problem = microphone_problem()
    if problem is None:
        pytest.skip("this machine has a microphone")
    assert main(["talk", "--mic"]) == 2
    assert "--wav" in capsys.readouterr().out


SID = "5e55"
TURN = [  # a typed question answered with a tool, then a spoken barge-in that CORTEX replies to
    {"type": "session", "session_id": SID},
    {"type": "decision", "utterance_id": 1, "decision": "REPLY", "basis": "rule", "rule": "question", "reason": ""},
    {"type": "response_start", "response_id": 1, "continuation": False},
    {"type": "tool_call", "response_id": 1, "name": "get_time", "arguments": {"timezone": "UTC"}, "result": None},
    {"type": "tool_call", "response_id": 1, "name": "get_time", "arguments": {"timezone": "UTC"},
     "result": {"time": "14:02"}},
    {"type": "cue", "response_id": 1, "cue": "speak", "route": "rosco", "fallback": False},
    {"type": "text_delta", "response_id": 1, "text": " It is"},
    {"type": "text_delta", "response_id": 1, "text": " two o'clock."},
    {"type": "vad", "state": "speech_started", "at_ms": 900.0},
    {"type": "tts_stop", "response_id": 1},
    {"type": "response_end", "response_id": 1, "status": "aborted", "reason": "barge-in"},
    {"type": "transcript", "utterance_id": 2, "text": "Wait, in Berlin", "final": False},
    {"type": "transcript", "utterance_id": 2, "text": "Wait, in Berlin?", "final": True},
    {"type": "decision", "utterance_id": 2, "decision": "INTERRUPT_AND_REPLY", "basis": "model", "reason": "objection"},
    {"type": "response_start", "response_id": 2, "continuation": False},
    {"type": "cue", "response_id": 2, "cue": "nod", "route": "behavior", "fallback": True},
    {"type": "text_delta", "response_id": 2, "text": "In Berlin it is four."},
    {"type": "tts_end", "response_id": 2, "frames": 10, "audio_ms": 400.0},
    {"type": "response_end", "response_id": 2, "status": "completed", "reason": ""},
]  # fmt: skip


def test_the_readable_view_shows_the_conversation() -> None:
    out = io.StringIO()
    view = ReadableView(out)
    view.event(TURN[0])
    view.typed("What time is it?")
    for event in TURN[1:]:
        view.event(event)
    view.saved(2, Path("out/reply_2.wav"))
    view.close()
    assert out.getvalue().splitlines() == [
        "session    5e55",
        "you        What time is it?",
        "decided    REPLY (rule: question)",
        'tool       get_time(timezone="UTC")',
        'tool       get_time → {"time": "14:02"}',
        "robot      [speak] It is two o'clock.",
        "barge-in   the robot stops speaking (r1)",
        "ended      r1 aborted: barge-in",
        "you        Wait, in Berlin?",
        "decided    INTERRUPT_AND_REPLY (model) — objection",
        "robot      [nod, fallback] In Berlin it is four.",
        "saved      r2 audio in out/reply_2.wav",
    ]


def test_the_robots_words_grow_on_one_line_as_they_stream() -> None:
    out = io.StringIO()
    view = ReadableView(out)
    view.event({"type": "text_delta", "response_id": 3, "text": "Once upon"})
    assert out.getvalue() == "robot      Once upon"  # no newline yet: the line is still growing
    view.event({"type": "text_delta", "response_id": 3, "text": " a\ntime "})  # a newline does not end the line
    view.event({"type": "tool_call", "response_id": 3, "name": "play_music", "arguments": {}, "result": None})
    view.event({"type": "text_delta", "response_id": 3, "text": " there was a dragon.\n"})
    view.event({"type": "text_delta", "response_id": 3, "text": "\nThe end.\n"})  # paragraphs: one space
    view.close()
    assert out.getvalue().splitlines() == [
        "robot      Once upon a time",
        "tool       play_music()",
        "robot      … there was a dragon. The end.",  # the same response, resumed after the tool line
    ]


def test_json_lines_carry_every_event_as_it_was_sent() -> None:
    out = io.StringIO()
    view = JsonLinesView(out)
    view.typed("What time is it?")
    for event in TURN:
        view.event(event)
    view.saved(2, Path("out/reply_2.wav"))
    records = [json.loads(line) for line in out.getvalue().splitlines()]
    assert records[0] == {"type": "text_input", "text": "What time is it?"}
    assert records[1:-1] == TURN
    assert records[-1] == {"type": "saved", "response_id": 2, "path": "out/reply_2.wav"}
