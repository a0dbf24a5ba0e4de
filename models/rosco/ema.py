"""An exponential moving average of the model's weights: the weights a checkpoint samples with.

Diffusion models are sampled from averaged weights (DDPM, diffusion_policy): with batches of 16 the raw
weights carry the last steps' gradient noise. (It did not cut ROSCO's output jitter; the velocity term
did — see the model card.) The decay warms up as (1 + n) / (10 + n) over the first updates,
so an average started late (a resumed run) does not hold on to its starting weights.
"""

from __future__ import annotations

import copy

import torch
from torch import nn


class WeightAverage:
    def __init__(self, model: nn.Module, decay: float, updates: int = 0) -> None:
        if not 0 <= decay < 1:
            raise ValueError(f"EMA decay {decay} must be in [0, 1)")
        self.decay, self.updates = decay, updates
        self.model = copy.deepcopy(model).eval().requires_grad_(False)

    def current_decay(self) -> float:
        return min(self.decay, (1 + self.updates) / (10 + self.updates))

    @torch.no_grad()
    def update(self, model: nn.Module) -> None:
        decay = self.current_decay()
        for averaged, live in zip(self.model.parameters(), model.parameters(), strict=True):
            averaged.lerp_(live.detach(), 1 - decay)
        self.updates += 1
