"""Cases as typed turns to the real CORTEX, over its client WebSocket: one session per case.

Each turn is a `text_input` (as `mira talk --text` sends one); the runner waits for the arbiter's decision,
then for the response it started to end, and keeps that response's words, cue and tool calls. The client
reports each response's audio as played as soon as all of it has arrived (`instant_playback`): the words
are what is judged, and a response still ends only once CORTEX has synthesized all of it.

Without a URL the runner starts CORTEX alone, as `mira cortex` does (the launcher's `running_stack` with
just "cortex", on the configured port): ROSCO, the behavior library and the bridge are not started, so
CORTEX reports its links to them down and speaks without motion, as it does whenever they are away.
"""

from __future__ import annotations

import asyncio
import contextlib
import socket
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar
from urllib.parse import urlsplit

import httpx
import websockets

from mira.client import CortexClient
from mira.evaluation.dialogue.cases import Case
from mira.evaluation.dialogue.checks import CaseResult, check_case
from mira.evaluation.dialogue.transcript import TurnTranscript, collect
from mira.launcher import running_stack
from mira_common.config import BenchConfig, MiraConfig

POLL_S = 0.02
T = TypeVar("T")


@dataclass(frozen=True)
class Waits:
    decision_s: float  # typed turn → its decision, and decision → its response's start
    turn_s: float  # response start → response end

    @classmethod
    def of(cls, bench: BenchConfig) -> Waits:
        return cls(bench.decision_timeout_s, bench.eval_turn_timeout_s)


def _next_event(
    client: CortexClient, since: int, wanted: Callable[[dict[str, Any]], bool], timeout_s: float
) -> dict[str, Any] | None:
    deadline = time.monotonic() + timeout_s
    while True:
        found = next((event for event in client.events_since(since) if wanted(event)), None)
        if found is not None or time.monotonic() >= deadline:
            return found
        time.sleep(POLL_S)


def run_turn(client: CortexClient, say: str, waits: Waits) -> TurnTranscript:
    since = len(client.events)
    client.send({"type": "text_input", "text": say})
    decided = _next_event(client, since, lambda e: e["type"] == "decision", waits.decision_s)
    if decided is None:
        return TurnTranscript(say, status=f"no decision within {waits.decision_s:g} s")
    decision = decided["decision"]
    if decision == "IGNORE":
        return TurnTranscript(say, decision=decision, status="ignored")
    start = _next_event(client, since, lambda e: e["type"] == "response_start", waits.decision_s)
    if start is None:
        return TurnTranscript(say, decision=decision, status="no response")
    response_id = start["response_id"]
    end = _next_event(
        client, since, lambda e: e["type"] == "response_end" and e["response_id"] == response_id, waits.turn_s
    )
    status = end["status"] if end is not None else f"timeout: no response_end within {waits.turn_s:g} s"
    return collect(say, decision, client.events_since(since), response_id, status)


def run_case(url: str, case: Case, waits: Waits, token: str | None = None) -> list[TurnTranscript]:
    """The case's turns in one fresh session; a session that cannot be had fails each turn with the reason."""
    try:
        client = CortexClient(url, token=token, instant_playback=True)
    except (OSError, websockets.exceptions.WebSocketException) as error:
        return [TurnTranscript(turn.say, status=f"no session: {error}") for turn in case.turns]
    try:
        client.hello()
        return [run_turn(client, turn.say, waits) for turn in case.turns]
    except (AssertionError, websockets.exceptions.ConnectionClosed) as error:  # no session event, or CORTEX left
        return [TurnTranscript(turn.say, status=f"session lost: {error}") for turn in case.turns]
    finally:
        client.close()


def run_cases(
    url: str,
    cases: Sequence[Case],
    waits: Waits,
    token: str | None = None,
    progress: Callable[[int, CaseResult], None] | None = None,
) -> list[CaseResult]:
    results = []
    for index, case in enumerate(cases, start=1):
        result = check_case(case, run_case(url, case, waits, token))
        results.append(result)
        if progress is not None:
            progress(index, result)
    return results


def session_url(config: MiraConfig) -> str:
    endpoint = config.services.cortex
    return f"ws://{endpoint.host}:{endpoint.port}/v1/session"


def served_llm(url: str) -> str:
    """The dialogue model CORTEX at `url` reports (`/healthz`), or "unknown"."""
    parts = urlsplit(url)
    scheme = "https" if parts.scheme == "wss" else "http"
    try:
        return str(httpx.get(f"{scheme}://{parts.netloc}/healthz", timeout=2.0).json().get("llm", "unknown"))
    except (httpx.HTTPError, ValueError):
        return "unknown"


def port_taken(host: str, port: int) -> bool:
    """Whether something already listens there: the launcher's health check would take it for our CORTEX."""
    with socket.socket() as probe:
        probe.settimeout(0.5)
        return probe.connect_ex((host, port)) == 0


class CortexUnavailable(RuntimeError):
    """CORTEX could not be started here."""


def with_cortex(config: MiraConfig, work: Callable[[str], T]) -> T:
    """`work(url)` while a CORTEX of our own runs (started alone, as `mira cortex`), stopped afterwards.

    The service's log lines go to stderr: stdout is the evaluation's table and JSON.
    """
    endpoint = config.services.cortex
    if port_taken(endpoint.host, endpoint.port):
        raise CortexUnavailable(
            f"something already listens on {endpoint.host}:{endpoint.port}: evaluate that CORTEX with --url, "
            "or give this one a free port (MIRA_SERVICES__CORTEX__PORT)"
        )

    async def started() -> T:
        async with contextlib.AsyncExitStack() as running:
            try:
                await running.enter_async_context(running_stack(config, ("cortex",)))
            except RuntimeError as error:
                raise CortexUnavailable(str(error)) from error
            return await asyncio.to_thread(work, session_url(config))

    with contextlib.redirect_stdout(sys.stderr):
        return asyncio.run(started())
