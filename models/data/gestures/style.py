"""How lively the procedural gestures are: beat density, holds, amplitude, the rest pose and a continuous drift.

Two named styles (`mira data synth --style`). `calm`, the dataclass defaults, is the generator the shipped ROSCO
checkpoint was trained on (its corpus: wrists 0.23 m/s, holds 0.29). `lively` is set against the retargeted BEAT
take (`mira eval corpus --data CORPUS --reference runs/data/beat`, docs/rosco.md): a person's hands rarely stop
while they speak (BEAT holds 5 % of the time), move about 0.6 m/s on average, and stay in front of the chest
between gestures instead of dropping to the hips. A model fine-tuned on it has not kept its margins yet
(docs/rosco.md), so it is not the default.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Left-arm offset from home of the ready pose (mirrored for the right): shoulder forward, elbow up, palm a bit up;
# the wrists then sit 0.40 m forward and 0.18 m above the hip-pitch axis, in front of the chest, 3.9 cm clear.
READY_OFFSET = np.array([-0.25, -0.1, 0.0, 0.8, 0.3, 0.0, 0.0])
# The drift's circle (left arm, mirrored for the right), unit size before × drift_rad: up and forward (shoulder
# and elbow) against out (abduction, upper-arm rotation). Not the last wrist joint: it moves no wrist centre, and
# the checkpoints' normalization has it still (σ at its 0.01 floor), so a fine-tune from them could not learn it.
DRIFT_AXES = np.array([[0.7, 0.0, 0.0, 0.7, 0.0, 0.0, 0.0], [0.0, 0.35, 0.65, 0.0, 0.0, 0.0, 0.0]])
DRIFT_AXES = DRIFT_AXES / np.linalg.norm(DRIFT_AXES, axis=1, keepdims=True)


# Each field's allowed range; an interval field's (low, high) must both lie in it, in order. A beat gap below 0.3 s
# leaves no room for a stroke (>= 0.27 s) and its rebound before the next one.
_BOUNDS = {
    "beat_gap_s": (0.3, 3.0),
    "hold_s": (0.0, 2.0),
    "amplitude_gain": (0.5, 2.0),
    "ready": (0.0, 1.0),
    "drift_rad": (0.0, 0.3),
    "drift_hz": (0.05, 2.0),
    "pause_drift": (0.0, 1.0),
    "beat_drift": (0.0, 1.0),
    "beat_slowdown_s": (0.02, 0.3),
}


@dataclass(frozen=True)
class GestureStyle:
    """The generator's liveliness tunables, validated; see the module docstring for the defaults' source."""

    beat_gap_s: tuple[float, float] = (0.55, 0.8)  # least spacing of a clip's beats, drawn per clip
    hold_s: tuple[float, float] = (0.3, 0.45)  # post-stroke hold (the rebound's end)
    amplitude_gain: float = 1.0  # every stroke's amplitude × this (lively: the authored shapes are a person's smallest)
    ready: float = 0.0  # the rest between units: 0 home (hands at the hips) .. 1 the ready pose (READY_OFFSET)
    drift_rad: float = 0.0  # radius (joint space) of the arms' continuous circling while there is speech
    drift_hz: tuple[float, float] = (0.5, 0.9)  # its rate (turns per second), drawn per clip and arm
    pause_drift: float = 0.7  # the drift in pauses, relative to speech's (people keep moving while they think)
    beat_drift: float = 0.3  # the drift at a beat, relative to between beats: the beats stay the slowest moments
    beat_slowdown_s: float = 0.15  # … slowed over this much on either side of each beat

    def __post_init__(self) -> None:
        for name, (low, high) in _BOUNDS.items():
            value = getattr(self, name)
            values = value if isinstance(value, tuple) else (value,)
            if not low <= values[0] <= values[-1] <= high:
                raise ValueError(f"{name} must be within [{low}, {high}] (an interval in order), got {value}")


STYLES = {
    "calm": GestureStyle(),
    "lively": GestureStyle(beat_gap_s=(0.42, 0.6), hold_s=(0.05, 0.12), amplitude_gain=1.6, ready=1.0, drift_rad=0.2),
}
