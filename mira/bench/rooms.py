"""Simulated rooms for `mira bench room`: where the robot's loudspeaker, its microphone and the people stand, and
the impulse responses between them (pyroomacoustics' image-source model of a shoebox room).

Each room is a `RoomSpec`; `acoustics(spec, rate, seed)` places the robot, the user and a bystander (their
bearings drawn from `seed`, so a run is repeatable) and returns the three impulse responses to the microphone.
The image-source model's reverberation time overshoots Sabine's formula, so the reflection order is the
smallest that reaches the room's RT60 as pyroomacoustics measures it; the measured value is reported.
Amplitudes keep the free-field 1/r law; all three responses are scaled by one factor per room, so that a
source's samples are its level at 1 m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyroomacoustics as pra

MIC_HEIGHT_M = 1.45  # the S1's head
MOUTH_HEIGHT_M = 1.6  # people standing
ORDERS = (6, 10, 14, 18, 24, 32, 40, 50, 64)  # reflection orders tried, cheapest first


@dataclass(frozen=True)
class RoomSpec:
    name: str
    size_m: tuple[float, float, float]
    rt60_s: float
    speaker_mic_m: float  # the robot's loudspeaker (chest) to its microphone (head)
    user_m: float  # the user's mouth to the microphone
    bystander_m: float
    noise_dbfs: float  # diffuse background noise at the microphone, RMS
    speaker_gain: float  # the robot's playback at 1 m, relative to a person's voice at 1 m (same samples' level)


# The loudspeaker is played softer where it is nearer the microphone, as a robot's volume is set: the echo
# then reaches the microphone at −5 … +2 dB against the user's voice (`echo_to_user_db`, in the report).
ROOMS: tuple[RoomSpec, ...] = (
    RoomSpec("small office", (4.0, 3.5, 2.7), 0.3, 0.25, 1.2, 2.0, -62.0, 0.25),
    RoomSpec("living room", (5.5, 4.5, 2.6), 0.5, 0.35, 1.6, 2.5, -56.0, 0.3),
    RoomSpec("lab", (8.0, 6.0, 3.2), 0.8, 0.5, 2.0, 3.0, -50.0, 0.3),
    RoomSpec("kitchen", (3.5, 3.0, 2.5), 0.2, 0.15, 1.0, 1.8, -48.0, 0.15),
    RoomSpec("hall", (10.0, 8.0, 4.0), 0.7, 0.3, 2.5, 3.5, -54.0, 0.3),
    RoomSpec("bedroom", (4.0, 3.0, 2.5), 0.4, 0.2, 1.4, 2.2, -60.0, 0.2),
)


@dataclass(frozen=True)
class RoomAcoustics:
    spec: RoomSpec
    speaker: np.ndarray  # loudspeaker → microphone
    user: np.ndarray
    bystander: np.ndarray
    rt60_s: float  # as measured on the loudspeaker's response

    @property
    def echo_to_user_db(self) -> float:
        """The echo's level at the microphone against the user's, both sources at the same level."""
        return float(10 * np.log10(np.sum(np.square(self.speaker)) / np.sum(np.square(self.user))))


def acoustics(spec: RoomSpec, rate_hz: int, seed: int) -> RoomAcoustics:
    rng = np.random.default_rng(seed)
    width, depth, _ = spec.size_m
    robot = np.array([width * 0.35, depth * 0.4])
    mic = np.array([*robot, MIC_HEIGHT_M])
    speaker = np.array([robot[0] + 0.05, robot[1], MIC_HEIGHT_M - spec.speaker_mic_m])
    bearings = rng.uniform(-0.6, 0.6, size=2)  # radians off the robot's front (+y)
    user, bystander = (
        _standing(robot, distance, np.pi / 2 + bearing, spec)
        for distance, bearing in ((spec.user_m, bearings[0]), (spec.bystander_m, np.pi / 3 + bearings[1]))
    )
    absorption, _ = pra.inverse_sabine(spec.rt60_s, list(spec.size_m))
    for order in ORDERS:
        room = pra.ShoeBox(list(spec.size_m), fs=rate_hz, materials=pra.Material(absorption), max_order=order)
        for source in (speaker, user, bystander):
            room.add_source(source)
        room.add_microphone(mic)
        room.compute_rir()
        measured = float(room.measure_rt60()[0][0])
        if measured >= spec.rt60_s:
            break
    responses = [np.asarray(room.rir[0][source], np.float32) for source in range(3)]
    # pyroomacoustics' direct path is 1/r: scale so that the user's is 1/r with r in metres, its level at 1 m
    scale = (1.0 / spec.user_m) / float(np.max(np.abs(responses[1])))
    speaker_ir, user_ir, bystander_ir = (response * scale for response in responses)
    return RoomAcoustics(spec, speaker_ir * spec.speaker_gain, user_ir, bystander_ir, measured)


def _standing(robot: np.ndarray, distance: float, angle: float, spec: RoomSpec) -> np.ndarray:
    """A mouth `distance` from the microphone (horizontally, nearly), kept half a metre off the walls."""
    width, depth, _ = spec.size_m
    x = np.clip(robot[0] + distance * np.cos(angle), 0.5, width - 0.5)
    y = np.clip(robot[1] + distance * np.sin(angle), 0.5, depth - 0.5)
    return np.array([x, y, MOUTH_HEIGHT_M])
