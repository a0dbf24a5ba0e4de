"""Every metric over clip sets: each clip replayed and scored once, then pooled into Table 2 (`evaluate_clips`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mira_common.robot import load_robot
from models.data.motion_file import AUDIO_RATE_HZ, MotionClip
from models.rosco.metrics.beats import (
    beat_align,
    beat_consistency,
    beat_rate,
    hold_share,
    onset_speed_dip,
    seam_beat_share,
)
from models.rosco.metrics.fid import clip_statistics, frechet_distance, resampled
from models.rosco.metrics.onsets import audio_onsets
from models.rosco.metrics.replay import robot_positions
from models.rosco.metrics.safety import chunk_boundary_smoothness, collision_frames, finite_mean, mean_acceleration
from models.rosco.metrics.table import MetricsRow, MetricsTable, PairedMargin


@dataclass(frozen=True)
class _ClipResult:
    """One clip replayed and scored once; a row pools these over its clips."""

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
    self_hit, env_hit = collision_frames(clip.q)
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


def _features(results: list[_ClipResult], partners: list[_ClipResult]) -> np.ndarray:
    """FID-G features; a clip with a same-named partner is first cut to their common duration."""
    by_name = {result.name: result for result in partners}
    rows = []
    for result in results:
        partner = by_name.get(result.name)
        span = result.span_s if partner is None else min(result.span_s, partner.span_s)
        rows.append(clip_statistics(resampled(result.positions, result.fps, span)))
    return np.stack(rows)


def _row(method: str, results: list[_ClipResult], fid_g: float) -> MetricsRow:
    self_hit = np.concatenate([result.self_hit for result in results])
    env_hit = np.concatenate([result.env_hit for result in results])
    seam = {key: finite_mean([result.seam[key] for result in results]) for key in results[0].seam if key != "ratio"}
    seam["ratio"] = seam["jerk_boundary"] / seam["jerk_inside"] if seam["jerk_inside"] > 0.0 else math.nan
    return MetricsRow(
        method=method,
        clips=len(results),
        frames=len(self_hit),
        bc=finite_mean([result.bc for result in results]),
        beat_align=finite_mean([result.beat_align for result in results]),
        fid_g=fid_g,
        collision_self=float(self_hit.mean()),
        collision_environment=float(env_hit.mean()),
        seam=seam,
        acceleration=finite_mean([result.acceleration for result in results]),
        onset_dip=finite_mean([result.onset_dip for result in results]),
        seam_beats=finite_mean([result.seam_beats for result in results]),
        beat_rate=finite_mean([result.beat_rate for result in results]),
        hold_share=finite_mean([result.hold_share for result in results]),
        bc_per_clip=tuple(result.bc for result in results),
        beat_align_per_clip=tuple(result.beat_align for result in results),
    )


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


def shuffled_audio(audios: list[np.ndarray], index: int) -> np.ndarray:
    """Another clip's speech, cut or looped to this clip's length; a lone clip gets itself rotated by half."""
    own = audios[index]
    other = audios[(index + 1) % len(audios)] if len(audios) > 1 else np.roll(own, len(own) // 2)
    return np.resize(other, len(own)).astype(own.dtype)


def with_shuffled_audio(clips: Sequence[MotionClip]) -> list[MotionClip]:
    """The clips' own motion, each with another clip's speech (`shuffled_audio`): the metric check's partner."""
    audios = [clip.load_audio() for clip in clips]
    return [
        MotionClip(clip.q, clip.fps, clip.joint_names, "gt-shuffled", audio=shuffled_audio(audios, i))
        for i, clip in enumerate(clips)
    ]


def audio_margins(matched: MetricsRow, shuffled: MetricsRow) -> dict[str, PairedMargin]:
    """Matched minus shuffled audio, per clip, for BC and BeatAlign."""
    return {
        "bc": PairedMargin.of(matched.bc_per_clip, shuffled.bc_per_clip),
        "beat_align": PairedMargin.of(matched.beat_align_per_clip, shuffled.beat_align_per_clip),
    }


def audio_check(clips: Sequence[MotionClip], commit_frames: int = 15) -> tuple[MetricsRow, dict[str, PairedMargin]]:
    """The clips' Table 2 row on their own audio, and BC / BeatAlign matched minus shuffled audio: does their
    motion follow its own speech? (`mira eval rosco`'s metric check, without a model.)"""
    matched = evaluate_clips(clips, None, commit_frames, method="matched audio").prediction
    shuffled = evaluate_clips(with_shuffled_audio(clips), None, commit_frames, method="shuffled audio").prediction
    return matched, audio_margins(matched, shuffled)
