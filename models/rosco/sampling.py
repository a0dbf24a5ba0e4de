"""How a loaded checkpoint turns noise into joint positions: sampler, guidance and decode, as one value.

A model and its ablation share one `SamplingSettings`, so an evaluation compares weights, not settings.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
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
            config.sampler,
            config.sample_steps,
            config.guidance,
            config.temperature,
            config.decode,
            config.dq_weight,
            config.timing_guidance,
            config.timing_shift_frames,
            tuple(config.timing_components),
        )

    def overridden(self, **values: Any) -> SamplingSettings:
        """These settings with every value given (not None) replaced."""
        unknown = set(values) - {f.name for f in fields(self)}
        if unknown:
            raise TypeError(f"unknown sampling settings: {sorted(unknown)}")
        return replace(self, **{name: value for name, value in values.items() if value is not None})

    def as_dict(self) -> dict[str, Any]:
        return {**asdict(self), "timing_components": list(self.timing_components)}
