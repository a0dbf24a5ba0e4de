"""CORTEX's echo canceller for raw-microphone clients (services/cortex/echo_fallback.py), on a simulated client
that plays on arrival (130 ms before CORTEX's playout-delay guess) and whose reports and frames arrive late by
a jittery network."""

from __future__ import annotations

import numpy as np

from mira_common.config import AudioProcessingConfig
from services.cortex.echo_fallback import FallbackEchoCanceller
from tests.unit.test_audio_processing import db, room_response, speech_like

RATE = 16_000
FRAME = 320
EARLY_S = 0.13  # the client starts playing this long before CORTEX's guess (issue 33)


def converse(
    reports: bool, seconds: float = 10.0, slow: float = 0.0, seed: int = 0
) -> tuple[FallbackEchoCanceller, np.ndarray, np.ndarray]:
    """CORTEX sends a reply at t = 0.5 s, a second shorter than `seconds`; the client's sound card runs `slow`
    (a fraction) slower than CORTEX's clock. Returns the fallback, the echo and the cleaned microphone."""
    rng = np.random.default_rng(seed)
    fallback = FallbackEchoCanceller(AudioProcessingConfig(), RATE, playout_delay_s=EARLY_S)
    reply = speech_like(seconds - 1.0, seed=1)
    sent_at, starts = 0.5, 0.5  # CORTEX sends it all at once; the client starts playing it on arrival
    for offset in range(0, len(reply), FRAME):
        fallback.sent(7, reply[offset : offset + FRAME], RATE, sent_at)
    played = np.zeros(round(seconds * RATE), np.float32)
    begin = round(starts * RATE)
    played[begin : begin + len(reply)] = reply
    echo = np.convolve(played, room_response(20.0, seed=2))[: len(played)].astype(np.float32)
    cleaned = []
    for index in range(len(echo) // FRAME):
        card = (index + 1) * FRAME / RATE  # the frame is whole at the client, on its card's clock
        now = card * (1 + slow)
        if reports and index % 5 == 0 and starts < card < starts + len(reply) / RATE:
            fallback.report(7, card - starts, False, now + rng.uniform(0.0, 0.015))
        cleaned.append(fallback.clean(echo[index * FRAME : (index + 1) * FRAME], now + rng.uniform(0.0, 0.015)))
    return fallback, echo, np.concatenate(cleaned)


def test_the_frames_sent_placed_by_playhead_reports_cancel_the_echo() -> None:
    fallback, echo, cleaned = converse(reports=True)
    settled = slice(3 * RATE, 9 * RATE)
    assert db(echo[settled]) - db(cleaned[settled]) >= 15.0
    assert np.percentile(np.abs(fallback.alignment_ms[3:]), 50) < 15.0  # once a few reports are in
    assert "P50" in (fallback.alignment() or "")


def test_without_reports_the_guessed_start_is_too_late_and_the_echo_stays() -> None:
    _, echo, cleaned = converse(reports=False)  # the reference lags the echo by 130 ms − the lead
    settled = slice(3 * RATE, 9 * RATE)
    assert db(echo[settled]) - db(cleaned[settled]) < 10.0


def test_a_client_clock_that_runs_slow_is_followed() -> None:
    """0.1 % slow (ten times a poor crystal's error): 30 ms behind CORTEX's clock after 30 s, and the echo is
    still cancelled at the end."""
    _, echo, cleaned = converse(reports=True, seconds=30.0, slow=0.001)
    late = slice(24 * RATE, 29 * RATE)
    assert db(echo[late]) - db(cleaned[late]) >= 15.0
