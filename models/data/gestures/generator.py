"""`ProceduralGestureGenerator`: audio → S1 joint trajectory, through prosody, planning, rendering and repair.

It picks beats from the salience peaks, groups them into units and draws every unit's and stroke's look from one
seeded generator (`plan`); builds the knots and loops of both arms, head nods and turns, and torso sway; renders
them on the motion clock; and repairs the result until every frame is safe. `shapes_from` seeds the shape
library with strokes cut from real (retargeted) motion.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from scipy.ndimage import uniform_filter1d
from scipy.signal import argrelextrema

from mira_common.blend import min_jerk
from mira_common.robot import RobotDescription
from models.data.gestures.prosody import PEAK_LEAD_S, Prosody, analyse_prosody
from models.data.gestures.safety import SafetyBounds, repair_until_safe
from models.data.gestures.shapes import ARM_MIRROR, LATERAL, GestureShape, mirrored, parametric_shapes
from models.data.gestures.strokes import LOOP_MIN_BEATS, MIN_AMPLITUDE, GestureTrack, Stroke, Unit
from models.data.gestures.style import DRIFT_AXES, READY_OFFSET, GestureStyle
from models.data.gestures.trajectory import Drift, Knots, Loop
from models.data.motion_file import MotionClip
from models.rosco.features import AudioFeatureConfig

LONG_PAUSE_S = 0.7  # a pause at least this long ends a gesture unit (full rest when there is time)
UNIT_GAP_S = 1.6  # beats further apart than this belong to different gesture units
UNIT_BEATS = (4, 10)  # a unit holds at most this many beats (drawn per unit, upper bound exclusive)
STROKE_S = (0.27, 0.4)  # stroke duration: >= 8 frames, so the preparation stop is outside BC's ±7-frame window
PREP_S = (0.35, 0.6)  # rest -> preparation pose
RETRACT_S = (0.45, 0.8)  # hold -> rest
BOUNCE = 8.0  # beat acceleration × stroke duration² / stroke length: how V-shaped the speed is at the beat
MAX_BULGE_RAD = 0.15  # how far that acceleration may push the next segment off its straight line
LOOP_SHARE = 0.5  # of units with >= LOOP_MIN_BEATS beats, the share that roll (one loop per beat) instead
LOOP_RADIUS = 0.35  # circle radius / the shape's prep-to-strike distance (joint space)
DRIFT_SMOOTHING_S = 0.5  # the drift's envelope: the speech mask averaged twice over this (a smooth ramp)

_MODES = {"left": (True, False), "right": (False, True), "both": (True, True)}
_RELAX = np.array([-0.05, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0])  # left-arm offset of a relaxed rest (elbow a bit bent)


class ProceduralGestureGenerator:
    """Audio → S1 joint trajectory (T, nq) with T = the feature frame count; deterministic given (audio, seed).

    `shapes_from`: retargeted clips (e.g. BEAT) whose short segments around arm speed minima become extra
    joint-space shapes, chosen half of the time — real motion seeds the corpus without being shipped with it.
    `style`: how lively the motion is (beat density, holds, amplitude, rest pose, drift).
    """

    def __init__(
        self,
        robot: RobotDescription,
        seed: int = 0,
        shapes_from: Sequence[MotionClip] = (),
        config: AudioFeatureConfig | None = None,
        style: GestureStyle | None = None,
    ) -> None:
        self.robot = robot
        self.seed = seed
        self.config = config or AudioFeatureConfig()
        self.style = style or GestureStyle()
        self._safety = SafetyBounds(robot)
        self._left = np.asarray(robot.groups["left_arm"])
        self._right = np.asarray(robot.groups["right_arm"])
        self._arms = (self._left, self._right)
        self._head = np.asarray(robot.groups["head"])
        torso = {name: i for i, name in enumerate(robot.joint_names)}
        self._sway = torso["astribot_torso_joint_4"]
        self._lean = torso["astribot_torso_joint_3"]
        home = robot.home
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
        min_gap_s = float(rng.uniform(*self.style.beat_gap_s))
        prosody = analyse_prosody(np.asarray(audio_16k, dtype=np.float32), config, min_gap_s)
        times = np.arange(prosody.frames) / fps
        units = self._plan_units(prosody, rng, min_gap_s)
        sway = self._sway_knots(prosody, rng)
        clock = prosody.motion_clock(times)
        beats = np.array([stroke.beat_s for unit in units for stroke in unit.strokes])
        drifts = self._drifts(prosody, rng, clock, beats)

        def render(units: list[Unit], calm: float) -> np.ndarray:
            return self._render(units, sway, drifts, clock, calm)

        q, rounds, clearance = repair_until_safe(units, render, clock, self._safety, fps, clearance_cap_m)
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
        hold_s = self.style.hold_s
        latest = end_s - hold_s[1] - RETRACT_S[1]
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
        rest_needs = hold_s[1] + RETRACT_S[0] + PREP_S[0] + STROKE_S[1] * 1.6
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
            amplitude = amplitude_of[i] * float(rng.uniform(0.85, 1.1)) * self.style.amplitude_gain
            stroke_s = float(rng.uniform(*STROKE_S)) * shape.stroke_scale
            if n > 0:
                # The next preparation must start >= 8 frames after the previous beat (see STROKE_S).
                room = beat_s[i] - beat_s[group[n - 1]] - STROKE_S[0]
                stroke_s = min(stroke_s, max(STROKE_S[0], room))
            nod = float(rng.uniform(0.05, 0.08) + 0.08 * amplitude) if amplitude > 0.55 and rng.random() < 0.6 else 0.0
            strokes.append(
                Stroke(
                    beat_s=float(beat_s[i]),
                    amplitude=float(min(amplitude, self.style.amplitude_gain)),
                    shape=shape,
                    alternatives=others[:2],
                    stroke_s=stroke_s,
                    hold_s=float(rng.uniform(*self.style.hold_s)),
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

    def _sway_knots(self, prosody: Prosody, rng: np.random.Generator) -> Knots:
        """Torso sway (waist yaw) and lean every 1.2-2.5 s, larger where the speech is louder; home at both ends."""
        end_s = (prosody.frames - 1) / prosody.fps
        knots = Knots(2)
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

    def _drifts(self, prosody: Prosody, rng: np.random.Generator, clock: np.ndarray, beats: np.ndarray) -> list[Drift]:
        """Each arm's drift (`GestureStyle.drift_rad`), while there is speech; none when the style has none.

        The drift slows at every planned beat (`GestureStyle.beat_drift`, over `beat_slowdown_s`): a drift at
        constant speed would hide the stroke's speed minimum at its beat and add minima wherever its velocity
        cancels a stroke's; slowed there, the hands' slowest moments stay on the speech's beats (not stopped:
        BC's motion beats are minima of a moving hand, above 0.3 × its mean speed)."""
        if self.style.drift_rad == 0.0:
            return []
        size = max(1, round(DRIFT_SMOOTHING_S * prosody.fps))
        # Full in speech, `pause_drift` in its pauses, none before the first word and after the last.
        spoken = np.flatnonzero(prosody.speech)
        level = np.zeros(prosody.frames)
        if len(spoken):
            level[spoken[0] : spoken[-1] + 1] = self.style.pause_drift
        level[prosody.speech] = 1.0
        envelope = uniform_filter1d(uniform_filter1d(level, size, mode="constant"), size, mode="constant")
        # Faded in and out over the clip's first and last `size` frames, so that it starts and ends at home.
        frame = np.arange(prosody.frames)
        envelope *= min_jerk(np.clip(np.minimum(frame, prosody.frames - 1 - frame) / size, 0.0, 1.0))
        if len(beats):
            nearest = np.abs(clock[:, None] - beats[None, :]).min(axis=1)  # motion-clock seconds to the closest beat
            slowdown = 1.0 - min_jerk(np.clip(nearest / self.style.beat_slowdown_s, 0.0, 1.0))
            envelope *= 1.0 - (1.0 - self.style.beat_drift) * slowdown
        u, v = self.style.drift_rad * DRIFT_AXES
        return [
            Drift(
                u=u if arm == 0 else u * ARM_MIRROR,
                v=v if arm == 0 else v * ARM_MIRROR,
                frequency_hz=float(rng.uniform(*self.style.drift_hz)),
                phase=float(rng.uniform(0.0, 2.0 * np.pi)),
                envelope=envelope,
            )
            for arm in (0, 1)
        ]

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
        """The rest after a unit: the style's ready pose (or home), a bit relaxed."""
        offset = self.style.ready * READY_OFFSET + relax * _RELAX
        return self._home_arms[arm] + (offset if arm == 0 else offset * ARM_MIRROR)

    def _loop(self, unit: Unit, gains: list[float], arm: int) -> Loop:
        """One arm's circles in a rolling unit: up toward the first shape's preparation pose and back down, with
        a sideways half (the shape's sweep, or a lateral one) so that the hand never stops."""
        shape = unit.strokes[0].shape
        up = shape.prep[arm] - shape.strike[arm]
        if np.linalg.norm(up) < 1e-6:
            up = 2.0 * shape.loop_u[arm]
        side = shape.sweep[arm] if np.linalg.norm(shape.sweep[arm]) > 1e-6 else LATERAL * (ARM_MIRROR if arm else 1.0)
        side = side - (side @ up) / max(float(up @ up), 1e-12) * up
        # A circle (equal, orthogonal axes), so the hand's speed follows the phase rate alone: one peak between
        # beats and its minimum on each beat.
        radius = LOOP_RADIUS * float(np.linalg.norm(up))
        return Loop(
            arm=arm,
            beats_s=np.array([stroke.beat_s for stroke in unit.strokes]),
            amplitudes=np.array([stroke.amplitude * gains[arm] for stroke in unit.strokes]),
            up=radius * up / max(float(np.linalg.norm(up)), 1e-12),
            side=radius * side / max(float(np.linalg.norm(side)), 1e-12),
        )

    def _build(self, units: list[Unit], end_s: float) -> tuple[list[Knots], list[Knots], Knots, Knots, list[Loop]]:
        """Knots of both arms (pose and sweep), head pitch and head yaw, and the rolling units' loops; sets every
        stroke's influence window."""
        loops: list[Loop] = []
        arm_knots = [Knots(7), Knots(7)]
        sweep_knots = [Knots(7), Knots(7)]
        pitch, yaw = Knots(1), Knots(1)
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

    def _render(
        self, units: list[Unit], sway: Knots, drifts: list[Drift], times: np.ndarray, calm: float
    ) -> np.ndarray:
        end_s = float(times[-1]) if len(times) else 0.0
        q = np.tile(self.robot.home, (len(times), 1))
        if len(times) < 2:
            return q
        arm_knots, sweep_knots, pitch, yaw, loops = self._build(units, end_s)
        for arm, index in enumerate(self._arms):
            q[:, index] = arm_knots[arm].render(times) + sweep_knots[arm].render(times)
        for loop in loops:
            q[:, self._arms[loop.arm]] += loop.render(times)
        for arm, drift in enumerate(drifts):
            q[:, self._arms[arm]] += calm * drift.render(times)
        q[:, self._head[0]] += calm * yaw.render(times)[:, 0]
        q[:, self._head[1]] += calm * pitch.render(times)[:, 0]
        torso = calm * sway.render(times)
        q[:, self._sway] += torso[:, 0]
        q[:, self._lean] += torso[:, 1]
        return q.astype(np.float32).astype(np.float64)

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
            if not self._safety.pose_is_safe(pose):
                return False
        return True
