"""Guidance distillation (Meng et al. 2023, stage one): one student pass for the teacher's three.

The service samples the teacher with audio guidance w and timing guidance w_τ: per denoising step, x0(audio),
x0(no audio) and x0(audio heard late), combined (`diffusion.guided`). The student — the same network with the
guidance embedding (`RoscoConfig.guidance_embedding`), started from the teacher's weights — is given (w, w_τ)
and trained to output that combination directly. Per batch: the training windows under the same condition
corruption as training, noised by `q_sample` at random timesteps; per row a weight pair
(`DistillationConfig`); the target is the frozen teacher's guided x0 at the row's weights (no gradient); the
loss is the `rich` loss between the two, plus an optional clearance hinge on the student.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import Tensor

from models.rosco.configuration import DistillationConfig, LossConfig
from models.rosco.dataset import Batch
from models.rosco.diffusion import NoiseSchedule, delayed, guided
from models.rosco.losses import LossTerms, corrupt, rich
from models.rosco.modeling import RoscoDiT
from models.rosco.representation import MotionRepresentation


def draw_weights(batch: int, config: DistillationConfig, generator: torch.Generator) -> Tensor:
    """[B, 2] (w, w_τ) per row: the anchor for a share `anchor_fraction` of the rows, else uniform in the ranges."""
    anchored = torch.rand(batch, generator=generator) < config.anchor_fraction
    uniform = torch.rand(batch, 2, generator=generator)
    low = torch.tensor([config.guidance_range[0], config.timing_guidance_range[0]])
    high = torch.tensor([config.guidance_range[1], config.timing_guidance_range[1]])
    anchor = torch.tensor([config.guidance, config.timing_guidance])
    return torch.where(anchored[:, None], anchor, low + uniform * (high - low))


@torch.no_grad()
def teacher_target(
    teacher: RoscoDiT,
    prefix: Tensor,
    noisy: Tensor,
    t: Tensor,
    audio: Tensor,
    weights: Tensor,
    timing_shift: int,
    mask: Tensor,
) -> Tensor:
    """The teacher's guided x0 with per-row weights [B, 2]: its three passes in one batch, as the sampler runs them."""
    n = 3
    audios = torch.cat([audio, torch.zeros_like(audio), delayed(audio, timing_shift)])
    conditional, silent, late = teacher(torch.cat([prefix] * n), torch.cat([noisy] * n), t.repeat(n), audios).chunk(n)
    w, w_timing = (weights[:, i, None, None].to(noisy) for i in range(2))
    return guided(conditional, silent, late, w, w_timing, mask.to(noisy))


def distillation_loss(
    student: RoscoDiT,
    teacher: RoscoDiT,
    schedule: NoiseSchedule,
    batch: Batch,
    representation: MotionRepresentation,
    loss_config: LossConfig,
    config: DistillationConfig,
    generator: torch.Generator,
) -> LossTerms:
    """One step's objective: the student's one pass against the teacher's guided x0 at the row's weights."""
    b, device = batch.target.shape[0], batch.target.device
    condition = corrupt(batch.prefix, batch.audio, loss_config, generator)  # the student must serve them all
    t = torch.randint(0, schedule.steps, (b,), generator=generator).to(device)
    noise = torch.randn(batch.target.shape, generator=generator).to(device)
    noisy = schedule.q_sample(batch.target, t, noise)
    weights = draw_weights(b, config, generator).to(device)
    mask = representation.channels(config.timing_components).to(device)
    target = teacher_target(
        teacher, condition.prefix, noisy, t, condition.audio, weights, config.timing_shift_frames, mask
    )
    prediction = student(condition.prefix, noisy, t, condition.audio, weights)
    rich_loss = rich(prediction, target, representation, loss_config)
    total, terms = rich_loss, {"rich": rich_loss.item()}
    if config.clearance > 0:
        q = representation.decode_as(prediction, loss_config.kinematics_decode, loss_config.dq_weight)
        clearance = representation.kinematics.clearance(q.to(representation.kinematics.dtype))
        hinge = (torch.relu(loss_config.clearance_margin_m - clearance).mean() * 100.0).to(rich_loss)  # cm
        total = total + config.clearance * hinge
        terms["clearance"] = hinge.item()
    terms["total"] = total.item()
    return LossTerms(total, terms)


@torch.no_grad()
def validate(
    student: RoscoDiT,
    teacher: RoscoDiT,
    schedule: NoiseSchedule,
    batches: list[Batch],
    representation: MotionRepresentation,
    loss_config: LossConfig,
    config: DistillationConfig,
) -> float:
    """Mean rich loss against the teacher at the anchor weights on fixed windows with fixed noise (no
    corruption): what the service would get, comparable across steps."""
    was_training = student.training
    student.eval()
    generator = torch.Generator().manual_seed(0)
    mask = representation.channels(config.timing_components)
    losses = []
    for batch in batches:
        b, device = batch.target.shape[0], batch.target.device
        t = torch.randint(0, schedule.steps, (b,), generator=generator).to(device)
        noise = torch.randn(batch.target.shape, generator=generator).to(device)
        noisy = schedule.q_sample(batch.target, t, noise)
        weights = torch.tensor([[config.guidance, config.timing_guidance]], device=device).expand(b, 2)
        target = teacher_target(
            teacher, batch.prefix, noisy, t, batch.audio, weights, config.timing_shift_frames, mask.to(device)
        )
        prediction = student(batch.prefix, noisy, t, batch.audio, weights)
        losses.append(rich(prediction, target, representation, loss_config).item())
    student.train(was_training)
    return float(np.mean(losses))
