"""The DDPM noise schedule and the samplers (DDPM, DDIM) in the streaming form RHPC needs.

ROSCO predicts the clean target x0 (paper section 4.2). Training noises x0 to x_t with
`q_sample`; sampling starts from Gaussian noise and, at every step, asks the model for x0 given the
clean prefix and the audio, then moves to the previous timestep (DDPM posterior, or the deterministic
DDIM update with `eta = 0`). Sampling takes a `torch.Generator`, so a fixed seed gives the same window.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import torch
from torch import Tensor

from models.rosco.configuration import DiffusionConfig
from models.rosco.modeling import RoscoDiT


class NoiseSchedule:
    def __init__(self, config: DiffusionConfig) -> None:
        self.config = config
        steps = config.train_steps
        if config.beta_schedule == "linear":
            betas = torch.linspace(config.beta_start, config.beta_end, steps, dtype=torch.float64)
        else:  # cosine (Nichol & Dhariwal): smoother at the ends
            s = 0.008
            t = torch.linspace(0, steps, steps + 1, dtype=torch.float64) / steps
            alphas_bar = torch.cos((t + s) / (1 + s) * math.pi / 2) ** 2
            betas = (1 - alphas_bar[1:] / alphas_bar[:-1]).clamp(max=0.999)
        self.betas = betas.float()
        self.alphas_bar = torch.cumprod(1 - betas, dim=0).float()

    @property
    def steps(self) -> int:
        return self.config.train_steps

    def q_sample(self, x0: Tensor, t: Tensor, noise: Tensor) -> Tensor:
        """x_t ~ q(x_t | x0) for integer timesteps t [B]."""
        a = self.alphas_bar.to(x0.device)[t].view(-1, *([1] * (x0.dim() - 1)))
        return a.sqrt() * x0 + (1 - a).sqrt() * noise

    def timesteps(self, sampler: str, sample_steps: int) -> list[int]:
        """The descending timesteps a sampler visits."""
        if sampler == "ddpm":
            return list(range(self.steps - 1, -1, -1))
        count = max(1, min(sample_steps, self.steps))
        return sorted({round(x) for x in torch.linspace(self.steps - 1, 0, count).tolist()}, reverse=True)


@torch.no_grad()
def sample_window(
    model: RoscoDiT,
    schedule: NoiseSchedule,
    prefix: Tensor,
    audio: Tensor,
    frames: int,
    generator: torch.Generator | list[torch.Generator] | None = None,
    sampler: str | None = None,
    sample_steps: int | None = None,
    eta: float | None = None,
    guidance: float = 1.0,
    temperature: float = 1.0,
    timing_guidance: float = 0.0,
    timing_shift: int = 8,
    timing_channels: Tensor | None = None,
    distilled: bool = False,
) -> Tensor:
    """Sample `frames` clean target frames after `prefix` [B, C, D], given audio [B, C + frames, A].

    With one generator per batch row, each row's samples equal what it would get alone: windows of
    several sessions can be denoised in one batch without changing any session's motion.

    `guidance` w ≠ 1 is classifier-free guidance on the audio: x0 = x0(no audio) + w · (x0(audio) − x0(no
    audio)), "no audio" being the zeroed features that condition corruption trains on. It costs a second
    model pass (batched with the first); w = 1 is the plain conditional sampler.

    `timing_guidance` w_τ ≠ 0 (not in the paper) adds w_τ · (x0(audio) − x0(audio delayed by `timing_shift`
    frames)): the same speech heard late has the same words and loudness, so the difference is what the
    model ties to *when* things are said — the slow-down after an onset — and only that is amplified. The
    delayed audio is the window's own, with zeros ("no audio") before its first frame; it is causal. A
    further model pass, in the same batch. `timing_channels` (a boolean mask over D; None: all) limits the
    term to some channels: RoscoModel gives it the Δq slice, since timing is where the motion slows, and
    extrapolating the poses as well walks the arms into the body.

    `distilled`: the model has the guidance embedding (a guidance-distilled student) and gives the guided x0 at
    (`guidance`, `timing_guidance`) in one pass a step, instead of the two or three passes above (its timing
    shift and channels are the ones it was distilled with).

    `temperature` τ scales the starting noise (and DDPM's / DDIM-η's step noise): τ < 1 trades variety for
    motion nearer the model's most likely one (τ = 1 is the plain sampler).
    """
    config = schedule.config
    sampler = sampler or config.sampler
    steps = schedule.timesteps(sampler, sample_steps or config.sample_steps)
    eta = config.ddim_eta if eta is None else eta
    batch, _, dim = prefix.shape
    x = temperature * _noise((batch, frames, dim), generator, prefix)
    alphas_bar = schedule.alphas_bar.to(prefix.device)
    predict = (
        _distilled_denoiser(model, prefix, audio, guidance, timing_guidance)
        if distilled
        else _denoiser(model, prefix, audio, guidance, timing_guidance, timing_shift, timing_channels)
    )
    for index, t in enumerate(steps):
        x0 = predict(x, torch.full((batch,), t, dtype=torch.long, device=prefix.device))
        t_prev = steps[index + 1] if index + 1 < len(steps) else -1
        a_t = alphas_bar[t]
        a_prev = alphas_bar[t_prev] if t_prev >= 0 else torch.tensor(1.0, device=prefix.device)
        if t_prev < 0:
            x = x0
            break
        eps = (x - a_t.sqrt() * x0) / (1 - a_t).sqrt()
        if sampler == "ddpm":
            beta = 1 - a_t / a_prev
            mean = (a_prev.sqrt() * beta * x0 + (1 - beta).sqrt() * (1 - a_prev) * x) / (1 - a_t)
            sigma = ((1 - a_prev) / (1 - a_t) * beta).sqrt()
        else:
            sigma = eta * ((1 - a_prev) / (1 - a_t) * (1 - a_t / a_prev)).sqrt()
            mean = a_prev.sqrt() * x0 + (1 - a_prev - sigma**2).clamp(min=0).sqrt() * eps
        x = mean + temperature * sigma * _noise(x.shape, generator, x)
    return x


def _denoiser(
    model: RoscoDiT,
    prefix: Tensor,
    audio: Tensor,
    guidance: float,
    timing_guidance: float,
    timing_shift: int,
    timing_channels: Tensor | None,
) -> Callable[[Tensor, Tensor], Tensor]:
    """(x_t, t) → the guided x0. The conditions (audio, no audio, delayed audio) are fixed for the window, so
    their batch is built once here, not at every denoising step."""
    conditions = [audio]
    if guidance != 1.0:
        conditions.append(torch.zeros_like(audio))
    if timing_guidance != 0.0:
        conditions.append(delayed(audio, timing_shift))
    n = len(conditions)
    if n == 1:
        return lambda x, t: model(prefix, x, t, audio)
    prefixes, audios = torch.cat([prefix] * n), torch.cat(conditions)
    mask = None if timing_channels is None else timing_channels.to(prefix.dtype)

    def predict(x: Tensor, t: Tensor) -> Tensor:
        predictions = model(prefixes, torch.cat([x] * n), torch.cat([t] * n), audios).chunk(n)
        silent = predictions[1] if guidance != 1.0 else None
        late = predictions[-1] if timing_guidance != 0.0 else None
        return guided(predictions[0], silent, late, guidance, timing_guidance, mask)

    return predict


def _distilled_denoiser(
    model: RoscoDiT, prefix: Tensor, audio: Tensor, guidance: float, timing_guidance: float
) -> Callable[[Tensor, Tensor], Tensor]:
    """(x_t, t) → a guidance-distilled student's x0 at (w, w_τ): one model pass."""
    if model.guidance_embedding is None:
        raise ValueError("distilled sampling needs a checkpoint with the guidance embedding (guidance_embedding)")
    weights = prefix.new_tensor([guidance, timing_guidance]).expand(prefix.shape[0], 2)
    return lambda x, t: model(prefix, x, t, audio, weights)


def guided(
    conditional: Tensor,
    silent: Tensor | None,
    late: Tensor | None,
    guidance: float | Tensor,
    timing_guidance: float | Tensor,
    mask: Tensor | None,
) -> Tensor:
    """The guided x0 from the model's passes: x0(audio), x0(no audio) (None: w = 1) and x0(audio heard late)
    (None: w_τ = 0). The weights are numbers or tensors broadcasting over [B, K, D] (per row, [B, 1, 1]);
    `mask` [D] limits the timing term to some channels (None: all)."""
    x0 = conditional if silent is None else silent + guidance * (conditional - silent)
    if late is None:
        return x0
    timing = timing_guidance * (conditional - late)
    return x0 + (timing if mask is None else timing * mask)


def delayed(audio: Tensor, frames: int) -> Tensor:
    """audio [B, T, A] heard `frames` later: row t is row t − frames, zeros before the first."""
    if frames <= 0:
        raise ValueError(f"the delay must be at least one frame, got {frames}")
    out = torch.zeros_like(audio)
    out[:, frames:] = audio[:, : audio.shape[1] - frames]
    return out


def _noise(
    shape: tuple[int, ...] | torch.Size, generator: torch.Generator | list[torch.Generator] | None, like: Tensor
) -> Tensor:
    if isinstance(generator, list):
        rows = [torch.randn(tuple(shape[1:]), generator=g, dtype=like.dtype) for g in generator]
        return torch.stack(rows).to(like.device)
    return torch.randn(tuple(shape), generator=generator, dtype=like.dtype).to(like.device)
