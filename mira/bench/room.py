"""`mira bench room`: a scripted conversation through simulated rooms, the robot's microphone hearing its own
loudspeaker (issue 33).

The client is the robot's own audio client (`mira/duplex_audio.py`) on a simulated sound card
(`mira/bench/room_channel.py`): every reply it plays comes back to its microphone through the room's impulse
response (`mira/bench/rooms.py`: pyroomacoustics, RT60 0.2–0.8 s, the loudspeaker 0.15–0.5 m from the
microphone, background noise), and WebRTC AEC3 cleans the microphone against the samples it played
(`mira_common/audio_processing.py`) before they go to CORTEX. The user asks questions; during the replies they
say fillers ("Mhm."), a bystander talks to someone else, and the user barges in for real ("No, wait, …",
"Stop."). All lines are the bench's synthesized user voice, placed on the microphone's sample clock.

Counted per room, on the microphone's clock (CORTEX's `vad` events give positions in the input audio):
- self-interruptions: a reply stopped or paused while no scripted line was being spoken;
- false speech: a `speech_started` outside every line; echo replies: such speech that the robot answered;
- barge-ins: a reply's audio stopped at the client after a barge-in began (latency: its first voiced
  sample sent → `tts_stop` at the client), or missed; filler stops: a reply stopped during a filler.
The clean channel (the people's dry speech only, no canceller) runs the same script, as a control. With
`--aec cortex` the client declares itself a raw microphone and CORTEX's fallback cancels the echo
(`services/cortex/echo_fallback.py`); `--aec off` shows the problem. Each channel's lines and client events
are kept in `<tracing.runs_dir>/bench-room/`. The LLM is a loopback fake with fixed replies
(`mira.bench.e2e.fixed_latency_llm`): the words do not matter here.
"""

from __future__ import annotations

import asyncio
import json
import threading
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from mira.bench.cortex import user_speech
from mira.bench.e2e import fixed_latency_llm
from mira.bench.room_channel import RoomChannel, Talker
from mira.bench.rooms import ROOMS, RoomSpec, acoustics
from mira.client import CortexClient
from mira.duplex_audio import DuplexAudio
from mira.launcher import SERVICE_ORDER, running_stack
from mira_common.audio_processing import EchoCanceller
from mira_common.config import MiraConfig

Kind = Literal["question", "filler", "bystander", "barge_in"]
Aec = Literal["client", "cortex", "off"]  # who cancels the echo: the robot's audio client, CORTEX's fallback, nobody
QUESTIONS = (
    "Can you tell me something about the moon?",
    "Can you tell me a story about a dragon?",
    "What do you know about the planets of our solar system?",
)
FILLERS = ("Mhm.", "Um.", "Uh-huh.", "Okay.")
# What follows the filler in a reply, in turn: a real barge-in, a bystander's side remark, a stop, or nothing.
LATER: tuple[tuple[Kind, str] | None, ...] = (
    ("barge_in", "No, wait, that is not what I asked about."),
    ("bystander", "Hey Tom, did you remember to feed the cat?"),
    ("barge_in", "Stop."),
    None,
)


@dataclass(frozen=True)
class Line:
    kind: Kind
    text: str
    onset: int  # microphone sample of its first voiced sample
    end: int  # ... and of its last
    interrupted: int | None  # the response playing when it began


@dataclass(frozen=True)
class Channel:
    name: str
    spec: RoomSpec | None  # None: the clean control channel
    aec: Aec


def channels(rooms: int, aec: Aec) -> list[Channel]:
    picked = [Channel(spec.name, spec, aec) for spec in ROOMS[:rooms]]
    return [*picked, Channel("clean (control)", None, "off")]


class Script:
    """The scripted user: speaks lines into the room while the client plays, until the robot has spoken enough."""

    def __init__(self, client: CortexClient, room: RoomChannel, config: MiraConfig, seed: int) -> None:
        self.client = client
        self.room = room
        self.bench = config.room
        self.rate = config.audio.sample_rate_hz
        self.user = config.bench
        self.rng = np.random.default_rng(seed)
        self.lines: list[Line] = []
        self._speech: dict[str, np.ndarray] = {}

    def run(self, robot_speech_s: float, deadline: float) -> None:
        for turn in range(10_000):
            if robot_speech(self.client) >= robot_speech_s or time.monotonic() > deadline:
                return
            self.wait_idle(deadline)
            reply = self._asked("question", QUESTIONS[turn % len(QUESTIONS)], deadline)
            if reply is None or not self._has_played(reply, self.rng.uniform(*self.bench.filler_at_s), deadline):
                continue
            self.say("filler", FILLERS[turn % len(FILLERS)], "user", reply)
            while self.room.speaking():
                time.sleep(0.02)
            later = LATER[turn % len(LATER)]
            current = self._latest()  # the reply, or its continuation if the filler cut it
            if later is None or current is None:
                continue
            if self._has_played(current, self.rng.uniform(*self.bench.event_at_s), deadline):
                kind, text = later
                self.say(kind, text, "bystander" if kind == "bystander" else "user", current)

    def say(self, kind: Kind, text: str, talker: Talker, interrupted: int | None = None) -> None:
        if text not in self._speech:
            self._speech[text] = user_speech(text, self.rate, self.user)
        speech = self._speech[text]
        voiced = np.flatnonzero(np.abs(speech) > 0.02 * np.abs(speech).max())
        start = self.room.say(speech, talker)
        self.lines.append(Line(kind, text, start + int(voiced[0]), start + int(voiced[-1]), interrupted))

    def wait_idle(self, deadline: float) -> None:
        """Until nobody has spoken, nothing has played and the latest response has ended, for `room.idle_pause_s`."""
        give_up = min(deadline, time.monotonic() + self.bench.reply_timeout_s)
        quiet_since = time.monotonic()
        while time.monotonic() < give_up and time.monotonic() - quiet_since < self.bench.idle_pause_s:
            latest = self._latest()
            ended = latest is None or bool(self.client.of_type("response_end", response_id=latest))
            if self.room.speaking() or not ended or any(not p.done for p in self.client.playback.values()):
                quiet_since = time.monotonic()
            time.sleep(0.05)

    def _asked(self, kind: Kind, text: str, deadline: float) -> int | None:
        """Say a line that asks for a reply; the new response, once it has begun (None if none came)."""
        before = self._latest()
        self.say(kind, text, "user")
        give_up = min(deadline, time.monotonic() + self.bench.reply_timeout_s)
        while time.monotonic() < give_up:
            latest = self._latest()
            if latest is not None and latest != before:
                return latest
            time.sleep(0.02)
        return None

    def _latest(self) -> int | None:
        starts = self.client.of_type("response_start")
        return starts[-1]["response_id"] if starts else None

    def _has_played(self, response_id: int, at_s: float, deadline: float) -> bool:
        """Once `at_s` of the response has played with `room.min_left_s` still to come; False if it never does."""
        give_up = min(deadline, time.monotonic() + self.bench.reply_timeout_s)
        while time.monotonic() < give_up:
            playback = self.client.playback.get(response_id)
            if playback is not None and playback.done:
                return False
            if playback is not None and playback.played_s >= at_s:
                return playback.received_s - playback.played_s >= self.bench.min_left_s or not playback.ended
            time.sleep(0.02)
        return False


def robot_speech(client: CortexClient) -> float:
    return sum(playback.played_s for playback in client.playback.values())


def tally(
    lines: Sequence[Line],
    timed: Sequence[tuple[float, dict[str, Any]]],
    sent_s: Sequence[float],
    frame: int,
    rate: int,
    margin_s: float,
    detect_within_s: float,
) -> dict[str, Any]:
    """The counts of one channel, from the client's timed events and the lines' places on the microphone's clock
    (microphone frame k, of `frame` samples, was sent at `sent_s[k]`). A barge-in is detected if the reply it
    interrupted stopped within `detect_within_s` of its end (the final decision's stop included)."""
    margin = round(margin_s * rate)
    events = sorted(timed, key=lambda item: item[0])
    starts = [(t, e["at_ms"] * rate / 1000) for t, e in events if e["type"] == "vad" and e["state"] == "speech_started"]

    def line_at(sample: float) -> Line | None:
        return next((line for line in lines if line.onset - margin <= sample <= line.end + margin), None)

    def cause(t: float) -> Line | None:
        """The line the speech that began last before `t` belongs to (None: nobody was speaking)."""
        before = [sample for started, sample in starts if started <= t]
        return line_at(before[-1]) if before else None

    stops = [(t, e) for t, e in events if e["type"] in ("tts_stop", "tts_pause")]
    by_cause = [(cause(t), t, e) for t, e in stops]
    answered = [t for t, e in events if e["type"] == "decision" and e["decision"] != "IGNORE"]
    latencies, missed = [], 0
    barge_ins = [line for line in lines if line.kind == "barge_in"]
    for line in barge_ins:
        onset_s = sent_s[min(line.onset // frame, len(sent_s) - 1)]
        stopped = [t for t, e in stops if e["response_id"] == line.interrupted and t >= onset_s]
        if stopped and stopped[0] - onset_s <= (line.end - line.onset) / rate + detect_within_s:
            latencies.append((stopped[0] - onset_s) * 1000)
        else:
            missed += 1
    fillers = [line for line in lines if line.kind == "filler"]
    bystanders = [line for line in lines if line.kind == "bystander"]
    continued = {e["response_id"] for _, e in events if e["type"] == "response_start" and e["continuation"]}
    return {
        "self_interruptions": sum(1 for line, _, _ in by_cause if line is None),
        "false_speech": sum(1 for _, sample in starts if line_at(sample) is None),
        "echo_replies": sum(1 for t in answered if cause(t) is None),
        "barge_ins": len(barge_ins),
        "detected": len(latencies),
        "missed": missed,
        "latency_p50_ms": round(float(np.percentile(latencies, 50)), 1) if latencies else None,
        "latency_p90_ms": round(float(np.percentile(latencies, 90)), 1) if latencies else None,
        "latencies_ms": [round(latency, 1) for latency in latencies],
        "fillers": len(fillers),
        "filler_stops": sum(1 for line, _, _ in by_cause if line is not None and line.kind == "filler"),
        "bystanders": len(bystanders),
        "bystander_stops": sum(1 for line, _, _ in by_cause if line is not None and line.kind == "bystander"),
        "continuations": len(continued),
    }


def converse(config: MiraConfig, channel: Channel, robot_speech_s: float, seed: int) -> dict[str, Any]:
    rate = config.audio.sample_rate_hz
    bench = config.room
    room = None if channel.spec is None else acoustics(channel.spec, rate, seed)
    card = RoomChannel(room, bench.mic_gain, seed)
    capabilities = ("playback_progress", *((config.aec.fallback_capability,) if channel.aec == "cortex" else ()))
    url = f"{config.services.cortex.ws_url}/v1/session"
    client = CortexClient(url, capabilities=capabilities, speaker_rate_hz=rate)
    canceller = EchoCanceller(config.aec, rate) if channel.aec == "client" else None
    audio = DuplexAudio(client, card, canceller, rate)
    stop = threading.Event()
    loop = threading.Thread(target=audio.run, args=(stop,), daemon=True)
    client.hello()
    loop.start()
    script = Script(client, card, config, seed)
    try:
        script.run(robot_speech_s, time.monotonic() + robot_speech_s * bench.wall_factor)
        script.wait_idle(time.monotonic() + bench.reply_timeout_s)
    finally:
        stop.set()
        loop.join(timeout=5)
        client.close()
    counts = tally(
        script.lines, client.events, audio.sent_s, audio.frame_samples, rate, bench.margin_s, bench.detect_within_s
    )
    counts["robot_speech_min"] = round(robot_speech(client) / 60, 2)
    described = {"room": channel.name, "aec": channel.aec}
    if room is not None:
        spec = asdict(room.spec)
        described |= {k: spec[k] for k in ("rt60_s", "speaker_mic_m", "user_m", "noise_dbfs")}
        described["rt60_measured_s"] = round(room.rt60_s, 2)
        described["echo_to_user_db"] = round(room.echo_to_user_db, 1)
    record = {"lines": [asdict(line) for line in script.lines], "events": client.events, "sent_s": audio.sent_s}
    out = Path(config.tracing.runs_dir) / "bench-room" / f"{channel.name.split(' ')[0]}-{client.session_id}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(record))  # what the counts come from, for a second look
    return described | counts


def summarize(rows: list[dict[str, Any]]) -> dict[str, Any]:
    rooms = [row for row in rows if row["room"] != "clean (control)"]
    detected = sum(row["detected"] for row in rooms)
    barge_ins = sum(row["barge_ins"] for row in rooms)
    latencies = [latency for row in rooms for latency in row["latencies_ms"]]
    total = {
        "rooms": len(rooms),
        "robot_speech_min": round(sum(row["robot_speech_min"] for row in rooms), 2),
        "self_interruptions": sum(row["self_interruptions"] for row in rooms),
        "echo_replies": sum(row["echo_replies"] for row in rooms),
        "detected_share": round(detected / barge_ins, 3) if barge_ins else None,
        "latency_p50_ms": round(float(np.median(latencies)), 1) if latencies else None,  # every room's barge-ins
        "filler_stops": sum(row["filler_stops"] for row in rooms),
    }
    total["done"] = (
        total["rooms"] >= 4
        and total["robot_speech_min"] >= 5
        and total["self_interruptions"] == 0
        and total["echo_replies"] == 0
        and (total["detected_share"] or 0) >= 0.95
        and (total["latency_p50_ms"] or float("inf")) <= 600
        and total["filler_stops"] == 0
    )
    return total


async def run_bench(config: MiraConfig, rooms: int, minutes: float, seed: int, aec: Aec) -> dict[str, Any]:
    started = time.monotonic()
    rows = []
    with fixed_latency_llm(config.room.fake_llm_ms) as llm:
        env = {"MIRA_LLM__BACKEND": "openai", "MIRA_LLM__URL": llm.base_url, "MIRA_LLM__MODEL": "fixed"}
        async with running_stack(config, SERVICE_ORDER, env):
            for index, channel in enumerate(channels(rooms, aec)):
                rows.append(await asyncio.to_thread(converse, config, channel, minutes * 60, seed + index))
    return {"rows": rows, "total": summarize(rows), "seed": seed, "elapsed_s": round(time.monotonic() - started, 1)}


COLUMNS = (
    ("room", "room", 16),
    ("aec", "AEC", 6),
    ("rt60_measured_s", "RT60 s", 6),
    ("echo_to_user_db", "echo/user dB", 12),
    ("speaker_mic_m", "spk-mic m", 9),
    ("robot_speech_min", "speech min", 10),
    ("self_interruptions", "self-int", 8),
    ("false_speech", "false VAD", 9),
    ("echo_replies", "echo rep", 8),
    ("detected", "barge-ins", 9),
    ("missed", "missed", 6),
    ("latency_p50_ms", "P50 ms", 7),
    ("latency_p90_ms", "P90 ms", 7),
    ("filler_stops", "filler stops", 12),
    ("bystander_stops", "bystander stops", 15),
)


def format_report(report: dict[str, Any]) -> str:
    def cell(row: dict[str, Any], key: str) -> str:
        value = row.get(key)
        if key == "detected":
            return f"{value}/{row['barge_ins']}"
        if key == "filler_stops":
            return f"{value}/{row['fillers']}"
        if key == "bystander_stops":
            return f"{value}/{row['bystanders']}"
        return "—" if value is None else str(value)

    lines = ["  ".join(title.ljust(width) for _, title, width in COLUMNS)]
    lines.append("  ".join("-" * width for _, _, width in COLUMNS))
    for row in report["rows"]:
        lines.append("  ".join(cell(row, key).ljust(width) for key, _, width in COLUMNS))
    total = report["total"]
    lines.append(
        f"{total['rooms']} rooms, {total['robot_speech_min']} min of robot speech: {total['self_interruptions']} "
        f"self-interruptions, {total['echo_replies']} echo replies, barge-ins detected {total['detected_share']}, "
        f"P50 {total['latency_p50_ms']} ms, filler stops {total['filler_stops']}; issue 33's targets "
        f"{'met' if total['done'] else 'not met'} (seed {report['seed']}, {report['elapsed_s']:.0f} s)"
    )
    return "\n".join(lines)
