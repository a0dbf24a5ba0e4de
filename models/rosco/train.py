"""`mira train rosco`: train ROSCO-DiT on a folder of `mira-motion/1` clips (train/ and val/ splits).

CUDA when torch sees one, else the CPU (`train.device`), seeded, resumable: the checkpoint folder holds
the model (its weight average, what sampling uses), the normalization statistics of the training split,
and — while training — the raw weights and the optimizer, step and RNG states. Logs go to `train_log.csv` beside
them; a progress bar shows the loss. Validation runs on fixed batches (same windows, same noise) of
the averaged weights, so numbers compare across steps.

With `distil_from` (a teacher checkpoint), the same loop trains a guidance-distilled student instead
(`models/rosco/distillation.py`): the objective is the teacher's guided x0, and validation (`val_distil`)
compares the student with the teacher at the service's weights.
"""

from __future__ import annotations

import csv
import math
import time
from collections.abc import Callable, Sequence
from functools import partial, reduce
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from tqdm import tqdm

from mira_common.config import load_config
from models.data.motion_file import load_clips
from models.rosco.checkpoint import load_checkpoint, save_checkpoint
from models.rosco.configuration import RoscoConfig
from models.rosco.dataset import Batch, TrainingWindows, clip_features, fit_audio_stats
from models.rosco.diffusion import NoiseSchedule
from models.rosco.distillation import distillation_loss
from models.rosco.distillation import validate as validate_distillation
from models.rosco.ema import WeightAverage
from models.rosco.features import AudioFeatureConfig
from models.rosco.kinematics import TorchKinematics
from models.rosco.losses import LossTerms, rich, training_loss
from models.rosco.modeling import RoscoDiT
from models.rosco.representation import MotionRepresentation, NormalizationStats

PRESETS = {"paper": RoscoConfig.paper, "mid": RoscoConfig.mid, "small": RoscoConfig.small}
# What a distilled student must share with its teacher: the network's shape (the weights load) and what its
# inputs mean (the teacher must see the windows it was trained on). Dropout, window length, losses may differ.
TEACHER_FIELDS = (
    "motion_dim",
    "audio_dim",
    "d_model",
    "n_blocks",
    "n_heads",
    "ffn_dim",
    "audio_kernel",
    "audio_dilations",
    "prefix_frames",
    "output_taps",
    "taps_history",
    "frame_audio",
    "audio_lookahead_frames",
    "diffusion.train_steps",
    "diffusion.beta_schedule",
    "diffusion.beta_start",
    "diffusion.beta_end",
)
VAL_BATCHES = 4
LOG_FIELDS = (
    "step",
    "time_s",
    "lr",
    "rich",
    "kin_position",
    "clearance",
    "velocity",
    "speed",
    "contrastive",
    "separation",
    "rollout",
    "total",
    "val_rich",
    "val_distil",
)


def read_config(path: Path, overrides: Sequence[str] = ()) -> RoscoConfig:
    """A YAML file: `preset: small|mid|paper` plus any RoscoConfig fields (nested `train`, `loss`, `diffusion`),
    then `section.field=value` overrides (values parsed as YAML)."""
    data: dict[str, Any] = yaml.safe_load(path.read_text()) or {}
    for override in overrides:
        key, separator, value = override.partition("=")
        if not separator:
            raise ValueError(f"override {override!r} is not KEY=VALUE")
        *sections, field_name = key.strip().split(".")
        target = data
        for section in sections:
            target = target.setdefault(section, {})
        target[field_name] = yaml.safe_load(value)
    preset = PRESETS[data.pop("preset", "paper")]()
    merged = preset.to_dict()
    for key, value in data.items():
        merged[key] = (
            {**merged[key], **value} if isinstance(value, dict) and isinstance(merged.get(key), dict) else value
        )
    return RoscoConfig.from_dict(merged)


def representation_for(stats: NormalizationStats | None = None) -> MotionRepresentation:
    return MotionRepresentation(TorchKinematics.from_robot(), stats=stats).to(torch.float32)


def prepare(
    config: RoscoConfig, data: Path, stats: tuple[NormalizationStats, NormalizationStats] | None = None
) -> tuple[TrainingWindows, TrainingWindows, NormalizationStats, NormalizationStats]:
    """Windows of the train and val splits, normalized by `stats` (motion, audio) or by statistics fitted
    on train only."""
    features = AudioFeatureConfig()
    train_clips, val_clips = load_clips(data / "train"), load_clips(data / "val")
    if stats is None:
        motion_stats = representation_for().fit_stats([clip.q for clip in train_clips])
        audio_stats = fit_audio_stats([clip_features(clip, features) for clip in train_clips])
    else:
        motion_stats, audio_stats = stats
    representation = representation_for(motion_stats)
    commit = load_config().rhpc.commit_frames

    def windows(clips: list) -> TrainingWindows:
        return TrainingWindows(
            clips,
            representation,
            audio_stats,
            features,
            config.prefix_frames,
            config.target_frames,
            commit,
            config.audio_lookahead_frames,
        )

    return windows(train_clips), windows(val_clips), motion_stats, audio_stats


def _header(log_path: Path) -> tuple[str, ...]:
    with log_path.open(newline="") as f:
        return tuple(next(csv.reader(f)))


def load_resumed(model: RoscoDiT, weights: dict[str, torch.Tensor]) -> list[str]:
    """Load saved weights; a module the run's config adds (`RoscoDiT.ADDABLE_ON_RESUME`) keeps its zero init.

    Returns the added parameters' names. Anything else missing or left over is an error.
    """
    missing, unexpected = model.load_state_dict(weights, strict=False)
    if unexpected or any(not name.startswith(model.ADDABLE_ON_RESUME) for name in missing):
        raise ValueError(f"saved weights do not fit this config: missing {missing}, unexpected {unexpected}")
    return missing


def _with_added_parameters(saved: dict, model: RoscoDiT, added: list[str]) -> dict:
    """The saved optimizer state re-indexed for `model`, whose `added` parameters it has not seen yet."""
    names = [name for name, _ in model.named_parameters()]
    kept = [index for index, name in enumerate(names) if name not in added]  # saved index i is now kept[i]
    (group,) = saved["param_groups"]
    return {
        "state": {kept[i]: moments for i, moments in saved["state"].items()},
        "param_groups": [{**group, "params": list(range(len(names)))}],
    }


def training_device(name: str) -> torch.device:
    """`auto`: CUDA when torch sees one, else the CPU. `cuda` without one is an error, not a CPU run."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise RuntimeError("train.device is 'cuda' but torch sees no CUDA device (this build or this machine)")
    return torch.device(name)


def train_step(
    model: RoscoDiT,
    optimizer: torch.optim.Optimizer,
    schedule: NoiseSchedule,
    batch: Batch,
    representation: MotionRepresentation,
    config: RoscoConfig,
    commit: int,
    generator: torch.Generator,
    full: bool,
) -> LossTerms:
    """One optimizer step on `batch` (on the model's device): the objective, its gradient, clipped, applied."""
    return optimizer_step(
        model,
        optimizer,
        config,
        lambda: training_loss(model, schedule, batch, representation, config.loss, commit, generator, full),
    )


def optimizer_step(
    model: RoscoDiT, optimizer: torch.optim.Optimizer, config: RoscoConfig, objective: Callable[[], LossTerms]
) -> LossTerms:
    """`objective` evaluated (under the config's autocast), its gradient clipped and applied."""
    device = next(model.parameters()).device
    with torch.autocast(device.type, dtype=torch.bfloat16, enabled=config.train.bf16):
        loss = objective()
    optimizer.zero_grad(set_to_none=True)
    loss.total.backward()
    torch.nn.utils.clip_grad_norm_(model.parameters(), config.train.grad_clip)
    optimizer.step()
    return loss


def learning_rate(step: int, config: RoscoConfig) -> float:
    train = config.train
    if step < train.warmup_steps:
        return train.lr * (step + 1) / train.warmup_steps
    progress = (step - train.warmup_steps) / max(1, train.max_steps - train.warmup_steps)
    return train.lr * (0.1 + 0.9 * 0.5 * (1 + math.cos(math.pi * min(1.0, progress))))


def train(
    config: RoscoConfig,
    data: Path,
    out: Path,
    resume: bool = False,
    time_budget_s: float | None = None,
    progress: bool = True,
    init: Path | None = None,
    distil_from: Path | None = None,
) -> dict[str, Any]:
    """Train into `out`; `resume` continues its run, else `init` (a checkpoint folder) gives the starting
    weights and normalization — a fine-tune with a fresh optimizer and schedule — else training starts at
    random weights with normalization fitted on the train split. `distil_from` (a checkpoint folder, the
    teacher) makes the run a guidance distillation: it needs `guidance_embedding` and the teacher's
    normalization (start from the teacher with `init`)."""
    tc = config.train
    torch.set_num_threads(tc.threads)
    torch.manual_seed(tc.seed)
    started = time.monotonic()
    resuming = resume and (out / "state.pt").exists()
    start = out if resuming else init
    trained, stats = None, None
    if start is not None:  # its normalization, not one refitted on this data: the weights were trained on it
        trained, motion_stats, audio_stats = load_checkpoint(start)
        stats = (motion_stats, audio_stats)
    teacher = _teacher(distil_from, config, stats) if distil_from is not None else None
    train_windows, val_windows, motion_stats, audio_stats = prepare(config, data, stats)
    device = training_device(tc.device)
    if teacher is not None:
        teacher = teacher.to(device)
    representation = representation_for(motion_stats).to(device)
    commit = load_config().rhpc.commit_frames
    model = RoscoDiT(config).to(device)
    schedule = NoiseSchedule(config.diffusion)
    optimizer = torch.optim.AdamW(model.parameters(), lr=tc.lr, weight_decay=tc.weight_decay)
    rng, generator = np.random.default_rng(tc.seed), torch.Generator().manual_seed(tc.seed)
    step, elapsed_before, averaged_updates = 0, 0.0, 0
    averaged_weights = None
    if resuming:
        state = torch.load(out / "state.pt", map_location="cpu", weights_only=False)  # the optimizer moves it
        # The run's config (losses may change on resume), the same shapes. A state saved before weight
        # averaging has no raw weights: the averaged ones start from the checkpoint.
        added = load_resumed(model, state.get("raw_model", trained.state_dict()))
        averaged_weights, averaged_updates = trained.state_dict(), state.get("ema_updates", 0)
        optimizer = torch.optim.AdamW(model.parameters(), lr=tc.lr, weight_decay=tc.weight_decay)
        optimizer.load_state_dict(_with_added_parameters(state["optimizer"], model, added))
        step, elapsed_before = state["step"], state["elapsed_s"]
        rng.bit_generator.state = state["numpy_rng"]
        generator.set_state(state["torch_rng"])
    elif trained is not None:
        load_resumed(model, trained.state_dict())  # the weight average starts from these weights too
    average = WeightAverage(model, tc.ema_decay, averaged_updates)  # a copy of `model`: the run's config
    if averaged_weights is not None:
        load_resumed(average.model, averaged_weights)
    model.train()
    val_batches = [batch.to(device) for batch in val_windows.fixed_batches(VAL_BATCHES, tc.batch_size, seed=12345)]
    log_path = out / "train_log.csv"
    out.mkdir(parents=True, exist_ok=True)
    fresh_log = not (resume and log_path.exists() and log_path.stat().st_size > 0)
    log_fields = LOG_FIELDS if fresh_log else _header(log_path)  # a resumed run keeps its log's columns
    log_file = log_path.open("w" if fresh_log else "a", newline="")
    writer: csv.DictWriter[str] | None = None
    bar = tqdm(total=tc.max_steps, initial=step, disable=not progress, desc="rosco", unit="step")
    last: dict[str, float] = {}
    val_column = "val_rich" if teacher is None else "val_distil"

    def distil(teacher: RoscoDiT, batch: Batch) -> LossTerms:
        return distillation_loss(
            model, teacher, schedule, batch, representation, config.loss, config.distillation, generator
        )

    def validation() -> float:
        if teacher is None:
            return validate(average.model, schedule, val_batches, representation, config)
        return validate_distillation(
            average.model, teacher, schedule, val_batches, representation, config.loss, config.distillation
        )

    def checkpoint() -> None:
        state = {
            "optimizer": optimizer.state_dict(),
            "raw_model": model.state_dict(),
            "ema_updates": average.updates,
            "step": step,
            "numpy_rng": rng.bit_generator.state,
            "torch_rng": generator.get_state(),
            "elapsed_s": elapsed_before + time.monotonic() - started,
        }
        save_checkpoint(out, average.model, motion_stats, audio_stats, state)

    try:
        while step < tc.max_steps:
            if time_budget_s is not None and time.monotonic() - started > time_budget_s:
                break
            for group in optimizer.param_groups:
                group["lr"] = learning_rate(step, config)
            batch = train_windows.batch(tc.batch_size, rng).to(device)
            if teacher is None:
                full = step >= tc.curriculum_full_after
                loss = train_step(model, optimizer, schedule, batch, representation, config, commit, generator, full)
            else:
                loss = optimizer_step(model, optimizer, config, partial(distil, teacher, batch))
            average.update(model)
            step += 1
            last = loss.terms
            bar.update(1)
            bar.set_postfix(loss=f"{loss.terms['total']:.3f}")
            row: dict[str, float] = {
                "step": step,
                "time_s": round(elapsed_before + time.monotonic() - started, 1),
                "lr": learning_rate(step - 1, config),
                **loss.terms,
            }
            if step % tc.val_every == 0 or step == tc.max_steps:
                row[val_column] = validation()
            if step % tc.log_every == 0 or val_column in row:
                if writer is None:
                    writer = csv.DictWriter(log_file, fieldnames=log_fields, extrasaction="ignore")
                    if fresh_log:
                        writer.writeheader()
                writer.writerow(row)
                log_file.flush()
            if step % tc.checkpoint_every == 0:
                checkpoint()
    finally:
        checkpoint()
        bar.close()
        log_file.close()
    return {
        "steps": step,
        "elapsed_s": elapsed_before + time.monotonic() - started,
        "last": last,
        val_column: validation(),
    }


def _teacher(
    folder: Path, config: RoscoConfig, stats: tuple[NormalizationStats, NormalizationStats] | None
) -> RoscoDiT:
    """The frozen teacher of a distillation; its windows must be normalized as it was trained."""
    if not config.guidance_embedding:
        raise ValueError("distillation trains a student with the guidance embedding: set guidance_embedding: true")
    teacher, motion_stats, audio_stats = load_checkpoint(folder)
    differing = [name for name in TEACHER_FIELDS if _field(config, name) != _field(teacher.config, name)]
    if differing:
        raise ValueError(f"the student's config differs from the teacher's ({folder}) in {differing}")
    if teacher.guidance_embedding is not None:
        raise ValueError(f"the teacher {folder} is itself a distilled student; distil from a guided checkpoint")
    same = stats is not None and all(
        torch.equal(ours.mean, theirs.mean) and torch.equal(ours.std, theirs.std)
        for ours, theirs in zip(stats, (motion_stats, audio_stats), strict=True)
    )
    if not same:
        raise ValueError(f"the student must start from the teacher's normalization: --init {folder} (or --resume)")
    return teacher.requires_grad_(False).eval()


def _field(config: RoscoConfig, name: str) -> Any:
    """A config value by its dotted name (`diffusion.train_steps`)."""
    return reduce(getattr, name.split("."), config)


@torch.no_grad()
def validate(
    model: RoscoDiT, schedule: NoiseSchedule, batches: list, representation: MotionRepresentation, config: RoscoConfig
) -> float:
    """Mean rich reconstruction loss on fixed windows with fixed noise (no corruption, no rollout)."""
    was_training = model.training
    model.eval()
    generator = torch.Generator().manual_seed(0)
    losses = []
    for batch in batches:
        device = batch.target.device
        t = torch.randint(0, schedule.steps, (batch.target.shape[0],), generator=generator).to(device)
        noise = torch.randn(batch.target.shape, generator=generator).to(device)
        noisy = schedule.q_sample(batch.target, t, noise)
        prediction = model(batch.prefix, noisy, t, batch.audio)
        losses.append(rich(prediction, batch.target, representation, config.loss).item())
    model.train(was_training)
    return float(np.mean(losses))
