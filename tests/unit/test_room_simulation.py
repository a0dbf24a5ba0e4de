"""The simulated rooms of `mira bench room` (mira/bench/rooms.py, mira/bench/room_channel.py)."""

from __future__ import annotations

import numpy as np

from mira.bench.room_channel import RoomChannel
from mira.bench.rooms import ROOMS, acoustics

RATE = 16_000
SPEED_OF_SOUND = 343.0


def run_channel(seed: int, played: np.ndarray, speech: np.ndarray) -> np.ndarray:
    channel = RoomChannel(acoustics(ROOMS[0], RATE, seed), mic_gain=0.3, seed=seed)
    channel.say(speech, "user")
    return np.concatenate([channel.exchange(played[start : start + 320]) for start in range(0, len(played), 320)])


def test_a_room_is_the_same_under_the_same_seed_and_another_under_another() -> None:
    rng = np.random.default_rng(5)
    played, speech = (0.1 * rng.standard_normal(RATE)).astype(np.float32), np.ones(400, np.float32) * 0.2
    first, again, other = run_channel(1, played, speech), run_channel(1, played, speech), run_channel(2, played, speech)
    assert np.array_equal(first, again)
    assert not np.allclose(first, other)  # the people stand elsewhere, the noise differs


def test_the_rooms_span_the_reverberation_and_distances_the_issue_asks_for() -> None:
    rooms = [acoustics(spec, RATE, seed=0) for spec in ROOMS]
    assert len(rooms) >= 4
    assert min(r.rt60_s for r in rooms) < 0.25 and max(r.rt60_s for r in rooms) > 0.7
    for room in rooms:
        assert abs(room.rt60_s - room.spec.rt60_s) < 0.2 * room.spec.rt60_s + 0.05
        # the loudspeaker's sound arrives after its flight time, about as loud as the user's voice
        flight = round(room.spec.speaker_mic_m / SPEED_OF_SOUND * RATE)
        assert abs(int(np.argmax(np.abs(room.speaker))) - flight) <= 45  # pyroomacoustics' fractional-delay filter
        assert -6.0 <= room.echo_to_user_db <= 3.0


def test_played_audio_rings_on_into_later_frames_and_the_clean_channel_has_none() -> None:
    room = acoustics(ROOMS[2], RATE, seed=0)  # the lab: RT60 0.8 s
    click = np.zeros(320, np.float32)
    click[0] = 1.0
    silence = np.zeros(320, np.float32)

    def frames(first: np.ndarray) -> np.ndarray:
        channel = RoomChannel(room, 0.3, seed=0)
        return np.concatenate(
            [channel.exchange(first)] + [channel.exchange(silence) for _ in range(len(room.speaker) // 320 + 5)]
        )

    echo = frames(click) - frames(silence)  # the same noise both times: what is left is the click's echo
    assert np.std(echo[round(0.2 * RATE) : round(0.4 * RATE)]) > 1e-3 * np.abs(echo).max()  # still ringing
    assert np.abs(echo[len(room.speaker) :]).max() < 1e-6  # then nothing (but FFT rounding): the response ends
    clean = RoomChannel(None, 0.3, seed=0)
    assert not np.any(clean.exchange(click))
    assert clean.say(np.ones(10, np.float32), "user") == 320  # lines begin at the next frame
