"""How a loaded checkpoint turns noise into joint positions: sampler, guidance and decode, as one value.

A model and its ablation share one `SamplingSettings`, so an evaluation compares weights, not settings.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from typing import Any

from mira_common.config import RoscoServiceConfig

GUIDANCE_MODES = ("passes", "distilled")


@dataclass(frozen=True)
class SamplingSettings:
    """Defaults are the paper's plain sampler; the service's (`RoscoServiceConfig`, same field names) may differ."""

    sampler: str = "ddim"
    sample_steps: int = 10
    guidance: float = 1.0  # classifier-free audio guidance; 1 = the plain sampler
    temperature: float = 1.0  # scale of the sampler's noise
    decode: str = "q"  # q: the window's q slice; q_dq: fitted to its q and Δq slices
    dq_weight: float = 16.0
    timing_guidance: float = 0.0  # weight of x0(audio) − x0(audio heard timing_shift_frames frames late)
    timing_shift_frames: int = 8
    timing_components: tuple[str, ...] = ("dq",)
    first_window_steps: int | None = None  # steps of a response's first window; None: `sample_steps`
    # passes: guidance as the model's passes combined (teacher); distilled: one pass of a guidance-distilled student
    guidance_mode: str = "passes"

    def __post_init__(self) -> None:
        object.__setattr__(self, "timing_components", tuple(self.timing_components))  # frozen, hashable
        if self.guidance_mode not in GUIDANCE_MODES:
            raise ValueError(f"guidance_mode must be one of {GUIDANCE_MODES}, got {self.guidance_mode!r}")

    @property
    def distilled(self) -> bool:
        return self.guidance_mode == "distilled"

    @classmethod
    def from_config(cls, config: RoscoServiceConfig) -> SamplingSettings:
        """The service's values of the fields of the same names."""
        return cls(**{field.name: getattr(config, field.name) for field in fields(cls)})

    def overridden(self, **values: Any) -> SamplingSettings:
        """These settings with every value given (not None) replaced; an unknown name is a TypeError."""
        return replace(self, **{name: value for name, value in values.items() if value is not None})

    def for_step(self, step: int) -> SamplingSettings:
        """The settings RHPC step `step` samples with. With `first_window_steps`, the first window is the plain
        conditional sampler (one model pass a step, no guidance) in that many steps: its motion plays under the
        bridge's cross-fade from the measured pose, where lateness shows and detail does not. (A distilled
        student gives it at (w, w_τ) = (1, 0), also in one pass.)"""
        if step == 0 and self.first_window_steps is not None:
            return replace(self, sample_steps=self.first_window_steps, guidance=1.0, timing_guidance=0.0)
        return self

    def as_dict(self) -> dict[str, Any]:
        return {**asdict(self), "timing_components": list(self.timing_components)}
