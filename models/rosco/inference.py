"""A loaded ROSCO checkpoint, ready for RHPC: batched window sampling and the exact decode to joint positions.

Audio features are normalized as they enter a horizon (with the training split's statistics), so that
RHPC's zero padding — before frame 0 and where TTS has not produced audio yet — is the same "zero" the
model saw in training. Decoded q is clipped to the joint limits; the bridge projects it for safety.
"""

from __future__ import annotations

from pathlib import Path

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


class RoscoModel:
    def __init__(
        self,
        folder: Path,
        sampler: str,
        sample_steps: int,
        robot: RobotDescription | None = None,
        guidance: float = 1.0,
        temperature: float = 1.0,
        decode: str = "q",
        dq_weight: float = 16.0,
        timing_guidance: float = 0.0,
        timing_shift: int = 8,
        timing_components: tuple[str, ...] = ("dq",),
    ) -> None:
        self.folder = folder
        self.guidance, self.temperature = guidance, temperature
        self.timing_guidance, self.timing_shift = timing_guidance, timing_shift
        self.decoding, self.dq_weight = decode, dq_weight
        self.model, motion_stats, self.audio_stats = load_checkpoint(folder)
        self.config = self.model.config
        self.schedule = NoiseSchedule(self.config.diffusion)
        self.sampler, self.sample_steps = sampler, sample_steps
        self.robot = robot or load_robot()
        self.representation = MotionRepresentation(TorchKinematics.from_robot(self.robot), stats=motion_stats)
        self.timing_components = tuple(timing_components)
        self.timing_channels = torch.zeros(self.config.motion_dim, dtype=torch.bool)
        for component in self.timing_components:
            self.timing_channels[self.representation.slices[component]] = True
        self.silence = silence_features()  # once, not at every response's start (~5 ms of feature extraction)

    @classmethod
    def load(
        cls,
        folder: Path,
        sampler: str = "ddim",
        sample_steps: int = 10,
        guidance: float = 1.0,
        temperature: float = 1.0,
        decode: str = "q",
        dq_weight: float = 16.0,
    ) -> RoscoModel:
        return cls(
            folder,
            sampler,
            sample_steps,
            guidance=guidance,
            temperature=temperature,
            decode=decode,
            dq_weight=dq_weight,
        )

    def sibling(self, folder: Path) -> RoscoModel:
        """Another checkpoint under this one's sampler, guidance, temperature and decode (an ablation)."""
        return RoscoModel(
            folder,
            self.sampler,
            self.sample_steps,
            self.robot,
            guidance=self.guidance,
            temperature=self.temperature,
            decode=self.decoding,
            dq_weight=self.dq_weight,
            timing_guidance=self.timing_guidance,
            timing_shift=self.timing_shift,
            timing_components=self.timing_components,
        )

    @classmethod
    def from_config(
        cls,
        config: RoscoServiceConfig,
        checkpoint: Path | None = None,
        sample_steps: int | None = None,
        guidance: float | None = None,
        temperature: float | None = None,
        decode: str | None = None,
        timing_guidance: float | None = None,
    ) -> RoscoModel:
        """The configured checkpoint (relative paths are the repository's), sampler, step count, guidance,
        temperature, decode and timing guidance; an argument given overrides its config value."""
        folder = repo_root() / (checkpoint or config.checkpoint)
        return cls(
            folder,
            config.sampler,
            sample_steps or config.sample_steps,
            guidance=config.guidance if guidance is None else guidance,
            temperature=config.temperature if temperature is None else temperature,
            decode=decode or config.decode,
            dq_weight=config.dq_weight,
            timing_guidance=config.timing_guidance if timing_guidance is None else timing_guidance,
            timing_shift=config.timing_shift_frames,
            timing_components=tuple(config.timing_components),
        )

    def describe(self) -> dict[str, object]:
        c = self.config
        return {
            "checkpoint": self.folder.name,
            "d_model": c.d_model,
            "blocks": c.n_blocks,
            "parameters": self.model.parameter_count(),
            "sampler": self.sampler,
            "steps": self.sample_steps,
            "guidance": self.guidance,
            "timing_guidance": self.timing_guidance,
            "timing_shift": self.timing_shift,
            "timing_components": list(self.timing_components),
            "temperature": self.temperature,
            "decode": self.decoding,
        }

    def sample(self, requests: list[WindowRequest], frames: int | None = None) -> list[torch.Tensor]:
        """One batched denoising of several sessions' windows; each row keeps its own generator."""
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
            self.sampler,
            self.sample_steps,
            guidance=self.guidance,
            temperature=self.temperature,
            timing_guidance=self.timing_guidance,
            timing_shift=self.timing_shift,
            timing_channels=self.timing_channels,
        )
        return list(windows)

    def decode(self, window: torch.Tensor, previous: np.ndarray | None = None) -> np.ndarray:
        """Joint positions of normalized frames [T, D]; `previous` is the last executed pose (q_dq uses it)."""
        last = None if previous is None else torch.from_numpy(np.asarray(previous, dtype=np.float64))
        q = self.representation.decode_as(window.double(), self.decoding, self.dq_weight, last).numpy()
        return np.clip(q, self.robot.lower, self.robot.upper)

    def normalize_audio(self, features: np.ndarray) -> np.ndarray:
        return self.audio_stats.normalize(torch.from_numpy(features).double()).float().numpy()

    def horizon(self, rhpc: RhpcConfig, seed: int, settle_frames: int) -> RecedingHorizon:
        def sampler(prefix: torch.Tensor, audio: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
            return self.sample([WindowRequest(prefix, audio, generator)], rhpc.window_frames)[0]

        return RecedingHorizon(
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
        )
