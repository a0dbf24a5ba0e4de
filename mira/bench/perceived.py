"""What a person feels: from the end of their voice to the robot's reply, heard and seen.

Both windows start when the client sent the last voiced sample of a user's utterance (the utterance's
last sample within `SILENCE_DB` of its loudest 10 ms; the client streams it in real time and keeps when
each frame left, `mira.client.Streamed`). They end at the reply that answered the utterance: the first
response CORTEX started after the utterance began and before the next one, unless it only continues an
interrupted answer (an ignored remark); utterances with no such reply (a stop command, a filler) give no
sample.

- voice-to-voice: when the client's playhead began that reply's audio;
- voice-to-motion: when the controller played that reply's first motion frame (`first_motion_played`,
  the simulator's own trace).

Client times are `time.monotonic()` and trace times `time.monotonic_ns()`: one clock.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mira.client import Playback, Streamed
from mira_common.tracing import EventName, TraceEvent

SILENCE_DB = -40.0  # below the utterance's loudest window by more than this: silence
WINDOW_MS = 10.0  # loudness is a speech frame's RMS, not one sample's peak; then refined to the sample


def last_voiced_sample(samples: np.ndarray, rate_hz: int) -> int | None:
    """Index of the last sample of the last non-silent window, or None when all of it is silent.

    Silence is relative to the loudest window, so a quiet speaker's voice ends where a loud one's would;
    that assumes clean audio (synthesized speech, zeros after it), not a noisy microphone."""
    window = max(1, round(rate_hz * WINDOW_MS / 1000))
    padded = np.zeros(-(-len(samples) // window) * window, dtype=np.float64)
    padded[: len(samples)] = samples
    rms = np.sqrt(np.mean(padded.reshape(-1, window) ** 2, axis=1))
    if rms.size == 0 or rms.max() == 0.0:
        return None
    threshold = rms.max() * 10 ** (SILENCE_DB / 20)
    last = int(np.nonzero(rms >= threshold)[0][-1])
    # The window's RMS reaches the threshold, so at least one of its samples does.
    loud = np.nonzero(np.abs(padded[last * window : (last + 1) * window]) >= threshold)[0]
    return last * window + int(loud[-1])


@dataclass(frozen=True)
class Answered:
    voice_end_s: float  # when the client sent the utterance's last voiced sample
    response_id: int  # the reply that answered it


def answered(streamed: Sequence[Streamed], client_events: Sequence[tuple[float, dict[str, Any]]]) -> list[Answered]:
    """Per utterance a client streamed that got a reply of its own: its voice end and that reply.

    `streamed` and `client_events` are the client's (`CortexClient.streamed`, `.events`)."""
    utterances = [u for u in streamed if u.sent_s]
    starts = [(t, e) for t, e in client_events if e["type"] == "response_start" and not e["continuation"]]
    bounds = [u.sent_s[0] for u in utterances[1:]] + [float("inf")]
    result = []
    for utterance, end_s in zip(utterances, bounds, strict=True):
        voice_end_s = _voice_end_s(utterance)
        reply = next((e for t, e in starts if utterance.sent_s[0] <= t < end_s), None)
        if voice_end_s is not None and reply is not None:
            result.append(Answered(voice_end_s, reply["response_id"]))
    return result


def _voice_end_s(utterance: Streamed) -> float | None:
    sample = last_voiced_sample(utterance.samples, utterance.rate_hz)
    return None if sample is None else utterance.sent_at(sample)


def voice_to_voice_ms(turns: Sequence[Answered], playback: Mapping[int, Playback]) -> list[float]:
    """Per answered utterance: its voice end → the client's playhead starts the reply (a reply never heard: none)."""
    durations = []
    for turn in turns:
        state = playback.get(turn.response_id)
        if state is not None and state.started is not None and state.received_s > 0:
            durations.append((state.started - turn.voice_end_s) * 1e3)
    return durations


def voice_to_motion_ms(turns: Sequence[Answered], events: Sequence[TraceEvent]) -> list[float]:
    """Per answered utterance: its voice end → the controller plays the reply's first frame; `events` are the
    turns' session's (response ids are per session). A reply that never moved gives no sample."""
    played = {e.response_id: e.t_ns for e in events if e.name == EventName.FIRST_MOTION_PLAYED}
    return [played[t.response_id] / 1e6 - t.voice_end_s * 1e3 for t in turns if t.response_id in played]


def motion_after_sound_ms(
    turns: Sequence[Answered], playback: Mapping[int, Playback], events: Sequence[TraceEvent]
) -> list[float]:
    """Per reply that was heard and moved: its first motion frame played − its first audio played (client)."""
    played = {e.response_id: e.t_ns for e in events if e.name == EventName.FIRST_MOTION_PLAYED}
    durations = []
    for turn in turns:
        state = playback.get(turn.response_id)
        if turn.response_id in played and state is not None and state.started is not None and state.received_s > 0:
            durations.append(played[turn.response_id] / 1e6 - state.started * 1e3)
    return durations
