"""Procedural co-speech gestures for the S1 from any speech audio: strokes on prosodic peaks, rests in pauses.

Why: BEAT is not reachable here, so the synthetic corpus needs motion whose rhythm follows its speech; the same
generator is the non-learned baseline ROSCO is compared against. It reads only the audio (any audio: speech,
noise bursts, clicks), through the very features ROSCO sees, so frame k of the motion is frame k of
`models.rosco.features.extract_features`.

How, in order:

1. Prosody. Speech is where log energy is within 35 dB of the clip's loud level (and above -65 dBFS); a quieter
   stretch longer than `PAUSE_S` is a pause. Salience = smoothed onset strength × the loudness of the vowel
   nucleus after it (the log-energy peak); its peaks at least `min_gap_s` (0.55-0.8 s, drawn) apart are the
   candidate beats. The features' window ends at its frame, so an onset shows up to one hop late: beats are
   placed `PEAK_LEAD_S` earlier.
2. Strokes. The most salient peaks that leave room for a stroke become beats; each beat's amplitude is the rank
   of its loudness (and, less, its salience) within the clip. Beats with no long pause between them form gesture
   units of a few beats (one arm, whose partner may echo it small and mirrored, or both), which start from rest
   (preparation), strike on each beat, hold, and retract to rest in a pause; a shorter pause inside a unit
   relaxes the hold toward rest.
3. Trajectory. A unit either *strikes*: knots at rest joined by quintic segments (minimum-jerk; a stroke may bow
   as an arc or trace a loop), where the beat's knot carries the rebound's acceleration, so the speed there is
   V-shaped with its minimum exactly on the beat, and a sweep keyed on the preparation and hold stops keeps the
   hand moving through it; or it *rolls*: the hands circle once per beat, their phase slowest on each beat,
   so speed dips there and nowhere else (BC's beats, which must be moving minima, come from these). Head nods on
   strong beats, head turns per unit, torso sway.
4. Timing. The motion's clock slows briefly on every onset the features show in speech (`onset_clock`): the
   trajectory is rendered at warped times, so the speed dips to about half its value just after each onset
   and the clock catches up over the next ~0.3 s. The dip starts at the onset and never before it, so a
   causal model that hears the onset can make it. Beats are planned on this clock, so strokes still end on
   them; shapes, holds and loops are unchanged.
5. Safety. Every frame is checked: inside the joint limits by `LIMIT_MARGIN_RAD` (no nearer than home where home
   is nearer), joint speeds below `VELOCITY_FRACTION` × robot.yaml limits, self-clearance >= `MIN_CLEARANCE_M`
   (`SelfCollisionChecker`). A stroke whose frames fail shrinks, then changes shape, then is dropped; the
   result always passes (home, the last resort, does).

Amplitudes scale every pose toward home, so a shrinking gesture converges on a safe pose. Grippers stay at home.
"""

from __future__ import annotations

import mira_common  # noqa: F401  (first: it sets MuJoCo's GL backend and BLAS threads before they load)

# isort: split

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.ndimage import maximum_filter1d, uniform_filter1d
from scipy.signal import argrelextrema, find_peaks

from mira_common.blend import min_jerk
from mira_common.collision import SelfCollisionChecker
from mira_common.robot import RobotDescription
from models.data.motion_file import MotionClip
from models.rosco.features import LOG_ENERGY, ONSET, AudioFeatureConfig, extract_features

# Prosody
SPEECH_RANGE_DB = 35.0  # speech is within this many dB of the clip's loud level (95th percentile of log energy)
SILENCE_FLOOR_DBFS = -65.0  # ... and above this mean-square level
PAUSE_S = 0.25  # a quieter stretch at least this long is a pause
LONG_PAUSE_S = 0.7  # a pause at least this long ends a gesture unit (full rest when there is time)
PEAK_LEAD_S = 0.025  # features see an onset 0-1 hop late (window ends at the frame)
ONSET_HEIGHT = 0.3  # an onset-feature peak, relative to the clip's 90th percentile in speech, that counts
ONSET_PROMINENCE = 0.2
ONSET_MIN_GAP_S = 0.12
# Timing: the clock's rate dips by this fraction (less the catch-up already begun: to ~0.48 of normal), lowest
# ONSET_DIP_S after the onset ...
ONSET_DIP_DEPTH = 0.6
ONSET_DIP_S = 0.05
ONSET_CATCH_UP = 4.0  # ... and runs fast over a bump this many times wider, which returns the lost time
ONSET_REACH_S = 3.0  # an onset's effect on the clock after this long is below a microsecond: it is cut there
# Strokes
UNIT_GAP_S = 1.6  # beats further apart than this belong to different gesture units
UNIT_BEATS = (4, 10)  # a unit holds at most this many beats (drawn per unit, upper bound exclusive)
STROKE_S = (0.27, 0.4)  # stroke duration: >= 8 frames, so the preparation stop is outside BC's ±7-frame window
HOLD_S = (0.3, 0.45)  # post-stroke hold
PREP_S = (0.35, 0.6)  # rest -> preparation pose
RETRACT_S = (0.45, 0.8)  # hold -> rest
MIN_AMPLITUDE = 0.3
BOUNCE = 8.0  # beat acceleration × stroke duration² / stroke length: how V-shaped the speed is at the beat
MAX_BULGE_RAD = 0.15  # how far that acceleration may push the next segment off its straight line
LOOP_SHARE = 0.5  # of units with >= LOOP_MIN_BEATS beats, the share that roll (one loop per beat) instead
LOOP_MIN_BEATS = 3
LOOP_RADIUS = 0.35  # circle radius / the shape's prep-to-strike distance (joint space)
LOOP_BEAT_RATE = 0.4  # a rolling unit's phase rate at a beat, relative to its mean: the speed dips to 0.4x
# Safety
MIN_CLEARANCE_M = 0.025
LIMIT_MARGIN_RAD = 0.05
VELOCITY_FRACTION = 0.45  # below the 0.5 x robot.yaml limit the bridge admits
MAX_REPAIR_ROUNDS = 16
SHRINK = 0.7

_ARM_MIRROR = np.array([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0])  # right arm = left arm with joints 1, 3, 5, 7 negated
_MODES = {"left": (True, False), "right": (False, True), "both": (True, True)}
_LATERAL = np.array([0.0, -0.15, -0.22, 0.0, 0.0, 0.0, 0.0])  # left arm: hand out to the side
_RELAX = np.array([-0.05, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0])  # left-arm offset of a relaxed rest (elbow a bit bent)


@dataclass(frozen=True)
class GestureShape:
    """One gesture's joint-space geometry, per arm (row 0 left, row 1 right), in each arm's own joint angles.

    `prep` and `strike` are absolute arm poses at amplitude 1 (the stroke runs prep → strike and ends on the
    beat); `arc` bows the stroke (× sin πs), `loop_u`/`loop_w` make it trace a loop (× 1 - cos 2πs, sin 2πs),
    `sweep` is the lateral drift through the beat. Only the arms in `arms` move.
    """

    name: str
    arms: tuple[bool, bool]
    prep: np.ndarray
    strike: np.ndarray
    arc: np.ndarray
    loop_u: np.ndarray
    loop_w: np.ndarray
    sweep: np.ndarray
    head_yaw: float = 0.0  # turn toward the gesture (left positive) at amplitude 1
    stroke_scale: float = 1.0  # loops take longer than a straight stroke
    weight: float = 1.0  # how often a unit picks it, relative to the other shapes for the same arms


def _left_shape(
    name: str,
    prep: Sequence[float],
    strike: Sequence[float],
    both: bool,
    arc: Sequence[float] = (0.0,) * 7,
    loop_u: Sequence[float] = (0.0,) * 7,
    loop_w: Sequence[float] = (0.0,) * 7,
    sweep: Sequence[float] = (0.0,) * 7,
    head_yaw: float = 0.0,
    stroke_scale: float = 1.0,
    weight: float = 1.0,
) -> GestureShape:
    """A shape authored in left-arm joint angles; `both` mirrors it onto the right arm too."""

    def rows(left: Sequence[float]) -> np.ndarray:
        row = np.asarray(left, dtype=np.float64)
        return np.stack([row, row * _ARM_MIRROR])

    return GestureShape(
        name=name,
        arms=(True, both),
        prep=rows(prep),
        strike=rows(strike),
        arc=rows(arc),
        loop_u=rows(loop_u),
        loop_w=rows(loop_w),
        sweep=rows(sweep),
        head_yaw=head_yaw,
        stroke_scale=stroke_scale,
        weight=weight,
    )


def mirrored(shape: GestureShape) -> GestureShape:
    """The same gesture on the other arm(s): rows swapped and joints 1, 3, 5, 7 negated."""

    def swap(rows: np.ndarray) -> np.ndarray:
        return rows[::-1] * _ARM_MIRROR

    return replace(
        shape,
        name=shape.name + "~",
        arms=shape.arms[::-1],
        prep=swap(shape.prep),
        strike=swap(shape.strike),
        arc=swap(shape.arc),
        loop_u=swap(shape.loop_u),
        loop_w=swap(shape.loop_w),
        sweep=swap(shape.sweep),
        head_yaw=-shape.head_yaw,
    )


def parametric_shapes() -> list[GestureShape]:
    """The built-in library, each unimanual shape on either arm (left-arm joint angles; home is
    [-0.1, 0.2, -1.45, 0.6, 0, 0.2, 0]: j1 shoulder pitch (- = forward/up), j2 abduction (- = out), j3 upper-arm
    rotation (- = hand out), j4 elbow flexion, j5 forearm roll (+ = palm up), j6 wrist pitch, j7 wrist yaw)."""
    lateral = _LATERAL.tolist()  # sweep: hand out to the side
    vertical = [-0.12, 0.0, 0.0, 0.22, 0.0, 0.0, 0.0]  # sweep: hand up and forward
    baton_prep, baton_strike = [-0.35, 0.05, -1.42, 1.5, 0.3, 0.3, 0.0], [-0.25, 0.05, -1.45, 1.0, 0.3, -0.15, 0.0]
    loop_centre = [-0.35, -0.05, -1.45, 1.15, 0.5, 0.1, 0.0]
    authored = [
        # baton: hand up with the wrist cocked, then down with a flick
        _left_shape("beat", baton_prep, baton_strike, both=False, sweep=lateral, weight=3.0),
        _left_shape("beat_both", baton_prep, baton_strike, both=True, sweep=lateral, weight=3.0),
        # open palm (supinated) sweeping out from the midline in an arc
        _left_shape("open_palm_arc", [-0.3, 0.12, -1.3, 1.3, 1.0, 0.0, 0.0], [-0.45, -0.3, -1.6, 1.05, 1.1, -0.1, 0.0],
                    both=False, arc=[-0.12, 0.0, 0.0, 0.15, 0.0, 0.0, 0.0], sweep=vertical, head_yaw=0.1, weight=2.0),
        # both hands from the centre out to the sides
        _left_shape("spread", [-0.3, 0.08, -1.3, 1.35, 0.6, 0.0, 0.0], [-0.35, -0.3, -1.55, 1.15, 1.0, -0.1, 0.0],
                    both=True, arc=[-0.08, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0], sweep=vertical, weight=2.0),
        # point forward, forearm extending
        _left_shape("point", [-0.3, 0.1, -1.45, 1.45, 0.0, 0.0, 0.0], [-0.85, -0.1, -1.4, 0.6, 0.0, 0.0, 0.0],
                    both=False, sweep=lateral, head_yaw=0.2),
        # iconic loop: the hand circles once and lands where it started, on the beat
        _left_shape("circle", loop_centre, loop_centre, both=False, loop_u=[-0.1, 0.0, 0.0, 0.15, 0.0, 0.0, 0.0],
                    loop_w=[0.0, -0.12, -0.15, 0.0, 0.0, 0.0, 0.0], sweep=lateral, stroke_scale=1.6),
        _left_shape("circle_both", loop_centre, loop_centre, both=True, loop_u=[-0.1, 0.0, 0.0, 0.15, 0.0, 0.0, 0.0],
                    loop_w=[0.0, -0.1, -0.12, 0.0, 0.0, 0.0, 0.0], sweep=lateral, stroke_scale=1.6),
        # shrug-ish: forearms open outward, palms up
        _left_shape("shrug", [-0.15, 0.1, -1.45, 1.0, 0.3, 0.1, 0.0], [-0.3, -0.45, -1.45, 1.45, 0.8, 0.0, 0.0],
                    both=True, sweep=vertical),
        # hand raised high, palm out
        _left_shape("hand_raise", [-0.4, 0.0, -1.45, 1.3, 0.2, 0.1, 0.0], [-1.1, -0.25, -1.45, 1.5, 0.6, 0.0, 0.0],
                    both=False, sweep=lateral, head_yaw=0.1, weight=0.6),
        # offering: the forearm extends forward, palm up
        _left_shape("offer", [-0.25, 0.1, -1.35, 1.35, 0.9, 0.1, 0.0], [-0.6, 0.0, -1.45, 0.75, 1.3, -0.15, 0.0],
                    both=False, arc=[-0.05, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0], sweep=lateral, weight=1.5),
    ]  # fmt: skip
    shapes: list[GestureShape] = []
    for shape in authored:
        shapes.append(shape)
        if not shape.arms[1]:
            shapes.append(mirrored(shape))
    return shapes


@dataclass(frozen=True)
class Prosody:
    """Per-frame prosodic reading of a clip; frame k is `extract_features` frame k (t = k / fps)."""

    fps: float
    speech: np.ndarray  # (T,) bool: speech, with gaps shorter than a pause filled
    level: np.ndarray  # (T,) log energy (nats) averaged over ±100 ms
    loudness: np.ndarray  # (T,) [0, 1]: log energy between the speech threshold (0) and the loud level (1)
    salience: np.ndarray  # (T,) >= 0
    pauses: list[tuple[float, float]]  # (start_s, end_s) of every quiet stretch >= PAUSE_S, edges included
    peaks: np.ndarray  # frame indices of the candidate beats, in time order
    onsets: np.ndarray  # times (s) of the onsets in speech, in time order

    @property
    def frames(self) -> int:
        return len(self.speech)

    def motion_clock(self, times: np.ndarray) -> np.ndarray:
        """The motion's clock at `times` (s): see `onset_clock`."""
        return onset_clock(np.asarray(times, dtype=np.float64), self.onsets)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) of every run of True."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1).tolist(), np.flatnonzero(edges == -1).tolist(), strict=True))


def analyse_prosody(audio: np.ndarray, config: AudioFeatureConfig, min_gap_s: float) -> Prosody:
    """Speech, pauses, loudness and salience peaks of 16 kHz audio, from ROSCO's features."""
    features = extract_features(audio, config).astype(np.float64)
    fps = config.fps
    energy, onset = features[:, LOG_ENERGY], features[:, ONSET]
    db_to_nats = np.log(10.0) / 10.0  # log energy is ln(mean square)
    loud_level = float(np.percentile(energy, 95))
    threshold = max(loud_level - SPEECH_RANGE_DB * db_to_nats, SILENCE_FLOOR_DBFS * db_to_nats)
    raw = energy > threshold
    pause_frames = round(PAUSE_S * fps)
    speech = raw.copy()
    pauses: list[tuple[float, float]] = []
    for start, end in _runs(~raw):
        if end - start < pause_frames and start > 0 and end < len(raw):
            speech[start:end] = True  # a short gap between words is still speech
        elif end - start >= pause_frames:
            pauses.append((start / fps, end / fps))
    span = max(loud_level - threshold, 1e-6)
    loudness = np.clip((energy - threshold) / span, 0.0, 1.0) * speech
    active_onsets = onset[speech]
    scale = float(np.percentile(active_onsets, 90)) if len(active_onsets) else 0.0
    onset_rel = np.clip(onset / scale, 0.0, 3.0) if scale > 0.0 else np.zeros_like(onset)
    # The nucleus after an onset carries the stress: take the loudest of the next ~130 ms.
    ahead = maximum_filter1d(loudness, size=5, origin=-2, mode="nearest")
    salience = uniform_filter1d(onset_rel, size=3, mode="constant") * (0.3 + 0.7 * ahead) * speech
    peaks = np.zeros(0, dtype=np.int64)
    if salience.max(initial=0.0) > 0.0:
        peaks, _ = find_peaks(salience, height=0.25, distance=max(1, round(min_gap_s * fps)), prominence=0.1)
    found, _ = find_peaks(
        onset_rel * speech,
        height=ONSET_HEIGHT,
        distance=max(1, round(ONSET_MIN_GAP_S * fps)),
        prominence=ONSET_PROMINENCE,
    )
    onsets = np.maximum(found / fps - PEAK_LEAD_S, 0.0)
    level = uniform_filter1d(energy, size=7, mode="nearest")
    return Prosody(
        fps=fps,
        speech=speech,
        level=level,
        loudness=loudness,
        salience=salience,
        pauses=pauses,
        peaks=peaks,
        onsets=onsets,
    )


def _lost_time(x: np.ndarray, width: float) -> np.ndarray:
    """∫₀ˣ of the bump (s / w)·e^(1 − s / w), zero for x <= 0: it peaks (at 1) at x = w and holds e·w in all."""
    x = np.maximum(x, 0.0)
    return width * np.e * (1.0 - (1.0 + x / width) * np.exp(-x / width))


def onset_clock(times: np.ndarray, onsets: np.ndarray) -> np.ndarray:
    """The motion's clock τ(t) at sorted `times`: t, slowed by a dip after each onset and sped by a wider bump
    that repays it.

    dτ/dt = 1 − depth · Σ (dip − catch-up), both bumps causal (zero before their onset) with equal area, so τ − t
    returns to 0 after each onset and τ never runs backwards (ONSET_DIP_DEPTH < 1; the catch-up is positive).
    """
    times = np.asarray(times, dtype=np.float64)  # sorted
    clock = times.copy()
    wide = ONSET_CATCH_UP * ONSET_DIP_S
    for onset in np.asarray(onsets, dtype=np.float64):
        # Each onset touches only the times within its reach, so the cost is linear in the clip's length.
        lo, hi = np.searchsorted(times, [onset, onset + ONSET_REACH_S])
        x = times[lo:hi] - onset
        clock[lo:hi] -= ONSET_DIP_DEPTH * (_lost_time(x, ONSET_DIP_S) - (ONSET_DIP_S / wide) * _lost_time(x, wide))
    return clock


@dataclass
class Stroke:
    """One planned stroke: it ends (speed minimum) at `beat_s` on `shape`, scaled by `amplitude`."""

    beat_s: float
    amplitude: float
    shape: GestureShape
    alternatives: list[GestureShape]  # shapes to try, in order, when this one cannot be made safe
    stroke_s: float
    hold_s: float
    sweep_sign: float
    rebound: float  # fraction of the way back toward the preparation pose during the hold
    relax_hold: float  # pull of the hold toward rest: > 0 when a pause follows before the next stroke
    nod: float  # head pitch at the beat (down positive), 0 for none
    window: tuple[float, float] = (0.0, 0.0)  # time span its knots influence (set when knots are built)


@dataclass
class Unit:
    """A gesture unit: consecutive strokes on the same arm(s), from rest to rest."""

    strokes: list[Stroke]
    prep_s: float
    retract_s: float
    relax: float  # how relaxed the rest after this unit is, 0 (home) .. 1
    head_yaw: float
    echo: float  # one-handed units: amplitude of the idle arm's small mirrored echo (0: it rests)
    rolling: bool  # True: the hands circle once per beat, slowest on each beat; False: separate strokes

    @property
    def rolls(self) -> bool:
        """Rolling, and still with enough beats for it (repairs may have dropped some)."""
        return self.rolling and len(self.strokes) >= LOOP_MIN_BEATS


@dataclass(frozen=True)
class GestureTrack:
    """What `ProceduralGestureGenerator.plan` produced: the motion and how it came about."""

    q: np.ndarray  # (T, nq) float64, float32-exact
    fps: float
    beats_s: np.ndarray  # beat times (s, audio time) of the strokes that were kept
    shapes: tuple[str, ...]  # their shapes
    amplitudes: np.ndarray
    candidate_peaks: int
    pauses: int
    units: int
    rolling_units: int
    min_clearance_m: float  # over all frames, capped at `clearance_cap_m`
    repair_rounds: int


Bow = tuple[np.ndarray, np.ndarray, np.ndarray]  # (arc, loop_u, loop_w) of a segment


@dataclass(frozen=True)
class _Loop:
    """A rolling unit's circles on one arm: one per beat interval, added to the arm's beat-to-beat path.

    Offset = A(t)·e(t)·[(1 - cos φ)·up + sin φ·side]: zero on every beat (φ = 2πn), `2·up` midway. The phase
    rate dips to `LOOP_BEAT_RATE` of its mean on each beat, so the hand is slowest, still moving, exactly there;
    A interpolates the beats' amplitudes and e fades the circles in over the first interval and out over the
    last (both minimum-jerk, so the arm stays C2).
    """

    arm: int
    beats_s: np.ndarray
    amplitudes: np.ndarray
    up: np.ndarray
    side: np.ndarray

    def render(self, times: np.ndarray) -> np.ndarray:
        out = np.zeros((len(times), len(self.up)))
        beats = self.beats_s
        inside = np.flatnonzero((times > beats[0]) & (times < beats[-1]))
        t = times[inside]
        n = np.clip(np.searchsorted(beats, t, side="right") - 1, 0, len(beats) - 2)
        tau = (t - beats[n]) / (beats[n + 1] - beats[n])
        phase = 2.0 * np.pi * (tau - (1.0 - LOOP_BEAT_RATE) / (2.0 * np.pi) * np.sin(2.0 * np.pi * tau))
        amplitude = self.amplitudes[n] + (self.amplitudes[n + 1] - self.amplitudes[n]) * min_jerk(tau)
        fade = np.ones_like(t)
        fade[n == 0] = min_jerk(tau[n == 0])
        last = n == len(beats) - 2
        fade[last] *= min_jerk(1.0 - tau[last])
        scale = (amplitude * fade)[:, None]
        out[inside] = scale * ((1.0 - np.cos(phase))[:, None] * self.up + np.sin(phase)[:, None] * self.side)
        return out


class _Knots:
    """Time-ordered knots of one channel group, at rest (zero velocity) with a given acceleration (default 0).

    Segments are quintic Hermite: with zero accelerations, minimum-jerk. A beat's knot gets the acceleration of
    its rebound, so the speed there is V-shaped (|a|·|t - t_beat|) instead of flat, and C2 holds across it.
    A segment may also bow (arc) or loop; those terms vanish, with their first two derivatives, at both ends.
    """

    def __init__(self, dim: int) -> None:
        self.times: list[float] = []
        self.values: list[np.ndarray] = []
        self.accelerations: list[np.ndarray] = []
        self.bows: list[Bow | None] = []  # of the segment ending at this knot
        self._dim = dim

    def add(self, t: float, value: np.ndarray, acceleration: np.ndarray | None = None, bow: Bow | None = None) -> None:
        if self.times and t <= self.times[-1] + 1e-9:
            raise ValueError(f"knot at {t:.4f} s is not after {self.times[-1]:.4f} s")
        self.times.append(t)
        self.values.append(np.asarray(value, dtype=np.float64))
        self.accelerations.append(np.zeros(self._dim) if acceleration is None else acceleration)
        self.bows.append(bow)

    def render(self, times: np.ndarray) -> np.ndarray:
        """Values at `times`: held before the first knot and after the last."""
        knots = np.asarray(self.times)
        values, accelerations = np.stack(self.values), np.stack(self.accelerations)
        segment = np.clip(np.searchsorted(knots, times, side="right") - 1, 0, len(knots) - 1)
        out = values[segment].copy()
        inside = np.flatnonzero((times > knots[0]) & (times < knots[-1]))
        seg = segment[inside]
        span = knots[seg + 1] - knots[seg]
        tau = ((times[inside] - knots[seg]) / span)[:, None]
        rise = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)  # minimum-jerk 0 -> 1
        start_acc = 0.5 * tau**2 * (1.0 - tau) ** 3  # Hermite basis of the start acceleration (× span²)
        end_acc = 0.5 * tau**3 * (1.0 - tau) ** 2
        out[inside] = (
            values[seg]
            + (values[seg + 1] - values[seg]) * rise
            + span[:, None] ** 2 * (accelerations[seg] * start_acc + accelerations[seg + 1] * end_acc)
        )
        for k, bow in enumerate(self.bows):
            rows = np.flatnonzero(seg == k - 1)
            if bow is None or len(rows) == 0:
                continue
            arc, loop_u, loop_w = bow
            phase = 2.0 * np.pi * rise[rows]
            out[inside[rows]] += np.sin(0.5 * phase) * arc + (1.0 - np.cos(phase)) * loop_u + np.sin(phase) * loop_w
        return out


class ProceduralGestureGenerator:
    """Audio → S1 joint trajectory (T, nq) with T = the feature frame count; deterministic given (audio, seed).

    `shapes_from`: retargeted clips (e.g. BEAT) whose short segments around arm speed minima become extra
    joint-space shapes, chosen half of the time — real motion seeds the corpus without being shipped with it.
    """

    def __init__(
        self,
        robot: RobotDescription,
        seed: int = 0,
        shapes_from: Sequence[MotionClip] = (),
        config: AudioFeatureConfig | None = None,
    ) -> None:
        self.robot = robot
        self.seed = seed
        self.config = config or AudioFeatureConfig()
        self._checker = SelfCollisionChecker(robot.load_model(), robot)
        self._left = np.asarray(robot.groups["left_arm"])
        self._right = np.asarray(robot.groups["right_arm"])
        self._arms = (self._left, self._right)
        self._head = np.asarray(robot.groups["head"])
        torso = {name: i for i, name in enumerate(robot.joint_names)}
        self._sway = torso["astribot_torso_joint_4"]
        self._lean = torso["astribot_torso_joint_3"]
        home = robot.home
        margin_lo, margin_hi = robot.lower + LIMIT_MARGIN_RAD, robot.upper - LIMIT_MARGIN_RAD
        self._lower = np.minimum(margin_lo, home)
        self._upper = np.maximum(margin_hi, home)
        self._max_speed = VELOCITY_FRACTION * robot.velocity_limit
        self._home_arms = np.stack([home[self._left], home[self._right]])
        self.shapes = parametric_shapes()
        self.extracted = self._extract_shapes(shapes_from) if shapes_from else []

    # ------------------------------------------------------------------ public

    def generate(self, audio_16k: np.ndarray, fps: float = 30.0, seed: int | None = None) -> np.ndarray:
        """Joint trajectory (T, nq) for `audio_16k`; `seed` (default: the generator's) fixes every choice."""
        return self.plan(audio_16k, fps, seed).q

    def plan(
        self, audio_16k: np.ndarray, fps: float = 30.0, seed: int | None = None, clearance_cap_m: float = 0.05
    ) -> GestureTrack:
        """Like `generate`, with the beats, shapes and safety margins that produced the motion."""
        config = self.config if fps == self.config.fps else replace(self.config, fps=fps)
        rng = np.random.default_rng([self.seed, 0 if seed is None else seed + 1])
        min_gap_s = float(rng.uniform(0.55, 0.8))
        prosody = analyse_prosody(np.asarray(audio_16k, dtype=np.float32), config, min_gap_s)
        times = np.arange(prosody.frames) / fps
        units = self._plan_units(prosody, rng, min_gap_s)
        sway = self._sway_knots(prosody, rng)
        clock = prosody.motion_clock(times)
        q, rounds, clearance = self._repair(units, sway, clock, fps, clearance_cap_m)
        kept = [stroke for unit in units for stroke in unit.strokes]
        return GestureTrack(
            q=q,
            fps=fps,
            beats_s=np.interp([stroke.beat_s for stroke in kept], clock, times),
            shapes=tuple(stroke.shape.name for stroke in kept),
            amplitudes=np.array([stroke.amplitude for stroke in kept]),
            candidate_peaks=len(prosody.peaks),
            pauses=len(prosody.pauses),
            units=len(units),
            rolling_units=sum(unit.rolls for unit in units),
            min_clearance_m=clearance,
            repair_rounds=rounds,
        )

    # ------------------------------------------------------------------ planning

    def _plan_units(self, prosody: Prosody, rng: np.random.Generator, min_gap_s: float) -> list[Unit]:
        """Choose beats from the salience peaks, group them into units, and draw every unit's and stroke's look."""
        fps, end_s = prosody.fps, (prosody.frames - 1) / prosody.fps
        peaks = prosody.peaks
        # Beats are planned on the motion clock, so a stroke still ends on its peak once the clock is warped.
        beat_s = prosody.motion_clock(peaks / fps - PEAK_LEAD_S)
        earliest = STROKE_S[1] * 1.6 + PREP_S[0]
        latest = end_s - HOLD_S[1] - RETRACT_S[1]
        strength = prosody.salience[peaks] * (0.5 + prosody.loudness[peaks])
        accepted: list[int] = []
        for i in np.argsort(-strength, kind="stable").tolist():
            if not earliest <= beat_s[i] <= latest:
                continue
            if all(abs(beat_s[i] - beat_s[j]) >= min_gap_s for j in accepted):
                accepted.append(i)
        accepted.sort()
        if not accepted:
            return []
        # Amplitude: how loud (and, less, how salient) the beat is relative to the rest of this clip, as ranks.
        levels = np.sort(prosody.level[prosody.speech])
        strengths = np.sort(strength)
        amplitude_of = {}
        for i in accepted:
            nucleus = float(prosody.level[peaks[i] : peaks[i] + 6].max())  # the vowel after the onset
            loud_rank = np.searchsorted(levels, nucleus) / max(1, len(levels))
            salience_rank = np.searchsorted(strengths, strength[i]) / max(1, len(strengths))
            amplitude_of[i] = MIN_AMPLITUDE + (1.0 - MIN_AMPLITUDE) * float(0.7 * loud_rank + 0.3 * salience_rank)
        # Units: split where beats are far apart or a long pause lies between them (and there is time to rest).
        groups: list[list[int]] = [[accepted[0]]]
        long_pauses = [(a, b) for a, b in prosody.pauses if b - a >= LONG_PAUSE_S]
        rest_needs = HOLD_S[1] + RETRACT_S[0] + PREP_S[0] + STROKE_S[1] * 1.6
        # A long run of beats is cut into units of a few beats (people change hands and gestures): once a unit is
        # full, beats are skipped until there is time to rest in between.
        limit = int(rng.integers(*UNIT_BEATS))
        for i in accepted[1:]:
            previous = groups[-1][-1]
            gap = beat_s[i] - beat_s[previous]
            paused = any(beat_s[previous] < a and b < beat_s[i] for a, b in long_pauses)
            if gap > rest_needs and (gap > UNIT_GAP_S or paused or len(groups[-1]) >= limit):
                groups.append([i])
                limit = int(rng.integers(*UNIT_BEATS))
            elif len(groups[-1]) < limit:
                groups[-1].append(i)
        units = [self._draw_unit(group, beat_s, amplitude_of, prosody, rng) for group in groups]
        for unit, following in itertools.pairwise(units):
            # Rest before the next unit's preparation: the grouping left room for at least the shortest retraction.
            last, first = unit.strokes[-1], following.strokes[0]
            room = first.beat_s - first.stroke_s - PREP_S[0] - last.beat_s - last.hold_s
            unit.retract_s = min(unit.retract_s, room)
        return units

    def _draw_unit(
        self,
        group: list[int],
        beat_s: np.ndarray,
        amplitude_of: dict[int, float],
        prosody: Prosody,
        rng: np.random.Generator,
    ) -> Unit:
        """Arms, shapes, timing and look of one unit's strokes."""
        mode = str(rng.choice(["right", "left", "both"], p=[0.4, 0.25, 0.35]))
        arms = _MODES[mode]
        pool = [shape for shape in self.shapes if shape.arms == arms]
        extracted = [shape for shape in self.extracted if shape.arms == arms]
        weights = np.array([shape.weight for shape in pool])
        weights /= weights.sum()
        primary = pool[int(rng.choice(len(pool), p=weights))]
        strokes: list[Stroke] = []
        sign = float(rng.choice([-1.0, 1.0]))
        for n, i in enumerate(group):
            if extracted and rng.random() < 0.5:
                shape = extracted[int(rng.integers(len(extracted)))]
            elif n > 0 and rng.random() < 0.55 and len(pool) > 1:
                # Another shape for this beat; the unit's primary shape keeps recurring, as in people's beats.
                others_weights = np.where([other is primary for other in pool], 0.0, weights)
                shape = pool[int(rng.choice(len(pool), p=others_weights / others_weights.sum()))]
            else:
                shape = primary
            # Fallbacks when this shape cannot be made safe: the smallest-motion ones (baton beats) come first.
            others = sorted((other for other in pool if other is not shape), key=lambda other: -other.weight)
            amplitude = amplitude_of[i] * float(rng.uniform(0.85, 1.1))
            stroke_s = float(rng.uniform(*STROKE_S)) * shape.stroke_scale
            if n > 0:
                # The next preparation must start >= 8 frames after the previous beat (see STROKE_S).
                room = beat_s[i] - beat_s[group[n - 1]] - STROKE_S[0]
                stroke_s = min(stroke_s, max(STROKE_S[0], room))
            nod = float(rng.uniform(0.05, 0.08) + 0.08 * amplitude) if amplitude > 0.55 and rng.random() < 0.6 else 0.0
            strokes.append(
                Stroke(
                    beat_s=float(beat_s[i]),
                    amplitude=float(min(amplitude, 1.0)),
                    shape=shape,
                    alternatives=others[:2],
                    stroke_s=stroke_s,
                    hold_s=float(rng.uniform(*HOLD_S)),
                    sweep_sign=sign,
                    rebound=float(rng.uniform(0.25, 0.4)),
                    relax_hold=0.0,
                    nod=nod,
                )
            )
            sign = -sign
        for a, b in itertools.pairwise(strokes):
            if any(a.beat_s < p0 and p1 < b.beat_s for p0, p1 in prosody.pauses):
                a.relax_hold = float(rng.uniform(0.3, 0.6))
        side = {"left": 1.0, "right": -1.0, "both": 0.0}[mode]
        return Unit(
            strokes=strokes,
            prep_s=float(rng.uniform(*PREP_S)),
            retract_s=float(rng.uniform(*RETRACT_S)),
            relax=float(rng.uniform(0.0, 1.0)),
            head_yaw=side * float(rng.uniform(0.03, 0.15)) + float(rng.uniform(-0.08, 0.08)),
            echo=float(rng.uniform(0.15, 0.3)) if mode != "both" and rng.random() < 0.6 else 0.0,
            rolling=len(strokes) >= LOOP_MIN_BEATS and rng.random() < LOOP_SHARE,
        )

    def _sway_knots(self, prosody: Prosody, rng: np.random.Generator) -> _Knots:
        """Torso sway (waist yaw) and lean every 1.2-2.5 s, larger where the speech is louder; home at both ends."""
        end_s = (prosody.frames - 1) / prosody.fps
        knots = _Knots(2)
        knots.add(0.0, np.zeros(2))
        t = float(rng.uniform(1.2, 2.5))
        while t < end_s - 1.2:
            frame = min(prosody.frames - 1, round(t * prosody.fps))
            lo, hi = max(0, frame - 30), frame + 30
            loud = float(prosody.loudness[lo:hi].mean())
            knots.add(t, np.array([rng.uniform(-0.05, 0.05) * (0.4 + loud), rng.uniform(0.0, 0.05) * loud]))
            t += float(rng.uniform(1.2, 2.5))
        if end_s > 0.0:
            knots.add(end_s, np.zeros(2))
        return knots

    # ------------------------------------------------------------------ trajectory

    def _pose(self, shape: GestureShape, rows: np.ndarray, amplitude: float, arm: int) -> np.ndarray:
        """Arm pose `rows[arm]` of `shape` scaled toward home by `amplitude`."""
        home = self._home_arms[arm]
        return home + amplitude * (rows[arm] - home)

    @staticmethod
    def _bounce(
        incoming: np.ndarray, back: np.ndarray, stroke: Stroke, outgoing: np.ndarray, outgoing_s: float
    ) -> np.ndarray:
        """Acceleration at the beat, back along the stroke's path: as sharp as `BOUNCE` allows, but no sharper than
        keeps the next segment (quintic Hermite, which moves a·T²·τ²(1-τ)³/2 off its straight line) from
        overshooting its target (a·T² <= 18 × the displacement along a) or bulging more than `MAX_BULGE_RAD`."""
        norm = float(np.linalg.norm(back))
        if norm < 1e-9:
            return np.zeros_like(back)
        direction = back / norm
        magnitude = BOUNCE * float(np.linalg.norm(incoming)) / stroke.stroke_s**2
        magnitude = min(magnitude, MAX_BULGE_RAD / (0.0173 * outgoing_s**2))
        along = float(outgoing @ direction)
        if along > 0.0:
            magnitude = min(magnitude, 18.0 * along / outgoing_s**2)
        return magnitude * direction

    def _rest(self, relax: float, arm: int) -> np.ndarray:
        offset = _RELAX if arm == 0 else _RELAX * _ARM_MIRROR
        return self._home_arms[arm] + relax * offset

    def _loop(self, unit: Unit, gains: list[float], arm: int) -> _Loop:
        """One arm's circles in a rolling unit: up toward the first shape's preparation pose and back down, with
        a sideways half (the shape's sweep, or a lateral one) so that the hand never stops."""
        shape = unit.strokes[0].shape
        up = shape.prep[arm] - shape.strike[arm]
        if np.linalg.norm(up) < 1e-6:
            up = 2.0 * shape.loop_u[arm]
        side = shape.sweep[arm] if np.linalg.norm(shape.sweep[arm]) > 1e-6 else _LATERAL * (_ARM_MIRROR if arm else 1.0)
        side = side - (side @ up) / max(float(up @ up), 1e-12) * up
        # A circle (equal, orthogonal axes), so the hand's speed follows the phase rate alone: one peak between
        # beats and its minimum on each beat.
        radius = LOOP_RADIUS * float(np.linalg.norm(up))
        return _Loop(
            arm=arm,
            beats_s=np.array([stroke.beat_s for stroke in unit.strokes]),
            amplitudes=np.array([stroke.amplitude * gains[arm] for stroke in unit.strokes]),
            up=radius * up / max(float(np.linalg.norm(up)), 1e-12),
            side=radius * side / max(float(np.linalg.norm(side)), 1e-12),
        )

    def _build(self, units: list[Unit], end_s: float) -> tuple[list[_Knots], list[_Knots], _Knots, _Knots, list[_Loop]]:
        """Knots of both arms (pose and sweep), head pitch and head yaw, and the rolling units' loops; sets every
        stroke's influence window."""
        loops: list[_Loop] = []
        arm_knots = [_Knots(7), _Knots(7)]
        sweep_knots = [_Knots(7), _Knots(7)]
        pitch, yaw = _Knots(1), _Knots(1)
        for arm in (0, 1):
            arm_knots[arm].add(0.0, self._home_arms[arm])
            sweep_knots[arm].add(0.0, np.zeros(7))
        pitch.add(0.0, np.zeros(1))
        yaw.add(0.0, np.zeros(1))
        rest = [self._home_arms[0], self._home_arms[1]]
        for unit in units:
            strokes = unit.strokes
            # The idle arm of a one-handed unit echoes the gesture, mirrored and small (gain `echo`), or rests.
            gains = [1.0 if active else unit.echo for active in strokes[0].shape.arms]
            moving = [gain > 0.0 for gain in gains]
            rolling = unit.rolls
            first_top = strokes[0].beat_s - strokes[0].stroke_s
            start = max(first_top - unit.prep_s, max(k.times[-1] for k in arm_knots) + 0.05)
            yaw.add(start, yaw.values[-1])
            for arm in (0, 1):
                if moving[arm]:
                    arm_knots[arm].add(start, rest[arm])
                    sweep_knots[arm].add(start, np.zeros(7))
            last = strokes[-1]
            finish = last.beat_s + last.hold_s + unit.retract_s
            for n, stroke in enumerate(strokes):
                shape = stroke.shape
                top = stroke.beat_s - stroke.stroke_s
                last_beat = n + 1 == len(strokes)
                rolls_on = rolling and not last_beat  # a rolling unit's loop carries the arm to the next beat
                next_top = None if last_beat else strokes[n + 1].beat_s - strokes[n + 1].stroke_s
                hold_at = stroke.beat_s + stroke.hold_s
                with_hold = last_beat or hold_at < next_top - 0.15
                for arm in (0, 1):
                    if not moving[arm]:
                        continue
                    a = stroke.amplitude * gains[arm]
                    prep = self._pose(shape, shape.prep, a, arm)
                    strike = self._pose(shape, shape.strike, a, arm)
                    if rolls_on:  # beat to beat through the strike poses; the loop layer adds the circles
                        if n == 0:
                            arm_knots[arm].add(top, prep)
                        arm_knots[arm].add(stroke.beat_s, strike)
                        continue
                    # The direction the stroke arrives in; the rebound heads back along it, part of the way.
                    incoming = strike - prep - np.pi * a * shape.arc[arm] + 2.0 * np.pi * a * shape.loop_w[arm]
                    size = max(float(np.linalg.norm(incoming)), 1e-9)
                    back = -incoming * min(1.0, max(float(np.linalg.norm(strike - prep)), 0.25 * a) / size)
                    # The sweep runs across the stroke (orthogonal to it, so the two never cancel) from the
                    # preparation stop to the hold stop: the hand still moves at the beat, a dip in speed.
                    sweep = a * shape.sweep[arm]
                    sweep = stroke.sweep_sign * (sweep - (sweep @ incoming) / size**2 * incoming)
                    if not rolling:
                        arm_knots[arm].add(top, prep)
                        sweep_knots[arm].add(top, sweep)
                    if with_hold:
                        hold = strike + stroke.rebound * back
                        target, target_at = hold + stroke.relax_hold * (self._rest(unit.relax, arm) - hold), hold_at
                    else:
                        nxt = strokes[n + 1]
                        next_prep = self._pose(nxt.shape, nxt.shape.prep, nxt.amplitude * gains[arm], arm)
                        target, target_at = next_prep, next_top
                    bounce = self._bounce(incoming, back, stroke, target - strike, target_at - stroke.beat_s)
                    bow = None if rolling else (a * shape.arc[arm], a * shape.loop_u[arm], a * shape.loop_w[arm])
                    arm_knots[arm].add(stroke.beat_s, strike, bounce, bow)
                    if with_hold:
                        arm_knots[arm].add(hold_at, target)
                        if not rolling:
                            sweep_knots[arm].add(hold_at, -sweep)
                if n == 0:
                    yaw.add(top, np.array([unit.head_yaw + stroke.amplitude * shape.head_yaw]))
                if stroke.nod > 0.0 and stroke.beat_s - 0.28 > pitch.times[-1]:
                    pitch.add(stroke.beat_s - 0.28, np.zeros(1))
                    pitch.add(stroke.beat_s, np.array([stroke.nod]))
                    pitch.add(stroke.beat_s + 0.35, np.zeros(1))
                # Every segment touching this stroke's knots: from the previous beat to the next preparation.
                after = finish if last_beat else strokes[n + 1].beat_s if rolling else next_top
                stroke.window = (strokes[n - 1].beat_s if n else start, after)
            if rolling:
                loops += [self._loop(unit, gains, arm) for arm in (0, 1) if moving[arm]]
            for arm in (0, 1):
                if moving[arm]:
                    rest[arm] = self._rest(unit.relax, arm)
                    arm_knots[arm].add(finish, rest[arm])
                    sweep_knots[arm].add(finish, np.zeros(7))
            yaw.add(finish, np.zeros(1) if unit.relax < 0.5 else yaw.values[-1] * 0.3)
        for arm in (0, 1):
            if arm_knots[arm].times[-1] < end_s:
                arm_knots[arm].add(end_s, self._home_arms[arm])
            if sweep_knots[arm].times[-1] < end_s:
                sweep_knots[arm].add(end_s, np.zeros(7))
        for knots in (pitch, yaw):
            if knots.times[-1] < end_s:
                knots.add(end_s, np.zeros(1))
        return arm_knots, sweep_knots, pitch, yaw, loops

    def _render(self, units: list[Unit], sway: _Knots, times: np.ndarray, calm: float) -> np.ndarray:
        end_s = float(times[-1]) if len(times) else 0.0
        q = np.tile(self.robot.home, (len(times), 1))
        if len(times) < 2:
            return q
        arm_knots, sweep_knots, pitch, yaw, loops = self._build(units, end_s)
        for arm, index in enumerate(self._arms):
            q[:, index] = arm_knots[arm].render(times) + sweep_knots[arm].render(times)
        for loop in loops:
            q[:, self._arms[loop.arm]] += loop.render(times)
        q[:, self._head[0]] += calm * yaw.render(times)[:, 0]
        q[:, self._head[1]] += calm * pitch.render(times)[:, 0]
        torso = calm * sway.render(times)
        q[:, self._sway] += torso[:, 0]
        q[:, self._lean] += torso[:, 1]
        return q.astype(np.float32).astype(np.float64)

    # ------------------------------------------------------------------ safety

    def _frame_faults(
        self, q: np.ndarray, frames: np.ndarray, clearance: np.ndarray, fps: float, cap: float
    ) -> np.ndarray:
        """Update `clearance` at `frames`; return the frames that break a limit, the speed bound or clearance."""
        for k in frames.tolist():
            clearance[k] = self._checker.min_clearance(q[k], distmax=cap)[0]
        bad = clearance < MIN_CLEARANCE_M
        bad |= np.any((q < self._lower - 1e-9) | (q > self._upper + 1e-9), axis=1)
        if len(q) > 1:
            fast = np.any(np.abs(np.diff(q, axis=0)) * fps > self._max_speed, axis=1)
            bad[1:] |= fast
            bad[:-1] |= fast
        return np.flatnonzero(bad)

    def _repair(
        self, units: list[Unit], sway: _Knots, clock: np.ndarray, fps: float, cap: float
    ) -> tuple[np.ndarray, int, float]:
        """Render at `clock` (each frame's motion-clock time), then shrink / reshape / drop the strokes over faulty
        frames until every frame is safe."""
        calm = 1.0
        q = self._render(units, sway, clock, calm)
        clearance = np.full(len(q), np.inf)
        faults = self._frame_faults(q, np.arange(len(q)), clearance, fps, cap)
        rounds = 0
        while len(faults):
            rounds += 1
            if rounds > MAX_REPAIR_ROUNDS:
                raise RuntimeError(f"gesture repair left {len(faults)} unsafe frames")  # home itself is unsafe
            fault_s = clock[faults]
            touched = False
            for unit in units:
                for stroke in list(unit.strokes):
                    lo, hi = stroke.window
                    if np.any((fault_s >= lo - 0.05) & (fault_s <= hi + 0.05)):
                        touched = True
                        self._weaken(unit, stroke)
            units[:] = [unit for unit in units if unit.strokes]
            if not touched:
                calm *= 0.5  # the fault lies outside every stroke: it is the torso or the head
            if rounds == MAX_REPAIR_ROUNDS:
                units.clear()  # last resort: home, with no sway
                calm = 0.0
            new_q = self._render(units, sway, clock, calm)
            changed = np.flatnonzero(np.any(new_q != q, axis=1))
            q = new_q
            faults = self._frame_faults(q, changed, clearance, fps, cap)
        return q, rounds, float(clearance.min(initial=cap))

    def _weaken(self, unit: Unit, stroke: Stroke) -> None:
        """Shrink a faulty stroke; below the minimum amplitude try its next shape; without one, drop it."""
        stroke.amplitude *= SHRINK
        if stroke.amplitude >= MIN_AMPLITUDE * SHRINK:
            return
        if stroke.alternatives:
            stroke.shape = stroke.alternatives.pop(0)
            stroke.amplitude = 0.6
            return
        unit.strokes.remove(stroke)

    # ------------------------------------------------------------------ shapes from real motion

    def _extract_shapes(self, clips: Sequence[MotionClip], limit: int = 64) -> list[GestureShape]:
        """Strokes cut from retargeted clips — the pose 0.3 s before an arm speed minimum → the pose at it — each
        also mirrored onto the other arm(s); at most `limit` strokes (evenly spread), only ones that pass the
        safety checks at both ends."""
        found: list[GestureShape] = []
        names = self.robot.joint_names
        for clip in clips:
            if tuple(clip.joint_names) != names:
                raise ValueError(f"clip {clip.source!r}: joints differ from robot.yaml's order")
            q = np.asarray(clip.q, dtype=np.float64)
            lead = max(1, round(0.3 * clip.fps))
            for arm, index in enumerate(self._arms):
                speed = np.linalg.norm(np.diff(q[:, index], axis=0), axis=1) * clip.fps
                for k in argrelextrema(speed, np.less, order=max(1, round(0.2 * clip.fps)))[0].tolist():
                    if k >= lead and speed[k - lead : k].max() >= 0.8:  # rad/s: a stroke came before it
                        shape = self._shape_from_segment(
                            q, k - lead, k, arm, f"{clip.source or 'clip'}@{k / clip.fps:.2f}"
                        )
                        if shape is not None:
                            found.append(shape)
        if len(found) > limit:
            found = [found[i] for i in np.linspace(0, len(found) - 1, limit).round().astype(int)]
        return [variant for shape in found for variant in (shape, mirrored(shape)) if self._safe_shape(variant)]

    def _shape_from_segment(self, q: np.ndarray, start: int, beat: int, arm: int, name: str) -> GestureShape | None:
        """The segment as a shape of this arm, or of both when the other arm moves at least half as much (then
        only from the arm that moves more, so a two-handed stroke is taken once)."""
        prep = np.stack([q[start, index] for index in self._arms])
        strike = np.stack([q[beat, index] for index in self._arms])
        moved = np.linalg.norm(strike - prep, axis=1)
        if moved[arm] < 0.15:
            return None
        both = moved[1 - arm] >= 0.5 * moved[arm]
        if both and moved[1 - arm] > moved[arm]:
            return None
        zeros = np.zeros((2, 7))
        arms = (True, True) if both else (arm == 0, arm == 1)
        return GestureShape(name, arms, prep, strike, zeros, zeros, zeros, zeros)

    def _safe_shape(self, shape: GestureShape) -> bool:
        """Both ends of the stroke inside the margins and clear of self-collision."""
        for rows in (shape.prep, shape.strike):
            pose = self.robot.home.copy()
            for arm, index in enumerate(self._arms):
                if shape.arms[arm]:
                    pose[index] = rows[arm]
            if np.any((pose < self._lower) | (pose > self._upper)):
                return False
            if self._checker.min_clearance(pose, distmax=MIN_CLEARANCE_M)[0] < MIN_CLEARANCE_M:
                return False
        return True
