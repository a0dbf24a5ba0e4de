"""CORTEX's openai backend against a real OpenAI-compatible server: llama-cpp-python's, serving the bundled SmolLM2.

`mira/fake_llm.py` scripts the protocol; here the server is the real thing: it validates CORTEX's request
(the tools included) against its own schema, renders the model's chat template and streams what llama.cpp
decodes, in its own framing (sse-starlette's). A pass-through on loopback in front of it keeps each request
body and the status the server answered, so the tests can say what reached the server.

The dialogue evaluation (`mira eval dialogue`) runs a few of its shipped cases here too, through its own CLI, as
a person would run it against a CORTEX that talks to such a server.

What this does not show: a tool call made by the model. The server only turns a reply into `tool_calls` with
a function-calling chat format and a `tool_choice`; with the model's own template (which ignores `tools`)
SmolLM2-135M answers in words. Tool-call streaming is tested against the fake server.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import httpx
import pytest
import yaml
from fastapi import Request
from fastapi.responses import StreamingResponse
from starlette.background import BackgroundTask

from mira.cli import main
from mira.client import CortexClient
from mira.doctor import Status, check_endpoints
from mira.evaluation.dialogue.command import default_cases
from mira.fake_llm import FakeOpenAI
from mira_common.config import load_config
from services.cortex.backends.llm import bundled_gguf
from tests.integration.conftest import Deployment, free_port

pytest.importorskip(
    "llama_cpp.server.app", reason="llama_cpp.server needs llama-cpp-python's [server] extra", exc_type=ImportError
)

ALIAS = "smollm2-135m"  # the name the server lists at /v1/models and CORTEX asks for
# A greeting, a routed tool request, a follow-up that needs the history, a story: one of each kind of turn.
EVAL_CASES = ("greet-hello", "weather-berlin", "follow-my-name", "story-dragon")


@dataclass
class RecordingPassThrough(FakeOpenAI):
    """The fake server's loopback plumbing, its chat route forwarded byte for byte to `upstream`."""

    upstream: str = ""
    statuses: list[int] = field(default_factory=list)

    async def _chat(self, request: Request) -> Any:
        body = await request.body()
        http = httpx.AsyncClient(timeout=60)
        headers = {"content-type": request.headers.get("content-type", "application/json")}
        forward = http.build_request("POST", f"{self.upstream}/chat/completions", content=body, headers=headers)
        response = await http.send(forward, stream=True)
        self.requests.append({"path": "chat", "body": json.loads(body)})
        self.statuses.append(response.status_code)

        async def close() -> None:
            await response.aclose()
            await http.aclose()

        return StreamingResponse(
            response.aiter_raw(),
            status_code=response.status_code,
            media_type=response.headers.get("content-type"),
            background=BackgroundTask(close),
        )


@pytest.fixture(scope="module")
def llama_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """`python -m llama_cpp.server` on a free loopback port: one thread, a small context, a fixed seed."""
    port = free_port()
    log_path = tmp_path_factory.mktemp("llama_server") / "server.log"
    argv = [sys.executable, "-m", "llama_cpp.server", "--model", str(bundled_gguf()), "--model_alias", ALIAS,
            "--n_ctx", "1024", "--n_threads", "1", "--n_threads_batch", "1", "--seed", "0",
            "--host", "127.0.0.1", "--port", str(port)]  # fmt: skip
    with log_path.open("w") as log:
        server = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}/v1"
    try:
        deadline = time.monotonic() + 30
        while True:
            if server.poll() is not None or time.monotonic() > deadline:
                pytest.fail(f"llama_cpp.server did not come up:\n{log_path.read_text()[-3000:]}")
            try:
                if httpx.get(f"{url}/models", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            time.sleep(0.1)
        yield url
    finally:
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()


@pytest.fixture
def recorder(llama_server: str) -> Iterator[RecordingPassThrough]:
    with RecordingPassThrough(upstream=llama_server) as proxy:
        yield proxy


@pytest.fixture
def client(deployment: Deployment, start_service, recorder: RecordingPassThrough) -> Iterator[CortexClient]:
    start_service(
        "cortex",
        MIRA_LLM__BACKEND="openai",
        MIRA_LLM__URL=recorder.base_url,
        MIRA_LLM__MODEL=ALIAS,
        MIRA_TOOLS__ROUTING="model",  # no keyword routing: the model is offered the tools itself
        # A response completes once the client has played it, in real time: keep the reply a few seconds long.
        MIRA_LLM__MAX_TOKENS="40",
        MIRA_TTS__RATE_WPM="400",
    )
    cortex = CortexClient(f"ws://127.0.0.1:{deployment.ports['cortex']}/v1/session")
    cortex.hello()
    yield cortex
    cortex.close()


def test_doctor_finds_the_model_on_the_real_server(llama_server: str) -> None:
    [llm] = check_endpoints(load_config(llm={"backend": "openai", "url": llama_server, "model": ALIAS}))
    assert (llm.status, llm.detail) == (Status.OK, f"{llama_server} serves {ALIAS}")


def test_a_typed_turn_streams_the_real_models_reply(client: CortexClient, recorder: RecordingPassThrough) -> None:
    client.send({"type": "text_input", "text": "Hello! Who are you?"})
    assert client.wait_for("response_end", response_id=1, timeout=40)["status"] == "completed"
    deltas = client.of_type("text_delta", response_id=1)
    assert len(deltas) > 1 and "".join(d["text"] for d in deltas).strip()  # streamed, not one block
    assert client.playback[1].received_s > 0.3  # and spoken
    [request] = recorder.requests
    assert recorder.statuses == [200]
    assert request["body"]["stream"] is True and request["body"]["model"] == ALIAS


def test_a_tool_request_offers_the_tools_and_completes(client: CortexClient, recorder: RecordingPassThrough) -> None:
    client.send({"type": "text_input", "text": "What is the weather like in Berlin?"})
    end = client.wait_for("response_end", response_id=1, timeout=40)
    assert end["status"] == "completed"  # a server error would have made it "failed" (the apology)
    assert "".join(d["text"] for d in client.of_type("text_delta", response_id=1)).strip()
    body = recorder.requests[0]["body"]
    assert recorder.statuses[0] == 200  # the server's schema accepted the request, tools and all
    offered = {tool["function"]["name"]: tool["function"] for tool in body["tools"]}
    assert "get_weather" in offered and offered["get_weather"]["parameters"]["type"] == "object"
    assert body["messages"][-1] == {"role": "user", "content": "What is the weather like in Berlin?"}


def test_the_dialogue_evaluation_runs_against_the_real_server(
    deployment: Deployment, start_service, recorder: RecordingPassThrough, tmp_path, capsys
) -> None:
    """`mira eval dialogue --url` on a subset of the shipped cases, against CORTEX on the real server.

    Asserted is what the system guarantees with this backend, not what the 135M model happens to say: every turn
    is answered with words and checked; the routed weather request takes the grounded path (the tool with the
    city asked about, its result spoken with its facts), so that case passes; the follow-up reaches the server
    with the conversation before it. Whether the greeting greets or the story tells of a dragon is the model's
    doing: reported per case, not asserted."""
    start_service(
        "cortex",
        MIRA_LLM__BACKEND="openai",
        MIRA_LLM__URL=recorder.base_url,
        MIRA_LLM__MODEL=ALIAS,
        # `auto` routes by keywords only for the embedded model (tool_router.uses_keyword_routing); the model
        # served here calls no tools itself (see above), so the weather case would have no tool result to state.
        MIRA_TOOLS__ROUTING="keywords",
        MIRA_LLM__MAX_TOKENS="60",  # a story of a few sentences: enough to judge, quick on one thread
    )
    shipped = yaml.safe_load(default_cases().read_text())  # the shipped cases themselves, not copies
    subset = {"categories": shipped["categories"], "cases": [c for c in shipped["cases"] if c["id"] in EVAL_CASES]}
    cases_path = tmp_path / "cases.yaml"
    cases_path.write_text(yaml.safe_dump(subset, sort_keys=False))
    url = f"ws://127.0.0.1:{deployment.ports['cortex']}/v1/session"

    assert main(["eval", "dialogue", "--cases", str(cases_path), "--url", url, "--json"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    report = json.loads(out[-1])
    cases = {case["id"]: case for case in report["cases"]}
    assert tuple(cases) == EVAL_CASES
    assert report["overall"]["cases"] == len(EVAL_CASES) and report["cortex"] == url
    for case_id, case in cases.items():  # the table has a line per case, PASS or FAIL
        assert any(line.split()[:3] in (["PASS", case["category"], case_id], ["FAIL", case["category"], case_id])
                   for line in out)  # fmt: skip
        for turn in case["turns"]:
            checks = {check["check"]: check for check in turn["checks"]}
            assert checks["answered"]["ok"] and turn["status"] == "completed", (case_id, turn)
            assert turn["said"].strip(), (case_id, turn)

    weather = cases["weather-berlin"]
    assert weather["passed"], weather["failures"]
    [turn] = weather["turns"]
    assert [(t["name"], t["arguments"]["city"]) for t in turn["tools"]] == [("get_weather", "Berlin")]
    assert {check["check"] for check in turn["checks"]} == {"answered", "tool", "args", "says"}

    first, follow_up = cases["follow-my-name"]["turns"]
    [request] = [r["body"] for r in recorder.requests if r["body"]["messages"][-1]["content"] == follow_up["say"]]
    history = [(m["role"], m["content"]) for m in request["messages"][1:-1]]
    assert ("user", first["say"]) in history
    opening = " ".join(first["said"].split()[:4])  # the robot's reply to it, as the server got it (cue and all)
    assert any(role == "assistant" and opening in " ".join(content.split()) for role, content in history), history
    assert all(status == 200 for status in recorder.statuses)
