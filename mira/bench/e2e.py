"""The paper's runtime table (Table 3) from a scripted conversation, plus what the paper leaves out.

Rows from the services' traces (`mira_common.tracing.RUNTIME_WINDOWS`), and five more:

- speech_started → motion halted: the bridge's `motion_halted` (the controller measured the arm at
  rest after the response's abort), per early abort.
- speech_started → reply audio stopped at the client: when the client received `tts_stop`.
- audio–motion sync offset: when the controller plays a frame minus when the client plays the audio of
  that frame. The bridge traces a frame's audio-clock time and its play time once a second
  (`motion_sync`); CORTEX traces each anchor of a response's audio clock (`audio_clock`); the client
  knows when it really began playing the response. Positive: motion late.
- voice-to-voice and voice-to-motion: from the user's last voiced sample, as the client sent it, to the
  reply's first sample played at the client and its first frame played at the controller
  (`mira.bench.perceived`).

`mira bench e2e --sessions N` runs N scripted sessions one after another on the whole stack, with the
configured LLM, or with `--fake-llm-ms`: a local OpenAI-compatible server that streams a fixed reply after
a fixed delay, so that the system's own overhead shows without the model's. With `--robots R` the first R
configured robots (`services.robot`, `services.robots`), each its own bridge and sim, hold their sessions
at the same time, one client per robot, on one CORTEX, ROSCO and behavior library; each robot's table comes
from its own sessions' traces (a trace folder is one session's).
"""

from __future__ import annotations

import asyncio
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mira.bench.perceived import answered, motion_after_sound_ms, voice_to_motion_ms, voice_to_voice_ms
from mira.client import CortexClient
from mira.conversation import DEMO_SCRIPT, Conversation, Turn, TurnRecord
from mira.launcher import SERVICE_ORDER, running_stack
from mira_common.config import MiraConfig
from mira_common.tracing import (
    EventName,
    TraceEvent,
    Window,
    WindowSummary,
    format_table,
    summarize,
    summary_row,
    window_durations_ms,
)

PAPER_P50 = {
    "Streaming ASR endpointing": "10.0 ms",
    "LLM first-token latency": "1.62 s",
    "Streaming audio ingress": "493 ms",
    "ROSCO chunk inference (T_gen)": "195 ms",
    "Emission RTF": "0.390",
    "First synthesized speech": "2.20 s",
    "Co-speech motion sync": "2.36 s",
    "Interruption preemption": "466 ms",
}
HALTED = Window("Motion halted", EventName.SPEECH_STARTED, EventName.MOTION_HALTED, "turn", "Preemption")


def audio_stopped_ms(events: Sequence[TraceEvent], client: CortexClient) -> list[float]:
    """speech_started → the client holds `tts_stop` of the response that speech aborted."""
    started = [e for e in events if e.name == EventName.SPEECH_STARTED]
    durations = []
    for abort in (e for e in events if e.name == EventName.EARLY_BARGE_IN_ABORT):
        speech = max((e for e in started if e.t_ns <= abort.t_ns), key=lambda e: e.t_ns, default=None)
        stops = [t for t, e in client.events if e["type"] == "tts_stop" and e["response_id"] == abort.response_id]
        if speech is not None and stops:
            durations.append(stops[0] * 1e3 - speech.t_ns / 1e6)
    return durations


def sync_offsets_ms(events: Sequence[TraceEvent], client: CortexClient) -> list[float]:
    """Per `motion_sync` sample: controller play time − when the client played the same audio instant (its
    playhead, gaps in the audio included: after a gap, speech and motion are both later than planned)."""
    offsets = []
    for sample in (e for e in events if e.name == EventName.MOTION_SYNC):
        anchors = [e for e in events if e.name == EventName.AUDIO_CLOCK and e.response_id == sample.response_id]
        anchor = max((e for e in anchors if e.t_ns <= sample.t_ns), key=lambda e: e.t_ns, default=None)
        playback = client.playback.get(sample.response_id or -1)
        if anchor is None or playback is None:
            continue
        heard = playback.played_at((sample.attrs["audio_ns"] - anchor.attrs["audio_start_ns"]) / 1e9)
        if heard is not None:
            offsets.append((sample.attrs["play_ns"] - heard * 1e9) / 1e6)
    return offsets


def audio_gaps_ms(client: CortexClient) -> list[float]:
    """Per reply that played: how long its playhead waited for audio that had not arrived (a gap heard)."""
    return [p.stalled_s * 1e3 for p in client.playback.values() if p.started is not None and p.played_s > 0]


def runtime_rows(events: list[TraceEvent], clients: Sequence[CortexClient], t_motion_ms: float) -> list[WindowSummary]:
    rows = summarize(events, t_motion_ms)
    halted = window_durations_ms(events, HALTED)
    own = {client.session_id: [e for e in events if e.session_id == client.session_id] for client in clients}
    stopped = [d for client in clients for d in audio_stopped_ms(own[client.session_id], client)]
    sync = [d for client in clients for d in sync_offsets_ms(own[client.session_id], client)]
    gaps = [d for client in clients for d in audio_gaps_ms(client)]
    voice: list[float] = []
    motion: list[float] = []
    after: list[float] = []
    for client in clients:
        turns = answered(client.streamed, client.events)
        voice += voice_to_voice_ms(turns, client.playback)
        motion += voice_to_motion_ms(turns, own[client.session_id])
        after += motion_after_sound_ms(turns, client.playback, own[client.session_id])
    extra = [
        (HALTED.label, f"{HALTED.start} → motion_halted (sim)", halted, "ms"),
        ("Reply audio stopped", "speech_started → tts_stop at the client", stopped, "ms"),
        ("Audio–motion sync offset", "motion play time − audio play time", sync, "ms"),
        ("Gaps in reply audio", "per reply: playhead waiting for audio (client)", gaps, "ms"),
        ("Voice-to-voice", "last voiced sample sent → reply's first sample played (client)", voice, "ms"),
        ("Voice-to-motion", "last voiced sample sent → reply's first frame played (sim)", motion, "ms"),
        ("Motion after sound", "per reply: first frame played − first audio played", after, "ms"),
    ]
    for label, window, values, unit in extra:
        rows.append(summary_row(label, window, "Beyond the paper", values, unit))
    return rows


def rows_by_label(rows: list[WindowSummary]) -> dict[str, dict[str, Any]]:
    """The table for `--json`: label → P50, P90 (ms, or as ratios for an RTF, which has no unit) and n."""
    suffix = {"ms": "_ms", "x": ""}

    def value(p: float | None) -> float | None:
        return None if p is None else round(p, 3)  # µs, or a thousandth of a ratio: beyond what a run resolves

    return {
        row.label: {f"p50{suffix[row.unit]}": value(row.p50), f"p90{suffix[row.unit]}": value(row.p90), "n": row.count}
        for row in rows
    }


def format_runtime(rows: list[WindowSummary]) -> str:
    table = format_table(rows).splitlines()
    width = max(len(line) for line in table)
    lines = [f"{table[0].ljust(width)}  paper P50", f"{table[1].ljust(width)}  ---------"]
    for row, line in zip(rows, table[2:], strict=True):
        lines.append(f"{line.ljust(width)}  {PAPER_P50.get(row.label, '')}")
    return "\n".join(lines)


# --- the benchmark -------------------------------------------------------------------------------


def converse(
    config: MiraConfig, script: tuple[Turn, ...], robot: str | None = None
) -> tuple[Conversation, list[TurnRecord]]:
    """One scripted session with robot `robot` (None: the first), its state read from that robot's own sim."""
    services = config.services
    sim = services.fleet()[robot or services.robot].sim
    conversation = Conversation(
        f"{services.cortex.ws_url}/v1/session",
        f"{sim.ws_url}/v1/state",
        config.audio.sample_rate_hz,
        config.bench,
        config.dialogue.continuation_bridge,
        robot,
    )
    return conversation, conversation.run(script)


@dataclass
class RobotRun:
    """What one robot's sessions left: their traces (only theirs), clients and turn records."""

    events: list[TraceEvent] = field(default_factory=list)
    clients: list[CortexClient] = field(default_factory=list)
    records: list[TurnRecord] = field(default_factory=list)

    @classmethod
    def merged(cls, runs: Sequence[RobotRun]) -> RobotRun:
        return cls(
            [e for run in runs for e in run.events],
            [c for run in runs for c in run.clients],
            [r for run in runs for r in run.records],
        )

    def add(self, conversation: Conversation, records: list[TurnRecord], traces: Path) -> None:
        self.events += conversation.records(records, traces)
        self.clients.append(conversation.client)
        self.records += records

    def report(self, t_motion_ms: float) -> dict[str, Any]:
        rows = runtime_rows(self.events, self.clients, t_motion_ms)
        return {
            "misbehaving": [f"{r.turn.name}: {c.what}" for r in self.records for c in r.checks if not c.ok],
            "turns_behaving": f"{sum(r.ok for r in self.records)}/{len(self.records)}",
            "rows": rows_by_label(rows),
            "table": format_runtime(rows),
        }


def converse_in_turn(config: MiraConfig, robot: str, sessions: int, traces: Path) -> RobotRun:
    """`sessions` scripted sessions with `robot`, one after another."""
    run = RobotRun()
    for _ in range(sessions):
        conversation, records = converse(config, DEMO_SCRIPT, robot)
        run.add(conversation, records, traces)
    return run


async def run_bench(
    config: MiraConfig, sessions: int, fake_llm_ms: float | None = None, robots: int = 1
) -> dict[str, Any]:
    if fake_llm_ms is not None:
        with fixed_latency_llm(fake_llm_ms) as fake:
            os.environ.update(MIRA_LLM__BACKEND="openai", MIRA_LLM__URL=fake.base_url, MIRA_LLM__MODEL="fixed")
            report = await _bench(config, sessions, robots)
        report["llm"] = f"fake, first token after {fake_llm_ms:.0f} ms"
        return report
    report = await _bench(config, sessions, robots)
    report["llm"] = config.llm.backend
    return report


async def _bench(config: MiraConfig, sessions: int, robots: int) -> dict[str, Any]:
    traces = Path(config.tracing.runs_dir) / "traces"
    names = list(config.services.fleet())[:robots]
    started = time.monotonic()
    async with running_stack(config, SERVICE_ORDER):
        runs = await asyncio.gather(
            *(asyncio.to_thread(converse_in_turn, config, robot, sessions, traces) for robot in names)
        )
    return {
        **RobotRun.merged(runs).report(config.t_motion_ms),
        "sessions": sessions,
        "elapsed_s": round(time.monotonic() - started, 1),
        "robots": {robot: run.report(config.t_motion_ms) for robot, run in zip(names, runs, strict=True)},
    }


def format_bench(report: dict[str, Any]) -> str:
    """One robot: the table. Several: each robot's own table, under how its sessions' turns behaved."""

    def behaved(run: dict[str, Any]) -> list[str]:
        return [f"turns behaving as scripted {run['turns_behaving']}", *(f"  ✗ {f}" for f in run["misbehaving"])]

    robots, llm = report["robots"], f"LLM {report['llm']}"
    if len(robots) == 1:
        first, *failures = behaved(report)
        return "\n".join([f"{report['sessions']} session(s), {llm}; {first}", *failures, report["table"]])
    lines = [f"{len(robots)} robots at once, a client each, {report['sessions']} session(s) per robot, {llm}"]
    for name, run in robots.items():
        first, *failures = behaved(run)
        lines += ["", f"robot {name}: {first}", *failures, run["table"]]
    return "\n".join(lines)


def without_tables(report: dict[str, Any]) -> dict[str, Any]:
    """The report for `--json`: everything but the tables made for people."""
    robots = {name: {k: v for k, v in run.items() if k != "table"} for name, run in report["robots"].items()}
    return {**{k: v for k, v in report.items() if k != "table"}, "robots": robots}


def fixed_latency_llm(first_token_ms: float) -> Any:
    """The loopback OpenAI-compatible peer (`mira.fake_llm`), scripted for DEMO_SCRIPT's turns.

    A benchmark fixture, not a dialogue model: each reply's first token comes `first_token_ms` after
    the request, the rest at 20 ms a word; the weather turn calls the tool, as a real model would."""
    from mira.fake_llm import FakeOpenAI, ScriptedReply

    delay = first_token_ms / 1000

    def reply(text: str) -> ScriptedReply:
        return ScriptedReply([f"{word} " for word in text.split()], chunk_delay_s=0.02, first_delay_s=delay)

    answer = (
        "<motion:speak> The moon is about three hundred eighty thousand kilometres away. It turns once on its "
        "axis for every trip around the Earth, so we always see the same side. Its pull raises the tides, twice "
        "a day, all around the world. People first walked on it in nineteen sixty nine."
    )
    story = (
        "<motion:speak> Once upon a time a small green dragon lived on a mountain above a quiet village. Every "
        "evening she flew down to warm the baker's ovens with her breath, and the village shared its bread with "
        "her. One winter the ovens froze, and the little dragon kept them burning until spring came back."
    )  # the demo's story turn checks that the words played tell of a dragon
    rules = [
        ("high_c", reply("<motion:speak> It is usually cloudy in Berlin this month, a little above freezing.")),
        ("interrupted", reply(answer.replace("<motion:speak> The moon", "<motion:speak> As I was saying, the moon"))),
        ("dragon", reply(story)),
        ("weather", ScriptedReply(tool_calls=[("get_weather", {"city": "Berlin"})], first_delay_s=delay)),
        ("meet you", reply("<motion:wave> Hello! It is lovely to meet you.")),
        ("Hi", reply("<motion:wave> Hello there!")),
        ("not what I", reply("<motion:apologize> Sorry about that. What would you like to know?")),
    ]
    return FakeOpenAI(rules=rules, default=reply(answer))
