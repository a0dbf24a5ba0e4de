"""The weight average that checkpoints sample with."""

from __future__ import annotations

import pytest
import torch
from torch import nn

from models.rosco.ema import WeightAverage


def test_the_average_follows_the_weights_with_a_warming_decay() -> None:
    live = nn.Linear(2, 1, bias=False)
    nn.init.zeros_(live.weight)
    average = WeightAverage(live, decay=0.9)
    assert average.current_decay() == pytest.approx(0.1)  # (1 + 0) / (10 + 0): the first update mostly copies
    with torch.no_grad():
        live.weight.fill_(1.0)
    average.update(live)
    assert torch.allclose(average.model.weight, torch.full((1, 2), 0.9))
    for _ in range(200):
        average.update(live)
    assert average.current_decay() == 0.9  # warmed up to the configured decay
    assert torch.allclose(average.model.weight, torch.ones(1, 2), atol=1e-6)


def test_the_average_is_a_separate_frozen_copy() -> None:
    live = nn.Linear(2, 1)
    average = WeightAverage(live, decay=0.99, updates=1000)
    with torch.no_grad():
        live.weight.add_(1.0)
    assert not torch.equal(average.model.weight, live.weight)
    assert not average.model.training and not any(p.requires_grad for p in average.model.parameters())
    average.update(live)
    assert average.updates == 1001


def test_a_decay_outside_zero_to_one_is_refused() -> None:
    with pytest.raises(ValueError, match="decay"):
        WeightAverage(nn.Linear(1, 1), decay=1.0)
