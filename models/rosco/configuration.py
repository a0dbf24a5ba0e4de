"""ROSCO's model, diffusion and training configuration (paper sections 4.2–4.3, 5.1), as dataclasses.

Every size is a field. `RoscoConfig.paper()` is the paper's model (d = 256, 8 Prefix-DiT blocks,
FFN 1024, dropout 0.1); `mid()` and `small()` are the sizes that train in CPU hours (docs/rosco.md,
"Training", has the cost). A config round-trips through a plain dict, so it is saved beside each checkpoint.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields, is_dataclass, replace
from typing import Any, Literal, Self, get_args, get_origin, get_type_hints

# The parts of the rich motion vector, in its order (models/rosco/representation.py lays them out).
COMPONENTS = ("q", "dq", "p_local", "r6d")


def _check_choices(config: Any, prefix: str = "") -> None:
    """Every `Literal` field, nested configs' too, holds one of its values (dataclasses check no types)."""
    for name, kind in get_type_hints(type(config)).items():
        value = getattr(config, name)
        if get_origin(kind) is Literal and value not in get_args(kind):
            choices = ", ".join(repr(choice) for choice in get_args(kind))
            raise ValueError(f"{prefix}{name} must be one of {choices}, got {value!r}")
        if is_dataclass(value):
            _check_choices(value, f"{prefix}{name}.")


@dataclass(frozen=True)
class DiffusionConfig:
    train_steps: int = 1000  # DDPM timesteps
    beta_schedule: Literal["linear", "cosine"] = "cosine"
    beta_start: float = 1e-4
    beta_end: float = 0.02
    sampler: Literal["ddpm", "ddim"] = "ddim"
    sample_steps: int = 10  # ddim steps at inference (ddpm always uses train_steps)
    ddim_eta: float = 0.0


@dataclass(frozen=True)
class LossConfig:
    """L = L_rich + λ_kin L_kin + λ_roll L_roll + λ_con L_con (paper section 4.3); weights here."""

    rich: float = 1.0
    component_weights: dict[str, float] = field(
        default_factory=lambda: {"q": 1.0, "dq": 1.0, "p_local": 1.0, "r6d": 0.5}
    )
    kinematic_position: float = 0.5  # FK position consistency, on denormalized q
    clearance: float = 0.5  # hinge on the collision clearance margin
    clearance_margin_m: float = 0.03
    velocity: float = 0.0  # not in the paper: q's frame differences match the target's, relative to its speed
    speed: float = 0.0  # not in the paper: FK(q̂)'s mean body speed per frame matches the target's
    # Which samples the speed term weighs: "uniform" = all timesteps alike; "signal" = each by ᾱ_t (its
    # signal share, over the schedule's mean). At high noise the best x0 is a blur of the possible strokes,
    # whose speed is flat; "signal" asks for the speed profile where x_t has already fixed the stroke.
    speed_weighting: Literal["uniform", "signal"] = "uniform"
    # How the speed term compares speeds: "squared" = squared error over the batch's mean squared speed;
    # "log" = squared error of log(speed + 0.1 × the batch's mean speed): moving where the target holds
    # still costs as much as a stroke of the wrong size (squared, a hold at 0.3 of the mean costs ~0.09).
    speed_error: Literal["squared", "log"] = "squared"
    # How the FK terms (position, clearance, speed) read q from a prediction: "q" = its q slice (the paper);
    # "q_dq" = fitted to its q and Δq slices, as `rosco.decode: q_dq` executes it (weight `dq_weight`).
    kinematics_decode: Literal["q", "q_dq"] = "q"
    dq_weight: float = 16.0
    rollout: float = 0.5  # two-step autoregressive rollout
    contrastive: float = 0.1  # audio contrastive (shuffled audio must reconstruct worse)
    contrastive_margin: float = 0.05
    separation: float = 0.1  # q predictions under matched vs shuffled audio must differ
    audio_mask_prob: float = 0.1  # condition corruption: audio features zeroed
    prefix_drop_prob: float = 0.1  # prefix removed (zeros: the session-start condition)
    prefix_truncate_prob: float = 0.1  # only the last few prefix frames kept
    prefix_noise_prob: float = 0.1
    prefix_noise_std: float = 0.1


@dataclass(frozen=True)
class TrainConfig:
    batch_size: int = 16
    lr: float = 3e-4
    weight_decay: float = 0.01
    warmup_steps: int = 200
    max_steps: int = 10_000
    grad_clip: float = 1.0
    seed: int = 0
    threads: int = 1
    val_every: int = 500
    checkpoint_every: int = 250
    log_every: int = 20
    bf16: bool = False  # CPU autocast; attention is explicit math, whose bf16 backward is fast on CPU
    ema_decay: float = 0.999  # weight average the checkpoint samples with (0: the raw weights)
    curriculum_full_after: int = 0  # steps of single-pass training before the shuffled pass and rollout join
    device: Literal["auto", "cpu", "cuda"] = "auto"  # auto: CUDA when torch sees one, else the CPU


@dataclass(frozen=True)
class DistillationConfig:
    """Guidance distillation (Meng et al. 2023, stage one; `mira train rosco --distil-from`): the student learns,
    in one pass conditioned on (w, w_τ), the frozen teacher's guided x0 — its three passes — at those weights.

    Each batch row draws its weights: a share `anchor_fraction` exactly at the weights the service samples with
    (where the student must be best), the rest uniform over the ranges (so nearby weights stay usable)."""

    guidance: float = 3.0  # the anchor: the service's audio guidance w …
    timing_guidance: float = 2.0  # … and timing guidance w_τ
    anchor_fraction: float = 0.5
    guidance_range: tuple[float, float] = (1.0, 4.0)
    timing_guidance_range: tuple[float, float] = (0.0, 3.0)
    # The teacher's timing term, as the service computes it (`rosco.timing_shift_frames`, `timing_components`):
    # the student learns this one contrast, so sampling it with another shift or mask is refused.
    timing_shift_frames: int = 8
    timing_components: tuple[str, ...] = ("dq",)
    # Clearance hinge on the student's prediction (LossConfig's margin): the teacher's extrapolated x0 is not
    # itself kept clear of the body, so the student is asked to be.
    clearance: float = 0.0

    def __post_init__(self) -> None:
        for name in ("guidance_range", "timing_guidance_range", "timing_components"):
            object.__setattr__(self, name, tuple(getattr(self, name)))  # YAML / JSON give lists
        for name in ("guidance_range", "timing_guidance_range"):
            low, high = getattr(self, name)
            if not low <= high:
                raise ValueError(f"distillation.{name} must be (low, high) with low <= high, got {(low, high)}")
        if not 0 <= self.anchor_fraction <= 1:
            raise ValueError(f"distillation.anchor_fraction must be in [0, 1], got {self.anchor_fraction}")
        if self.timing_shift_frames < 1:
            raise ValueError(f"distillation.timing_shift_frames must be >= 1, got {self.timing_shift_frames}")
        if not self.timing_components or not set(self.timing_components) <= set(COMPONENTS):
            raise ValueError(f"distillation.timing_components must be some of {COMPONENTS}")
        if self.clearance < 0:
            raise ValueError(f"distillation.clearance must be >= 0, got {self.clearance}")


@dataclass(frozen=True)
class RoscoConfig:
    motion_dim: int = 397  # [q, Δq, p_local, R_6D] of the S1 (models/rosco/representation.py)
    audio_dim: int = 84  # models/rosco/features.py
    d_model: int = 256
    n_blocks: int = 8
    n_heads: int = 4
    ffn_dim: int = 1024
    dropout: float = 0.1
    audio_kernel: int = 3
    audio_dilations: tuple[int, ...] = (1, 2, 4, 8, 16)
    prefix_frames: int = 10  # C (RHPC prefix)
    target_frames: int = 100  # K in training; RHPC samples windows of 50
    max_frames: int = 512  # longest prefix + target sequence (sinusoidal positions beyond work too)
    # Not in the paper: causal FIR taps over time on the predicted window, (1.0,) = the plain head.
    # Zeros at the frame rate's Nyquist keep the denoiser's frame-to-frame noise out of every x0.
    output_taps: tuple[float, ...] = (1.0,)
    # What the taps read before the window's first frame: "prefix" = the clean prefix frames; "head" = the
    # head's own outputs at the prefix positions. With "prefix" the filter's one-frame delay cannot be
    # learned away at the window's start (the prefix does not lead), so every window starts slow.
    taps_history: Literal["prefix", "head"] = "prefix"
    # Not in the paper: each frame's encoded audio is also added to its own motion token (zero-initialized),
    # so timing that follows the audio frame by frame need not wait for cross-attention to learn to find it.
    frame_audio: bool = False
    # Not in the paper: motion frame t is conditioned on the audio of frame t + L (L frames ahead; 0 = the
    # paper). Attention stays causal in the token index; the audio is shifted. A gesture's stroke starts
    # before the syllable it lands on, so a model that hears only the past can react to an onset but
    # cannot strike on it. RHPC then waits for L more frames of TTS audio before each step.
    audio_lookahead_frames: int = 0
    # Not in the paper: the guidance weights (w, w_τ) embedded (small MLP, zero-initialized) and added to the
    # timestep condition, so one pass can give what guidance costs three passes for (guidance distillation,
    # `distillation` below). Off, the model is the teacher; switched on, the teacher's weights load unchanged.
    guidance_embedding: bool = False
    diffusion: DiffusionConfig = field(default_factory=DiffusionConfig)
    loss: LossConfig = field(default_factory=LossConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    distillation: DistillationConfig = field(default_factory=DistillationConfig)

    @classmethod
    def paper(cls, **overrides: Any) -> Self:
        return replace(cls(), **overrides)

    @classmethod
    def mid(cls, **overrides: Any) -> Self:
        return replace(cls(d_model=192, n_blocks=6, n_heads=4, ffn_dim=768), **overrides)

    @classmethod
    def small(cls, **overrides: Any) -> Self:
        return replace(cls(d_model=128, n_blocks=4, n_heads=4, ffn_dim=512), **overrides)

    def __post_init__(self) -> None:
        if self.d_model % self.n_heads:
            raise ValueError(f"d_model {self.d_model} is not divisible by n_heads {self.n_heads}")
        if not 0 <= self.dropout < 1:
            raise ValueError("dropout must be in [0, 1)")
        if not self.output_taps or abs(sum(self.output_taps) - 1.0) > 1e-6:
            raise ValueError(f"output_taps {self.output_taps} must be non-empty and sum to 1 (keep a held pose)")
        if self.loss.dq_weight <= 0:
            raise ValueError(f"loss.dq_weight must be > 0, got {self.loss.dq_weight}")
        if self.audio_lookahead_frames < 0:
            raise ValueError(f"audio_lookahead_frames must be >= 0, got {self.audio_lookahead_frames}")
        _check_choices(self)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Self:
        nested = {
            "diffusion": DiffusionConfig,
            "loss": LossConfig,
            "train": TrainConfig,
            "distillation": DistillationConfig,
        }
        known = {f.name for f in fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"unknown RoscoConfig fields: {sorted(unknown)}")
        values = dict(data)
        for name, kind in nested.items():
            if isinstance(values.get(name), dict):
                values[name] = kind(**values[name])
        for name in ("audio_dilations", "output_taps"):
            if name in values:
                values[name] = tuple(values[name])
        return cls(**values)
