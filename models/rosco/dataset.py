"""Training windows for ROSCO: prefix C + target K (+ the next window for the two-step rollout).

Each clip (`mira-motion/1`) becomes normalized rich vectors and normalized audio features on the same
30 fps frames. A window may start before the clip (its prefix and audio there are zeros — exactly what
RHPC sees at the start of a response) and may run past the end (the last pose held over silence —
what the robot does after it has spoken). A sample covers frames s … s + C + H + K, H = the RHPC
commit: the rollout's second window starts H frames later, as RHPC's next step does.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import torch
from torch import Tensor

from models.data.motion_file import MotionClip
from models.rosco.features import AudioFeatureConfig, extract_features, silence_features
from models.rosco.representation import MotionRepresentation, NormalizationStats


@dataclass(frozen=True)
class Batch:
    prefix: Tensor  # [B, C, D] normalized rich vectors
    target: Tensor  # [B, K, D]
    audio: Tensor  # [B, C + K, A] normalized audio features
    next_target: Tensor  # [B, K, D], frames H later (the rollout's second window)
    next_audio: Tensor  # [B, C + K, A]

    def to(self, device: torch.device) -> Batch:
        return Batch(*(getattr(self, f.name).to(device) for f in fields(self)))


@dataclass(frozen=True)
class PreparedClip:
    motion: np.ndarray  # [C + T + pad, D] normalized, zero-padded before, last pose held after
    audio: np.ndarray  # [C + T + pad, A] normalized, zeros before, silence after
    frames: int  # T, the clip's own frames


def clip_features(clip: MotionClip, config: AudioFeatureConfig) -> np.ndarray:
    return extract_features(clip.load_audio(), config)


def fit_audio_stats(features: list[np.ndarray], min_std: float = 1e-2) -> NormalizationStats:
    stacked = np.concatenate(features).astype(np.float64)
    mean, std = stacked.mean(axis=0), np.maximum(stacked.std(axis=0), min_std)
    names = tuple(f"audio:{i}" for i in range(stacked.shape[1]))
    return NormalizationStats(torch.from_numpy(mean), torch.from_numpy(std), names)


class TrainingWindows:
    def __init__(
        self,
        clips: list[MotionClip],
        representation: MotionRepresentation,
        audio_stats: NormalizationStats,
        feature_config: AudioFeatureConfig,
        prefix_frames: int,
        target_frames: int,
        rollout_offset: int,
        audio_lookahead: int = 0,
    ) -> None:
        self.c, self.k, self.h, self.lookahead = prefix_frames, target_frames, rollout_offset, audio_lookahead
        silence = audio_stats.normalize(torch.from_numpy(silence_features(feature_config)))
        self.clips = [self._prepare(clip, representation, audio_stats, feature_config, silence) for clip in clips]
        self.clips = [clip for clip in self.clips if clip.frames > 0]
        if not self.clips:
            raise ValueError("no clips with motion and audio")
        self.weights = np.array([clip.frames for clip in self.clips], dtype=np.float64)
        self.weights /= self.weights.sum()

    def _prepare(
        self,
        clip: MotionClip,
        representation: MotionRepresentation,
        audio_stats: NormalizationStats,
        feature_config: AudioFeatureConfig,
        silence: Tensor,
    ) -> PreparedClip:
        features = clip_features(clip, feature_config)
        frames = min(len(features), len(clip.q))
        heard = features[self.lookahead : frames + self.lookahead]  # frame t hears frame t + lookahead
        with torch.no_grad():
            motion = representation.encode(torch.as_tensor(clip.q[:frames], dtype=torch.float64)).float().numpy()
            audio = audio_stats.normalize(torch.from_numpy(heard).double()).float().numpy()
        pad = self.h + self.k
        motion = np.concatenate(
            [np.zeros((self.c, motion.shape[1]), np.float32), motion, np.repeat(motion[-1:], pad, 0)]
        )
        silent = np.repeat(silence.float().numpy()[None], pad + frames - len(audio), 0)
        audio = np.concatenate([np.zeros((self.c, audio.shape[1]), np.float32), audio, silent])
        return PreparedClip(motion, audio, frames)

    def batch(self, size: int, rng: np.random.Generator) -> Batch:
        picks = rng.choice(len(self.clips), size=size, p=self.weights)
        # Padded index of the prefix start: 0 is a response's first window; at most half a target past the end.
        starts = [int(rng.integers(0, max(1, self.clips[i].frames - self.k // 2))) for i in picks]
        return self._gather(picks, starts)

    def fixed_batches(self, count: int, size: int, seed: int) -> list[Batch]:
        """The same batches every time: validation that compares across steps."""
        rng = np.random.default_rng(seed)
        return [self.batch(size, rng) for _ in range(count)]

    def _gather(self, picks: np.ndarray, starts: list[int]) -> Batch:
        c, k, h = self.c, self.k, self.h

        def cut(kind: str, offset: int, length: int) -> Tensor:
            rows = [
                getattr(self.clips[i], kind)[s + offset : s + offset + length]
                for i, s in zip(picks, starts, strict=True)
            ]
            return torch.from_numpy(np.stack(rows))

        return Batch(
            prefix=cut("motion", 0, c),
            target=cut("motion", c, k),
            audio=cut("audio", 0, c + k),
            next_target=cut("motion", c + h, k),
            next_audio=cut("audio", h, c + k),
        )
