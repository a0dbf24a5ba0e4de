"""Cases as typed turns to the real CORTEX, over its client WebSocket: one session per case.

Each turn is a `text_input` (as `mira talk --text` sends one); the runner waits for the arbiter's decision,
then for the response it started to end, and keeps that response's words, cue and tool calls. A turn's
`aside` is spoken into its reply as microphone audio (synthesized, in the simulated user's voice), and the
runner follows what came of it: the decision, and the reply's continuation, judged word for word. The client
reports each response's audio as played as soon as all of it has arrived (`instant_playback`): the words
are what is judged, and a response still ends only once CORTEX has synthesized all of it; a case with an
aside plays in real time instead, so that the aside lands while its reply is being heard.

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

from mira.bench.cortex import user_speech
from mira.client import CortexClient
from mira.evaluation.dialogue.cases import Case, TurnSpec
from mira.evaluation.dialogue.checks import CaseResult, check_case
from mira.evaluation.dialogue.transcript import BLANKS, AsideOutcome, TurnTranscript, collect
from mira.heard import continuity, heard
from mira.launcher import running_stack
from mira_common.config import BenchConfig, MiraConfig

POLL_S = 0.02
SPEECH_RATE_HZ = 16_000  # the aside's microphone audio
T = TypeVar("T")


@dataclass(frozen=True)
class Pacing:
    decision_s: float  # typed turn → its decision, and decision → its response's start
    turn_s: float  # response start → response end
    bench: BenchConfig  # when an aside is spoken into a reply (mid_answer_s, min_left_s), and in which voice
    bridge: str  # the words a continuation opens with (dialogue.continuation_bridge)

    @classmethod
    def of(cls, config: MiraConfig) -> Pacing:
        bench = config.bench
        return cls(bench.decision_timeout_s, bench.eval_turn_timeout_s, bench, config.dialogue.continuation_bridge)


def _next_event(
    client: CortexClient, since: int, wanted: Callable[[dict[str, Any]], bool], timeout_s: float
) -> dict[str, Any] | None:
    deadline = time.monotonic() + timeout_s
    while True:
        found = next((event for event in client.events_since(since) if wanted(event)), None)
        if found is not None or time.monotonic() >= deadline:
            return found
        time.sleep(POLL_S)


def run_turn(client: CortexClient, spec: TurnSpec, pacing: Pacing) -> TurnTranscript:
    say = spec.say
    since = len(client.events)
    client.send({"type": "text_input", "text": say})
    decided = _next_event(client, since, lambda e: e["type"] == "decision", pacing.decision_s)
    if decided is None:
        return TurnTranscript(say, status=f"no decision within {pacing.decision_s:g} s")
    decision = decided["decision"]
    if decision == "IGNORE":
        return TurnTranscript(say, decision=decision, status="ignored")
    start = _next_event(client, since, lambda e: e["type"] == "response_start", pacing.decision_s)
    if start is None:
        return TurnTranscript(say, decision=decision, status="no response")
    response_id = start["response_id"]
    aside = speak_aside(client, spec.aside, response_id, pacing) if spec.aside is not None else None
    end = _next_event(
        client, since, lambda e: e["type"] == "response_end" and e["response_id"] == response_id, pacing.turn_s
    )
    status = end["status"] if end is not None else f"timeout: no response_end within {pacing.turn_s:g} s"
    transcript = collect(say, decision, client.events_since(since), response_id, status)
    transcript.aside = aside
    return transcript


def _mid_reply(client: CortexClient, response_id: int, pacing: Pacing) -> bool:
    """Wait until the reply has played `mid_answer_s` with `min_left_s` still to play; False if it ends first."""
    deadline = time.monotonic() + pacing.turn_s
    while time.monotonic() < deadline:
        playback = client.playback.get(response_id)
        if playback is not None and playback.done:
            return False
        left_s = playback.received_s - playback.played_s if playback is not None else 0.0
        if playback is not None and playback.played_s >= pacing.bench.mid_answer_s:
            return not playback.ended or left_s >= pacing.bench.min_left_s
        time.sleep(POLL_S)
    return False


def speak_aside(client: CortexClient, aside: str, response_id: int, pacing: Pacing) -> AsideOutcome | None:
    """Speak `aside` into the reply and follow it: its decision, and whether the listener heard every word of the
    reply (it was never stopped, or its continuation said the rest word for word: mira/heard.py). None: the reply
    ended before the aside could be spoken."""
    if not _mid_reply(client, response_id, pacing):
        return None
    since = len(client.events)
    client.stream(user_speech(aside, SPEECH_RATE_HZ, pacing.bench), SPEECH_RATE_HZ)
    decided = _next_event(client, since, lambda e: e["type"] == "decision", pacing.decision_s)
    decision = decided["decision"] if decided is not None else None
    ended = _next_event(
        client, since, lambda e: e["type"] == "response_end" and e["response_id"] == response_id, pacing.turn_s
    )
    stopped = any(e["type"] == "tts_stop" and e.get("response_id") == response_id for e in client.events_since(since))
    if not stopped:
        status = ended["status"] if ended is not None else "still running"
        return AsideOutcome(decision, "", status == "completed", f"the reply was never stopped ({status})")
    resumed = _next_event(
        client, since, lambda e: e["type"] == "response_start" and e["continuation"], pacing.decision_s
    )
    if resumed is None:
        return AsideOutcome(decision, "", False, "the reply stopped for the aside and never went on")
    continued_id = resumed["response_id"]
    _next_event(
        client, since, lambda e: e["type"] == "response_end" and e["response_id"] == continued_id, pacing.turn_s
    )
    playback = client.playback[response_id]
    listener = heard(client.of_type("tts_segment", response_id=response_id), playback.played_s, playback.received_s)
    said, continued = _said(client, response_id), _said(client, continued_id)
    kept = continuity(said, continued, pacing.bridge, listener)
    return AsideOutcome(decision, BLANKS.sub(" ", continued).strip(), kept.ok, kept.what)


def _said(client: CortexClient, response_id: int) -> str:
    return "".join(e["text"] for e in client.of_type("text_delta", response_id=response_id))


def run_case(url: str, case: Case, pacing: Pacing, token: str | None = None) -> list[TurnTranscript]:
    """The case's turns in one fresh session; a session that cannot be had fails each turn with the reason.

    A case with an aside is played in real time: the aside must land while the reply is being heard."""
    realtime = any(turn.aside is not None for turn in case.turns)
    try:
        client = CortexClient(url, token=token, instant_playback=not realtime)
    except (OSError, websockets.exceptions.WebSocketException) as error:
        return [TurnTranscript(turn.say, status=f"no session: {error}") for turn in case.turns]
    try:
        client.hello()
        return [run_turn(client, turn, pacing) for turn in case.turns]
    except (AssertionError, websockets.exceptions.ConnectionClosed) as error:  # no session event, or CORTEX left
        return [TurnTranscript(turn.say, status=f"session lost: {error}") for turn in case.turns]
    finally:
        client.close()


def run_cases(
    url: str,
    cases: Sequence[Case],
    pacing: Pacing,
    token: str | None = None,
    progress: Callable[[int, CaseResult], None] | None = None,
) -> list[CaseResult]:
    results = []
    for index, case in enumerate(cases, start=1):
        result = check_case(case, run_case(url, case, pacing, token))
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
