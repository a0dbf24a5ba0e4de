"""Motion beats and the metrics that score them against audio onsets: BC, BeatAlign and beat-timing diagnostics.

Works on any (T, J, 3) positions (robot FK or human joints). BC and BeatAlign follow their reference code
(each function names it and its constants); the diagnostics use frame-to-frame speeds ``‖p[t+1] − p[t]‖ · fps``
(m/s) with sample t at the midpoint ``(t + 0.5) / fps``. Onsets after the motion's last frame are dropped,
since no motion beat can answer them. A clip without onsets has no BC / BeatAlign (NaN) and is left out of
the means.

Not in the paper: `onset_speed_dip`, whether the motion slows right at the onsets (what BeatAlign rewards);
`seam_beat_share`, whether beats follow RHPC's commit clock; `beat_rate` and `hold_share`: how many beats any
audio's onsets can find, and how much of the time the motion holds still (the corpus's GT holds, so its beats
are sparse and a shuffled track misses them).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.signal import argrelextrema, find_peaks

# BC (BEAT / EMAGE / GestureLSM `alignment`): σ = 0.3 s; beats are speed minima of order 7 above 0.3 × mean speed.
BC_SIGMA_S = 0.3
BC_ORDER = 7
BC_SPEED_THRESHOLD = 0.3
# A body whose mean speed is below this is still (it moves only by numerical noise): no beats.
STILL_SPEED_M_S = 1e-3
# BeatAlign (AIST++ / Bailando `calc_ba_score`): the joint-mean speed smoothed by a 5-frame Gaussian, σ = 3 frames.
BEAT_ALIGN_SMOOTHING_FRAMES = 5.0
BEAT_ALIGN_SIGMA_FRAMES = 3.0
# The diagnostics' beats: minima of the unsmoothed joint-mean speed at least 0.25 s apart (a seam's slow step shows).
DIAGNOSTIC_BEAT_GAP_S = 0.25

# Onset dip: speed samples just after vs just before each onset (the corpus's onset clock slows ~50 ms after one).
ONSET_DIP_AFTER_FRAMES = (1, 2)
ONSET_DIP_BEFORE_FRAMES = (-3, -1)
# Hold: a speed sample below this share of the clip's mean speed.
HOLD_SPEED_SHARE = 0.2


def _checked(positions: np.ndarray) -> np.ndarray:
    positions = np.asarray(positions, dtype=np.float64)
    if positions.ndim != 3 or positions.shape[2] != 3 or len(positions) < 2:
        raise ValueError(f"positions must be T × J × 3 with T >= 2, got {positions.shape}")
    return positions


def frame_speeds(positions: np.ndarray, fps: float) -> np.ndarray:
    """Frame-to-frame speed (T-1, J) in m/s; sample t sits at (t + 0.5) / fps."""
    return np.linalg.norm(np.diff(_checked(positions), axis=0), axis=2) * fps


def _onsets_in_motion(onset_times: np.ndarray, frames: int, fps: float) -> np.ndarray:
    onsets = np.asarray(onset_times, dtype=np.float64).ravel()
    return onsets[(onsets >= 0.0) & (onsets <= (frames - 1) / fps)]


def _coverage(onsets: np.ndarray, beats: np.ndarray, sigma_s: float) -> float:
    """Mean over onsets of exp(−d² / 2σ²), d = distance to the nearest motion beat; 0 without beats."""
    if len(beats) == 0:
        return 0.0
    distance = np.abs(onsets[:, None] - beats[None, :]).min(axis=1)
    return float(np.exp(-(distance**2) / (2.0 * sigma_s**2)).mean())


def bc_beats(positions: np.ndarray, fps: float) -> list[np.ndarray]:
    """Each joint's BC motion beats (s), by the reference ``alignment.load_pose``.

    Velocity by central differences, ``(p[t+1] − p[t−1]) · fps / 2`` (forward and backward at the ends), so
    speed sample t sits at frame t, ``t / fps`` s. A beat is a speed minimum of order 7
    (``argrelextrema(np.less, order=7)``) whose normalized speed exceeds 0.3. The reference normalizes by each
    joint's mean speed over its training corpus; no corpus is at hand here, so each joint's mean speed over
    the clip itself is used: a beat is a slow-down, not a hold. A still joint has no beats.
    """
    speeds = np.linalg.norm(np.gradient(_checked(positions), axis=0), axis=2) * fps
    beats = []
    for speed in speeds.T:
        mean_speed = speed.mean()
        if mean_speed < STILL_SPEED_M_S:
            beats.append(np.zeros(0))
            continue
        minima = argrelextrema(speed, np.less, order=BC_ORDER)[0]
        beats.append(minima[speed[minima] / mean_speed > BC_SPEED_THRESHOLD] / fps)
    return beats


def beat_consistency(positions: np.ndarray, fps: float, onset_times: np.ndarray) -> float:
    """BC: per-joint Gaussian (σ = 0.3 s) coverage of the audio onsets by motion beats, averaged over joints.

    The reference code BEAT, EMAGE and GestureLSM report BC with (``utils/metric.py``, ``alignment``:
    ``load_pose`` for the beats, see `bc_beats`; ``GAHR`` and ``calculate_align`` for the score): per joint,
    the mean over audio onsets of exp(−d² / 2σ²), d the distance to the joint's nearest motion beat; a joint
    without beats, a still one included, scores 0 and still counts in the average. NaN when no onset falls
    within the motion (the reference would divide by zero).
    """
    onsets = _onsets_in_motion(onset_times, len(positions), fps)
    if len(onsets) == 0:
        return math.nan
    return float(np.mean([_coverage(onsets, beats, BC_SIGMA_S) for beats in bc_beats(positions, fps)]))


def beat_align_beats(positions: np.ndarray, fps: float) -> np.ndarray:
    """BeatAlign's motion beats (s): local minima of the smoothed joint-mean speed.

    As the AIST++ / Bailando reference (``calc_db``): u_t = mean_j ‖p[t+1,j] − p[t,j]‖, smoothed by a Gaussian
    of σ = 5 frames (``scipy.ndimage.gaussian_filter``, reflected edges), beats at ``argrelextrema(u, np.less)``;
    sample t is frame t (``t / fps`` s), as there.
    """
    speed = np.linalg.norm(np.diff(_checked(positions), axis=0), axis=2).mean(axis=1)
    smoothed = gaussian_filter1d(speed, BEAT_ALIGN_SMOOTHING_FRAMES)
    return argrelextrema(smoothed, np.less)[0] / fps


def beat_align(positions: np.ndarray, fps: float, onset_times: np.ndarray) -> float:
    """BeatAlign: Gaussian (σ = 3 frames) coverage of the audio onsets by `beat_align_beats`.

    The Beat Align Score of AIST++ (Li et al. 2021) as its reference code computes it (Bailando
    ``calc_ba_score``: the mean over audio beats of exp(−d² / 2·3²), d in frames to the nearest motion beat),
    with librosa's onsets as the audio beats. 0 when the motion has no beats (a still clip); NaN when no onset
    falls within the motion.
    """
    onsets = _onsets_in_motion(onset_times, len(positions), fps)
    if len(onsets) == 0:
        return math.nan
    return _coverage(onsets, beat_align_beats(positions, fps), BEAT_ALIGN_SIGMA_FRAMES / fps)


def _diagnostic_beats(positions: np.ndarray, fps: float) -> np.ndarray:
    """Speed-sample indices of the unsmoothed joint-mean speed's minima, >= 0.25 s apart (the deeper one wins)."""
    speed = frame_speeds(positions, fps).mean(axis=1)
    beats, _ = find_peaks(-speed, distance=max(1, math.ceil(DIAGNOSTIC_BEAT_GAP_S * fps - 1e-9)))
    return beats


def seam_beat_share(positions: np.ndarray, fps: float, commit_frames: int = 15, offset: int = 0) -> float:
    """Share of the joint-mean speed's minima (>= 0.25 s apart) on a commit seam (streaming; not in the paper).

    A beat is on the seam before frame b when its speed sample is b − 2, b − 1 (the step across the
    seam) or b: 3 of every `commit_frames` samples, so motion that ignores the commit clock scores
    ~3 / commit_frames (0.2 at 15), and a model whose every window starts slow scores far more — beats
    that follow the RHPC clock, not the audio. NaN without beats.
    """
    beats = _diagnostic_beats(positions, fps)
    if len(beats) == 0:
        return math.nan
    phase = (beats + 1 - offset) % commit_frames  # 0: the step across the seam
    return float(np.isin(phase, (commit_frames - 1, 0, 1)).mean())


def beat_rate(positions: np.ndarray, fps: float) -> float:
    """The diagnostics' beats per second: the more there are, the more onsets of any audio they cover."""
    return len(_diagnostic_beats(positions, fps)) * fps / (len(positions) - 1)


def hold_share(positions: np.ndarray, fps: float) -> float:
    """Share of speed samples below `HOLD_SPEED_SHARE` of the clip's mean joint speed; NaN for a still clip.

    A hold is flat, so it has hardly any speed minima; motion that never holds has beats all along.
    """
    speed = frame_speeds(positions, fps).mean(axis=1)
    if speed.mean() < STILL_SPEED_M_S:
        return math.nan
    return float(np.mean(speed < HOLD_SPEED_SHARE * speed.mean()))


def onset_speed_dip(positions: np.ndarray, fps: float, onset_times: np.ndarray) -> float:
    """Mean joint speed just after the audio onsets minus just before them, over the clip's mean speed.

    A diagnostic beside BeatAlign, which rewards a speed minimum near each onset: negative when the
    motion slows at onsets (the corpus's GT: ~ −0.17), ~0 when it ignores them (any motion on other
    speech). Speed sample k sits at (k + 0.5) / fps, so an onset at τ is sample round(τ · fps − 0.5);
    lags −3…−1 are "before", +1…+2 "after". NaN when no onset has all its samples inside the clip,
    or the clip does not move.
    """
    speed = frame_speeds(positions, fps).mean(axis=1)
    if speed.mean() < STILL_SPEED_M_S:
        return math.nan
    speed = speed / speed.mean()
    before = np.arange(ONSET_DIP_BEFORE_FRAMES[0], ONSET_DIP_BEFORE_FRAMES[1] + 1)
    after = np.arange(ONSET_DIP_AFTER_FRAMES[0], ONSET_DIP_AFTER_FRAMES[1] + 1)
    centres = np.round(np.asarray(onset_times, dtype=np.float64) * fps - 0.5).astype(int)
    centres = centres[(centres + before[0] >= 0) & (centres + after[-1] < len(speed))]
    if len(centres) == 0:
        return math.nan
    return float(speed[centres[:, None] + after].mean() - speed[centres[:, None] + before].mean())
