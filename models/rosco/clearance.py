"""Signed distances between collision proxies in torch: the self-clearance half of `TorchKinematics`.

Batched over the frames and differentiable, and equal to MuJoCo's ``mj_geomDistance`` where the geoms are
apart. Clearance per geom-type pair (all exact where the geoms are apart; signed, negative when they overlap):

* capsule/sphere – capsule/sphere: closed-form segment–segment distance minus both radii (spheres are
  zero-length segments), equal to MuJoCo also when penetrating;
* capsule/sphere – box/cylinder: a convex 1-D search along the segment of the exact signed distance
  function (SDF) of the box or cylinder, minus the radius;
* box – box: the same search along all 24 edges (each box's edges against the other): where two boxes
  are apart, one of their closest points always lies on an edge;
* box – cylinder (the chassis against chest, palms and fingers): conservative, the box is replaced by
  its bounding capsule along its longest axis (chest up to 4.9 cm, palm 6.8 mm, finger 9.4 mm closer);
* cylinder – cylinder (none on the S1): refused.

Pairs whose bounding spheres are farther apart than ``distmax`` (default 10 cm, above any clearance margin)
are not computed: they report that lower bound, itself >= ``distmax``, as ``mj_geomDistance`` reports
``distmax``. Where geoms overlap, the searches return the SDF's depth, a smooth signed estimate that need not equal
MuJoCo's penetration depth. Closest-point parameters are found without gradient and the distance is then
evaluated differentiably at them, which is the exact gradient (envelope theorem) and never divides by a
vanishing denominator.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import product

import mujoco
import numpy as np
import torch
from torch import Tensor, nn

_SEARCH_STEPS = 12  # golden-section steps: brackets shrink to 0.618**12 = 3e-3; apart, distance errors are < 1 µm
_INV_PHI = (math.sqrt(5.0) - 1.0) / 2.0
_TINY = 1e-18  # squared-norm floor: sqrt has no gradient at 0
SEGMENT_TYPES = (mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_CAPSULE)
SOLID_TYPES = (mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CYLINDER)
DEFAULT_DISTMAX = 0.1  # m, like mj_geomDistance: exact below it, some lower bound >= it beyond


# Geometry below takes vectors coordinates first ([3, ...]): reducing over 3 coordinates is then elementwise
# over long contiguous rows, several times faster on a CPU than reducing a trailing dim of size 3.
def _norm(v: Tensor) -> Tensor:
    return torch.sqrt(torch.clamp((v * v).sum(0), min=_TINY))


def _take(x: Tensor, frame: Tensor, index: Tensor) -> Tensor:
    """``x[frame, index]`` for ``x`` [N, n, ...], ``frame`` [M], ``index`` [M, ...]: one fast flat index_select."""
    rows = frame.view(-1, *([1] * (index.dim() - 1))) * x.shape[1] + index
    return x.flatten(0, 1).index_select(0, rows.flatten()).view(*rows.shape, *x.shape[2:])


def _box_sdf(p: Tensor, half: Tensor) -> Tensor:
    d = p.abs() - half
    return _norm(d.clamp(min=0.0)) + d.amax(0).clamp(max=0.0)


def _cylinder_sdf(p: Tensor, half: Tensor) -> Tensor:
    # half = (radius, radius, half-height); the axis is the geom's z, as in MuJoCo.
    radial = torch.sqrt(torch.clamp(p[0] ** 2 + p[1] ** 2, min=_TINY))
    d = torch.stack([radial - half[0], p[2].abs() - half[2]])
    return _norm(d.clamp(min=0.0)) + d.amax(0).clamp(max=0.0)


def _golden_min(f: Callable[[Tensor], Tensor], like: Tensor) -> Tensor:
    """Argmin over [0, 1] of a convex ``f`` evaluated elementwise on tensors shaped like ``like``."""
    lo, hi = torch.zeros_like(like), torch.ones_like(like)
    x1, x2 = hi - _INV_PHI, lo + _INV_PHI
    f1, f2 = f(x1), f(x2)
    for _ in range(_SEARCH_STEPS):
        left = f1 < f2  # the minimum lies in [lo, x2]
        hi, lo = torch.where(left, x2, hi), torch.where(left, lo, x1)
        xn = torch.where(left, hi - _INV_PHI * (hi - lo), lo + _INV_PHI * (hi - lo))
        fn = f(xn)
        x1, x2, f1, f2 = (
            torch.where(left, xn, x2),
            torch.where(left, x1, xn),
            torch.where(left, fn, f2),
            torch.where(left, f1, fn),
        )
    # Minima at an end of the segment are common (slope != 0 there): take those exactly, not to the bracket.
    t = (lo + hi) / 2
    best = f(t)
    for end in (0.0, 1.0):
        at_end = torch.full_like(like, end)
        value = f(at_end)
        t, best = torch.where(value < best, at_end, t), torch.minimum(value, best)
    return t


def _segment_parameters(p1: Tensor, d1: Tensor, p2: Tensor, d2: Tensor) -> tuple[Tensor, Tensor]:
    """Closest-point parameters (s, t) in [0, 1] of segments p1 + s d1 and p2 + t d2 (Ericson, RTCD §5.1.9)."""
    eps = 1e-12
    r = p1 - p2
    a, e = (d1 * d1).sum(0), (d2 * d2).sum(0)
    b, c, f = (d1 * d2).sum(0), (d1 * r).sum(0), (d2 * r).sum(0)
    a_safe, e_safe = torch.where(a > eps, a, 1.0), torch.where(e > eps, e, 1.0)
    denom = a * e - b * b
    s = torch.where(denom > eps * a * e, (b * f - c * e) / torch.where(denom > 0, denom, 1.0), 0.0).clamp(0.0, 1.0)
    t = (b * s + f) / e_safe
    # Where t leaves [0, 1], clamp it and recompute s for the clamped t.
    s = torch.where(t < 0.0, -c / a_safe, torch.where(t > 1.0, (b - c) / a_safe, s)).clamp(0.0, 1.0)
    t = t.clamp(0.0, 1.0)
    # Degenerate segments (spheres): the closest point of the other segment to a point.
    s = torch.where(e > eps, s, (-c / a_safe).clamp(0.0, 1.0))
    t = torch.where(e > eps, t, 0.0)
    return torch.where(a > eps, s, 0.0), torch.where(a > eps, t, (f / e_safe).clamp(0.0, 1.0) * (e > eps))


# Corners of a box are numbered 4 ix + 2 iy + iz (i = 0 for the negative side); an edge flips one bit.
BOX_EDGES = tuple((c, c | bit) for c in range(8) for bit in (4, 2, 1) if not c & bit)
AXIS_SEGMENT = ((0, 1),)


@dataclass(frozen=True)
class Geom:
    """A collision geom; ``body`` is its body's slot in the breadth-first order, pose in that body's frame."""

    type: int
    body: int
    pos: np.ndarray
    rot: np.ndarray
    size: np.ndarray

    @property
    def half(self) -> np.ndarray:
        if self.type == mujoco.mjtGeom.mjGEOM_CYLINDER:
            return np.array([self.size[0], self.size[0], self.size[1]])
        return self.size.copy()

    @property
    def bound_radius(self) -> float:
        if self.type == mujoco.mjtGeom.mjGEOM_SPHERE:
            return float(self.size[0])
        if self.type == mujoco.mjtGeom.mjGEOM_CAPSULE:
            return float(self.size[0] + self.size[1])
        return float(np.linalg.norm(self.half if self.type == mujoco.mjtGeom.mjGEOM_BOX else self.size[:2]))

    def axis(self) -> tuple[list[np.ndarray], float]:
        """Axis endpoints (body frame) and radius: exact for spheres and capsules, a bounding capsule for boxes."""
        if self.type == mujoco.mjtGeom.mjGEOM_SPHERE:
            return [self.pos, self.pos], float(self.size[0])
        if self.type == mujoco.mjtGeom.mjGEOM_CAPSULE:
            half_length, radius, axis = float(self.size[1]), float(self.size[0]), 2
        else:
            axis = int(np.argmax(self.size))
            half_length, radius = float(self.size[axis]), float(np.linalg.norm(np.delete(self.size, axis)))
        offset = self.rot[:, axis] * half_length
        return [self.pos - offset, self.pos + offset], radius

    def corners(self) -> list[np.ndarray]:
        """The 8 corners of a box (body frame), numbered as ``BOX_EDGES`` expects."""
        return [self.pos + self.rot @ (np.array(signs) * self.size) for signs in product((-1.0, 1.0), repeat=3)]


@dataclass(frozen=True)
class Directed:
    """A query: segments between ``points`` (of one geom, inflated by ``radius``) against ``target``'s SDF."""

    target: int
    points: list[int]
    radius: float


class _Pairs(nn.Module):
    """Geom pairs of one kind; a bounding-sphere lower bound prunes those that cannot be closer than ``distmax``.

    Pruned pairs report the bound (>= ``distmax``); the rest their exact distance (``_exact``).
    """

    def __init__(self, geom_pairs: Sequence[tuple[int, int]], bound_radii: Sequence[float]) -> None:
        super().__init__()
        self.register_buffer("geom_a", torch.tensor([a for a, _ in geom_pairs], dtype=torch.long), persistent=False)
        self.register_buffer("geom_b", torch.tensor([b for _, b in geom_pairs], dtype=torch.long), persistent=False)
        self.register_buffer("bound_radii", torch.tensor(bound_radii, dtype=torch.float64), persistent=False)

    def forward(self, points: Tensor, geom_pos: Tensor, geom_rot: Tensor, distmax: float) -> Tensor:
        centers = geom_pos.permute(2, 0, 1)
        bound = _norm(centers.index_select(2, self.geom_a) - centers.index_select(2, self.geom_b)) - self.bound_radii
        frame, pair = torch.nonzero(bound < distmax, as_tuple=True)
        if frame.numel() == 0:
            return bound
        exact = self._exact(points, geom_pos, geom_rot, frame, pair)
        return bound.flatten().index_copy(0, frame * bound.shape[1] + pair, exact).view_as(bound)

    def _exact(self, points: Tensor, geom_pos: Tensor, geom_rot: Tensor, frame: Tensor, pair: Tensor) -> Tensor:
        raise NotImplementedError


class SegmentPairs(_Pairs):
    """Capsule/sphere pairs: closed-form segment–segment distance minus both radii."""

    def __init__(
        self,
        geom_pairs: Sequence[tuple[int, int]],
        bound_radii: Sequence[float],
        endpoints: Sequence[Sequence[int]],
        radii: Sequence[float],
    ) -> None:
        super().__init__(geom_pairs, bound_radii)
        self.register_buffer("endpoints", torch.tensor(endpoints, dtype=torch.long), persistent=False)
        self.register_buffer("radii", torch.tensor(radii, dtype=torch.float64), persistent=False)

    def _exact(self, points: Tensor, geom_pos: Tensor, geom_rot: Tensor, frame: Tensor, pair: Tensor) -> Tensor:
        a0, a1, b0, b1 = _take(points, frame, self.endpoints[pair]).permute(1, 2, 0).contiguous()  # [3, M] each
        with torch.no_grad():
            s, t = _segment_parameters(a0, a1 - a0, b0, b1 - b0)
        gap = a0 + s * (a1 - a0) - b0 - t * (b1 - b0)
        return _norm(gap) - self.radii[pair]


class SolidPairs(_Pairs):
    """Pairs with a box or cylinder: the minimum of a 1-D SDF search along each of a pair's segments.

    Each pair has ``J`` directed queries (2 for box–box: each box's edges against the other, else 1), each
    ``K`` points of one geom with segments between them, against the SDF of a target geom.
    """

    def __init__(
        self,
        geom_pairs: Sequence[tuple[int, int]],
        bound_radii: Sequence[float],
        kind: int,
        segments: Sequence[tuple[int, int]],
        queries: Sequence[Sequence[Directed]],
        halves: Sequence[Sequence[np.ndarray]],
    ) -> None:
        super().__init__(geom_pairs, bound_radii)
        self._sdf = _box_sdf if kind == mujoco.mjtGeom.mjGEOM_BOX else _cylinder_sdf
        long, real = torch.long, torch.float64
        self.register_buffer("seg_start", torch.tensor([a for a, _ in segments], dtype=long), persistent=False)
        self.register_buffer("seg_end", torch.tensor([b for _, b in segments], dtype=long), persistent=False)
        targets = [[d.target for d in row] for row in queries]
        self.register_buffer("targets", torch.tensor(targets, dtype=long), persistent=False)
        self.register_buffer("points", torch.tensor([[d.points for d in row] for row in queries]), persistent=False)
        self.register_buffer(
            "radii", torch.tensor([[d.radius for d in row] for row in queries], dtype=real), persistent=False
        )
        self.register_buffer("halves", torch.tensor(np.array(halves), dtype=real), persistent=False)

    def _exact(self, points: Tensor, geom_pos: Tensor, geom_rot: Tensor, frame: Tensor, pair: Tensor) -> Tensor:
        target = self.targets[pair]  # [M, J]
        rot, origin = _take(geom_rot, frame, target), _take(geom_pos, frame, target)
        # The queries' points in their target's frame: R^T (p - x), as row vectors (p - x) R.
        local = (_take(points, frame, self.points[pair]) - origin.unsqueeze(-2)) @ rot  # [M, J, K, 3]
        local = local.movedim(-1, 0).contiguous()
        p0, p1 = local.index_select(-1, self.seg_start), local.index_select(-1, self.seg_end)  # [3, M, J, S]
        half = self.halves[pair].movedim(-1, 0).unsqueeze(-1)

        def sdf(t: Tensor) -> Tensor:
            return self._sdf(p0 + t * (p1 - p0), half)

        with torch.no_grad():
            t = _golden_min(sdf, p0[0])
        return (sdf(t) - self.radii[pair].unsqueeze(-1)).flatten(1).amin(-1)
