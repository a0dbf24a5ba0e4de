"""Trace events with the paper's names, JSONL trace files, and the runtime table (paper Table 3).

Times are `time.monotonic_ns()`: CLOCK_MONOTONIC is system-wide on Linux, so events from different
processes on one host are directly comparable. Each service writes its own file per session,
`<runs_dir>/traces/<session_id>/<service>.jsonl`; a summary reads them all back and merges by time.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import IO, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field


class EventName(StrEnum):
    """Trace event names; the first group are the paper's."""

    SPEECH_STARTED = "speech_started"
    SPEECH_END = "speech_end"
    USER_TURN = "user_turn"
    LLM_FIRST_TOKEN = "llm_first_token"
    PCM_RECEIVED = "pcm_received"
    MOTION_READY = "motion_ready"
    TTS_FIRST_AUDIO = "tts_first_audio"
    FIRST_MOTION_UDP = "first_motion_udp"
    EARLY_BARGE_IN_ABORT = "early_barge_in_abort"
    ABORT_CMD_SENT = "abort_cmd_sent"
    ABORT_CMD_RECEIVED = "abort_cmd_received"
    HOLD_STARTED = "hold_started"
    MOTION_HALTED = "motion_halted"
    DECISION = "decision"
    RESPONSE_START = "response_start"
    RESPONSE_END = "response_end"
    RESPONSE_RESUMED = "response_resumed"
    MOTION_DELAY = "motion_delay"  # the bridge plays a response's frames this much after their audio-clock times
    MOTION_SYNC = "motion_sync"  # a frame's audio-clock time and its play time at the controller (1 per s)
    FIRST_MOTION_PLAYED = "first_motion_played"  # the controller's first tick at or past a response's first frame
    AUDIO_CLOCK = "audio_clock"  # CORTEX (re)anchors a response's audio clock: host time of its sample 0
    CUE_PARSED = "cue_parsed"
    STALE_REJECTED = "stale_rejected"
    DEADLINE_MISSED = "deadline_missed"


class TraceEvent(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str
    t_ns: int = Field(description="time.monotonic_ns() when it happened")
    service: str
    session_id: str | None = None
    response_id: int | None = None
    attrs: dict[str, Any] = Field(default_factory=dict)


def make_event(
    name: str,
    t_ns: int,
    service: str,
    session_id: str | None = None,
    response_id: int | None = None,
    **attrs: Any,
) -> TraceEvent:
    """A trace event at `t_ns`: the time the core decided it (its injected clock), not when it is written."""
    return TraceEvent(
        name=name, t_ns=t_ns, service=service, session_id=session_id, response_id=response_id, attrs=attrs
    )


@dataclass(frozen=True)
class Trace:
    """A core's command to record an event, decided at ``t_ns`` on its injected clock; its shell writes it.

    ``session_id`` is None where the shell serves one session and knows it (CORTEX).
    """

    name: str
    t_ns: int
    session_id: str | None = None
    response_id: int | None = None
    attrs: dict[str, Any] = field(default_factory=dict)


class TraceWriter:
    """Appends events as JSON lines, one file per (session, service); for service shells, not cores."""

    def __init__(self, runs_dir: Path, service: str, enabled: bool = True) -> None:
        self.root = runs_dir / "traces"
        self.service = service
        self.enabled = enabled
        self._files: dict[str, IO[str]] = {}

    def write(self, event: TraceEvent) -> None:
        if not self.enabled:
            return
        key = event.session_id or "no-session"
        handle = self._files.get(key)
        if handle is None:
            path = self.root / key / f"{self.service}.jsonl"
            path.parent.mkdir(parents=True, exist_ok=True)
            handle = self._files[key] = path.open("a", buffering=1)  # line-buffered: readable while live
        handle.write(event.model_dump_json() + "\n")

    def record(self, trace: Trace, session_id: str | None = None) -> None:
        """Write a core's `Trace` command; attributes that are None are left out."""
        attrs = {key: value for key, value in trace.attrs.items() if value is not None}
        session = trace.session_id if trace.session_id is not None else session_id
        self.write(make_event(trace.name, trace.t_ns, self.service, session, trace.response_id, **attrs))

    def close_session(self, session_id: str) -> None:
        handle = self._files.pop(session_id, None)
        if handle is not None:
            handle.close()

    def close(self) -> None:
        for handle in self._files.values():
            handle.close()
        self._files.clear()


def read_events(path: Path) -> list[TraceEvent]:
    """All events in a JSONL file or under a directory (recursively), ordered by time."""
    files = sorted(path.rglob("*.jsonl")) if path.is_dir() else [path]
    events = []
    for file in files:
        for line_no, line in enumerate(file.read_text().splitlines(), start=1):
            if not line.strip():
                continue
            try:
                events.append(TraceEvent.model_validate_json(line))
            except ValueError as exc:
                raise ValueError(f"{file}:{line_no}: not a trace event ({exc})") from None
    return sorted(events, key=lambda event: event.t_ns)


Scope = Literal["turn", "response", "step"]


@dataclass(frozen=True)
class Window:
    """A measurement window `start → end` of the runtime table.

    Pairing: within a session and scope key, each `start` pairs with the first `end` after it and
    before the next `start` of the same key (so a filler with no abort after it yields no sample).
    Scope "turn" keys by session only; "response" adds the response_id; "step" adds the response_id and
    the event's `step` attribute.
    """

    label: str
    start: EventName
    end: EventName
    scope: Scope
    group: str


RUNTIME_WINDOWS: tuple[Window, ...] = (
    Window("Streaming ASR endpointing", EventName.SPEECH_END, EventName.USER_TURN, "turn", "Upstream"),
    Window("LLM first-token latency", EventName.USER_TURN, EventName.LLM_FIRST_TOKEN, "turn", "Upstream"),
    Window("Streaming audio ingress", EventName.LLM_FIRST_TOKEN, EventName.PCM_RECEIVED, "response", "Upstream"),
    Window("ROSCO chunk inference (T_gen)", EventName.PCM_RECEIVED, EventName.MOTION_READY, "step", "Motion"),
    Window("First synthesized speech", EventName.USER_TURN, EventName.TTS_FIRST_AUDIO, "turn", "Responsiveness"),
    Window("Co-speech motion sync", EventName.USER_TURN, EventName.FIRST_MOTION_UDP, "turn", "Responsiveness"),
    Window("Interruption preemption", EventName.SPEECH_STARTED, EventName.ABORT_CMD_SENT, "turn", "Preemption"),
)
T_GEN_LABEL = "ROSCO chunk inference (T_gen)"


def _scope_key(event: TraceEvent, scope: Scope) -> tuple[Any, ...]:
    if scope == "turn":
        return (event.session_id,)
    if scope == "response":
        return (event.session_id, event.response_id)
    return (event.session_id, event.response_id, event.attrs.get("step"))


def window_durations_ms(events: Iterable[TraceEvent], window: Window) -> list[float]:
    pending: dict[tuple[Any, ...], int] = {}
    durations = []
    for event in sorted(events, key=lambda e: e.t_ns):
        if event.name == window.start:
            pending[_scope_key(event, window.scope)] = event.t_ns
        elif event.name == window.end:
            start_ns = pending.pop(_scope_key(event, window.scope), None)
            if start_ns is not None:
                durations.append((event.t_ns - start_ns) / 1e6)
    return durations


@dataclass(frozen=True)
class WindowSummary:
    label: str
    window: str
    group: str
    count: int
    p50: float | None
    p90: float | None
    unit: str = "ms"


def summarize(events: list[TraceEvent], t_motion_ms: float) -> list[WindowSummary]:
    """P50/P90 per window, plus the emission RTF = T_gen / T_motion (committed motion duration)."""
    rows = []
    for window in RUNTIME_WINDOWS:
        durations = window_durations_ms(events, window)
        rows.append(summary_row(window.label, f"{window.start} → {window.end}", window.group, durations, "ms"))
        if window.label == T_GEN_LABEL:
            rtf = [d / t_motion_ms for d in durations]
            rows.append(summary_row("Emission RTF", f"T_gen / T_motion ({t_motion_ms:.0f} ms)", "Motion", rtf, "x"))
    return rows


def summary_row(label: str, window: str, group: str, values: list[float], unit: str) -> WindowSummary:
    """P50 and P90 of `values` as a row of the runtime table."""
    if not values:
        return WindowSummary(label, window, group, 0, None, None, unit)
    p50, p90 = np.percentile(values, [50, 90])
    return WindowSummary(label, window, group, len(values), float(p50), float(p90), unit)


def format_table(rows: list[WindowSummary]) -> str:
    def fmt(value: float | None, unit: str) -> str:
        if value is None:
            return "—"
        if unit == "x":
            return f"{value:.3f}"
        return f"{value / 1000:.2f} s" if value >= 1000 else f"{value:.1f} ms"

    header = ("Stage", "Window", "n", "P50", "P90")
    body = [(r.label, r.window, str(r.count), fmt(r.p50, r.unit), fmt(r.p90, r.unit)) for r in rows]
    widths = [max(len(line[i]) for line in [header, *body]) for i in range(len(header))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(line, widths, strict=True)) for line in [header, *body]]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def summary_report(rows: list[WindowSummary]) -> dict[str, Any]:
    grouped: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        grouped[row.group].append(row.__dict__)
    return {"runtime_table": grouped}
