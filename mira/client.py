"""A CORTEX client for scripts, benchmarks and tests: streams microphone audio, plays TTS audio in real time.

Playback is simulated on a real-time clock (no sound device needed). Like a real client, it
acknowledges what it plays: `playback_progress` every 100 ms of playback and
`playback_done` once all of a response's audio (announced by `tts_end`) has played, or at once on `tts_stop`.
With `instant_playback` it reports each response's audio as played as soon as all of it has arrived, and
sends no progress: for evaluations that judge the words (`mira eval dialogue`), a response then ends when
CORTEX has synthesized it rather than seconds of real-time listening later.
With `speaker_rate_hz` the client is a sound card's: no thread of its own plays, the card's audio loop
(`mira/duplex_audio.py`) calls `advance` once a frame and gets the samples the speaker plays in it, at its rate.
A reader thread records every event and audio frame with its arrival time; each streamed utterance is
kept with the time each of its frames was sent. Times are `time.monotonic()`, the clock of the services'
traces (in seconds where they have nanoseconds), so client and service times compare.
"""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import soxr
import websockets.sync.client

from mira_common.config import get_config
from mira_common.protocol.audio_frame import AudioFrame, decode_audio_frame


@dataclass
class Playback:
    received_s: float = 0.0
    started: float | None = None
    played_s: float = 0.0
    ended: bool = False
    stopped: bool = False
    done: bool = False
    stalled_s: float = 0.0  # time the playhead waited for audio not yet arrived, inside the reply (a gap heard)
    playhead: list[tuple[float, float]] = field(default_factory=list)  # (time.monotonic(), played_s) per tick
    pcm: bytearray = field(default_factory=bytearray)  # float32 at the speaker's rate: what a sound card plays
    resampler: soxr.ResampleStream | None = None  # one per response: frame edges must not click

    def played_at(self, audio_s: float) -> float | None:
        """When the audio `audio_s` into the response was heard (after any gap before it), or None if never."""
        previous: tuple[float, float] | None = None
        for t, played in self.playhead:
            if played >= audio_s:
                if previous is None or played == previous[1]:
                    return t
                t0, p0 = previous
                return t0 + (t - t0) * (audio_s - p0) / (played - p0)  # the playhead moves evenly between ticks
            previous = (t, played)
        return None


@dataclass(frozen=True)
class Streamed:
    """One `stream()` call: the samples and when each frame of them was sent."""

    samples: np.ndarray
    rate_hz: int
    frame_samples: int
    sent_s: tuple[float, ...]  # per frame, time.monotonic() once the socket took it

    def sent_at(self, sample: int) -> float:
        """When the frame holding `sample` was sent: a frame's samples leave together."""
        return self.sent_s[sample // self.frame_samples]


@dataclass
class CortexClient:
    url: str
    capabilities: tuple[str, ...] = ("playback_progress",)
    token: str | None = None
    instant_playback: bool = False
    frame_s: float = field(default_factory=lambda: get_config().audio.client_frame_ms / 1000)
    speaker_rate_hz: int | None = None  # a sound card plays the replies: `advance` is its clock (see above)
    events: list[tuple[float, dict[str, Any]]] = field(default_factory=list)
    audio: list[tuple[float, AudioFrame]] = field(default_factory=list)
    streamed: list[Streamed] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.ws = websockets.sync.client.connect(self.url, max_size=2**22, legacy=True)  # closed by close()
        self.session_id = ""
        self.playback: dict[int, Playback] = {}
        self._lock = threading.Lock()
        self._closed = threading.Event()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._player = threading.Thread(target=self._play, daemon=True)
        self._last_report = time.monotonic()

    def hello(self, **fields: Any) -> dict[str, Any]:
        # Playback starts at the player's next tick after the audio arrives: half a tick later on average.
        hello = {
            "type": "hello",
            "client": "mira-client",
            "capabilities": list(self.capabilities),
            "playout_delay_ms": self.frame_s * 1000 / 2,
        }
        self.send({**hello, "token": self.token, **fields})
        self._reader.start()
        if self.speaker_rate_hz is None:
            self._player.start()
        session = self.wait_for("session")
        self.session_id = session["session_id"]
        return session

    def send(self, message: dict[str, Any] | str) -> None:
        self.ws.send(message if isinstance(message, str) else json.dumps(message))

    def send_bytes(self, data: bytes) -> None:
        self.ws.send(data)

    def stream(self, samples: np.ndarray, rate: int = 16_000, realtime: bool = True) -> None:
        """Microphone audio in `frame_s` frames, paced like a live microphone; recorded in `streamed`."""
        step = round(self.frame_s * rate)
        start = time.monotonic()
        sent = []
        for index, offset in enumerate(range(0, len(samples), step)):
            self.send_bytes(AudioFrame.from_samples(samples[offset : offset + step], rate, 0, index).encode())
            sent.append(time.monotonic())
            if realtime:
                time.sleep(max(0.0, start + (index + 1) * self.frame_s - time.monotonic()))
        self.streamed.append(Streamed(samples, rate, step, tuple(sent)))

    def close(self) -> None:
        self._closed.set()
        self.ws.close()

    # --- reading ---------------------------------------------------------------------------------

    def of_type(self, kind: str, **match: Any) -> list[dict[str, Any]]:
        with self._lock:
            return [e for _, e in self.events if e["type"] == kind and all(e.get(k) == v for k, v in match.items())]

    def wait_for(self, kind: str, timeout: float = 30.0, **match: Any) -> dict[str, Any]:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            found = self.of_type(kind, **match)
            if found:
                return found[0]
            time.sleep(0.01)
        raise AssertionError(f"no {kind} {match} within {timeout} s; events: {[e['type'] for _, e in self.events]}")

    def events_since(self, index: int) -> list[dict[str, Any]]:
        """The events received after the first `index` (a caller's mark of where a turn began)."""
        with self._lock:
            return [event for _, event in self.events[index:]]

    def when(self, kind: str, **match: Any) -> float:
        with self._lock:
            return next(t for t, e in self.events if e["type"] == kind and all(e.get(k) == v for k, v in match.items()))

    def _read(self) -> None:
        while not self._closed.is_set():
            try:
                data = self.ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except websockets.exceptions.ConnectionClosed:
                return
            now = time.monotonic()
            if isinstance(data, bytes):
                frame = decode_audio_frame(data)
                assert isinstance(frame, AudioFrame), frame
                with self._lock:
                    self.audio.append((now, frame))
                    state = self.playback.setdefault(frame.response_id, Playback())
                    state.received_s += frame.duration_s
                    if self.speaker_rate_hz is not None:
                        self._keep_samples(state, frame)
                continue
            event = json.loads(data)
            with self._lock:
                self.events.append((now, event))
                response_id = event.get("response_id")
                if event["type"] == "tts_end":
                    state = self.playback.setdefault(response_id, Playback())
                    state.ended = True
                    if state.resampler is not None:
                        state.pcm += state.resampler.resample_chunk(np.zeros(0, np.float32), last=True).tobytes()
                elif event["type"] == "tts_stop":
                    self.playback.setdefault(response_id, Playback()).stopped = True

    def _keep_samples(self, state: Playback, frame: AudioFrame) -> None:
        assert self.speaker_rate_hz is not None
        if state.resampler is None:
            state.resampler = soxr.ResampleStream(frame.sample_rate, self.speaker_rate_hz, 1, dtype="float32")
        state.pcm += state.resampler.resample_chunk(frame.samples().astype(np.float32)).tobytes()

    def _play(self) -> None:
        """Real-time playback on this process's clock (no sound card)."""
        last_tick = time.monotonic()
        while not self._closed.is_set():
            time.sleep(self.frame_s)
            now = time.monotonic()
            elapsed, last_tick = now - last_tick, now  # a late wake-up still plays in real time
            try:
                self.advance(now, elapsed)
            except websockets.exceptions.ConnectionClosed:
                return

    def advance(self, now: float, elapsed: float) -> np.ndarray:
        """Plays `elapsed` seconds: each response's playhead advances while it has audio; reports go back to CORTEX.
        Returns the speaker's samples over that time, every response playing mixed (empty without a sound card)."""
        rate = self.speaker_rate_hz or 0
        out = np.zeros(round(elapsed * rate), np.float32)
        report = now - self._last_report >= 0.1
        with self._lock:
            states = list(self.playback.items())
        for response_id, state in states:
            if state.done:
                continue
            if state.started is None:
                state.started, elapsed_here = now, 0.0
            else:
                elapsed_here = elapsed
            before = state.played_s
            played = state.received_s if self.instant_playback else state.played_s + elapsed_here
            if played > state.received_s and not state.ended and not state.stopped:
                state.stalled_s += played - state.received_s
            state.played_s = min(state.received_s, played)
            state.playhead.append((now, state.played_s))
            if rate and not state.stopped:
                with self._lock:
                    heard = np.frombuffer(state.pcm, np.float32)[round(before * rate) : round(state.played_s * rate)]
                    out[: len(heard)] += heard[: len(out)]
                    del heard  # the buffer grows while frames arrive: no view may outlive the lock
            finished = state.ended and state.played_s >= state.received_s
            ids = {"session_id": self.session_id, "response_id": response_id, "played_ms": state.played_s * 1000}
            if state.stopped or finished:
                state.done = True
                self.send({"type": "playback_done", "interrupted": state.stopped, **ids})
            elif report and not self.instant_playback:
                self.send({"type": "playback_progress", **ids})
        if report:
            self._last_report = now
        return out
