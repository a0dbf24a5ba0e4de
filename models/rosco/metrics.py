"""Motion-quality metrics of the paper's Table 2 (section 5.2), computed from robot FK positions.

Every metric starts from joint trajectories `q` (T × nq, `robot.yaml` order) replayed kinematically in
the S1's MuJoCo model; nothing is stepped. The definitions follow section 5.2; where the paper leaves a
detail open, the choice is stated at the function that makes it and used everywhere:

* Positions are those of the `robot.yaml` tracked bodies (the paper's "selected joints"), expressed in
  the chassis frame. The chassis is fixed, so speeds equal world-frame speeds.
* Speeds are forward differences ``‖p[t+1] − p[t]‖ · fps`` (m/s), the paper's frame-to-frame speed; the
  sample for frames t, t+1 is placed at their midpoint, ``(t + 0.5) / fps`` s.
* Audio onsets come from a self-contained spectral-flux detector (`audio_onsets`); onsets after the
  motion's last frame are dropped, since no motion beat can answer them. A clip without onsets has no
  BC / BeatAlign (NaN) and is left out of the means.
* `chunk_boundary_smoothness` is not in the paper: it checks RHPC's commit seams for streaming; nor is
  `mean_acceleration`, the jitter a sampler leaves (it also makes speed minima, i.e. beats, everywhere),
  nor `onset_speed_dip`, whether the motion slows right at the onsets (what BeatAlign rewards), nor
  `beat_rate` and `hold_share`: how many beats any audio's onsets can find, and how much of the time
  the motion holds still (the corpus's GT holds, so its beats are sparse and a shuffled track misses them).
"""

from __future__ import annotations

import mira_common  # noqa: F401  (first: it sets MuJoCo's GL backend and BLAS threads before they load)

# isort: split

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from scipy.ndimage import maximum_filter1d, uniform_filter1d
from scipy.signal import argrelextrema, find_peaks

from mira_common.robot import load_robot
from models.data.motion_file import AUDIO_RATE_HZ, MotionClip

ROOT_BODY = "chassis_base"

# BC (paper 5.2, after GestureLSM): local speed minima of order 7, kept above 0.3 of the joint's mean speed.
BC_SIGMA_S = 0.3
BC_ORDER = 7
BC_SPEED_THRESHOLD = 0.3
# A body whose mean speed is below this is still (it moves only by numerical noise): no beats.
STILL_SPEED_M_S = 1e-3
# BeatAlign (paper 5.2, after OMG): minima of the joint-mean speed at least 0.25 s apart, σ = 3 frames.
BEAT_ALIGN_MIN_GAP_S = 0.25
BEAT_ALIGN_SIGMA_FRAMES = 3.0
# FID-G: pairs are truncated to their common duration and resampled to ROSCO's 30 fps.
FID_RATE_HZ = 30.0

# Onset dip: speed samples just after vs just before each onset (the corpus's onset clock slows ~50 ms after one).
ONSET_DIP_AFTER_FRAMES = (1, 2)
ONSET_DIP_BEFORE_FRAMES = (-3, -1)
# Hold: a speed sample below this share of the clip's mean speed.
HOLD_SPEED_SHARE = 0.2

# Onset detector: 32 ms Hann frames every 10 ms; peak-picking windows as librosa's `onset_detect`.
ONSET_WINDOW_S = 0.032
ONSET_HOP_S = 0.010
ONSET_TOP_DB = 80.0
ONSET_MAX_S = 0.03
ONSET_AVG_S = 0.10
ONSET_DELTA = 0.07
ONSET_WAIT_S = 0.03


@dataclass(frozen=True)
class _Robot:
    model: mujoco.MjModel
    root: int
    bodies: np.ndarray
    robot_body: np.ndarray
    self_pairs: frozenset[tuple[int, int]]


@functools.cache
def _robot() -> _Robot:
    """The S1 model with the ids the metrics need, compiled once per process."""
    description = load_robot()
    model = description.load_model()

    def body_id(name: str) -> int:
        index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if index < 0:
            raise ValueError(f"body {name!r} is not in {description.mjcf_path}")
        return index

    def geom_id(name: str) -> int:
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)

    root = body_id(ROOT_BODY)
    pairs = frozenset(
        (min(geom_id(a), geom_id(b)), max(geom_id(a), geom_id(b))) for a, b in description.collision_pairs
    )
    return _Robot(
        model=model,
        root=root,
        bodies=np.array([body_id(name) for name in description.tracked_bodies]),
        robot_body=model.body_rootid == model.body_rootid[root],
        self_pairs=pairs,
    )


def _as_q(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    nq = _robot().model.nq
    if q.ndim != 2 or q.shape[1] != nq or len(q) == 0:
        raise ValueError(f"q must be T × {nq} with T >= 1, got {q.shape}")
    return q


def robot_positions(q: np.ndarray) -> np.ndarray:
    """FK positions (T, tracked bodies, 3) in the chassis frame: what every metric is computed from."""
    robot = _robot()
    data = mujoco.MjData(robot.model)
    q = _as_q(q)
    out = np.empty((len(q), len(robot.bodies), 3))
    for t, frame in enumerate(q):
        data.qpos[:] = frame
        # mj_kinematics gives the same body positions as mj_forward without the dynamics stages.
        mujoco.mj_kinematics(robot.model, data)
        rotation = data.xmat[robot.root].reshape(3, 3)
        out[t] = (data.xpos[robot.bodies] - data.xpos[robot.root]) @ rotation
    return out


def audio_onsets(audio: np.ndarray, sample_rate: int = AUDIO_RATE_HZ) -> np.ndarray:
    """Onset times (s) of `audio`: a spectral-flux envelope with librosa-style peak picking.

    Why this method: librosa's `onset_detect` (what the BC reference code uses) does the same, and
    librosa is not a dependency. Frames (32 ms Hann, every 10 ms) lie wholly inside the signal, since
    padded edges would read as onsets; each is timed at its centre, which puts a click within one hop
    of its true time. Their log power (linear-frequency bins rather than librosa's mel bands) is
    clipped `ONSET_TOP_DB` below the loudest bin; the envelope is the mean over bins of the positive
    change from the previous frame, scaled to [0, 1]. Frame n is an onset when it is the maximum
    within ±30 ms (librosa looks only backwards), exceeds the mean within ±100 ms by 0.07, and comes
    ≥ 30 ms after the previous onset.
    """
    x = np.asarray(audio, dtype=np.float64).ravel()
    window = round(ONSET_WINDOW_S * sample_rate)
    hop = round(ONSET_HOP_S * sample_rate)
    if len(x) < window:
        return np.zeros(0)
    frames = np.lib.stride_tricks.sliding_window_view(x, window)[::hop] * np.hanning(window)
    power_db = 10.0 * np.log10(np.maximum(np.abs(np.fft.rfft(frames, axis=1)) ** 2, 1e-10))
    power_db = np.maximum(power_db, power_db.max() - ONSET_TOP_DB)
    envelope = np.concatenate([[0.0], np.maximum(np.diff(power_db, axis=0), 0.0).mean(axis=1)])
    envelope -= envelope.min()
    if envelope.max() <= 0.0:
        return np.zeros(0)
    envelope /= envelope.max()
    frame_rate = sample_rate / hop
    local_max = maximum_filter1d(envelope, 2 * round(ONSET_MAX_S * frame_rate) + 1, mode="constant")
    local_mean = uniform_filter1d(envelope, 2 * round(ONSET_AVG_S * frame_rate) + 1, mode="constant")
    candidates = np.flatnonzero((envelope == local_max) & (envelope >= local_mean + ONSET_DELTA))
    wait = round(ONSET_WAIT_S * frame_rate)
    onsets: list[int] = []
    for n in candidates.tolist():
        if not onsets or n - onsets[-1] >= wait:
            onsets.append(n)
    return (np.asarray(onsets, dtype=np.float64) * hop + window / 2) / sample_rate


def _speeds(positions: np.ndarray, fps: float) -> np.ndarray:
    """Frame-to-frame speed (T-1, J) in m/s; sample t sits at (t + 0.5) / fps."""
    positions = np.asarray(positions, dtype=np.float64)
    if positions.ndim != 3 or positions.shape[2] != 3 or len(positions) < 2:
        raise ValueError(f"positions must be T × J × 3 with T >= 2, got {positions.shape}")
    return np.linalg.norm(np.diff(positions, axis=0), axis=2) * fps


def _onsets_in_motion(onset_times: np.ndarray, frames: int, fps: float) -> np.ndarray:
    onsets = np.asarray(onset_times, dtype=np.float64).ravel()
    return onsets[(onsets >= 0.0) & (onsets <= (frames - 1) / fps)]


def _coverage(onsets: np.ndarray, beats: np.ndarray, sigma_s: float) -> float:
    """Mean over onsets of exp(−d² / 2σ²), d = distance to the nearest motion beat; 0 without beats."""
    if len(beats) == 0:
        return 0.0
    distance = np.abs(onsets[:, None] - beats[None, :]).min(axis=1)
    return float(np.exp(-(distance**2) / (2.0 * sigma_s**2)).mean())


def beat_consistency(positions: np.ndarray, fps: float, onset_times: np.ndarray) -> float:
    """BC (paper 5.2): per-joint Gaussian (σ = 0.3 s) coverage of the audio onsets by motion beats, averaged.

    Works on any (T, J, 3) positions (robot FK or human joints). A joint's beats are its speed minima
    of order 7 (`argrelextrema(np.less, order=7)`) whose normalized speed is above 0.3. The paper does
    not say what normalizes the speed; its BC reference code (BEAT / EMAGE / GestureLSM `alignment`)
    divides by each joint's mean speed over the training corpus. No corpus is at hand here, so each
    joint's mean speed over the clip itself is used: a beat is a slow-down, not a hold (a stop at
    speed 0 is no beat). A joint without beats, a still one included, scores 0 and still counts in
    the average, as in the reference code. NaN when no onset falls within the motion.
    """
    speeds = _speeds(positions, fps)
    onsets = _onsets_in_motion(onset_times, len(positions), fps)
    if len(onsets) == 0:
        return math.nan
    scores = []
    for speed in speeds.T:
        mean_speed = speed.mean()
        if mean_speed < STILL_SPEED_M_S:
            scores.append(0.0)
            continue
        minima = argrelextrema(speed, np.less, order=BC_ORDER)[0]
        beats = minima[speed[minima] / mean_speed > BC_SPEED_THRESHOLD]
        scores.append(_coverage(onsets, (beats + 0.5) / fps, BC_SIGMA_S))
    return float(np.mean(scores))


def beat_align(positions: np.ndarray, fps: float, onset_times: np.ndarray) -> float:
    """BeatAlign (paper 5.2): Gaussian (σ = 3 frames) coverage of the onsets by minima of the mean joint speed.

    Works on any (T, J, 3) positions. Beats are the local minima of u_t = mean_j ‖p[t+1,j] − p[t,j]‖,
    at least 0.25 s apart (`find_peaks(−u, distance=⌈0.25 · fps⌉)`, which keeps the deeper of two
    close minima). NaN when no onset falls within the motion.
    """
    onsets = _onsets_in_motion(onset_times, len(positions), fps)
    if len(onsets) == 0:
        return math.nan
    return _coverage(onsets, (_beat_align_beats(positions, fps) + 0.5) / fps, BEAT_ALIGN_SIGMA_FRAMES / fps)


def _beat_align_beats(positions: np.ndarray, fps: float) -> np.ndarray:
    """BeatAlign's motion beats: speed-sample indices of the mean joint speed's minima, >= 0.25 s apart."""
    speed = _speeds(positions, fps).mean(axis=1)
    beats, _ = find_peaks(-speed, distance=max(1, math.ceil(BEAT_ALIGN_MIN_GAP_S * fps - 1e-9)))
    return beats


def seam_beat_share(positions: np.ndarray, fps: float, commit_frames: int = 15, offset: int = 0) -> float:
    """Share of BeatAlign's motion beats on a commit seam (streaming; not in the paper).

    A beat is on the seam before frame b when its speed sample is b − 2, b − 1 (the step across the
    seam) or b: 3 of every `commit_frames` samples, so motion that ignores the commit clock scores
    ~3 / commit_frames (0.2 at 15), and a model whose every window starts slow scores far more — beats
    that follow the RHPC clock, not the audio. NaN without beats.
    """
    beats = _beat_align_beats(positions, fps)
    if len(beats) == 0:
        return math.nan
    phase = (beats + 1 - offset) % commit_frames  # 0: the step across the seam
    return float(np.isin(phase, (commit_frames - 1, 0, 1)).mean())


def beat_rate(positions: np.ndarray, fps: float) -> float:
    """BeatAlign's motion beats per second. The more there are, the more onsets of any audio they cover."""
    return len(_beat_align_beats(positions, fps)) * fps / (len(positions) - 1)


def hold_share(positions: np.ndarray, fps: float) -> float:
    """Share of speed samples below `HOLD_SPEED_SHARE` of the clip's mean joint speed; NaN for a still clip.

    A hold is flat, so it gives BeatAlign at most one beat; motion that never holds has beats all along.
    """
    speed = _speeds(positions, fps).mean(axis=1)
    if speed.mean() < STILL_SPEED_M_S:
        return math.nan
    return float(np.mean(speed < HOLD_SPEED_SHARE * speed.mean()))


def mean_acceleration(positions: np.ndarray, fps: float) -> float:
    """Mean over frames and bodies of ‖p[t+1] − 2 p[t] + p[t−1]‖ · fps² (m/s²); NaN below three frames."""
    positions = np.asarray(positions, dtype=np.float64)
    if len(positions) < 3:
        return math.nan
    return float(np.linalg.norm(np.diff(positions, 2, axis=0), axis=2).mean() * fps**2)


def onset_speed_dip(positions: np.ndarray, fps: float, onset_times: np.ndarray) -> float:
    """Mean joint speed just after the audio onsets minus just before them, over the clip's mean speed.

    A diagnostic beside BeatAlign, which rewards a speed minimum near each onset: negative when the
    motion slows at onsets (the corpus's GT: ~ −0.17), ~0 when it ignores them (any motion on other
    speech). Speed sample k sits at (k + 0.5) / fps, so an onset at τ is sample round(τ · fps − 0.5);
    lags −3…−1 are "before", +1…+2 "after". NaN when no onset has all its samples inside the clip,
    or the clip does not move.
    """
    speed = _speeds(positions, fps).mean(axis=1)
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


def clip_statistics(positions: np.ndarray) -> np.ndarray:
    """FID-G geometry feature of one clip: mean, std, p5 and p95 over time of every root-local coordinate."""
    flat = np.asarray(positions, dtype=np.float64).reshape(len(positions), -1)
    p5, p95 = np.percentile(flat, [5.0, 95.0], axis=0)
    return np.concatenate([flat.mean(axis=0), flat.std(axis=0), p5, p95])


def _covariance(features: np.ndarray) -> np.ndarray:
    # One clip has no spread to estimate: its covariance is taken as zero.
    if len(features) < 2:
        return np.zeros((features.shape[1], features.shape[1]))
    return np.cov(features, rowvar=False)


def _psd_sqrt(matrix: np.ndarray) -> np.ndarray:
    values, vectors = np.linalg.eigh(matrix)
    return (vectors * np.sqrt(np.clip(values, 0.0, None))) @ vectors.T


def frechet_distance(features_a: np.ndarray, features_b: np.ndarray) -> float:
    """Fréchet distance ‖μa − μb‖² + Tr(Σa + Σb − 2(ΣaΣb)^½) between two feature sets (N × D each).

    With fewer clips than feature dimensions (the usual case: D = 4 · 3 · bodies) both covariances are
    singular and `scipy.linalg.sqrtm(Σa Σb)` returns complex noise. Instead the trace term uses the
    identity Tr((ΣaΣb)^½) = Tr((Σa^½ Σb Σa^½)^½): a symmetric PSD matrix, whose eigenvalues are real
    and are clipped at 0 against rounding. No εI is added, so identical sets give 0 up to rounding;
    the result is clipped at 0 for the same reason.
    """
    a = np.atleast_2d(np.asarray(features_a, dtype=np.float64))
    b = np.atleast_2d(np.asarray(features_b, dtype=np.float64))
    if a.shape[1] != b.shape[1] or len(a) == 0 or len(b) == 0:
        raise ValueError(f"feature sets must be non-empty with equal width, got {a.shape} and {b.shape}")
    cov_a, cov_b = _covariance(a), _covariance(b)
    root_a = _psd_sqrt(cov_a)
    cross = np.sqrt(np.clip(np.linalg.eigvalsh(root_a @ cov_b @ root_a), 0.0, None)).sum()
    mean_term = float(np.sum((a.mean(axis=0) - b.mean(axis=0)) ** 2))
    return max(0.0, mean_term + float(np.trace(cov_a) + np.trace(cov_b)) - 2.0 * float(cross))


def _collision_frames(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per frame: any self-contact, any environment contact (distance <= 0, after mj_forward)."""
    robot = _robot()
    model = robot.model
    data = mujoco.MjData(model)
    q = _as_q(q)
    self_hit = np.zeros(len(q), dtype=bool)
    env_hit = np.zeros(len(q), dtype=bool)
    for t, frame in enumerate(q):
        data.qpos[:] = frame
        mujoco.mj_forward(model, data)
        for (g1, g2), dist in zip(data.contact.geom.tolist(), data.contact.dist.tolist(), strict=True):
            if dist > 0.0:
                continue
            on_robot = robot.robot_body[model.geom_bodyid[g1]], robot.robot_body[model.geom_bodyid[g2]]
            if all(on_robot):
                self_hit[t] |= (min(g1, g2), max(g1, g2)) in robot.self_pairs
            elif any(on_robot):
                env_hit[t] = True
    return self_hit, env_hit


def collision_rate(q: np.ndarray) -> dict[str, float]:
    """Fractions of frames with a self-contact and with an environment contact (paper 5.2: the former).

    Each frame is replayed with `mj_forward` (no stepping) and its contacts with signed distance <= 0
    are classified by MuJoCo body: both geoms on robot bodies (the chassis's kinematic tree) is a self
    contact, one of them on the world (the floor) an environment contact. Self contacts count only for
    the geom pairs of `robot.yaml` `self_collision.pairs`, as in `SelfCollisionChecker`; those are the
    pairs MuJoCo tests, so the filter drops exactly what the model excludes (parent-child, one body).
    """
    self_hit, env_hit = _collision_frames(q)
    return {"self": float(self_hit.mean()), "environment": float(env_hit.mean()), "frames": len(self_hit)}


def chunk_boundary_smoothness(q: np.ndarray, fps: float, commit_frames: int = 15, offset: int = 0) -> dict[str, float]:
    """Joint acceleration and jerk across commit seams versus inside chunks (streaming; not in the paper).

    Chunks of `commit_frames` start at frames ≡ `offset` (mod `commit_frames`); a seam lies between the
    last frame of one chunk and the first of the next. Acceleration (rad/s², second difference) and
    jerk (rad/s³, third difference) are the L2 norm over all joints of a finite-difference stencil; a
    stencil is "boundary" when it spans a seam, "inside" otherwise, and each group is averaged.
    `ratio` = jerk_boundary / jerk_inside: ≈ 1 for seamless streaming, ≫ 1 for a jump at the seams
    (NaN when either is undefined).
    """
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or commit_frames < 1:
        raise ValueError(f"q must be T × nq and commit_frames >= 1, got {q.shape} and {commit_frames}")
    seams = np.arange(offset % commit_frames, len(q), commit_frames)
    seams = seams[seams > 0]
    result: dict[str, float] = {}
    for name, order in (("acc", 2), ("jerk", 3)):
        magnitude = np.linalg.norm(np.diff(q, order, axis=0), axis=1) * fps**order
        # Stencil i covers frames i..i+order, so it spans the seam before frame b when b - order <= i < b.
        at_seam = np.zeros(len(magnitude), dtype=bool)
        for shift in range(1, order + 1):
            starts = seams - shift
            at_seam[starts[(starts >= 0) & (starts < len(magnitude))]] = True
        result[f"{name}_boundary"] = _mean(magnitude[at_seam])
        result[f"{name}_inside"] = _mean(magnitude[~at_seam])
    inside = result["jerk_inside"]
    result["ratio"] = result["jerk_boundary"] / inside if inside > 0.0 else math.nan
    return result


def _mean(values: Sequence[float] | np.ndarray) -> float:
    """Mean of the finite values; NaN when there are none (a metric undefined for every clip)."""
    array = np.asarray(values, dtype=np.float64)
    array = array[np.isfinite(array)]
    return float(array.mean()) if len(array) else math.nan


@dataclass(frozen=True)
class _ClipResult:
    name: str
    fps: float
    positions: np.ndarray
    bc: float
    beat_align: float
    self_hit: np.ndarray
    env_hit: np.ndarray
    seam: dict[str, float]
    acceleration: float
    onset_dip: float
    seam_beats: float
    beat_rate: float
    hold_share: float

    @property
    def span_s(self) -> float:
        return (len(self.positions) - 1) / self.fps


def _clip_name(clip: MotionClip) -> str:
    # Prediction and reference clips pair up by file name, so folders mirror each other.
    return Path(clip.meta["path"]).stem if "path" in clip.meta else clip.source


def _evaluate_clip(clip: MotionClip, commit_frames: int) -> _ClipResult:
    joint_names = load_robot().joint_names
    if tuple(clip.joint_names) != joint_names:
        raise ValueError(f"clip {_clip_name(clip)!r}: joints differ from robot.yaml's order")
    positions = robot_positions(clip.q)
    onsets = audio_onsets(clip.load_audio(), AUDIO_RATE_HZ)
    self_hit, env_hit = _collision_frames(clip.q)
    return _ClipResult(
        name=_clip_name(clip),
        fps=clip.fps,
        positions=positions,
        bc=beat_consistency(positions, clip.fps, onsets),
        beat_align=beat_align(positions, clip.fps, onsets),
        self_hit=self_hit,
        env_hit=env_hit,
        seam=chunk_boundary_smoothness(clip.q, clip.fps, commit_frames),
        acceleration=mean_acceleration(positions, clip.fps),
        onset_dip=onset_speed_dip(positions, clip.fps, onsets),
        seam_beats=seam_beat_share(positions, clip.fps, commit_frames),
        beat_rate=beat_rate(positions, clip.fps),
        hold_share=hold_share(positions, clip.fps),
    )


def _resampled(result: _ClipResult, span_s: float) -> np.ndarray:
    """Positions over [0, span_s] at `FID_RATE_HZ`, linearly interpolated between frames."""
    times = np.arange(math.floor(span_s * FID_RATE_HZ + 1e-9) + 1) / FID_RATE_HZ
    index = np.minimum(times * result.fps, len(result.positions) - 1)
    lower = np.floor(index).astype(int)
    upper = np.minimum(lower + 1, len(result.positions) - 1)
    weight = (index - lower)[:, None, None]
    return (1.0 - weight) * result.positions[lower] + weight * result.positions[upper]


def _features(results: list[_ClipResult], partners: list[_ClipResult]) -> np.ndarray:
    """FID-G features; a clip with a same-named partner is first cut to their common duration."""
    by_name = {result.name: result for result in partners}
    rows = []
    for result in results:
        partner = by_name.get(result.name)
        span = result.span_s if partner is None else min(result.span_s, partner.span_s)
        rows.append(clip_statistics(_resampled(result, span)))
    return np.stack(rows)


def _json_ready(record: Any) -> dict[str, Any]:
    """A dataclass's fields as JSON-ready values: NaN (undefined) becomes null, in dicts and tuples too."""

    def clean(value: Any) -> Any:
        if isinstance(value, dict):
            return {key: clean(item) for key, item in value.items()}
        if isinstance(value, tuple):
            return [clean(item) for item in value]
        return None if isinstance(value, float) and not math.isfinite(value) else value

    return {name: clean(getattr(record, name)) for name in record.__dataclass_fields__}


@dataclass(frozen=True)
class MetricsRow:
    """One method's line of Table 2 plus what it was computed over."""

    method: str
    clips: int
    frames: int
    bc: float
    beat_align: float
    fid_g: float
    collision_self: float
    collision_environment: float
    seam: dict[str, float]
    acceleration: float  # mean FK acceleration (m/s²) of the tracked bodies: jitter shows here first
    onset_dip: float  # relative speed change right after the audio onsets (negative: slows at onsets)
    seam_beats: float  # share of BeatAlign's beats on a commit seam (~0.2 when the motion ignores the RHPC clock)
    beat_rate: float  # BeatAlign's motion beats per second
    hold_share: float  # share of the time the motion holds (speed below 0.2 of its mean)
    bc_per_clip: tuple[float, ...] = ()  # in clip order: paired comparisons between methods on the same clips
    beat_align_per_clip: tuple[float, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        return _json_ready(self)


def _row(method: str, results: list[_ClipResult], fid_g: float) -> MetricsRow:
    self_hit = np.concatenate([result.self_hit for result in results])
    env_hit = np.concatenate([result.env_hit for result in results])
    seam = {key: _mean([result.seam[key] for result in results]) for key in results[0].seam if key != "ratio"}
    seam["ratio"] = seam["jerk_boundary"] / seam["jerk_inside"] if seam["jerk_inside"] > 0.0 else math.nan
    return MetricsRow(
        method=method,
        clips=len(results),
        frames=len(self_hit),
        bc=_mean([result.bc for result in results]),
        beat_align=_mean([result.beat_align for result in results]),
        fid_g=fid_g,
        collision_self=float(self_hit.mean()),
        collision_environment=float(env_hit.mean()),
        seam=seam,
        acceleration=_mean([result.acceleration for result in results]),
        onset_dip=_mean([result.onset_dip for result in results]),
        seam_beats=_mean([result.seam_beats for result in results]),
        beat_rate=_mean([result.beat_rate for result in results]),
        hold_share=_mean([result.hold_share for result in results]),
        bc_per_clip=tuple(result.bc for result in results),
        beat_align_per_clip=tuple(result.beat_align for result in results),
    )


@dataclass(frozen=True)
class PairedMargin:
    """Per-clip differences of one metric between two methods on the same clips: mean, standard error, wins."""

    mean: float
    standard_error: float
    ahead: int
    clips: int

    @classmethod
    def of(cls, better: Sequence[float], worse: Sequence[float]) -> PairedMargin:
        if len(better) != len(worse):
            raise ValueError(f"paired metrics need the same clips: {len(better)} vs {len(worse)}")
        difference = np.asarray(better, dtype=np.float64) - np.asarray(worse, dtype=np.float64)
        difference = difference[np.isfinite(difference)]
        if len(difference) == 0:
            return cls(math.nan, math.nan, 0, 0)
        spread = float(difference.std(ddof=1) / math.sqrt(len(difference))) if len(difference) > 1 else math.nan
        return cls(float(difference.mean()), spread, int((difference > 0).sum()), len(difference))

    def format(self) -> str:
        spread = f" ± {self.standard_error:.4f}" if math.isfinite(self.standard_error) else " (one clip: no spread)"
        return f"{self.mean:+.4f}{spread} (ahead on {self.ahead}/{self.clips} clips)"

    def as_dict(self) -> dict[str, Any]:
        return _json_ready(self)


def format_rows(rows: Sequence[MetricsRow]) -> str:
    """Plain-text table in the paper's Table 2 layout, plus the streaming and beat-timing diagnostics."""

    def number(value: float, spec: str) -> str:
        return format(value, spec) if math.isfinite(value) else "--"

    header = (
        "Method",
        "BC ↑",
        "BeatAlign ↑",
        "FID-G ↓",
        "Collision Rate (%) ↓",
        "Seam jerk ratio",
        "Accel m/s²",
        "Onset dip",
        "Seam beats",
        "Beats/s",
        "Holds",
    )
    lines = [header]
    for row in rows:
        collision = number(100.0 * row.collision_self, ".2f") + ("%" if math.isfinite(row.collision_self) else "")
        scores = (number(row.bc, ".4f"), number(row.beat_align, ".4f"), number(row.fid_g, ".4f"))
        lines.append(
            (
                row.method,
                *scores,
                collision,
                number(row.seam["ratio"], ".2f"),
                number(row.acceleration, ".2f"),
                number(row.onset_dip, "+.3f"),
                number(row.seam_beats, ".2f"),
                number(row.beat_rate, ".2f"),
                number(row.hold_share, ".2f"),
            )
        )
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    text = ["  ".join(cell.ljust(width) for cell, width in zip(line, widths, strict=True)) for line in lines]
    text.insert(1, "-" * len(text[0]))
    return "\n".join(line.rstrip() for line in text)


@dataclass(frozen=True)
class MetricsTable:
    """Table 2 for one prediction set, with the reference set as the GT row when one was given."""

    prediction: MetricsRow
    reference: MetricsRow | None

    def rows(self) -> list[MetricsRow]:
        return [self.reference, self.prediction] if self.reference else [self.prediction]

    def format(self) -> str:
        return format_rows(self.rows())

    def as_dict(self) -> dict[str, Any]:
        return {
            "prediction": self.prediction.as_dict(),
            "reference": self.reference.as_dict() if self.reference else None,
        }


def evaluate_clips(
    pred_clips: Sequence[MotionClip],
    ref_clips: Sequence[MotionClip] | None = None,
    commit_frames: int = 15,
    method: str = "prediction",
) -> MetricsTable:
    """Table 2 over clip sets: mean BC / BeatAlign over clips with onsets, FID-G against the reference
    (only when given), self-collision rate pooled over all frames, and the commit-seam smoothness."""
    if not pred_clips:
        raise ValueError("no prediction clips")
    pred = [_evaluate_clip(clip, commit_frames) for clip in pred_clips]
    if not ref_clips:
        return MetricsTable(prediction=_row(method, pred, math.nan), reference=None)
    ref = [_evaluate_clip(clip, commit_frames) for clip in ref_clips]
    fid_g = frechet_distance(_features(pred, ref), _features(ref, pred))
    return MetricsTable(prediction=_row(method, pred, fid_g), reference=_row("Ground Truth (GT)", ref, math.nan))
