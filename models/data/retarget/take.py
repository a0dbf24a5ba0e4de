"""One take: a BVH (and its speech) retargeted into a ``mira-motion/1`` clip, with what was read and how well."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from mira_common.audio import read_wav, resample
from models.data.bvh import read_bvh, thinned_rate
from models.data.motion_file import AUDIO_RATE_HZ, MotionClip
from models.data.retarget.retargeter import Retargeted, Retargeter


def read_speech(path: Path) -> np.ndarray:
    """A take's speech as 16 kHz mono float32 (BEAT's WAVs are 32-bit float, which ``read_wav`` reads too)."""
    samples, rate = read_wav(path)
    return resample(samples, rate, AUDIO_RATE_HZ)


@dataclass(frozen=True)
class Take:
    """One retargeted take: the clip to save and the result behind it (for reports and previews)."""

    clip: MotionClip
    result: Retargeted
    notes: tuple[str, ...]  # how the file was read, when not at face value


def retarget_take(retargeter: Retargeter, bvh_path: Path, wav_path: Path | None = None) -> Take:
    """Retarget one BVH (with its speech, when given) into a ``mira-motion/1`` clip.

    A clip's audio is trimmed to its motion, so frame k plays at k / fps s of it.
    """
    motion = read_bvh(bvh_path)
    notes = []
    declared_fps = motion.fps
    audio = read_speech(wav_path) if wav_path is not None else None
    if audio is not None and (rate := thinned_rate(motion, len(audio) / AUDIO_RATE_HZ)) is not None:
        notes.append(
            f"{bvh_path.name}: {motion.n_frames} of {motion.truncated_from} declared frames span the "
            f"{len(audio) / AUDIO_RATE_HZ:.1f} s take: read as {rate:g} fps, not {declared_fps:g}"
        )
        motion = replace(motion, fps=rate)
    elif motion.truncated_from is not None:
        notes.append(f"{bvh_path.name}: cut short, {motion.n_frames} of {motion.truncated_from} frames")
    result = retargeter.retarget(motion)
    if audio is not None:
        audio = audio[: round(len(result.q) / result.settings.fps * AUDIO_RATE_HZ)]
    family = result.mapping.family
    meta = {
        "skeleton": family,
        "bvh": bvh_path.name,
        "bvh_fps_declared": declared_fps,
        "bvh_fps": motion.fps,
        "bvh_frames": motion.n_frames,
        "notes": notes,
        "retarget": result.settings.as_meta(),
        "seconds_per_frame": round(result.seconds_per_frame, 5),
        "min_clearance_m": np.round(result.clearance_m, 4).tolist(),
        "frames_below_clearance": result.frames_below_clearance,
        "colliding_frames": result.colliding_frames,
        "wrist_height_correlation": result.wrist_height_correlation(),
    }
    clip = MotionClip(
        q=result.q,
        fps=result.settings.fps,
        joint_names=retargeter.robot.joint_names,
        source=f"beat:{bvh_path.stem}" if family == "beat" else f"bvh:{bvh_path.name}",
        audio=audio,
        meta=meta,
    )
    return Take(clip, result, tuple(notes))
