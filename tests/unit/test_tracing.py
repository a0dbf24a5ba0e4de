"""Trace events, JSONL files, and the runtime-table summary with its pairing rules."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mira.cli import main
from mira_common.tracing import (
    RUNTIME_WINDOWS,
    EventName,
    TraceEvent,
    TraceWriter,
    Window,
    read_events,
    summarize,
    window_durations_ms,
)

SID = "a" * 32
MS = 1_000_000


def ev(name: str, t_ms: float, response_id: int | None = None, **attrs: object) -> TraceEvent:
    return TraceEvent(name=name, t_ns=int(t_ms * MS), service="t", session_id=SID, response_id=response_id, attrs=attrs)


def window(label: str) -> Window:
    return next(w for w in RUNTIME_WINDOWS if w.label.startswith(label))


def test_each_start_pairs_with_the_first_end_before_the_next_start() -> None:
    events = [
        ev("speech_started", 0),  # a filler: no abort follows before the next speech
        ev("speech_started", 1000),
        ev("abort_cmd_sent", 1466),
        ev("abort_cmd_sent", 1500),  # a second abort for the same speech is not a new sample
    ]
    assert window_durations_ms(events, window("Interruption")) == [pytest.approx(466)]


def test_step_scope_pairs_per_rhpc_step() -> None:
    events = [
        ev("pcm_received", 0, 1, step=0),
        ev("pcm_received", 400, 1, step=1),
        ev("motion_ready", 195, 1, step=0),
        ev("motion_ready", 600, 1, step=1),
        ev("motion_ready", 700, 2, step=1),  # another response: unpaired
    ]
    assert window_durations_ms(events, window("ROSCO")) == [pytest.approx(195), pytest.approx(200)]


def test_sessions_do_not_mix() -> None:
    other = TraceEvent(name="user_turn", t_ns=5 * MS, service="t", session_id="b" * 32)
    events = [ev("speech_end", 0), other, ev("user_turn", 10)]
    assert window_durations_ms(events, window("Streaming ASR")) == [pytest.approx(10)]


def test_summary_percentiles_and_rtf() -> None:
    events = []
    for i, t_gen in enumerate([100, 200, 300]):
        events += [ev("pcm_received", 1000 * i, 1, step=i), ev("motion_ready", 1000 * i + t_gen, 1, step=i)]
    rows = {row.label: row for row in summarize(events, t_motion_ms=500)}
    assert rows["ROSCO chunk inference (T_gen)"].p50 == pytest.approx(200)
    assert rows["ROSCO chunk inference (T_gen)"].p90 == pytest.approx(280)
    assert rows["Emission RTF"].p50 == pytest.approx(0.4)
    assert rows["First synthesized speech"].count == 0 and rows["First synthesized speech"].p50 is None


def test_writer_files_read_back_and_cli_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cortex, rosco = TraceWriter(tmp_path, "cortex"), TraceWriter(tmp_path, "rosco")
    cortex.write(ev(EventName.SPEECH_END, 0))
    cortex.write(ev(EventName.USER_TURN, 12))
    rosco.write(ev(EventName.PCM_RECEIVED, 20, 1, step=0))
    rosco.write(ev(EventName.MOTION_READY, 215, 1, step=0))
    cortex.close()
    rosco.close()
    assert sorted(p.name for p in (tmp_path / "traces" / SID).iterdir()) == ["cortex.jsonl", "rosco.jsonl"]
    events = read_events(tmp_path / "traces")
    assert [e.name for e in events] == ["speech_end", "user_turn", "pcm_received", "motion_ready"]

    assert main(["trace", "summarize", str(tmp_path / "traces"), "--json"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert any("speech_end → user_turn" in line and "12.0 ms" in line for line in out)
    table = json.loads(out[-1])["runtime_table"]
    t_gen = next(r for r in table["Motion"] if r["label"].startswith("ROSCO"))
    assert t_gen["p50"] == pytest.approx(195)


def test_corrupt_trace_line_is_reported_with_its_location(tmp_path: Path) -> None:
    path = tmp_path / "bad.jsonl"
    path.write_text(ev("speech_end", 0).model_dump_json() + "\n{oops\n")
    with pytest.raises(ValueError, match=r"bad\.jsonl:2"):
        read_events(path)
