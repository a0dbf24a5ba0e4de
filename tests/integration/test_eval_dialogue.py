"""`mira eval dialogue` end to end: the command starts the real CORTEX alone and types three cases to it.

The dialogue model is the loopback fake (`mira.fake_llm`), so the replies are fixed: a greeting, a timer
that is set and then recalled (the model calls `set_timer` and words its result), and a weather question
the fake answers without calling the tool or stating any of its facts — a reply the evaluation must fail.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from mira.fake_llm import FakeOpenAI, ScriptedReply
from tests.integration.conftest import Deployment

CASES = """
categories:
  greeting: a hello
  timer: set_timer, and a follow-up that needs its result
  weather: get_weather
cases:
  - id: hello
    category: greeting
    turns:
      - {say: "Hello!", cue_in: [greeting, wave], no_bare_refusal: true}
  - id: timer-and-recall
    category: timer
    turns:
      - say: "Set a timer for five minutes."
        tool: set_timer
        args: {seconds: 300}
        says: [{result: seconds, as: duration}]
      - say: "What did I just ask you?"
        tool: none
        says: [timer, {result: seconds, turn: 1, as: duration}]
  - id: weather-without-facts
    category: weather
    turns:
      - say: "What's the weather like in Berlin?"
        tool: get_weather
        args: {city: Berlin}
        says: [Berlin, {result: high_c}]
"""


def reply(text: str) -> ScriptedReply:
    return ScriptedReply([f"{word} " for word in text.split()])


@pytest.fixture
def fake() -> Iterator[FakeOpenAI]:
    rules = [
        ("seconds", reply("<motion:speak> Your timer for five minutes is running.")),  # the tool's result
        ("timer for", ScriptedReply(tool_calls=[("set_timer", {"seconds": 300})])),
        ("just ask", reply("<motion:speak> You asked me to set a timer for five minutes.")),
        ("weather", reply("<motion:speak> It is a lovely day, I am sure.")),  # no tool call, no facts
        ("Hello", reply("<motion:wave> Hello! It is lovely to meet you.")),
    ]
    with FakeOpenAI(rules=rules) as server:
        yield server


def test_the_eval_passes_grounded_replies_and_fails_one_without_the_tools_facts(
    deployment: Deployment, fake: FakeOpenAI, tmp_path: Path
) -> None:
    cases = tmp_path / "cases.yaml"
    cases.write_text(CASES)
    env = {
        **os.environ, **deployment.env, "PYTHONUNBUFFERED": "1",
        "MIRA_LLM__BACKEND": "openai", "MIRA_LLM__URL": fake.base_url, "MIRA_LLM__MODEL": "fixed",
        "MIRA_ASR__BACKEND": "openai", "MIRA_ASR__URL": fake.base_url,  # typed turns only: no ASR model to load
        "MIRA_CORTEX__LINK_RETRY_S": "0.2",
    }  # fmt: skip
    done = subprocess.run(
        [sys.executable, "-m", "mira", "eval", "dialogue", "--json", "--cases", str(cases)],
        env=env, capture_output=True, text=True, timeout=240,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    lines = done.stdout.strip().splitlines()
    report = json.loads(lines[-1])
    results = {case["id"]: case for case in report["cases"]}

    assert results["hello"]["passed"], results["hello"]
    assert results["hello"]["turns"][0]["cue"] == "wave"
    timer = results["timer-and-recall"]
    assert timer["passed"], timer
    assert timer["turns"][0]["tools"] == [
        {"name": "set_timer", "arguments": {"seconds": 300}, "result": {"timer": "timer", "seconds": 300.0}}
    ]
    assert timer["turns"][1]["said"] == "You asked me to set a timer for five minutes."

    weather = results["weather-without-facts"]
    assert not weather["passed"]
    failed = {check["check"]: check["detail"] for check in weather["turns"][0]["checks"] if not check["ok"]}
    assert set(failed) == {"tool", "args", "says"}, failed
    assert "high_c (no tool result has it)" in failed["says"] and "Berlin" in failed["says"]
    assert weather["turns"][0]["said"] == "It is a lovely day, I am sure."

    assert report["categories"] == {
        "greeting": {"passed": 1, "cases": 1, "rate": 1.0},
        "timer": {"passed": 1, "cases": 1, "rate": 1.0},
        "weather": {"passed": 0, "cases": 1, "rate": 0.0},
    }
    assert report["overall"] == {"passed": 2, "cases": 3, "rate": 0.667}
    # The table: one line per case, the failed one with its first failed check; the service's logs went to stderr.
    assert any(line.startswith("FAIL  weather") and "✗ tool: no call" in line for line in lines)
    assert sum(line.startswith("PASS") for line in lines) == 2
    assert "cortex |" in done.stderr and "cortex |" not in done.stdout
