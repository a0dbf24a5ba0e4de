"""`mira bench train`: seconds per optimizer step and samples/s of ROSCO training, per step kind and threads.

The step timed is `train.train_step` — the config's objective (the matched pass alone, or with the
shuffled-audio pass and the two-step rollout: a curriculum's two kinds), its backward and the optimizer
update — on random batches of the config's shapes, so no corpus is needed. Size a run from it before
starting one: steps = budget / (seconds per step). Memory is the process's peak resident set (CPU; it
only grows) or the peak allocated on the GPU.
"""

from __future__ import annotations

import resource
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import torch

from mira_common.config import load_config
from mira_common.robot import load_robot
from models.rosco.configuration import RoscoConfig
from models.rosco.dataset import Batch
from models.rosco.diffusion import NoiseSchedule
from models.rosco.modeling import RoscoDiT
from models.rosco.representation import MotionRepresentation
from models.rosco.train import representation_for, train_step, training_device

STEP_KINDS = {"matched pass": False, "full (+ shuffled, rollout)": True}


def random_batch(config: RoscoConfig, batch_size: int, generator: torch.Generator) -> Batch:
    """Normalized windows of the config's shapes (prefix C, target K, audio C + K)."""
    c, k = config.prefix_frames, config.target_frames

    def normal(frames: int, dim: int) -> torch.Tensor:
        return torch.randn(batch_size, frames, dim, generator=generator)

    return Batch(
        normal(c, config.motion_dim),
        normal(k, config.motion_dim),
        normal(c + k, config.audio_dim),
        normal(k, config.motion_dim),
        normal(c + k, config.audio_dim),
    )


def _peak_memory_mib(device: torch.device) -> float:
    if device.type == "cuda":
        return torch.cuda.max_memory_allocated(device) / 2**20
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**10  # KiB on Linux


def bench_representation(device: torch.device) -> MotionRepresentation:
    """The S1's representation, normalized by statistics of random poses near home."""
    nq = load_robot().nq
    motion = [np.random.default_rng(i).uniform(-0.3, 0.3, (32, nq)) for i in range(4)]
    return representation_for(representation_for().fit_stats(motion)).to(device)


def time_steps(
    config: RoscoConfig, representation: MotionRepresentation, full: bool, steps: int, device: torch.device
) -> dict[str, float]:
    generator = torch.Generator().manual_seed(config.train.seed)
    model = RoscoDiT(config).to(device).train()
    optimizer = torch.optim.AdamW(model.parameters(), lr=config.train.lr)
    schedule = NoiseSchedule(config.diffusion)
    commit = load_config().rhpc.commit_frames
    if device.type == "cuda":
        torch.cuda.reset_peak_memory_stats(device)
    times = []
    for index in range(steps + 1):  # the first step warms up (allocations, kernels) and is not timed
        batch = random_batch(config, config.train.batch_size, generator).to(device)
        started = time.perf_counter()
        train_step(model, optimizer, schedule, batch, representation, config, commit, generator, full)
        if device.type == "cuda":
            torch.cuda.synchronize(device)
        if index:
            times.append(time.perf_counter() - started)
    p50 = float(np.median(times))
    return {
        "s_per_step_p50": round(p50, 4),
        "s_per_step_max": round(max(times), 4),
        "samples_per_s": round(config.train.batch_size / p50, 2),
        "peak_memory_mib": round(_peak_memory_mib(device), 1),
    }


def run_bench(config: RoscoConfig, steps: int, threads: Sequence[int]) -> dict[str, Any]:
    device = training_device(config.train.device)
    representation = bench_representation(device)
    rows: dict[str, Any] = {}
    for count in threads:
        torch.set_num_threads(count)
        for kind, full in STEP_KINDS.items():
            rows[f"{kind} / {count} thread(s)"] = time_steps(config, representation, full, steps, device)
    return {
        "device": str(device),
        "parameters": RoscoDiT(config).parameter_count(),
        "batch_size": config.train.batch_size,
        "frames": config.prefix_frames + config.target_frames,
        "bf16": config.train.bf16,
        "steps_timed": steps,
        "rows": rows,
    }


def format_report(report: dict[str, Any]) -> str:
    lines = [
        f"ROSCO training step on {report['device']}: {report['parameters'] / 1e6:.1f} M parameters, "
        f"batch {report['batch_size']} x {report['frames']} frames, bf16 {report['bf16']}, "
        f"{report['steps_timed']} steps timed",
        f"{'step kind / threads':42} {'s/step P50':>10} {'max':>7} {'samples/s':>10} {'peak MiB':>9}",
    ]
    for key, row in report["rows"].items():
        lines.append(
            f"{key:42} {row['s_per_step_p50']:>10.3f} {row['s_per_step_max']:>7.3f} "
            f"{row['samples_per_s']:>10.1f} {row['peak_memory_mib']:>9.0f}"
        )
    return "\n".join(lines)
