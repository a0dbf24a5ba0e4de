"""A loaded ROSCO checkpoint, ready for RHPC: batched window sampling and the exact decode to joint positions.

Audio features are normalized as they enter a horizon (with the training split's statistics), so that
RHPC's zero padding — before frame 0 and where TTS has not produced audio yet — is the same "zero" the
model saw in training. Decoded q is clipped to the joint limits; the bridge projects it for safety.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from mira_common.config import RhpcConfig, RoscoServiceConfig
from mira_common.paths import repo_root
from mira_common.robot import RobotDescription, load_robot
from models.rosco.checkpoint import load_checkpoint
from models.rosco.diffusion import NoiseSchedule, sample_window
from models.rosco.features import silence_features
from models.rosco.kinematics import TorchKinematics
from models.rosco.representation import MotionRepresentation
from models.rosco.rhpc import RecedingHorizon, WindowRequest
from models.rosco.sampling import SamplingSettings


class RoscoModel:
    def __init__(
        self, folder: Path, settings: SamplingSettings | None = None, robot: RobotDescription | None = None
    ) -> None:
        self.folder = folder
        self.settings = settings or SamplingSettings()
        self.model, motion_stats, self.audio_stats = load_checkpoint(folder)
        self.config = self.model.config
        self.schedule = NoiseSchedule(self.config.diffusion)
        self.robot = robot or load_robot()
        self.representation = MotionRepresentation(TorchKinematics.from_robot(self.robot), stats=motion_stats)
        self.timing_channels = self.representation.channels(self.settings.timing_components)
        self.silence = silence_features()  # once, not at every response's start (~5 ms of feature extraction)
        self.check(self.settings)

    def check(self, settings: SamplingSettings) -> None:
        """Distilled sampling needs a student, sampled with the timing contrast it learned (another shift or
        channel set would silently give the learned one)."""
        if not settings.distilled:
            return
        if not self.config.guidance_embedding:
            raise ValueError(
                f"guidance_mode 'distilled' needs a distilled checkpoint; {self.folder} is not one (sample it "
                "with rosco.guidance_mode: passes, or distil a student from it: mira train rosco --distil-from)"
            )
        learned = self.config.distillation
        given = (settings.timing_shift_frames, tuple(settings.timing_components))
        if given != (learned.timing_shift_frames, learned.timing_components):
            raise ValueError(
                f"{self.folder} was distilled with timing shift {learned.timing_shift_frames} on "
                f"{list(learned.timing_components)}; sampling asks for {given[0]} on {list(given[1])}"
            )

    @classmethod
    def from_config(cls, config: RoscoServiceConfig, checkpoint: Path | None = None, **overrides: Any) -> RoscoModel:
        """The configured checkpoint (relative paths are the repository's) and sampling settings; each
        override given (not None) replaces its config value."""
        settings = SamplingSettings.from_config(config).overridden(**overrides)
        return cls(repo_root() / (checkpoint or config.checkpoint), settings)

    def sibling(self, folder: Path) -> RoscoModel:
        """Another checkpoint under these sampling settings (an ablation)."""
        return RoscoModel(folder, self.settings, self.robot)

    def describe(self) -> dict[str, object]:
        c = self.config
        return {
            "checkpoint": self.folder.name,
            "d_model": c.d_model,
            "blocks": c.n_blocks,
            "parameters": self.model.parameter_count(),
            "audio_lookahead_frames": c.audio_lookahead_frames,
            **self.settings.as_dict(),
        }

    def sample(
        self, requests: list[WindowRequest], frames: int | None = None, settings: SamplingSettings | None = None
    ) -> list[torch.Tensor]:
        """One batched denoising of several sessions' windows; each row keeps its own generator.

        `settings` replaces the model's sampler settings for this batch (the decode stays the model's)."""
        settings = settings or self.settings
        if settings is not self.settings:
            self.check(settings)
        prefix = torch.stack([r.prefix for r in requests])
        audio = torch.stack([r.audio for r in requests])
        length = frames if frames is not None else audio.shape[1] - prefix.shape[1]
        generators = [r.generator for r in requests]
        windows = sample_window(
            self.model,
            self.schedule,
            prefix,
            audio,
            length,
            generators,
            settings.sampler,
            settings.sample_steps,
            guidance=settings.guidance,
            temperature=settings.temperature,
            timing_guidance=settings.timing_guidance,
            timing_shift=settings.timing_shift_frames,
            timing_channels=self.timing_channels,
            distilled=settings.distilled,
        )
        return list(windows)

    def decode(self, window: torch.Tensor, previous: np.ndarray | None = None) -> np.ndarray:
        """Joint positions of normalized frames [T, D]; `previous` is the last executed pose (q_dq uses it)."""
        last = None if previous is None else torch.from_numpy(np.asarray(previous, dtype=np.float64))
        settings = self.settings
        q = self.representation.decode_as(window.double(), settings.decode, settings.dq_weight, last).numpy()
        return np.clip(q, self.robot.lower, self.robot.upper)

    def normalize_audio(self, features: np.ndarray) -> np.ndarray:
        return self.audio_stats.normalize(torch.from_numpy(features).double()).float().numpy()

    def horizon(
        self, rhpc: RhpcConfig, seed: int, settle_frames: int, first_audio_frames: int | None = None
    ) -> RecedingHorizon:
        def sampler(prefix: torch.Tensor, audio: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
            settings = self.settings.for_step(horizon.steps)
            return self.sample([WindowRequest(prefix, audio, generator)], rhpc.window_frames, settings)[0]

        horizon = RecedingHorizon(
            sampler,
            self.decode,
            rhpc,
            self.config.motion_dim,
            self.config.audio_dim,
            self.robot.home,
            seed,
            settle_frames,
            normalize_audio=self.normalize_audio,
            audio_lookahead=self.config.audio_lookahead_frames,
            silence=self.silence,
            first_audio_frames=first_audio_frames,
        )
        return horizon
