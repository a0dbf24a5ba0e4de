"""`mira bench sessions`: whether one session's work delays another's first audio, and whether memory comes back.

A real CORTEX process. First a probe client asks `probes` short questions of an idle CORTEX, one after
another, listening to each reply in real time. Then `loaders` clients each ask for a story, listen to it in
real time and ask for the next one; once every loader's story is being told, a fresh probe client asks the same
questions. The probe's first audio is CORTEX's own trace window `user_turn → tts_first_audio` (the runtime
table's "First synthesized speech"); the issue's bar is a loaded P50 within 2× of the idle one.

Last, `churn` sessions are opened, given one typed turn each (played at once, `instant_playback`) and closed,
a few at a time; CORTEX's resident memory (VmRSS) is read before, every `rss_every` sessions and after.
"""

from __future__ import annotations

import asyncio
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import httpx
import numpy as np

from mira.bench.cortex import user_speech
from mira.client import CortexClient
from mira.launcher import running_stack
from mira_common.config import MiraConfig
from mira_common.protocol.client import Decision
from mira_common.tracing import EventName, read_events

# Questions the dialogue model answers (no routed tool, no guard's canned reply), each a one-line reply.
PROBES = (
    "How are you today?",
    "What do you like to do for fun?",
    "Do you have a favourite colour?",
    "What makes you happy?",
    "Do you like the rain?",
    "What is your favourite animal?",
    "Are you a good listener?",
    "What did you do this morning?",
)
STORIES = (
    "Can you tell me a story?",
    "Tell me a story about a dragon.",
    "Tell me a bedtime story.",
    "Tell me a story about the sea.",
)
CHURN_TEXT = "How are you?"
CHURN_AT_ONCE = 4  # concurrent churn sessions: below cortex.max_sessions, like clients coming and going
SETTLE_S = 2.0  # after the last churn session closed, before the last RSS reading


def rss_mb(pid: int) -> float:
    """Resident set size of process `pid` in MB (Linux /proc)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError(f"no VmRSS for process {pid}")


def wait_reply(client: CortexClient, asked: int, timeout_s: float, stop: threading.Event | None = None) -> None:
    """Until the reply to the `asked`-th turn (1-based) has ended, or the arbiter decided to ignore the turn."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not (stop is not None and stop.is_set()):
        starts = client.of_type("response_start")
        if len(starts) >= asked and client.of_type("response_end", response_id=starts[asked - 1]["response_id"]):
            return
        decisions = client.of_type("decision")
        if len(decisions) >= asked and decisions[asked - 1]["decision"] == Decision.IGNORE:
            return
        time.sleep(0.05)


def probe(url: str, speech: Sequence[np.ndarray], timeout_s: float) -> str:
    """One session asks every question in turn, each after the last reply has been heard; its session id."""
    client = CortexClient(url)
    session = client.hello()["session_id"]
    try:
        for asked, samples in enumerate(speech, start=1):
            client.stream(samples)
            wait_reply(client, asked, timeout_s)
            time.sleep(0.5)
    finally:
        client.close()
    return session


def tell_stories(url: str, speech: Sequence[np.ndarray], stop: threading.Event, telling: threading.Event) -> str:
    """Asks for a story, listens to all of it, asks for the next, until `stop`; sets `telling` at its first audio."""
    client = CortexClient(url)
    session = client.hello()["session_id"]
    try:
        asked = 0
        while not stop.is_set():
            client.stream(speech[asked % len(speech)])
            asked += 1
            deadline = time.monotonic() + 120.0
            while not client.audio and time.monotonic() < deadline and not stop.is_set():
                time.sleep(0.05)
            if client.audio:
                telling.set()
            wait_reply(client, asked, 120.0, stop)
    finally:
        client.close()
    return session


def drained(health_url: str, timeout_s: float = 30.0) -> None:
    """Until CORTEX has closed every session (the clients' closes reach it a little later)."""
    deadline = time.monotonic() + timeout_s
    while httpx.get(health_url).json().get("sessions") and time.monotonic() < deadline:
        time.sleep(0.1)


def churn(url: str, sessions: int, rss: Callable[[], float], every: int) -> list[tuple[int, float]]:
    """`sessions` short sessions, `CHURN_AT_ONCE` at a time; (sessions closed so far, RSS MB) every `every`."""

    def one(_: int) -> None:
        client = CortexClient(url, instant_playback=True)
        client.hello()
        try:
            client.send({"type": "text_input", "text": CHURN_TEXT})
            wait_reply(client, 1, 60.0)
        finally:
            client.send({"type": "bye"})
            client.close()

    readings = [(0, rss())]
    done = 0
    with ThreadPoolExecutor(CHURN_AT_ONCE) as pool:
        while done < sessions:
            batch = min(every, sessions - done)
            list(pool.map(one, range(batch)))
            done += batch
            time.sleep(SETTLE_S)
            readings.append((done, rss()))
    return readings


def first_audio_ms(runs_dir: Path, session: str) -> list[float]:
    """Per turn of `session`: user_turn → its response's first audio, in ms (turns without a reply are skipped)."""
    events = read_events(runs_dir / "traces" / session)
    turn_at: int | None = None
    durations = []
    for event in events:
        if event.name == EventName.USER_TURN:
            turn_at = event.t_ns
        elif event.name == EventName.TTS_FIRST_AUDIO and turn_at is not None:
            durations.append((event.t_ns - turn_at) / 1e6)
            turn_at = None
    return durations


def _stats(values: list[float]) -> dict[str, Any]:
    if not values:
        return {"n": 0, "p50_ms": None, "p90_ms": None, "max_ms": None}
    p50, p90 = np.percentile(values, [50, 90])
    return {"n": len(values), "p50_ms": round(float(p50), 1), "p90_ms": round(float(p90), 1), "max_ms": max(values)}


def _loaded(url: str, loaders: int, stories: list[np.ndarray], speech: list[np.ndarray], timeout_s: float) -> str:
    stop = threading.Event()
    telling = [threading.Event() for _ in range(loaders)]
    with ThreadPoolExecutor(loaders) as pool:
        running = [
            pool.submit(tell_stories, url, stories[i % len(stories) :] + stories[: i % len(stories)], stop, telling[i])
            for i in range(loaders)
        ]
        try:
            deadline = time.monotonic() + 180.0
            while not all(t.is_set() for t in telling) and time.monotonic() < deadline:
                time.sleep(0.1)
            return probe(url, speech, timeout_s)
        finally:
            stop.set()
            for future in running:
                future.result()


async def run_bench(
    config: MiraConfig, loaders: int, probes: int, churn_sessions: int, rss_every: int, timeout_s: float
) -> dict[str, Any]:
    endpoint = config.services.cortex
    url = f"ws://{endpoint.host}:{endpoint.port}/v1/session"
    rate = config.audio.sample_rate_hz
    speech = [user_speech(PROBES[i % len(PROBES)], rate, config.bench) for i in range(probes)]
    stories = [user_speech(text, rate, config.bench) for text in STORIES]
    runs_dir = Path(config.tracing.runs_dir)
    async with running_stack(config, ["cortex"]) as launcher:
        pid = launcher.children["cortex"].pid
        rss_start = rss_mb(pid)
        idle = await asyncio.to_thread(probe, url, speech, timeout_s)
        loaded = await asyncio.to_thread(_loaded, url, loaders, stories, speech, timeout_s)
        await asyncio.to_thread(drained, f"{endpoint.http_url}/healthz")
        readings = await asyncio.to_thread(churn, url, churn_sessions, lambda: rss_mb(pid), rss_every)
    return {
        "config": {"llm": config.llm.backend, "asr": config.asr.backend, "tts": config.tts.backend},
        "loaders": loaders,
        "first_audio": {
            "idle": _stats(first_audio_ms(runs_dir, idle)),
            f"{loaders} story sessions": _stats(first_audio_ms(runs_dir, loaded)),
        },
        "rss_mb": {"start": round(rss_start, 1), "churn": [(n, round(mb, 1)) for n, mb in readings]},
    }


def format_report(report: dict[str, Any]) -> str:
    def fmt(value: float | None) -> str:
        return "—" if value is None else f"{value / 1000:.2f} s" if value >= 1000 else f"{value:.0f} ms"

    stack = ", ".join(f"{k} {v}" for k, v in report["config"].items())
    lines = [
        f"CORTEX, {stack}: a probe session's first audio (user_turn → tts_first_audio)",
        f"{'condition':20} {'n':>3} {'P50':>9} {'P90':>9} {'max':>9}",
    ]
    rows = report["first_audio"]
    for name, row in rows.items():
        lines.append(f"{name:20} {row['n']:>3} {fmt(row['p50_ms']):>9} {fmt(row['p90_ms']):>9} {fmt(row['max_ms']):>9}")
    idle, loaded = (row["p50_ms"] for row in rows.values())
    if idle and loaded:
        lines.append(f"loaded / idle P50: {loaded / idle:.2f}× (issue 32: at most 2×)")
    rss = report["rss_mb"]
    lines.append(f"CORTEX RSS: {rss['start']:.0f} MB at start")
    lines += [f"  {n:>4} sessions opened and closed: {mb:.0f} MB" for n, mb in rss["churn"]]
    return "\n".join(lines)
