"""ROSCO-DiT: sizes, causality (committed frames never depend on the window's tail), sampling determinism."""

from __future__ import annotations

import pytest
import torch

from models.rosco.configuration import DiffusionConfig, RoscoConfig
from models.rosco.diffusion import NoiseSchedule, delayed, sample_window
from models.rosco.modeling import RoscoDiT, causal_fir

torch.set_num_threads(1)


def randomized(config: RoscoConfig) -> RoscoDiT:
    """A model whose zero-initialized AdaLN layers are randomized, so every path carries signal."""
    model = RoscoDiT(config).eval()
    generator = torch.Generator().manual_seed(0)
    with torch.no_grad():
        for parameter in model.parameters():
            if not parameter.abs().sum():
                parameter.copy_(torch.randn(parameter.shape, generator=generator) * 0.02)
    return model


@pytest.mark.parametrize(("preset", "millions"), [("paper", 14.6), ("mid", 6.4), ("small", 2.1)])
def test_sizes(preset: str, millions: float) -> None:
    model = RoscoDiT(getattr(RoscoConfig, preset)())
    assert model.parameter_count() / 1e6 == pytest.approx(millions, abs=0.1)


@pytest.mark.parametrize(
    ("taps", "history", "frame_audio"),
    [
        ((1.0,), "prefix", False),
        ((0.25, 0.5, 0.25), "prefix", False),
        ((0.25, 0.5, 0.25), "head", False),
        ((1.0,), "prefix", True),
    ],
)
def test_outputs_up_to_frame_t_ignore_motion_noise_and_audio_after_t(
    taps: tuple[float, ...], history: str, frame_audio: bool
) -> None:
    config = RoscoConfig.small(dropout=0.0, output_taps=taps, taps_history=history, frame_audio=frame_audio)
    model = randomized(config)
    generator = torch.Generator().manual_seed(1)
    prefix, noisy = torch.randn(2, 10, 397, generator=generator), torch.randn(2, 50, 397, generator=generator)
    audio = torch.randn(2, 60, 84, generator=generator)
    t = torch.tensor([3, 700])
    base = model(prefix, noisy, t, audio)
    changed_noisy, changed_audio = noisy.clone(), audio.clone()
    changed_noisy[:, 15:] = torch.randn(2, 35, 397, generator=generator)
    changed_audio[:, 10 + 15 :] = torch.randn(2, 35, 84, generator=generator)
    changed = model(prefix, changed_noisy, t, changed_audio)
    assert torch.equal(base[:, :15], changed[:, :15])  # the 15 committed frames
    assert (base[:, 15:] - changed[:, 15:]).abs().max() > 1e-3  # the tail does depend on them


def test_sampling_is_deterministic_under_a_seed_and_the_committed_frames_need_no_tail() -> None:
    config = RoscoConfig.small(dropout=0.0)
    model, schedule = randomized(config), NoiseSchedule(config.diffusion)
    prefix, audio = torch.zeros(1, 10, 397), torch.randn(1, 60, 84, generator=torch.Generator().manual_seed(2))
    first = sample_window(model, schedule, prefix, audio, 50, torch.Generator().manual_seed(7))
    again = sample_window(model, schedule, prefix, audio, 50, torch.Generator().manual_seed(7))
    assert torch.equal(first, again)
    assert torch.isfinite(first).all()
    for sampler in ("ddpm", "ddim"):
        window = sample_window(model, schedule, prefix, audio, 50, torch.Generator(), sampler, 5)
        assert window.shape == (1, 50, 397) and torch.isfinite(window).all()


def test_output_taps_filter_the_window_causally_and_cancel_frame_to_frame_alternation() -> None:
    taps, none = (0.25, 0.5, 0.25), torch.zeros(1, 0, 1)
    ramp = torch.arange(6.0).view(1, 6, 1)
    assert causal_fir(ramp, taps, none).flatten().tolist() == [0.0, 0.25, 1.0, 2.0, 3.0, 4.0]
    # With the prefix as history, a ramp that continues the prefix is delayed by one frame, no slow-down.
    assert causal_fir(ramp, taps, torch.tensor([-3.0, -2.0, -1.0]).view(1, 3, 1)).flatten().tolist() == [
        -1.0,
        0.0,
        1.0,
        2.0,
        3.0,
        4.0,
    ]
    assert causal_fir(ramp, taps, torch.tensor([-1.0]).view(1, 1, 1)).flatten().tolist()[:2] == [-0.75, 0.0]
    alternating = torch.tensor([1.0, -1.0] * 4).view(1, 8, 1)
    assert causal_fir(alternating, taps, none)[:, 2:].abs().max() == 0.0  # zero gain at Nyquist
    held = torch.full((1, 5, 2), 0.7)
    assert torch.allclose(causal_fir(held, taps, held[:, :2]), held)  # unit gain at rest
    with pytest.raises(ValueError, match="sum to 1"):
        RoscoConfig.small(output_taps=(0.5, 0.4))


def test_with_head_history_the_prefix_reaches_the_window_only_through_the_network() -> None:
    """The "prefix" history mixes the clean prefix into the first frames (the filter's delay, which slows
    every window's start); the "head" history filters the head's own prefix outputs instead."""
    generator = torch.Generator().manual_seed(4)
    prefix, noisy = torch.randn(1, 10, 397, generator=generator), torch.randn(1, 50, 397, generator=generator)
    audio, t = torch.randn(1, 60, 84, generator=generator), torch.tensor([50])
    moved = prefix + 1.0
    for history, prefix_enters_directly in (("prefix", True), ("head", False)):
        model = randomized(RoscoConfig.small(dropout=0.0, output_taps=(0.25, 0.5, 0.25), taps_history=history))
        with torch.no_grad():
            model.motion_in.weight.zero_()  # the network no longer reads motion values
        difference = model(moved, noisy, t, audio) - model(prefix, noisy, t, audio)
        assert (difference[:, :2].abs().max() > 0.1) == prefix_enters_directly
        assert torch.equal(difference[:, 2:], torch.zeros_like(difference[:, 2:]))
    with pytest.raises(ValueError, match="taps_history"):
        RoscoConfig.small(taps_history="tail")


def test_frame_audio_starts_as_the_plain_model_and_then_carries_each_frames_audio() -> None:
    plain = randomized(RoscoConfig.small(dropout=0.0))
    with_frame_audio = RoscoDiT(RoscoConfig.small(dropout=0.0, frame_audio=True)).eval()
    missing, unexpected = with_frame_audio.load_state_dict(plain.state_dict(), strict=False)
    assert sorted(missing) == ["frame_audio.bias", "frame_audio.weight"] and not unexpected
    generator = torch.Generator().manual_seed(3)
    prefix, noisy = torch.randn(1, 10, 397, generator=generator), torch.randn(1, 20, 397, generator=generator)
    audio, t = torch.randn(1, 30, 84, generator=generator), torch.tensor([500])
    assert torch.equal(with_frame_audio(prefix, noisy, t, audio), plain(prefix, noisy, t, audio))
    assert with_frame_audio.frame_audio is not None
    with torch.no_grad():
        with_frame_audio.frame_audio.weight.normal_(0.0, 0.05, generator=generator)
    assert (with_frame_audio(prefix, noisy, t, audio) - plain(prefix, noisy, t, audio)).abs().max() > 1e-3


def test_config_round_trips_through_a_dict() -> None:
    config = RoscoConfig.mid(target_frames=80, output_taps=(0.5, 0.5))
    assert RoscoConfig.from_dict(config.to_dict()) == config
    with pytest.raises(ValueError, match="unknown"):
        RoscoConfig.from_dict({"no_such_field": 1})


def test_a_batch_with_one_generator_per_row_samples_what_each_row_would_alone() -> None:
    config = RoscoConfig.small(dropout=0.0)
    model, schedule = randomized(config), NoiseSchedule(config.diffusion)
    generator = torch.Generator().manual_seed(3)
    prefix, audio = torch.randn(2, 10, 397, generator=generator), torch.randn(2, 60, 84, generator=generator)
    batched = sample_window(model, schedule, prefix, audio, 50, [torch.Generator().manual_seed(s) for s in (1, 2)])
    for row, seed in enumerate((1, 2)):
        alone = sample_window(
            model, schedule, prefix[row : row + 1], audio[row : row + 1], 50, torch.Generator().manual_seed(seed)
        )
        assert torch.allclose(batched[row], alone[0], atol=1e-5)


def test_audio_guidance_extrapolates_from_the_silent_prediction() -> None:
    """w = 1 is the plain sampler; w = 0 ignores the audio (= sampling with zeroed audio); other w mix the two."""
    config = RoscoConfig.small(dropout=0.0)
    model, schedule = randomized(config), NoiseSchedule(config.diffusion)
    generator = torch.Generator().manual_seed(4)
    prefix, audio = torch.randn(1, 10, 397, generator=generator), torch.randn(1, 60, 84, generator=generator)

    def sample(audio: torch.Tensor, guidance: float) -> torch.Tensor:
        return sample_window(
            model, schedule, prefix, audio, 50, torch.Generator().manual_seed(5), "ddim", 1, guidance=guidance
        )

    plain, silent = sample(audio, 1.0), sample(torch.zeros_like(audio), 1.0)
    assert torch.allclose(sample(audio, 1.0), plain)
    assert torch.allclose(sample(audio, 0.0), silent, atol=1e-5)
    # one DDIM step returns x0 itself, so the guided window is exactly the extrapolation
    assert torch.allclose(sample(audio, 3.0), silent + 3.0 * (plain - silent), atol=1e-4)
    assert not torch.allclose(plain, silent, atol=1e-3)


def test_timing_guidance_contrasts_the_audio_with_itself_heard_late() -> None:
    """w_τ = 0 is the plain sampler; otherwise x0 moves by w_τ · (x0(audio) − x0(audio delayed)), on top of
    the audio guidance, in the chosen channels only."""
    config = RoscoConfig.small(dropout=0.0)
    model, schedule = randomized(config), NoiseSchedule(config.diffusion)
    generator = torch.Generator().manual_seed(8)
    prefix, audio = torch.randn(1, 10, 397, generator=generator), torch.randn(1, 60, 84, generator=generator)

    def sample(audio: torch.Tensor, guidance: float = 1.0, timing: float = 0.0, **options: object) -> torch.Tensor:
        return sample_window(
            model,
            schedule,
            prefix,
            audio,
            50,
            torch.Generator().manual_seed(5),
            "ddim",
            1,
            guidance=guidance,
            timing_guidance=timing,
            timing_shift=4,
            **options,
        )

    plain, late, silent = sample(audio), sample(delayed(audio, 4)), sample(torch.zeros_like(audio))
    assert not torch.allclose(plain, late, atol=1e-3)
    assert torch.equal(sample(audio, timing=0.0), plain)
    # one DDIM step returns x0 itself, so the guided window is exactly the combination
    term = 2.0 * (plain - late)
    assert torch.allclose(sample(audio, timing=2.0), plain + term, atol=1e-4)
    both = silent + 3.0 * (plain - silent) + term
    assert torch.allclose(sample(audio, guidance=3.0, timing=2.0), both, atol=1e-4)
    dq = torch.zeros(397, dtype=torch.bool)
    dq[32:64] = True
    only_dq = sample(audio, timing=2.0, timing_channels=dq)
    assert torch.allclose(only_dq[..., dq], (plain + term)[..., dq], atol=1e-4)
    assert torch.allclose(only_dq[..., ~dq], plain[..., ~dq], atol=1e-5)


def test_delayed_audio_is_the_past_shifted_in() -> None:
    audio = torch.arange(2 * 6 * 3, dtype=torch.float32).reshape(2, 6, 3)
    late = delayed(audio, 2)
    assert torch.equal(late[:, :2], torch.zeros(2, 2, 3))
    assert torch.equal(late[:, 2:], audio[:, :4])
    with pytest.raises(ValueError):
        delayed(audio, 0)


@pytest.mark.parametrize("sampler", ["ddim", "ddpm"])
def test_sampling_temperature_scales_the_noise_and_zero_leaves_none(sampler: str) -> None:
    """τ = 1 is the plain sampler; τ = 0 is one deterministic path, whatever the seed."""
    config = RoscoConfig.small(dropout=0.0, diffusion=DiffusionConfig(train_steps=20))
    model, schedule = randomized(config), NoiseSchedule(config.diffusion)
    generator = torch.Generator().manual_seed(6)
    prefix, audio = torch.randn(1, 10, 397, generator=generator), torch.randn(1, 60, 84, generator=generator)

    def sample(seed: int, **temperature: float) -> torch.Tensor:
        generator = torch.Generator().manual_seed(seed)
        return sample_window(model, schedule, prefix, audio, 50, generator, sampler, 4, **temperature)

    assert torch.equal(sample(1), sample(1, temperature=1.0))
    assert torch.allclose(sample(1, temperature=0.0), sample(2, temperature=0.0))
    assert not torch.allclose(sample(1), sample(2), atol=1e-3)
    spread = (sample(1, temperature=0.5) - sample(2, temperature=0.5)).std()
    assert 0 < spread < (sample(1) - sample(2)).std()
