"""`mira bench rosco`: T_gen per RHPC step and RTF = T_gen / T_motion for 1, 2, 4 and 8 concurrent streams.

Concurrent streams due at the same moment are denoised as one batch (as the server does), so T_gen
for N streams is the time of one batched window. T_motion is the committed duration, 15 frames =
500 ms. Each size runs idle and with the other core kept busy (a deployment shares the CPU with ASR
and the LLM). The paper: T_gen 195 ms, RTF 0.39 on its GPU; the goal here is RTF <= 0.15 for one stream.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from mira.bench.load import cpu_load
from mira_common.config import MiraConfig
from models.rosco.inference import RoscoModel
from models.rosco.rhpc import WindowRequest

STREAMS = (1, 2, 4, 8)
LOADS = ("idle", "busy")  # busy: the other core kept loaded by a spinning process


def time_steps(model: RoscoModel, streams: int, repeats: int, window: int) -> list[float]:
    config = model.config
    generator = torch.Generator().manual_seed(0)
    requests = [
        WindowRequest(
            torch.randn(config.prefix_frames, config.motion_dim, generator=generator),
            torch.randn(config.prefix_frames + window, config.audio_dim, generator=generator),
            torch.Generator().manual_seed(i),
        )
        for i in range(streams)
    ]
    model.sample(requests, window)  # warm-up
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        model.sample(requests, window)
        times.append((time.perf_counter() - started) * 1e3)
    return times


def run_bench(
    config: MiraConfig,
    repeats: int,
    steps: tuple[int, ...],
    checkpoint: Path | None = None,
    guidance_mode: str | None = None,
    loads: tuple[str, ...] = LOADS,
) -> dict[str, Any]:
    """`checkpoint` and `guidance_mode` replace the service's (None: its own); `loads` picks idle and/or busy."""
    torch.set_num_threads(config.rosco.threads)
    rosco = config.rosco
    t_motion_ms = config.t_motion_ms
    rows: dict[str, Any] = {}
    for load in loads:
        busy = load == "busy"
        with cpu_load(busy):
            for sample_steps in steps:
                model = RoscoModel.from_config(
                    rosco, checkpoint, sample_steps=sample_steps, guidance_mode=guidance_mode
                )
                for streams in STREAMS:
                    t = np.array(time_steps(model, streams, repeats, config.rhpc.window_frames))
                    p50, p90 = np.percentile(t, [50, 90])
                    key = f"{'busy' if busy else 'idle'}/steps {sample_steps}/{streams} stream(s)"
                    rows[key] = {
                        "t_gen_p50_ms": round(float(p50), 1),
                        "t_gen_p90_ms": round(float(p90), 1),
                        "rtf_p50": round(float(p50) / t_motion_ms, 3),
                    }
    return {
        "checkpoint": str(model.folder),
        "guidance_mode": model.settings.guidance_mode,
        "threads": rosco.threads,
        "t_motion_ms": t_motion_ms,
        "rows": rows,
    }


def format_report(report: dict[str, Any]) -> str:
    title = f"ROSCO {Path(report['checkpoint']).name} ({report['guidance_mode']}), {report['threads']} thread(s)"
    lines = [
        f"{title}, T_motion {report['t_motion_ms']:.0f} ms",
        f"{'load / DDIM steps / streams':36} {'T_gen P50':>10} {'P90':>8} {'RTF':>6}",
    ]
    for key, row in report["rows"].items():
        lines.append(f"{key:36} {row['t_gen_p50_ms']:>8.1f}ms {row['t_gen_p90_ms']:>6.1f}ms {row['rtf_p50']:>6.3f}")
    return "\n".join(lines)
