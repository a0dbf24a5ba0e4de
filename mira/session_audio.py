"""The robot's speech in a session as its client heard it, on the simulator's clock: a session video's soundtrack."""

from __future__ import annotations

import numpy as np

from mira.client import CortexClient
from mira_common.audio import resample
from mira_common.protocol.audio_frame import AudioFrame
from models.data.motion_file import AUDIO_RATE_HZ


def heard_audio(client: CortexClient, t0: float, duration_s: float) -> np.ndarray:
    """Mono float32 at `AUDIO_RATE_HZ`, sample 0 at `t0` (``time.monotonic()``, the state stream's clock too).

    Each response's audio starts where the client's playback of it started and stops at what it played,
    so an interrupted reply ends where the listener stopped hearing it; replies that overlap are mixed. A
    stall inside a reply (audio late from the server) is not reproduced: its audio plays on without the gap.
    """
    out = np.zeros(round(duration_s * AUDIO_RATE_HZ), dtype=np.float32)
    frames: dict[int, list[AudioFrame]] = {}
    for _, frame in client.audio:
        frames.setdefault(frame.response_id, []).append(frame)
    for response_id, received in frames.items():
        playback = client.playback.get(response_id)
        if playback is None or playback.started is None:
            continue
        received.sort(key=lambda frame: frame.seq)
        samples = resample(np.concatenate([f.samples() for f in received]), received[0].sample_rate, AUDIO_RATE_HZ)
        samples = samples[: round(playback.played_s * AUDIO_RATE_HZ)]
        start = round((playback.started - t0) * AUDIO_RATE_HZ)
        lo, hi = max(start, 0), min(start + len(samples), len(out))
        if hi > lo:
            out[lo:hi] += samples[lo - start : hi - start]
    return out
