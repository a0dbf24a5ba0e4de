"""`mira bench cortex`: the paper's upstream latencies with the configured (by default the embedded) stack.

A real CORTEX process is started; a client speaks a few turns into it (espeak-ng's voice, 20 ms frames
in real time) and plays the replies in real time; CORTEX's own trace events give the windows
`speech_end → user_turn`, `user_turn → llm_first_token` and `user_turn → tts_first_audio` (the paper's
Table 3 reports 10 ms, 1.62 s and 2.20 s), plus the arbiter's decision latency.
"""

from __future__ import annotations

import asyncio
import time
from pathlib import Path
from typing import Any

import numpy as np

from mira.client import CortexClient
from mira.launcher import running_stack
from mira_common.audio import pcm16_to_float, resample
from mira_common.config import BenchConfig, MiraConfig, TtsConfig, get_config
from mira_common.tracing import RUNTIME_WINDOWS, EventName, read_events, window_durations_ms
from services.cortex.backends.tts import EspeakSynthesizer

TURNS = (
    "Hello, who are you?",
    "What time is it?",
    "Can you tell me a short story?",
    "What is the weather like in Berlin?",
    "Thank you, that was nice.",
    "Can you play some music?",
)
PAPER_MS = {
    "Streaming ASR endpointing": 10.0,
    "LLM first-token latency": 1620.0,
    "First synthesized speech": 2200.0,
}


def user_speech(text: str, rate_hz: int, user: BenchConfig | None = None, pause_after: str | None = None) -> np.ndarray:
    """The user's turn in a voice unlike the robot's (`bench.user_voice`), then enough silence to end the utterance.

    With `pause_after` (the words `text` starts with), the user pauses `bench.mid_sentence_pause_ms` after them,
    as a person does who is still thinking of the rest."""
    user = user or get_config().bench
    synthesizer = EspeakSynthesizer(TtsConfig(voice=user.user_voice, rate_wpm=user.user_rate_wpm))

    def spoken(words: str) -> np.ndarray:
        pcm = b"".join(synthesizer.synthesize(words))
        return resample(pcm16_to_float(pcm), synthesizer.sample_rate_hz, rate_hz)

    if pause_after is None:
        parts = [spoken(text)]
    else:
        if not text.startswith(pause_after):
            raise ValueError(f"{text!r} does not start with the words the pause comes after, {pause_after!r}")
        pause = np.zeros(round(user.mid_sentence_pause_ms / 1000 * rate_hz), dtype=np.float32)
        parts = [spoken(pause_after), pause, spoken(text[len(pause_after) :].strip())]
    return np.concatenate([*parts, np.zeros(rate_hz, dtype=np.float32)])


def talk(url: str, turns: int, timeout_s: float, rate_hz: int, user: BenchConfig) -> str:
    client = CortexClient(url)
    session = client.hello()["session_id"]
    try:
        for index in range(turns):
            text = TURNS[index % len(TURNS)]
            client.stream(user_speech(text, rate_hz, user))
            deadline = time.monotonic() + timeout_s
            while time.monotonic() < deadline:  # wait until this turn's response has finished (or none came)
                starts = client.of_type("response_start")
                if starts and client.of_type("response_end", response_id=starts[-1]["response_id"]):
                    break
                if len(client.of_type("decision")) > index and not starts:
                    break
                time.sleep(0.05)
            time.sleep(0.5)
    finally:
        client.close()
    return session


async def run_bench(config: MiraConfig, turns: int, timeout_s: float) -> dict[str, Any]:
    endpoint = config.services.cortex
    async with running_stack(config, ["cortex"]):
        url = f"ws://{endpoint.host}:{endpoint.port}/v1/session"
        session = await asyncio.to_thread(talk, url, turns, timeout_s, config.audio.sample_rate_hz, config.bench)
    events = read_events(Path(config.tracing.runs_dir) / "traces" / session)
    rows: dict[str, Any] = {}
    for window in RUNTIME_WINDOWS:
        if window.label in PAPER_MS:
            rows[window.label] = _stats(window_durations_ms(events, window), PAPER_MS[window.label])
    decisions = [e.attrs["latency_ms"] for e in events if e.name == EventName.DECISION]
    rows["Turn arbiter decision"] = _stats(decisions, None)
    return {"session": session, "config": _stack(config), "rows": rows}


def _stack(config: MiraConfig) -> dict[str, str]:
    return {
        "asr": config.asr.backend,
        "llm": config.llm.backend,
        "tts": config.tts.backend,
        "arbiter": config.arbiter.backend,
    }


def _stats(values: list[float], paper_ms: float | None) -> dict[str, Any]:
    if not values:
        return {"n": 0, "p50_ms": None, "p90_ms": None, "paper_ms": paper_ms}
    p50, p90 = np.percentile(values, [50, 90])
    return {"n": len(values), "p50_ms": round(float(p50), 1), "p90_ms": round(float(p90), 1), "paper_ms": paper_ms}


def format_report(report: dict[str, Any]) -> str:
    def fmt(value: float | None) -> str:
        return "—" if value is None else f"{value / 1000:.2f} s" if value >= 1000 else f"{value:.0f} ms"

    stack = ", ".join(f"{k} {v}" for k, v in report["config"].items())
    lines = [f"CORTEX, {stack}", f"{'window':32} {'n':>3} {'P50':>9} {'P90':>9} {'paper P50':>10}"]
    for name, row in report["rows"].items():
        cells = f"{row['n']:>3} {fmt(row['p50_ms']):>9} {fmt(row['p90_ms']):>9} {fmt(row['paper_ms']):>10}"
        lines.append(f"{name:32} {cells}")
    return "\n".join(lines)
