"""The demo's session video: its soundtrack (the replies as the client heard them) and its player in the report."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np

from mira.client import Playback
from mira.report import video_section
from mira.session_audio import heard_audio
from mira_common.protocol.audio_frame import AudioFrame
from models.data.motion_file import AUDIO_RATE_HZ


def frames(response_id: int, value: float, seconds: float, rate: int = 22_050) -> list[tuple[float, AudioFrame]]:
    """`seconds` of a constant level in 0.1 s frames, as the client's reader records them (arrival time, frame)."""
    pcm = np.full(round(0.1 * rate), round(value * 32767), dtype="<i2").tobytes()
    return [(0.0, AudioFrame(response_id, seq, rate, pcm)) for seq in range(round(seconds / 0.1))]


def test_replies_play_where_their_playback_started_and_stop_where_it_stopped() -> None:
    # Reply 1: 1 s, heard whole from t = 10.5. Reply 2: 1 s sent, interrupted after 0.3 s, from t = 12.
    client = SimpleNamespace(
        audio=frames(1, 0.25, 1.0) + frames(2, 0.5, 1.0)[::-1],  # arrival order does not matter: seq does
        playback={1: Playback(received_s=1.0, started=10.5, played_s=1.0), 2: Playback(started=12.0, played_s=0.3)},
    )

    audio = heard_audio(client, t0=10.0, duration_s=3.0)  # type: ignore[arg-type]

    assert len(audio) == 3 * AUDIO_RATE_HZ
    spans = ((0.0, 0.45), (0.55, 1.45), (1.55, 1.95), (2.05, 2.25), (2.35, 3.0))  # seconds from t0
    level = [float(np.median(audio[round(a * AUDIO_RATE_HZ) : round(b * AUDIO_RATE_HZ)])) for a, b in spans]
    np.testing.assert_allclose(level, [0.0, 0.25, 0.0, 0.5, 0.0], atol=2e-3)


def test_the_report_embeds_the_video_beside_it(tmp_path: Path) -> None:
    section = video_section(tmp_path / "report.html", tmp_path / "session.mp4")
    assert '<video controls preload="metadata"' in section and 'src="session.mp4"' in section
    assert video_section(tmp_path / "report.html", None) == ""
