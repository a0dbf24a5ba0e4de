"""Guidance distillation: the student starts as its teacher, learns the teacher's guided x0, and samples in one pass."""

from __future__ import annotations

from dataclasses import replace

import pytest
import torch

from models.rosco.configuration import DistillationConfig, RoscoConfig
from models.rosco.dataset import Batch
from models.rosco.diffusion import NoiseSchedule, sample_window
from models.rosco.distillation import distillation_loss, draw_weights, teacher_target
from models.rosco.losses import LossTerms
from models.rosco.modeling import RoscoDiT
from models.rosco.sampling import SamplingSettings
from models.rosco.train import load_resumed, optimizer_step, representation_for
from tests.unit.rosco.test_modeling import randomized

torch.set_num_threads(1)

TINY = RoscoConfig.small(d_model=32, n_blocks=1, n_heads=2, ffn_dim=64, dropout=0.0, target_frames=20)
SERVICE = DistillationConfig(guidance=3.0, timing_guidance=2.0, anchor_fraction=0.5)
PLAIN = DistillationConfig(guidance=1.0, timing_guidance=0.0, anchor_fraction=1.0)


def teacher_and_student() -> tuple[RoscoDiT, RoscoDiT]:
    teacher = randomized(TINY).requires_grad_(False)
    student = RoscoDiT(replace(TINY, guidance_embedding=True))
    added = load_resumed(student, teacher.state_dict())
    assert sorted(added) == [f"guidance_embedding.{i}.{kind}" for i in (0, 2) for kind in ("bias", "weight")]
    return teacher, student.eval()


def fixed_batch(size: int = 4) -> Batch:
    generator = torch.Generator().manual_seed(7)
    c, k, d, a = TINY.prefix_frames, TINY.target_frames, TINY.motion_dim, TINY.audio_dim
    shapes = ((size, c, d), (size, k, d), (size, c + k, a), (size, k, d), (size, c + k, a))
    return Batch(*(torch.randn(shape, generator=generator) for shape in shapes))


def terms(student: RoscoDiT, teacher: RoscoDiT, config: DistillationConfig, seed: int = 0) -> LossTerms:
    schedule, representation = NoiseSchedule(TINY.diffusion), representation_for()
    generator = torch.Generator().manual_seed(seed)
    return distillation_loss(student, teacher, schedule, fixed_batch(), representation, TINY.loss, config, generator)


def loss_of(student: RoscoDiT, teacher: RoscoDiT, config: DistillationConfig, seed: int = 0) -> torch.Tensor:
    return terms(student, teacher, config, seed).total.detach()


def test_the_added_embedding_leaves_the_loaded_teachers_outputs_unchanged() -> None:
    teacher, student = teacher_and_student()
    generator = torch.Generator().manual_seed(1)
    prefix, noisy = torch.randn(2, 10, 397, generator=generator), torch.randn(2, 20, 397, generator=generator)
    audio, t = torch.randn(2, 30, 84, generator=generator), torch.tensor([5, 900])
    expected = teacher(prefix, noisy, t, audio)
    assert torch.equal(student(prefix, noisy, t, audio), expected)  # no weights: the plain (1, 0)
    assert torch.equal(student(prefix, noisy, t, audio, torch.tensor([[3.0, 2.0], [1.5, 0.5]])), expected)
    with pytest.raises(ValueError, match="guidance embedding"):
        teacher(prefix, noisy, t, audio, torch.tensor([[3.0, 2.0], [3.0, 2.0]]))


def test_the_loss_is_zero_when_the_student_is_the_teacher_without_guidance() -> None:
    teacher, student = teacher_and_student()
    assert loss_of(student, teacher, PLAIN).item() < 1e-10
    assert loss_of(student, teacher, SERVICE).item() > 1e-6  # guidance moves x0: there is something to learn


def test_one_distillation_step_reduces_the_loss_on_a_fixed_batch() -> None:
    teacher, student = teacher_and_student()
    before = loss_of(student, teacher, SERVICE).item()
    optimizer = torch.optim.SGD(student.parameters(), lr=0.05)
    student.train()
    optimizer_step(student, optimizer, TINY, lambda: terms(student, teacher, SERVICE))
    assert loss_of(student.eval(), teacher, SERVICE).item() < before


def test_the_loss_is_deterministic_under_a_seed() -> None:
    teacher, student = teacher_and_student()
    assert torch.equal(loss_of(student, teacher, SERVICE, seed=3), loss_of(student, teacher, SERVICE, seed=3))
    assert not torch.equal(loss_of(student, teacher, SERVICE, seed=3), loss_of(student, teacher, SERVICE, seed=4))


def test_weights_are_the_anchor_for_its_share_of_rows_and_uniform_in_the_ranges_elsewhere() -> None:
    config = DistillationConfig(anchor_fraction=0.5, guidance_range=(1.0, 4.0), timing_guidance_range=(0.0, 3.0))
    weights = draw_weights(4000, config, torch.Generator().manual_seed(0))
    anchored = (weights == torch.tensor([3.0, 2.0])).all(dim=1)
    assert 0.45 < anchored.float().mean() < 0.55
    rest = weights[~anchored]
    assert rest[:, 0].min() >= 1.0 and rest[:, 0].max() <= 4.0 and rest[:, 1].min() >= 0.0 and rest[:, 1].max() <= 3.0
    assert torch.equal(weights, draw_weights(4000, config, torch.Generator().manual_seed(0)))


def test_the_teachers_target_is_its_guided_x0_row_by_row() -> None:
    """Per-row weights give each row what the sampler's guidance gives it alone at those weights."""
    teacher, _ = teacher_and_student()
    schedule, representation = NoiseSchedule(TINY.diffusion), representation_for()
    batch, mask, k = fixed_batch(2), representation.channels(SERVICE.timing_components), TINY.target_frames
    seeds, weights = (2, 3), torch.tensor([[3.0, 2.0], [1.5, 0.0]])
    # One DDIM step from the first timestep returns the guided x0 of the starting noise itself.
    noise = torch.cat([torch.randn(1, k, TINY.motion_dim, generator=torch.Generator().manual_seed(s)) for s in seeds])
    t = torch.full((2,), schedule.steps - 1)
    target = teacher_target(teacher, batch.prefix, noise, t, batch.audio, weights, 8, mask)
    for row, (seed, (w, w_timing)) in enumerate(zip(seeds, weights.tolist(), strict=True)):
        alone = sample_window(
            teacher, schedule, batch.prefix[row : row + 1], batch.audio[row : row + 1], k,
            torch.Generator().manual_seed(seed), "ddim", 1, guidance=w, timing_guidance=w_timing, timing_channels=mask,
        )  # fmt: skip
        assert torch.allclose(target[row], alone[0], atol=1e-5)
    assert not torch.allclose(target[0], teacher(batch.prefix, noise, t, batch.audio)[0], atol=1e-3)


class PassCounter:
    """Rows through the model per forward call: guidance's passes run as one call of several batches."""

    def __init__(self, model: RoscoDiT) -> None:
        self.rows: list[int] = []
        model.register_forward_hook(lambda _module, inputs, _output: self.rows.append(inputs[0].shape[0]))


@pytest.mark.parametrize("steps", [3, 5])
def test_the_distilled_sampler_runs_one_pass_per_step_where_guidance_runs_three(steps: int) -> None:
    teacher, student = teacher_and_student()
    schedule = NoiseSchedule(TINY.diffusion)
    batch = fixed_batch(2)
    teacher_passes, student_passes = PassCounter(teacher), PassCounter(student)
    guided = {"guidance": 3.0, "timing_guidance": 2.0}
    sample_window(teacher, schedule, batch.prefix, batch.audio, 20, None, "ddim", steps, **guided)
    sample_window(student, schedule, batch.prefix, batch.audio, 20, None, "ddim", steps, **guided, distilled=True)
    assert teacher_passes.rows == [3 * 2] * steps
    assert student_passes.rows == [2] * steps
    with pytest.raises(ValueError, match="guidance embedding"):
        sample_window(teacher, schedule, batch.prefix, batch.audio, 20, None, "ddim", steps, distilled=True)


def test_distilled_sampling_is_deterministic_and_each_batch_row_gets_what_it_would_alone() -> None:
    _, student = teacher_and_student()
    with torch.no_grad():  # a student that has learned something: its embedding carries the weights
        student.guidance_embedding[2].weight.normal_(0.0, 0.05, generator=torch.Generator().manual_seed(9))
    schedule, batch = NoiseSchedule(TINY.diffusion), fixed_batch(2)

    def sample(rows: slice, seeds: list[int]) -> torch.Tensor:
        generators = [torch.Generator().manual_seed(s) for s in seeds]
        return sample_window(
            student, schedule, batch.prefix[rows], batch.audio[rows], 20, generators, "ddim", 4,
            guidance=3.0, timing_guidance=2.0, distilled=True,
        )  # fmt: skip

    together = sample(slice(0, 2), [1, 2])
    assert torch.equal(together, sample(slice(0, 2), [1, 2]))
    for row, seed in enumerate((1, 2)):
        assert torch.allclose(together[row], sample(slice(row, row + 1), [seed])[0], atol=1e-5)
    plain = sample_window(student, schedule, batch.prefix, batch.audio, 20, [torch.Generator().manual_seed(1)] * 2)
    assert not torch.allclose(together[0], plain[0], atol=1e-4)  # the weights reach the samples


def test_the_first_window_of_a_distilled_student_is_its_plain_one_pass_sampler() -> None:
    settings = SamplingSettings(guidance=3.0, timing_guidance=2.0, first_window_steps=2, guidance_mode="distilled")
    first = settings.for_step(0)
    assert (first.guidance, first.timing_guidance, first.distilled) == (1.0, 0.0, True)


def test_settings_and_config_values_are_validated() -> None:
    with pytest.raises(ValueError, match="guidance_mode"):
        SamplingSettings(guidance_mode="fast")
    with pytest.raises(ValueError, match="guidance_range"):
        DistillationConfig(guidance_range=(4.0, 1.0))
    with pytest.raises(ValueError, match="anchor_fraction"):
        DistillationConfig(anchor_fraction=1.5)
    with pytest.raises(ValueError, match="timing_components"):
        DistillationConfig(timing_components=("elbows",))
    config = RoscoConfig.small(guidance_embedding=True, distillation=DistillationConfig(clearance=0.5))
    assert RoscoConfig.from_dict(config.to_dict()) == config  # the ranges come back from JSON lists as tuples
