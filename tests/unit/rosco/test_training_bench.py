"""`mira bench train` times the real training step; `train.device` picks CUDA only when torch sees one."""

from __future__ import annotations

import json

import pytest
import torch

from mira.cli import main
from mira_common.paths import repo_root
from models.rosco.configuration import RoscoConfig, TrainConfig
from models.rosco.train import training_device


def test_the_training_bench_times_both_step_kinds_on_the_configs_shapes(capsys: pytest.CaptureFixture[str]) -> None:
    config = repo_root() / "configs" / "rosco" / "tiny.yaml"
    arguments = ["bench", "train", "--config", str(config), "--steps", "1", "--threads", "1", "--json"]
    assert main([*arguments, "--set", "train.batch_size=2"]) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert report["device"] == "cpu" and report["batch_size"] == 2 and report["frames"] == 10 + 50
    matched, full = (
        report["rows"]["matched pass / 1 thread(s)"],
        report["rows"]["full (+ shuffled, rollout) / 1 thread(s)"],
    )
    for row in (matched, full):
        assert row["samples_per_s"] == pytest.approx(2 / row["s_per_step_p50"], rel=0.01)
        assert row["peak_memory_mib"] > 0
    assert full["s_per_step_p50"] > matched["s_per_step_p50"]  # three model passes against one


def test_auto_trains_on_cuda_when_torch_sees_one_and_cuda_without_a_gpu_is_an_error() -> None:
    assert training_device("cpu") == torch.device("cpu")
    if torch.cuda.is_available():
        assert training_device("auto").type == "cuda"
    else:  # this repository's pinned torch is the CPU wheel
        assert training_device("auto") == torch.device("cpu")
        with pytest.raises(RuntimeError, match="no CUDA device"):
            training_device("cuda")
    with pytest.raises(ValueError, match=r"train\.device"):
        RoscoConfig.small(train=TrainConfig(device="tpu"))  # type: ignore[arg-type]
