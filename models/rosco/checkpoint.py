"""A ROSCO checkpoint folder: everything inference needs, and everything training needs to resume.

config.json      RoscoConfig (model, diffusion, loss, train) as a dict
model.pt         the model's state dict (fp32): the weight average, what sampling uses
motion.norm.npz  normalization of the rich motion vector (training split)
audio.norm.npz   normalization of the audio features (training split)
state.pt         raw weights, optimizer, step and RNG states (training only; never shipped)
MODEL_CARD.md    data, steps, training time and the evaluation table
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import torch

from models.rosco.configuration import RoscoConfig
from models.rosco.modeling import RoscoDiT
from models.rosco.representation import NormalizationStats


def save_checkpoint(
    folder: Path,
    model: RoscoDiT,
    motion_stats: NormalizationStats,
    audio_stats: NormalizationStats,
    training_state: dict[str, Any] | None = None,
) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "config.json").write_text(json.dumps(model.config.to_dict(), indent=2))
    weights = {name: tensor.cpu() for name, tensor in model.state_dict().items()}  # loads on any machine
    _atomic_save(weights, folder / "model.pt")  # a crash mid-write never leaves a torn checkpoint
    motion_stats.save(folder / "motion.norm.npz")
    audio_stats.save(folder / "audio.norm.npz")
    if training_state is not None:
        _atomic_save(training_state, folder / "state.pt")


def load_checkpoint(folder: Path) -> tuple[RoscoDiT, NormalizationStats, NormalizationStats]:
    if not (folder / "model.pt").exists():
        raise FileNotFoundError(f"no ROSCO checkpoint in {folder} (train one with `mira train rosco`)")
    config = RoscoConfig.from_dict(json.loads((folder / "config.json").read_text()))
    model = RoscoDiT(config)
    model.load_state_dict(torch.load(folder / "model.pt", map_location="cpu", weights_only=True))
    motion = NormalizationStats.load(folder / "motion.norm.npz")
    audio = NormalizationStats.load(folder / "audio.norm.npz")
    return model.eval(), motion, audio


def _atomic_save(obj: Any, path: Path) -> None:
    tmp = path.with_name(path.name + ".tmp")
    torch.save(obj, tmp)
    tmp.replace(path)
