"""How a loaded checkpoint turns noise into joint positions: sampler, guidance and decode, as one value.

A model and its ablation share one `SamplingSettings`, so an evaluation compares weights, not settings.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any

from mira_common.config import RoscoServiceConfig


@dataclass(frozen=True)
class SamplingSettings:
    sampler: str = "ddim"
    sample_steps: int = 10
    guidance: float = 1.0  # classifier-free audio guidance; 1 = the plain sampler
    temperature: float = 1.0  # scale of the sampler's noise
    decode: str = "q"  # q: the window's q slice; q_dq: fitted to its q and Δq slices
    dq_weight: float = 16.0
    timing_guidance: float = 0.0  # weight of x0(audio) − x0(audio heard timing_shift frames late)
    timing_shift: int = 8
    timing_components: tuple[str, ...] = ("dq",)

    @classmethod
    def from_config(cls, config: RoscoServiceConfig) -> SamplingSettings:
        return cls(
            sampler=config.sampler,
            sample_steps=config.sample_steps,
            guidance=config.guidance,
            temperature=config.temperature,
            decode=config.decode,
            dq_weight=config.dq_weight,
            timing_guidance=config.timing_guidance,
            timing_shift=config.timing_shift_frames,
            timing_components=tuple(config.timing_components),
        )

    def overridden(self, **values: Any) -> SamplingSettings:
        """These settings with every value given (not None) replaced; an unknown name is a TypeError."""
        return replace(self, **{name: value for name, value in values.items() if value is not None})

    def as_dict(self) -> dict[str, Any]:
        return {**asdict(self), "timing_components": list(self.timing_components)}
