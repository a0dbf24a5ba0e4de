"""ROSCO's training objective (paper section 4.3), one function per term, weights from `LossConfig`.

- `rich`: MSE of the predicted clean target per component of the rich vector (q, Δq, p_local, R_6D),
  in normalized units, weighted per component.
- `kinematic`: FK of the predicted q against the target's body positions (the L_kin consistency term,
  through the differentiable S1 kinematics), and a hinge on the self-collision clearance margin.
- `velocity` (not in the paper; weight 0 there): frame-to-frame differences of the predicted q against
  the target's, relative to the batch's own mean squared frame difference. Per-frame MSE alone leaves the
  frames' errors independent, which reads as jitter: the denoiser passes a little of its input noise
  through at every timestep, and in q's normalized units that error is a small share of the loss even
  when it is larger than the motion's own frame-to-frame change.
- `speed` (not in the paper; weight 0 there): the per-frame mean body speed of FK(q̂) (BeatAlign's
  signal) against the target's, relative to the batch's mean squared speed. It rewards where the motion
  slows (onsets, stroke ends, pauses) without asking for the direction, which the audio does not decide.
  Optionally weighted per sample by the timestep's signal share ᾱ_t (`speed_weighting`), and compared in
  log speed (`speed_error`), which charges motion where the target holds still.
- `rollout`: the two-step autoregressive rollout — the first prediction, detached, becomes the next
  window's prefix (its Δq recomputed from its own q), as RHPC does H frames later.
- `contrastive`: the same window under cyclically shuffled audio (batch rolled by one) must reconstruct
  worse by a margin (stop-gradient on the shuffled loss, so the model cannot meet it by getting worse at
  the shuffled case), and its q predictions must differ from the matched ones.
- `corrupt`: condition corruption — audio masked, prefix removed, truncated or noised.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor

from models.rosco.configuration import LossConfig
from models.rosco.dataset import Batch
from models.rosco.diffusion import NoiseSchedule
from models.rosco.modeling import RoscoDiT
from models.rosco.representation import MotionRepresentation


@dataclass(frozen=True)
class Condition:
    prefix: Tensor
    audio: Tensor


def corrupt(prefix: Tensor, audio: Tensor, config: LossConfig, generator: torch.Generator) -> Condition:
    """Per sample: audio zeroed; prefix dropped (the start of a response), truncated, or noised."""
    batch, frames = prefix.shape[:2]

    def chance(p: float) -> Tensor:
        return torch.rand(batch, generator=generator) < p

    # Drawn on the CPU generator on any device: a seed gives the same run on the CPU and on CUDA.
    audio_kept = (~chance(config.audio_mask_prob)).float()[:, None, None]
    keep = torch.ones(batch, frames)
    keep[chance(config.prefix_drop_prob)] = 0.0
    truncated = chance(config.prefix_truncate_prob)
    cut = torch.randint(1, max(2, frames), (batch,), generator=generator)
    positions = torch.arange(frames)[None]
    keep = torch.where(truncated[:, None], keep * (positions >= cut[:, None]).float(), keep)
    noise = torch.randn(prefix.shape, generator=generator) * config.prefix_noise_std
    noised = chance(config.prefix_noise_prob).float()[:, None, None]
    device = prefix.device
    corrupted = (prefix + noised.to(device) * noise.to(device)) * keep[..., None].to(device)
    return Condition(corrupted, audio * audio_kept.to(device))


def rich(prediction: Tensor, target: Tensor, representation: MotionRepresentation, config: LossConfig) -> Tensor:
    total = prediction.new_zeros(())
    for component, weight in config.component_weights.items():
        part = representation.slices[component]
        total = total + weight * ((prediction[..., part] - target[..., part]) ** 2).mean()
    return total


@dataclass(frozen=True)
class Kinematics:
    """FK of a prediction: joint positions and the tracked bodies' root-frame positions ``[..., T, nbody, 3]`` (m)."""

    q: Tensor
    positions: Tensor

    @classmethod
    def of(cls, prediction: Tensor, representation: MotionRepresentation, config: LossConfig) -> Kinematics:
        q = representation.decode_as(prediction, config.kinematics_decode, config.dq_weight)
        q = q.to(representation.kinematics.dtype)
        return cls(q, representation.body_frames(q)[0])


def target_positions(target: Tensor, representation: MotionRepresentation) -> Tensor:
    """The target's tracked-body positions ``[..., T, nbody, 3]`` (m), from its normalized p_local."""
    stats = representation.stats
    assert stats is not None
    return stats.denormalize(target)[..., representation.slices["p_local"]].unflatten(-1, (-1, 3))


def kinematic(
    predicted: Kinematics, target: Tensor, representation: MotionRepresentation, config: LossConfig
) -> tuple[Tensor, Tensor]:
    """(position consistency in normalized p_local units, clearance hinge in cm)."""
    stats, part = representation.stats, representation.slices["p_local"]
    assert stats is not None
    positions = predicted.positions.flatten(-2).to(target)
    normalized = (positions - stats.mean[part].to(target)) / stats.std[part].to(target)
    consistency = ((normalized - target[..., part]) ** 2).mean()
    clearance = representation.kinematics.clearance(predicted.q)
    hinge = torch.relu(config.clearance_margin_m - clearance).mean() * 100.0
    return consistency, hinge.to(target)


VELOCITY_FLOOR = 0.02  # normalized q per frame: a batch at rest is judged against this spread


def velocity(prediction: Tensor, target: Tensor, representation: MotionRepresentation) -> Tensor:
    """Squared error of q's frame differences over the target's mean squared difference (one scalar).

    One scale for all joints: per-joint scales made slow joints (the torso) so stiff that their
    per-frame positions drifted off.
    """
    part = representation.slices["q"]
    wanted = target[..., part].diff(dim=1)
    spread = wanted.pow(2).mean().detach() + VELOCITY_FLOOR**2
    return ((prediction[..., part].diff(dim=1) - wanted) ** 2).mean() / spread


SPEED_FLOOR_M = 1e-3  # m per frame (0.03 m/s): a batch at rest is judged against this speed
LOG_SPEED_OFFSET = 0.1  # × the batch's mean target speed: log speed's offset (a hold is ~0, not −∞)
_NORM_EPS_M = 1e-5  # keeps the norm's gradient finite at rest


def mean_body_speed(positions: Tensor) -> Tensor:
    """Per frame, the mean over bodies of ‖p[t+1] − p[t]‖ ``[..., T − 1]`` (m per frame): BeatAlign's u_t."""
    step = positions.diff(dim=-3)
    return (step.pow(2).sum(-1) + _NORM_EPS_M**2).sqrt().mean(-1)


def speed(
    predicted: Kinematics,
    target: Tensor,
    representation: MotionRepresentation,
    weights: Tensor | None = None,
    error: str = "squared",
) -> Tensor:
    """Error of the mean body speed per frame (one scalar); `weights` [B] weigh the samples (mean 1 keeps
    the scale), none: all alike. "squared": over the target's mean squared speed; "log": of
    log(speed + `LOG_SPEED_OFFSET` × the target's mean speed), so a hold that moves is charged."""
    wanted = mean_body_speed(target_positions(target, representation))
    got = mean_body_speed(predicted.positions).to(target)
    if error == "log":
        offset = LOG_SPEED_OFFSET * (wanted.mean().detach() + SPEED_FLOOR_M)
        per_sample = ((got + offset).log() - (wanted + offset).log()).pow(2).flatten(1).mean(1)
    else:
        spread = wanted.pow(2).mean().detach() + SPEED_FLOOR_M**2
        per_sample = ((got - wanted) ** 2).flatten(1).mean(1) / spread
    return (per_sample if weights is None else per_sample * weights.to(per_sample)).mean()


def speed_weights(schedule: NoiseSchedule, t: Tensor, config: LossConfig) -> Tensor | None:
    """Per-sample weights of the speed term: ᾱ_t over its mean across the schedule ("signal"), or none."""
    if config.speed_weighting == "uniform":
        return None
    alphas_bar = schedule.alphas_bar.to(t.device)
    return alphas_bar[t] / alphas_bar.mean()


def with_recomputed_dq(window: Tensor, start: int, length: int, representation: MotionRepresentation) -> Tensor:
    """Frames [start, start + length) of `window` as a prefix, Δq recomputed from its own q (normalized)."""
    stats = representation.stats
    assert stats is not None and start >= 1
    dq_part = representation.slices["dq"]
    q = representation.decode(window[:, start - 1 : start + length])
    dq = (q[:, 1:] - q[:, :-1] - stats.mean[dq_part].to(q)) / stats.std[dq_part].to(q)
    prefix = window[:, start : start + length].clone()
    prefix[..., dq_part] = dq.to(prefix)
    return prefix


@dataclass
class LossTerms:
    total: Tensor
    terms: dict[str, float]


def training_loss(
    model: RoscoDiT,
    schedule: NoiseSchedule,
    batch: Batch,
    representation: MotionRepresentation,
    config: LossConfig,
    rollout_offset: int,
    generator: torch.Generator,
    full: bool = True,
) -> LossTerms:
    """One step's objective; `full` adds the shuffled-audio pass and the rollout (a curriculum may start without)."""
    b = batch.target.shape[0]

    def denoise(prefix: Tensor, target: Tensor, audio: Tensor) -> tuple[Tensor, Tensor, Tensor]:
        t = torch.randint(0, schedule.steps, (b,), generator=generator).to(target.device)
        noise = torch.randn(target.shape, generator=generator).to(target.device)
        noisy = schedule.q_sample(target, t, noise)
        return model(prefix, noisy, t, audio), noisy, t

    condition = corrupt(batch.prefix, batch.audio, config, generator)
    prediction, noisy, t = denoise(condition.prefix, batch.target, condition.audio)
    rich_loss = rich(prediction, batch.target, representation, config)
    predicted = Kinematics.of(prediction, representation, config)
    position, clearance = kinematic(predicted, batch.target, representation, config)
    smoothness = velocity(prediction, batch.target, representation)
    rhythm = speed(predicted, batch.target, representation, speed_weights(schedule, t, config), config.speed_error)
    total = (
        config.rich * rich_loss
        + config.kinematic_position * position
        + config.clearance * clearance
        + config.velocity * smoothness
        + config.speed * rhythm
    )
    terms = {
        "rich": rich_loss.item(),
        "kin_position": position.item(),
        "clearance": clearance.item(),
        "velocity": smoothness.item(),
        "speed": rhythm.item(),
    }
    if full:
        shuffled = model(condition.prefix, noisy, t, condition.audio.roll(1, dims=0))
        shuffled_loss = rich(shuffled, batch.target, representation, config)
        contrastive = torch.relu(rich_loss - shuffled_loss.detach() + config.contrastive_margin)
        q_part = representation.slices["q"]
        difference = (prediction[..., q_part] - shuffled[..., q_part]).abs().mean()
        separation = torch.relu(config.contrastive_margin - difference)
        prefix_frames = model.config.prefix_frames
        start = rollout_offset - prefix_frames  # RHPC's next prefix: the last committed frames
        prefix = with_recomputed_dq(prediction.detach(), start, prefix_frames, representation)
        rolled, _, _ = denoise(prefix, batch.next_target, batch.next_audio)
        rollout = rich(rolled, batch.next_target, representation, config)
        total = total + config.contrastive * contrastive + config.separation * separation + config.rollout * rollout
        terms |= {"contrastive": contrastive.item(), "separation": separation.item(), "rollout": rollout.item()}
    terms["total"] = total.item()
    return LossTerms(total, terms)
