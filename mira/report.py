"""The demo's HTML report: the session video, the turns, a timeline, joint trajectories. Plain SVG, no scripts."""

from __future__ import annotations

import html
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mira.conversation import TurnRecord
from mira_common.tracing import EventName, TraceEvent

WIDTH, LANE, LEFT = 1100, 34, 120
COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f")


def tag(name: str, body: str = "", **attrs: object) -> str:
    """An SVG element; attribute names use `_` for `-` (stroke_width → stroke-width)."""
    rendered = " ".join(f'{key.replace("_", "-")}="{value}"' for key, value in attrs.items())
    return f"<{name} {rendered}>{body}</{name}>"


class Timeline:
    """Lanes of intervals and markers on one time axis (seconds since `t0`)."""

    def __init__(self, t0: float, t1: float) -> None:
        self.t0, self.span = t0, max(t1 - t0, 1e-3)
        self.parts: list[str] = []
        self.lanes: list[str] = []

    def x(self, t: float) -> float:
        return LEFT + (t - self.t0) / self.span * (WIDTH - LEFT - 10)

    def lane(self, name: str) -> float:
        self.lanes.append(name)
        y = 20 + (len(self.lanes) - 1) * LANE
        self.parts.append(tag("text", html.escape(name), x=4, y=y + 17, font_size=12))
        self.parts.append(tag("line", x1=LEFT, x2=WIDTH - 10, y1=y + LANE - 4, y2=y + LANE - 4, stroke="#eee"))
        return y

    def interval(self, y: float, start: float, end: float, color: str, label: str = "") -> None:
        x0, x1 = self.x(start), max(self.x(end), self.x(start) + 1.5)
        title = tag("title", f"{html.escape(label)} {start - self.t0:.2f}–{end - self.t0:.2f} s")
        self.parts.append(tag("rect", title, x=f"{x0:.1f}", y=y + 4, width=f"{x1 - x0:.1f}", height=22, fill=color))
        if label and x1 - x0 > 40:
            text = html.escape(label[:40])
            self.parts.append(tag("text", text, x=f"{x0 + 3:.1f}", y=y + 19, font_size=10, fill="white"))

    def marker(self, y: float, t: float, color: str, label: str) -> None:
        x = f"{self.x(t):.1f}"
        title = tag("title", f"{html.escape(label)} at {t - self.t0:.2f} s")
        self.parts.append(tag("line", title, x1=x, x2=x, y1=y + 2, y2=y + LANE - 6, stroke=color, stroke_width=2))
        self.parts.append(tag("text", html.escape(label[:28]), x=x, y=y + 12, font_size=9, fill=color))

    def curve(self, y: float, t: np.ndarray, values: np.ndarray, color: str) -> None:
        if len(t) < 2:
            return
        top = max(float(values.max()), 1e-6)
        points = " ".join(
            f"{self.x(a):.1f},{y + LANE - 6 - v / top * (LANE - 10):.1f}" for a, v in zip(t, values, strict=True)
        )
        self.parts.append(tag("polyline", points=points, fill="none", stroke=color, stroke_width=1))

    def svg(self) -> str:
        height = 30 + len(self.lanes) * LANE
        ticks = [
            tag("text", f"{second}s", x=f"{self.x(self.t0 + second):.1f}", y=height - 2, font_size=9, fill="#888")
            for second in range(0, int(self.span) + 1, max(1, int(self.span / 20)))
        ]
        return svg(WIDTH, height + 10, "".join(self.parts + ticks))


def svg(width: int, height: int, body: str) -> str:
    return tag("svg", body, width=width, height=height, xmlns="http://www.w3.org/2000/svg")


def timeline_svg(
    records: Sequence[TurnRecord],
    events: Sequence[TraceEvent],
    client_events: Sequence[tuple[float, dict]],
    playback_starts: dict[int, float],
    state_t: np.ndarray,
    state_q: np.ndarray,
) -> str:
    t0 = records[0].started_s - 0.5 if records else 0.0
    t1 = max([t for t, _ in client_events] + [t0 + 1.0])
    timeline = Timeline(t0, t1)
    user = timeline.lane("user speech")
    for record in records:
        timeline.marker(user, record.started_s, "#555", record.turn.name)
    started = None
    for event in events:
        if event.name == EventName.SPEECH_STARTED:
            started = event.t_ns / 1e9
        elif event.name == EventName.SPEECH_END and started is not None:
            timeline.interval(user, started, event.t_ns / 1e9, "#999", "VAD speech")
            started = None
    decided = timeline.lane("decisions")
    for t, event in client_events:
        if event["type"] == "decision":
            color = {"IGNORE": "#7f7f7f", "REPLY": "#2ca02c"}.get(event["decision"], "#d62728")
            timeline.marker(decided, t, color, event["decision"] + (f" ({event['rule']})" if event["rule"] else ""))
    aborts = timeline.lane("abort / halted")
    for event in events:
        if event.name in (EventName.ABORT_CMD_SENT, EventName.MOTION_HALTED):
            color = "#d62728" if event.name == EventName.ABORT_CMD_SENT else "#9467bd"
            timeline.marker(aborts, event.t_ns / 1e9, color, f"{event.name} r{event.response_id}")
    audio = timeline.lane("robot audio")
    ends = {e["response_id"]: t for t, e in client_events if e["type"] in ("tts_stop", "response_end")}
    cues = {e["response_id"]: e["cue"] for _, e in client_events if e["type"] == "cue"}
    for response_id, start in sorted(playback_starts.items()):
        color = COLORS[response_id % len(COLORS)]
        timeline.interval(
            audio, start, ends.get(response_id, start), color, f"r{response_id} {cues.get(response_id, '')}"
        )
    motion = timeline.lane("joint speed")
    if len(state_t) > 2:
        speed = np.abs(np.diff(state_q, axis=0)).max(axis=1) / np.maximum(np.diff(state_t), 1e-3)
        timeline.curve(motion, state_t[1:], speed, "#1f77b4")
    return timeline.svg()


def joints_svg(title: str, t: np.ndarray, q: np.ndarray, names: Sequence[str], t0: float) -> str:
    height = 180
    if len(t) < 2:
        return ""
    low, high = float(q.min()), float(q.max())
    high = high if high > low else low + 1e-3
    step = max(1, len(t) // 1500)
    xs = LEFT + (t[::step] - t0) / (t[-1] - t0) * (WIDTH - LEFT - 10)
    lines = []
    for index, name in enumerate(names):
        ys = 10 + (high - q[::step, index]) / (high - low) * (height - 30)
        points = " ".join(f"{a:.1f},{b:.1f}" for a, b in zip(xs, ys, strict=True))
        color = COLORS[index % len(COLORS)]
        lines.append(tag("polyline", tag("title", html.escape(name)), points=points, fill="none", stroke=color))
    labels = [
        tag("text", html.escape(title), x=4, y=20, font_size=12),
        tag("text", f"{high:.2f} rad", x=4, y=36, font_size=9),
        tag("text", f"{low:.2f} rad", x=4, y=height - 20, font_size=9),
    ]
    return svg(WIDTH, height, "".join(labels + lines))


def turns_table(records: Sequence[TurnRecord]) -> str:
    rows = []
    for record in records:
        replies = "<br>".join(
            html.escape(
                f"response {r['response_id']} <{r['cue']}> {r['said'][:160]}"
                + (f" tools {r['tools']}" if r["tools"] else "")
            )
            for r in record.responses
        )
        checks = "<br>".join(("✓ " if c.ok else "✗ ") + html.escape(c.what) for c in record.checks)
        cells = (record.turn.name, record.turn.says, record.heard, f"{record.decision} {record.rule or ''}")
        rows.append(
            "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + f"<td>{replies}</td><td>{checks}</td></tr>"
        )
    head = "".join(f"<th>{h}</th>" for h in ("turn", "user says", "heard", "decision", "robot", "checks"))
    return f"<table><tr>{head}</tr>{''.join(rows)}</table>"


def video_section(report: Path, video: Path | None) -> str:
    if video is None:
        return ""
    source = html.escape(Path(os.path.relpath(video, report.parent)).as_posix())
    return (
        f'<h2>Session video</h2><video controls preload="metadata" width="640" src="{source}">'
        f'<a href="{source}">{source}</a></video>'
    )


def write_report(
    path: Path,
    records: Sequence[TurnRecord],
    events: Sequence[TraceEvent],
    client_events: Sequence[tuple[float, dict]],
    playback_starts: dict[int, float],
    state: tuple[np.ndarray, np.ndarray, Sequence[str]],
    groups: dict[str, Sequence[int]],
    runtime_table: str,
    video: Path | None = None,
) -> None:
    """`video`, an MP4 beside the report, is embedded as an HTML5 player (a relative link: the folder moves whole)."""
    t, q, names = state
    t0 = records[0].started_s - 0.5 if records else 0.0
    plots = "".join(
        joints_svg(group, t, q[:, list(indices)], [names[i] for i in indices], t0)
        for group, indices in groups.items()
        if len(q)
    )
    verdict = sum(r.ok for r in records)
    body = f"""<!doctype html><html><head><meta charset="utf-8"><title>MIRA demo</title>
<style>body{{font-family:sans-serif;margin:20px}} table{{border-collapse:collapse;font-size:13px}}
td,th{{border:1px solid #ccc;padding:4px;vertical-align:top}} pre{{background:#f6f6f6;padding:8px}}</style></head><body>
<h1>MIRA demo</h1><p>{verdict} of {len(records)} scripted turns behaved as described.</p>
{video_section(path, video)}<h2>Turns</h2>{turns_table(records)}
<h2>Timeline</h2>{timeline_svg(records, events, client_events, playback_starts, t, q)}
<h2>Joint trajectories (simulator state stream)</h2>{plots}
<h2>Runtime</h2><pre>{html.escape(runtime_table)}</pre></body></html>"""
    path.write_text(body)
