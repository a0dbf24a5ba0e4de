"""ROSCO's rich motion representation x_t = [q, Δq, p_local, R_6D] (paper §4.1), its normalization and inverse.

The geometric components give the diffusion model Cartesian supervision that joint angles alone do not;
only q is executed: ``decode`` reads q back from its slice, ``decode_with_dq`` fits it to the q and Δq
slices together (smoother, see there), and the rest is training signal.

Components, in this order (S1: D = 32 + 32 + 37·3 + 37·6 = 397; the paper's 460 counts 44 bodies of its
own model, the S1's MJCF has 37 bodies that move with a joint, ``robot.yaml``'s ``tracked_bodies``):

* ``q``: joint positions (rad), the robot's joint order;
* ``dq``: per-frame differences Δq_t = q_t − q_{t−1} (rad/frame; × fps for rad/s). The first frame uses
  ``previous`` when given (a streaming prefix), else Δq_0 = 0;
* ``p_local``: tracked-body origins in the root frame (m), body-major (x, y, z per body). The root is the
  ``chassis_base``: it is fixed on the S1, so this is the robot-centric frame (x forward, z up);
* ``r6d``: tracked-body orientations in the root frame as the first two columns of each rotation matrix
  (Zhou et al. 2019), column-major per body: (R00, R10, R20, R01, R11, R21).

Normalization follows the paper: q and p_local are standardized with training-split statistics; Δq is
scaled by q's standard deviation (mean 0); R_6D, already in [−1, 1], is left as is (mean 0, std 1).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import Tensor

from models.rosco.configuration import COMPONENTS
from models.rosco.kinematics import TorchKinematics

ROOT_BODY = "chassis_base"
MIN_STD = 1e-2  # rad or m: a dimension that varies less carries no gesture; its std is floored to this
STATS_FORMAT = "mira-rosco-norm/1"
_R6D_ENTRIES = ("R00", "R10", "R20", "R01", "R11", "R21")


@dataclass(frozen=True, eq=False)
class NormalizationStats:
    """Per-dimension mean and (floored) std of a feature vector; ``names`` pins the layout they belong to."""

    mean: Tensor
    std: Tensor
    names: tuple[str, ...]

    def __post_init__(self) -> None:
        if self.mean.shape != (len(self.names),) or self.std.shape != (len(self.names),):
            raise ValueError(
                f"mean {tuple(self.mean.shape)} and std {tuple(self.std.shape)} must be ({len(self.names)},)"
            )
        if not bool((self.std > 0).all()):
            raise ValueError("std must be positive")

    def normalize(self, x: Tensor) -> Tensor:
        return (x - self.mean.to(x)) / self.std.to(x)

    def denormalize(self, x: Tensor) -> Tensor:
        return x * self.std.to(x) + self.mean.to(x)

    def save(self, path: Path) -> Path:
        """Write to exactly ``path`` (a checkpoint keeps its statistics beside its weights)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("wb") as f:  # a file object, so numpy does not append ".npz" to the name
            np.savez(
                f,
                format=np.array(STATS_FORMAT),
                mean=self.mean.double().cpu().numpy(),
                std=self.std.double().cpu().numpy(),
                names=np.array(self.names),
            )
        return path

    @classmethod
    def load(cls, path: Path) -> NormalizationStats:
        with np.load(path, allow_pickle=False) as data:
            if str(data["format"]) != STATS_FORMAT:
                raise ValueError(f"{path}: format {data['format']}, expected {STATS_FORMAT}")
            return cls(
                mean=torch.from_numpy(data["mean"]),
                std=torch.from_numpy(data["std"]),
                names=tuple(str(n) for n in data["names"]),
            )


class MotionRepresentation:
    """Encodes joint trajectories ``[..., T, nq]`` into rich vectors ``[..., T, dim]`` and decodes q back."""

    def __init__(
        self, kinematics: TorchKinematics, root: str = ROOT_BODY, stats: NormalizationStats | None = None
    ) -> None:
        self.kinematics = kinematics
        if root not in kinematics.body_names:
            raise ValueError(f"root body {root!r} is not in the model")
        self.root = root
        self.joint_names: tuple[str, ...] = kinematics.joint_names
        self.bodies = kinematics.tracked_bodies
        nq, nb = len(self.joint_names), len(self.bodies)
        sizes = {"q": nq, "dq": nq, "p_local": 3 * nb, "r6d": 6 * nb}
        ends = np.cumsum([sizes[c] for c in COMPONENTS]).tolist()
        self.slices = {c: slice(end - sizes[c], end) for c, end in zip(COMPONENTS, ends, strict=True)}
        self.dim: int = ends[-1]
        self.names = (
            *(f"q:{j}" for j in self.joint_names),
            *(f"dq:{j}" for j in self.joint_names),
            *(f"p_local:{b}.{axis}" for b in self.bodies for axis in "xyz"),
            *(f"r6d:{b}.{entry}" for b in self.bodies for entry in _R6D_ENTRIES),
        )
        if stats is not None and stats.names != self.names:
            raise ValueError("normalization statistics were computed for another layout (robot, bodies or root)")
        self.stats = stats

    def channels(self, components: Iterable[str]) -> Tensor:
        """A boolean mask [dim] over the rich vector: the channels of `components`."""
        mask = torch.zeros(self.dim, dtype=torch.bool)
        for component in components:
            mask[self.slices[component]] = True
        return mask

    def to(self, *args: object, **kwargs: object) -> MotionRepresentation:
        """Move or cast the kinematics (statistics follow each input's dtype and device)."""
        self.kinematics.to(*args, **kwargs)
        return self

    def body_frames(self, q: Tensor) -> tuple[Tensor, Tensor]:
        """Root-frame positions ``[..., nbody, 3]`` and rotations ``[..., nbody, 3, 3]`` of the tracked bodies.

        The same map L_kin applies to predicted q (FK(q̂) against p_local).
        """
        return self.kinematics(q, root=self.root)

    def features(self, q: Tensor, previous: Tensor | None = None) -> Tensor:
        """Unnormalized rich vectors ``[..., T, dim]`` of ``q`` ``[..., T, nq]``; ``previous`` ``[..., nq]``."""
        q = torch.as_tensor(q, dtype=self.kinematics.dtype)
        if previous is None:
            first = torch.zeros_like(q[..., :1, :])
        else:
            first = q[..., :1, :] - torch.as_tensor(previous, dtype=q.dtype).unsqueeze(-2)
        dq = torch.cat([first, q[..., 1:, :] - q[..., :-1, :]], dim=-2)
        pos, rot = self.body_frames(q)
        r6d = rot[..., :2].transpose(-1, -2)  # [..., nbody, column, row]
        return torch.cat([q, dq, pos.flatten(-2), r6d.flatten(-3)], dim=-1)

    def encode(self, q: Tensor, previous: Tensor | None = None) -> Tensor:
        """Normalized rich vectors: what the model reads and predicts."""
        return self._stats().normalize(self.features(q, previous))

    def decode(self, x: Tensor) -> Tensor:
        """Joint positions ``[..., T, nq]`` of normalized rich vectors: the exact inverse of q's slice."""
        return self._denormalize(x, "q")

    def decode_with_dq(self, x: Tensor, previous: Tensor | None, dq_weight: float) -> Tensor:
        """Joint positions ``[..., T, nq]`` fitting both the q and the Δq slice of normalized frames ``x``.

        Why: a predicted q slice errs by a small amount that changes from frame to frame, which frame
        differences turn into jitter (speed is what BC, BeatAlign and the motors see); the Δq slice is smooth but
        drifts when integrated. The least-squares fit of Σ‖q_t − q̂_t‖² + w Σ‖q_t − q_{t−1} − Δq̂_t‖²
        keeps q̂'s pose and Δq̂'s shape; q_{−1} is ``previous`` ``[..., nq]`` (the last executed pose), and
        without it the first difference is left out. w → 0 gives ``decode``; w → ∞ integrates Δq̂ from
        ``previous``. Differentiable: a loss can see what this decode will execute.
        """
        q_hat, dq_hat = self._denormalize(x, "q"), self._denormalize(x, "dq")
        frames = q_hat.shape[-2]
        identity = torch.eye(frames, dtype=q_hat.dtype, device=q_hat.device)
        difference = identity - torch.diag(identity.new_ones(frames - 1), -1)
        wanted = dq_hat.clone()
        if previous is None:
            difference[0] = 0.0
            wanted[..., 0, :] = 0.0
        else:
            wanted[..., 0, :] = wanted[..., 0, :] + torch.as_tensor(previous).to(q_hat)
        normal = identity + dq_weight * difference.T @ difference
        return torch.linalg.solve(normal, q_hat + dq_weight * difference.T @ wanted)

    def decode_as(self, x: Tensor, decoding: str, dq_weight: float, previous: Tensor | None = None) -> Tensor:
        """Joint positions by a named decode: "q" is ``decode``, "q_dq" is ``decode_with_dq``."""
        if decoding == "q":
            return self.decode(x)
        if decoding == "q_dq":
            return self.decode_with_dq(x, previous, dq_weight)
        raise ValueError(f"decode must be 'q' or 'q_dq', got {decoding!r}")

    def _denormalize(self, x: Tensor, component: str) -> Tensor:
        stats, part = self._stats(), self.slices[component]
        return x[..., part] * stats.std[part].to(x) + stats.mean[part].to(x)

    def fit_stats(self, clips: Iterable[Tensor | np.ndarray], min_std: float = MIN_STD) -> NormalizationStats:
        """Statistics of the training split: ``clips`` are its joint trajectories ``[T, nq]``, one per clip."""
        sums, count, shift = torch.zeros(2, self.dim, dtype=torch.float64), 0, None
        with torch.no_grad():
            for clip in clips:
                x = self.features(torch.as_tensor(clip)).double().reshape(-1, self.dim)
                shift = x[0] if shift is None else shift  # shifted sums keep the variance well conditioned
                centered = x - shift
                sums += torch.stack([centered.sum(0), (centered**2).sum(0)])
                count += len(x)
        if shift is None:
            raise ValueError("no training clips to compute statistics from")
        mean = sums[0] / count
        std = torch.sqrt(torch.clamp(sums[1] / count - mean**2, min=0.0)).clamp(min=min_std)
        mean = mean + shift
        q, dq, r6d = self.slices["q"], self.slices["dq"], self.slices["r6d"]
        mean[dq], std[dq] = 0.0, std[q]
        mean[r6d], std[r6d] = 0.0, 1.0
        return NormalizationStats(mean=mean, std=std, names=self.names)

    def _stats(self) -> NormalizationStats:
        if self.stats is None:
            raise RuntimeError("this representation has no normalization statistics: fit_stats or load them")
        return self.stats
