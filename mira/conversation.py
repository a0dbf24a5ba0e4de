"""A scripted spoken conversation with the running stack, and what each turn should make the robot do.

The user's lines are synthesized speech (a voice unlike the robot's), streamed in real time by a real
WebSocket client that plays the replies in real time and reports its playhead. A turn is spoken either
when the robot is idle or mid-answer (after `bench.mid_answer_s` of the current reply has played). A second
connection records the simulator's state stream. `mira demo` and `mira bench e2e` both run this; the
turn records come from what the client saw and from the services' trace files. Besides how a turn is
decided and moves, some turns check what the reply said, in the words the client played (`mira/reply_content.py`).
"""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import websockets.sync.client

from mira.bench.cortex import user_speech
from mira.client import CortexClient
from mira.heard import continuity, heard
from mira.reply_content import ReplyContent, check_content
from mira_common.config.bench import BenchConfig
from mira_common.tracing import EventName, TraceEvent, read_events


@dataclass(frozen=True)
class Turn:
    name: str
    says: str
    timing: Literal["idle", "mid_answer"]
    decision: str | None  # the arbiter's expected verdict
    early_abort: bool = False  # the reply in progress stops before the turn ends (the gate, or a stop on a partial)
    route: Literal["behavior", "rosco"] | None = None  # how the new reply moves
    tool: str | None = None
    continuation: bool = False  # the interrupted reply goes on
    stops: bool = False  # the reply in progress is aborted and nothing new starts
    content: ReplyContent | None = None  # what the new reply says, in the words played
    pause_after: str | None = None  # the user pauses mid-sentence after these words: still one turn


# The words of a greeting, as `configs/eval/dialogue.yaml` has them (`&hello`).
GREETING = ReplyContent(
    "a greeting",
    ({"any": ["hello", "hi", "hey", "greetings", "welcome", "good morning", "good evening", "nice to meet you"]},),
)
# The tool's result, as a person must hear it: the city asked about, both temperatures (digits or words,
# "minus 1"), the condition. The values are the result's own, whatever the offline data holds.
WEATHER_IN_BERLIN = ReplyContent(
    "the weather", ("Berlin", {"result": "high_c"}, {"result": "low_c"}, {"result": "condition"})
)
DRAGON_STORY = ReplyContent("a story about a dragon", ({"any": ["dragon", "dragons"]},), no_bare_refusal=True)

DEMO_SCRIPT: tuple[Turn, ...] = (
    Turn("greeting", "Hello, nice to meet you!", "idle", "REPLY", route="behavior", content=GREETING),
    Turn("open question", "Can you tell me something about the moon?", "idle", "REPLY", route="rosco"),
    Turn(
        "objection", "No, wait, that is not what I asked about.", "mid_answer", "INTERRUPT_AND_REPLY", early_abort=True
    ),
    Turn("second question", "What do you know about the planets of our solar system?", "idle", "REPLY", route="rosco"),
    Turn("bystander", "Hey Tom, did you remember to feed the cat?", "mid_answer", "IGNORE", True, continuation=True),
    Turn(
        "tool request",
        "What is the weather like in Berlin?",
        "idle",
        "REPLY",
        route="rosco",
        tool="get_weather",
        content=WEATHER_IN_BERLIN,
    ),
    Turn(
        "long answer", "Can you tell me a story about a dragon?", "idle", "REPLY", route="rosco", content=DRAGON_STORY
    ),
    Turn("filler", "Um.", "mid_answer", "IGNORE"),
    Turn(
        "paused question",
        "Can you tell me about the rings of Saturn?",
        "idle",
        "REPLY",
        route="rosco",
        pause_after="Can you tell me about",
    ),
    # Too short for the gate: the stop phrase on its partial transcript stops the reply, before the turn ends.
    Turn("stop command", "Stop.", "mid_answer", "INTERRUPT_AND_REPLY", early_abort=True, stops=True),
)


@dataclass
class Check:
    what: str
    ok: bool


@dataclass
class TurnRecord:
    turn: Turn
    started_s: float  # monotonic, when the user began speaking
    heard: str = ""
    decision: str = ""
    rule: str | None = None
    interrupted: int | None = None  # the response that was playing when the turn began
    responses: list[dict[str, Any]] = field(default_factory=list)
    checks: list[Check] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(check.ok for check in self.checks)


class StateRecorder:
    """The simulator's state stream (`/v1/state`): (time, q) samples, for plots and motion checks."""

    def __init__(self, url: str) -> None:
        self.ws = websockets.sync.client.connect(url, max_size=2**22)
        self.joint_names: tuple[str, ...] = ()
        self.samples: list[tuple[float, list[float]]] = []
        self._closed = threading.Event()
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        while not self._closed.is_set():
            try:
                message = json.loads(self.ws.recv(timeout=0.2))
            except TimeoutError:
                continue
            except websockets.exceptions.ConnectionClosed:
                return
            if message["type"] == "sim_hello":
                self.joint_names = tuple(message["joint_names"])
            elif message["type"] == "sim_state":
                self.samples.append((message["t_ns"] / 1e9, message["q"]))

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        if not self.samples:
            return np.zeros(0), np.zeros((0, len(self.joint_names)))
        t, q = zip(*self.samples, strict=True)
        return np.asarray(t), np.asarray(q)

    def peak_speed(self, start_s: float, end_s: float) -> float:
        """Largest joint speed (rad/s) the controller measured between two times."""
        t, q = self.arrays()
        inside = (t >= start_s) & (t <= end_s)
        if inside.sum() < 2:
            return 0.0
        return float(np.max(np.abs(np.diff(q[inside], axis=0)) / np.diff(t[inside])[:, None]))

    def close(self) -> None:
        self._closed.set()
        self.ws.close()


class Conversation:
    def __init__(
        self, cortex_url: str, sim_url: str, rate_hz: int, pacing: BenchConfig, bridge: str, robot: str | None = None
    ) -> None:
        self.client = CortexClient(cortex_url)
        self.state = StateRecorder(sim_url)  # the robot's own simulator
        self.robot = robot  # the robot the session moves (None: CORTEX's first)
        self.rate_hz = rate_hz
        self.pacing = pacing
        self.bridge = bridge  # CORTEX's continuation bridge phrase (dialogue.continuation_bridge)
        self.session_id = ""

    def run(self, script: tuple[Turn, ...]) -> list[TurnRecord]:
        self.session_id = self.client.hello(robot=self.robot)["session_id"]
        records = []
        try:
            for turn in script:
                speech = user_speech(turn.says, self.rate_hz, self.pacing, turn.pause_after)
                playing = self._wait_for(turn.timing)
                decisions, response_id = len(self.client.of_type("decision")), self._latest_response_id()
                heard = self._speech_starts()
                records.append(TurnRecord(turn, time.monotonic(), interrupted=playing))
                self.client.stream(speech)
                self._settle(turn, decisions, response_id, heard)
            self._wait_idle()
        finally:
            self.client.close()
            self.state.close()
        return records

    # --- pacing ----------------------------------------------------------------------------------

    def _latest_response_id(self) -> int | None:
        starts = self.client.of_type("response_start")
        return starts[-1]["response_id"] if starts else None

    def _active(self, response_id: int | None) -> bool:
        if response_id is None:
            return False
        ended = self.client.of_type("response_end", response_id=response_id)
        playback = self.client.playback.get(response_id)
        return not ended or (playback is not None and not playback.done)

    def _wait_for(self, timing: str) -> int | None:
        """Idle: until the robot has finished. Mid-answer: until the current reply has played a while."""
        deadline = time.monotonic() + self.pacing.turn_timeout_s
        if timing == "idle":
            self._wait_idle()
            return None
        while time.monotonic() < deadline:
            response_id = self._latest_response_id()
            playback = self.client.playback.get(response_id) if response_id is not None else None
            if playback is not None and playback.played_s >= self.pacing.mid_answer_s and not playback.done:
                left = playback.received_s - playback.played_s
                if left >= self.pacing.min_left_s or not playback.ended:
                    return response_id
            if response_id is not None and not self._active(response_id):
                return None  # the reply ended before the turn could interrupt it
            time.sleep(0.02)
        return None

    def _wait_idle(self) -> None:
        deadline = time.monotonic() + self.pacing.turn_timeout_s
        while time.monotonic() < deadline and self._active(self._latest_response_id()):
            time.sleep(0.05)
        time.sleep(self.pacing.idle_pause_s)

    def _speech_starts(self) -> int:
        return len(self.client.of_type("vad", state="speech_started"))

    def _settle(self, turn: Turn, decisions: int, response_id: int | None, heard: int) -> None:
        """Until the turn's decision is in and the reply it asks for has begun. Every utterance the VAD
        opened gets a decision, however slow ASR is (else it would land in the next turn); speech it
        never opened (a filler may be too short) gets none, so that wait ends `bench.unheard_s` after the speech."""
        now = time.monotonic()
        deadline, unheard_deadline = now + self.pacing.decision_timeout_s, now + self.pacing.unheard_s
        while time.monotonic() < deadline and len(self.client.of_type("decision")) <= decisions:
            if self._speech_starts() <= heard and time.monotonic() > unheard_deadline:
                break
            time.sleep(0.05)
        if turn.route is not None or turn.continuation:
            deadline = time.monotonic() + 10.0
            while time.monotonic() < deadline and self._latest_response_id() == response_id:
                time.sleep(0.05)

    # --- what happened -----------------------------------------------------------------------------

    def records(self, records: list[TurnRecord], traces: Path) -> list[TraceEvent]:
        """Fill in each turn from the client's events and the trace files; returns the traces."""
        events = read_events(traces / self.session_id) if (traces / self.session_id).exists() else []
        timed = sorted(self.client.events, key=lambda item: item[0])
        bounds = [r.started_s for r in records] + [float("inf")]
        for record, end_s in zip(records, bounds[1:], strict=True):
            window = [e for t, e in timed if record.started_s <= t < end_s]
            finals = [e["text"] for e in window if e["type"] == "transcript" and e["final"]]
            decisions = [e for e in window if e["type"] == "decision"]
            record.heard = finals[0] if finals else ""
            if decisions:
                record.decision, record.rule = decisions[0]["decision"], decisions[0]["rule"]
            for start in (e for e in window if e["type"] == "response_start"):
                record.responses.append(self._response(start["response_id"], start["continuation"], events))
            record.checks = self._checks(record, window, events, end_s)
        return events

    def _response(self, response_id: int, continuation: bool, events: list[TraceEvent]) -> dict[str, Any]:
        of = self.client.of_type
        cue = next(iter(of("cue", response_id=response_id)), {})
        end = next(iter(of("response_end", response_id=response_id)), {})
        started = self.client.when("response_start", response_id=response_id)
        ended = self.client.when("response_end", response_id=response_id) if end else started
        playback = self.client.playback.get(response_id)
        return {
            "response_id": response_id,
            "continuation": continuation,
            "cue": cue.get("cue"),
            "route": cue.get("route"),
            "said": self._said(response_id).strip(),
            "tools": [{"name": e["name"], "result": e["result"]} for e in of("tool_call", response_id=response_id)],
            "status": end.get("status", "?"),
            "audio_s": round(playback.played_s, 2) if playback else 0.0,
            "motion_steps": sum(1 for e in events if e.name == EventName.MOTION_READY and e.response_id == response_id),
            "peak_speed": round(self.state.peak_speed(started, ended + 1.0), 3),
        }

    def _checks(
        self, record: TurnRecord, window: list[dict[str, Any]], events: list[TraceEvent], end_s: float
    ) -> list[Check]:
        turn, checks = record.turn, []
        new = [r for r in record.responses if not r["continuation"]]
        in_window = [e for e in events if record.started_s * 1e9 <= e.t_ns < end_s * 1e9]
        early = any(e.name == EventName.EARLY_BARGE_IN_ABORT for e in in_window)
        if turn.timing == "mid_answer":
            checks.append(Check("spoken while the robot was answering", record.interrupted is not None))
        checks.append(Check(f"heard: {record.heard!r}", bool(record.heard) or turn.decision == "IGNORE"))
        if turn.pause_after is not None:
            finals = sum(1 for e in window if e["type"] == "transcript" and e["final"])
            whole = finals == 1 and record.heard.rstrip(".?!").split()[-1:] == turn.says.rstrip(".?!").split()[-1:]
            checks.append(Check(f"one turn through the mid-sentence pause ({finals} final transcripts)", whole))
        if turn.decision is not None:
            ok = record.decision == turn.decision or (turn.decision == "IGNORE" and not record.decision)
            checks.append(Check(f"decision {turn.decision} (got {record.decision or 'none'})", ok))
        checks.append(Check("early abort" if turn.early_abort else "no early abort", early == turn.early_abort))
        if turn.route is not None:
            routes = [r["route"] for r in new]
            checks.append(Check(f"a reply moving by {turn.route} (got {routes})", turn.route in routes))
            moved = any(r["peak_speed"] > 0.05 for r in new)
            checks.append(Check("the simulated robot moved", moved))
            if turn.route == "rosco":
                checks.append(Check("ROSCO committed motion", any(r["motion_steps"] > 0 for r in new)))
        if turn.tool is not None:
            called = [t["name"] for r in new for t in r["tools"] if t["result"] is not None]
            checks.append(Check(f"tool {turn.tool} ran (got {called})", turn.tool in called))
        if turn.content is not None:
            checks.append(self._content(turn.content, new))
        if turn.continuation:
            continued = [r for r in record.responses if r["continuation"]]
            checks.append(Check("the interrupted reply continued", bool(continued)))
            if continued and record.interrupted is not None:
                checks.append(self._continuity(record.interrupted, continued[0]["response_id"]))
        if turn.timing == "mid_answer":
            stopped = any(e["type"] == "tts_stop" and e.get("response_id") == record.interrupted for e in window)
            expected = turn.stops or turn.early_abort
            checks.append(
                Check("the reply in progress stopped" if expected else "the answer went on", stopped == expected)
            )
        if turn.stops:
            checks.append(Check("no new reply", not new))
        return checks

    def _continuity(self, interrupted: int, continued: int) -> Check:
        """The continuation's words against the part of the interrupted reply this client had not played."""
        playback = self.client.playback.get(interrupted)
        if playback is None:
            return Check("the interrupted reply had played", False)
        listener = heard(
            self.client.of_type("tts_segment", response_id=interrupted), playback.played_s, playback.received_s
        )
        result = continuity(self._said(interrupted), self._said(continued), self.bridge, listener)
        return Check(result.what, result.ok)

    def _content(self, content: ReplyContent, new: list[dict[str, Any]]) -> Check:
        """The turn's reply (its first new response) against what it must say, in the part this client played."""
        if not new:
            return Check(f"said {content.what}: no reply", False)
        response_id = new[0]["response_id"]
        playback = self.client.playback.get(response_id)
        events = [e for e in self.client.events_since(0) if e.get("response_id") == response_id]
        played_s, received_s = (playback.played_s, playback.received_s) if playback else (0.0, 0.0)
        result = check_content(content, events, played_s, received_s)
        return Check(result.what, result.ok)

    def _said(self, response_id: int) -> str:
        return "".join(e["text"] for e in self.client.of_type("text_delta", response_id=response_id))
