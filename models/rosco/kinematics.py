"""Differentiable forward kinematics and self-clearance of the robot in torch, built from its MJCF.

ROSCO's kinematic loss (paper §4.3, L_kin) maps predicted joint positions to body positions and penalizes
small clearances between collision proxies. Both run inside the training loss, so they are batched over
any leading dims (batch, time) and differentiable, and both equal MuJoCo's (``mj_kinematics`` body poses,
``mj_geomDistance`` clearances): the loss then trains what the bridge and the sim later check.

Clearance per geom-type pair (all exact where the geoms are apart; signed, negative when they overlap):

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

from mira_common.robot import RobotDescription, load_robot

_SEARCH_STEPS = 12  # golden-section steps: brackets shrink to 0.618**12 = 3e-3; apart, distance errors are < 1 µm
_INV_PHI = (math.sqrt(5.0) - 1.0) / 2.0
_TINY = 1e-18  # squared-norm floor: sqrt has no gradient at 0
_SEGMENT_TYPES = (mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_CAPSULE)
_SOLID_TYPES = (mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CYLINDER)
DEFAULT_DISTMAX = 0.1  # m, like mj_geomDistance: exact below it, some lower bound >= it beyond


def _quat_to_mat(quat: np.ndarray) -> np.ndarray:
    out = np.empty(9)
    mujoco.mju_quat2Mat(out, np.asarray(quat, dtype=np.float64))
    return out.reshape(3, 3)


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


# Geometry below takes vectors coordinates first ([3, ...]): reducing over 3 coordinates is then elementwise
# over long contiguous rows, several times faster on a CPU than reducing a trailing dim of size 3.
def _norm(v: Tensor) -> Tensor:
    return torch.sqrt(torch.clamp((v * v).sum(0), min=_TINY))


def _apply(rot: Tensor, vec: Tensor) -> Tensor:
    return (rot @ vec.unsqueeze(-1)).squeeze(-1)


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


def _even_view(parents: np.ndarray) -> slice | None:
    """Evenly spaced parent slots as a slice (one repeated parent: a broadcast view); ``None`` otherwise."""
    step = int(parents[1] - parents[0]) if len(parents) > 1 else 0
    if step < 0 or np.any(np.diff(parents) != step):
        return None
    start = int(parents[0])
    return slice(start, start + 1) if step == 0 else slice(start, start + step * (len(parents) - 1) + 1, step)


# Corners of a box are numbered 4 ix + 2 iy + iz (i = 0 for the negative side); an edge flips one bit.
_BOX_EDGES = tuple((c, c | bit) for c in range(8) for bit in (4, 2, 1) if not c & bit)
_AXIS_SEGMENT = ((0, 1),)


@dataclass(frozen=True)
class _Geom:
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
        """The 8 corners of a box (body frame), numbered as ``_BOX_EDGES`` expects."""
        return [self.pos + self.rot @ (np.array(signs) * self.size) for signs in product((-1.0, 1.0), repeat=3)]


@dataclass(frozen=True)
class _Directed:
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


class _SegmentPairs(_Pairs):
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


class _SolidPairs(_Pairs):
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
        queries: Sequence[Sequence[_Directed]],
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


class TorchKinematics(nn.Module):
    """Forward kinematics and self-clearance of an MJCF's hinge/slide tree, batched and differentiable.

    Buffers are float64 as built; ``.to(torch.float32)`` (or a device) converts them, and inputs must
    then match. Body order is MuJoCo's (``body_names``, the world included); ``tracked_bodies`` and the
    collision geoms and pairs come from the robot description.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        tracked_bodies: Sequence[str],
        collision_geoms: Sequence[str] = (),
        collision_pairs: Sequence[tuple[str, str]] = (),
    ) -> None:
        super().__init__()
        self.nq = model.nq
        self.joint_names = tuple(model.joint(j).name for j in range(model.njnt))
        self.body_names = tuple(model.body(b).name for b in range(model.nbody))
        self.tracked_bodies = tuple(tracked_bodies)
        self.collision_geoms = tuple(collision_geoms)
        self.collision_pairs = tuple((a, b) for a, b in collision_pairs)
        slot = self._build_tree(model)
        tracked = self._ids(model, mujoco.mjtObj.mjOBJ_BODY, self.tracked_bodies)
        self.register_buffer("tracked_index", torch.tensor(tracked), persistent=False)  # into body_names
        self.register_buffer("_tracked_slot", torch.tensor(slot[tracked]), persistent=False)
        self._build_collision(model, slot)

    @classmethod
    def from_robot(cls, robot: RobotDescription | None = None) -> TorchKinematics:
        """The robot's kinematics (default: the S1), from its validated description and MJCF."""
        robot = robot or load_robot()
        return cls(robot.load_model(), robot.tracked_bodies, robot.collision_geoms, robot.collision_pairs)

    @staticmethod
    def _ids(model: mujoco.MjModel, kind: mujoco.mjtObj, names: Sequence[str]) -> np.ndarray:
        ids = np.array([mujoco.mj_name2id(model, kind, name) for name in names], dtype=np.int64)
        missing = [name for name, i in zip(names, ids, strict=True) if i < 0]
        if missing:
            raise ValueError(f"not in the model: {missing}")
        return ids

    def _build_tree(self, model: mujoco.MjModel) -> np.ndarray:
        """Precompute per-body constants in breadth-first order; return each body's slot in that order."""
        # A body's pose in its parent is body_rot @ joint(theta), theta = q[qpos] - qpos0; for a hinge
        # about unit axis k (skew K) through anchor a: rotation I + sin(theta) K + (1 - cos(theta)) K^2 and
        # translation a - rotation a; for a slide, translation theta k. Precomputed in the parent frame,
        # a forward pass is elementwise plus one composition per tree depth.
        nb = model.nbody
        body_rot = np.stack([_quat_to_mat(model.body_quat[b]) for b in range(nb)])
        rot_sin, rot_cos = np.zeros((nb, 3, 3)), np.zeros((nb, 3, 3))
        pos_sin, pos_cos, slide = np.zeros((nb, 3)), np.zeros((nb, 3)), np.zeros((nb, 3))
        qpos_index, qpos0 = np.zeros(nb, dtype=np.int64), np.zeros(nb)
        for j in range(model.njnt):
            b, kind = int(model.jnt_bodyid[j]), int(model.jnt_type[j])
            if model.body_jntnum[b] != 1:
                raise ValueError(f"body {self.body_names[b]} has {model.body_jntnum[b]} joints; one is supported")
            if kind not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
                raise ValueError(f"joint {model.joint(j).name}: only hinge and slide joints are supported")
            qpos_index[b], qpos0[b] = model.jnt_qposadr[j], model.qpos0[model.jnt_qposadr[j]]
            axis = model.jnt_axis[j] / np.linalg.norm(model.jnt_axis[j])
            if kind == mujoco.mjtJoint.mjJNT_HINGE:
                k = _skew(axis)
                rot_sin[b], rot_cos[b] = body_rot[b] @ k, body_rot[b] @ k @ k
                pos_sin[b], pos_cos[b] = rot_sin[b] @ model.jnt_pos[j], rot_cos[b] @ model.jnt_pos[j]
            else:
                slide[b] = body_rot[b] @ axis
        # Breadth-first order makes every tree depth a contiguous run of slots whose parents are in the
        # previous run; a level whose parents are evenly spaced there reads them by a strided view.
        depth = np.zeros(nb, dtype=np.int64)
        for b in range(1, nb):
            depth[b] = depth[model.body_parentid[b]] + 1
        order = np.argsort(depth, kind="stable")
        self._level_sizes: list[int] = np.bincount(depth).tolist()
        slot_in_level = np.concatenate([np.arange(n) for n in self._level_sizes])[np.argsort(order)]
        parent_slot = slot_in_level[model.body_parentid[order]]
        levels = np.split(parent_slot, np.cumsum(self._level_sizes)[:-1])[1:]
        self._parent_views = [_even_view(level) for level in levels]
        for name, value in {
            "body_rot": body_rot,
            "body_pos": model.body_pos,
            "rot_sin": rot_sin,
            "rot_cos": rot_cos,
            "pos_sin": pos_sin,
            "pos_cos": pos_cos,
            "slide": slide,
            "qpos0": qpos0,
        }.items():
            self.register_buffer(
                f"_{name}", torch.tensor(np.asarray(value)[order], dtype=torch.float64), persistent=False
            )
        self.register_buffer("_qpos_index", torch.tensor(qpos_index[order]), persistent=False)
        self.register_buffer("_parent_slot", torch.tensor(parent_slot[1:]), persistent=False)
        slot = np.argsort(order)
        self.register_buffer("_body_slot", torch.tensor(slot), persistent=False)
        self._slot_of = {name: int(slot[b]) for b, name in enumerate(self.body_names)}
        return slot

    def _build_collision(self, model: mujoco.MjModel, slot: np.ndarray) -> None:
        ids = self._ids(model, mujoco.mjtObj.mjOBJ_GEOM, self.collision_geoms)
        geoms = [
            _Geom(
                type=int(model.geom_type[g]),
                body=int(slot[model.geom_bodyid[g]]),
                pos=model.geom_pos[g].copy(),
                rot=_quat_to_mat(model.geom_quat[g]),
                size=model.geom_size[g].copy(),
            )
            for g in ids
        ]
        unsupported = sorted(
            n for n, g in zip(self.collision_geoms, geoms, strict=True) if g.type not in _SEGMENT_TYPES + _SOLID_TYPES
        )
        if unsupported:
            raise ValueError(f"collision geoms must be spheres, capsules, boxes or cylinders: {unsupported}")
        # Every point a query needs, fixed in a body: transformed to world once per frame.
        point_body: list[int] = []
        point_pos: list[np.ndarray] = []
        registered: dict[tuple[int, str], tuple[list[int], float]] = {}

        def body_points(g: int, role: str) -> tuple[list[int], float]:
            if (g, role) not in registered:
                xyz, radius = geoms[g].axis() if role == "axis" else (geoms[g].corners(), 0.0)
                registered[g, role] = list(range(len(point_body), len(point_body) + len(xyz))), radius
                point_body.extend([geoms[g].body] * len(xyz))
                point_pos.extend(xyz)
            return registered[g, role]

        index = {name: i for i, name in enumerate(self.collision_geoms)}
        segment_rows: list[tuple[int, int, int, list[int], float]] = []  # column, a, b, 4 endpoints, radii
        solid_rows: dict[tuple[int, tuple[tuple[int, int], ...]], list[tuple[int, int, int, list[_Directed]]]] = {}
        box, cylinder = mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CYLINDER
        for column, names in enumerate(self.collision_pairs):
            a, b = (index[n] for n in names)
            type_a, type_b = geoms[a].type, geoms[b].type
            if type_a in _SEGMENT_TYPES and type_b in _SEGMENT_TYPES:
                (pa, ra), (pb, rb) = body_points(a, "axis"), body_points(b, "axis")
                segment_rows.append((column, a, b, pa + pb, ra + rb))
                continue
            if type_a == type_b == cylinder:
                raise ValueError(f"collision pair {names}: cylinder–cylinder distances are not supported")
            if type_a in _SEGMENT_TYPES or (type_a == box and type_b == cylinder):
                a, b = b, a  # a: the solid searched; b: supplies segments (its axis, a box's bounding capsule)
            if geoms[a].type == geoms[b].type == box:
                segments = _BOX_EDGES
                queries = [_Directed(b, *body_points(a, "corners")), _Directed(a, *body_points(b, "corners"))]
            else:
                segments, queries = _AXIS_SEGMENT, [_Directed(a, *body_points(b, "axis"))]
            solid_rows.setdefault((geoms[a].type, segments), []).append((column, a, b, queries))

        def bounds(pairs: Sequence[tuple[int, int]]) -> list[float]:
            return [geoms[a].bound_radius + geoms[b].bound_radius for a, b in pairs]

        self._pairs = nn.ModuleList()
        columns = [row[0] for row in segment_rows]
        if segment_rows:
            pairs = [(a, b) for _, a, b, _, _ in segment_rows]
            endpoints, radii = [row[3] for row in segment_rows], [row[4] for row in segment_rows]
            self._pairs.append(_SegmentPairs(pairs, bounds(pairs), endpoints, radii))
        for (kind, segments), rows in solid_rows.items():
            pairs = [(a, b) for _, a, b, _ in rows]
            queries = [row[3] for row in rows]
            halves = [[geoms[d.target].half for d in directed] for directed in queries]
            self._pairs.append(_SolidPairs(pairs, bounds(pairs), kind, segments, queries, halves))
            columns.extend(row[0] for row in rows)
        real = torch.float64
        self.register_buffer("_pair_unorder", torch.tensor(np.argsort(columns), dtype=torch.long), persistent=False)
        self.register_buffer("_geom_body", torch.tensor([g.body for g in geoms], dtype=torch.long), persistent=False)
        self.register_buffer(
            "_geom_pos", torch.tensor(np.array([g.pos for g in geoms]).reshape(-1, 3), dtype=real), persistent=False
        )
        self.register_buffer(
            "_geom_rot", torch.tensor(np.array([g.rot for g in geoms]).reshape(-1, 3, 3), dtype=real), persistent=False
        )
        self.register_buffer("_point_body", torch.tensor(point_body, dtype=torch.long), persistent=False)
        self.register_buffer(
            "_point_pos", torch.tensor(np.array(point_pos).reshape(-1, 3), dtype=real), persistent=False
        )

    @property
    def dtype(self) -> torch.dtype:
        return self._body_rot.dtype

    def _flat(self, q: Tensor) -> Tensor:
        if q.shape[-1] != self.nq:
            raise ValueError(f"expected q[..., {self.nq}], got {tuple(q.shape)}")
        if q.dtype != self.dtype:
            raise TypeError(f"q is {q.dtype} but the kinematics are {self.dtype}: use .to()")
        return q.reshape(-1, self.nq)

    def _slots(self, q: Tensor) -> tuple[Tensor, Tensor]:
        """World positions ``[N, nbody, 3]`` and rotations ``[N, nbody, 3, 3]`` in breadth-first slots."""
        theta = q.index_select(1, self._qpos_index) - self._qpos0
        sin, cos = torch.sin(theta).unsqueeze(-1), (1.0 - torch.cos(theta)).unsqueeze(-1)
        rot_local = self._body_rot + sin.unsqueeze(-1) * self._rot_sin + cos.unsqueeze(-1) * self._rot_cos
        pos_local = self._body_pos - sin * self._pos_sin - cos * self._pos_cos + theta.unsqueeze(-1) * self._slide
        # split (not slicing) so that backward concatenates the level gradients instead of zero-filling each.
        rot_levels, pos_levels = rot_local.split(self._level_sizes, 1), pos_local.split(self._level_sizes, 1)
        rots, poss = [rot_levels[0]], [pos_levels[0]]  # the world body: identity
        gathers = self._parent_slot.split(self._level_sizes[1:])
        for view, gather, rot, pos in zip(self._parent_views, gathers, rot_levels[1:], pos_levels[1:], strict=True):
            if view is None:
                parent_rot, parent_pos = rots[-1].index_select(1, gather), poss[-1].index_select(1, gather)
            else:
                parent_rot, parent_pos = rots[-1][:, view], poss[-1][:, view]
            rots.append(parent_rot @ rot)
            poss.append(parent_pos + _apply(parent_rot, pos))
        return torch.cat(poss, 1), torch.cat(rots, 1)

    def all_bodies(self, q: Tensor) -> tuple[Tensor, Tensor]:
        """World positions ``[..., nbody, 3]`` and rotations ``[..., nbody, 3, 3]`` of every body (``body_names``)."""
        pos, rot = self._slots(self._flat(q))
        lead = q.shape[:-1]
        pos, rot = pos.index_select(1, self._body_slot), rot.index_select(1, self._body_slot)
        return pos.reshape(*lead, -1, 3), rot.reshape(*lead, -1, 3, 3)

    def forward(self, q: Tensor, root: str | None = None) -> tuple[Tensor, Tensor]:
        """Positions ``[..., ntracked, 3]`` and rotations ``[..., ntracked, 3, 3]`` of the tracked bodies.

        In the world frame, or in the frame of body ``root`` (R_root^T (p - x_root), R_root^T R).
        """
        pos, rot = self._slots(self._flat(q))
        tracked_pos, tracked_rot = pos.index_select(1, self._tracked_slot), rot.index_select(1, self._tracked_slot)
        if root is not None:
            slot = self._slot_of[root]
            root_pos, root_rot = pos[:, slot], rot[:, slot]
            # Row vectors: (p - x) R = (R^T (p - x))^T; stacked R_i^T R = (R^T R_i)^T, one batched product each.
            tracked_pos = (tracked_pos - root_pos.unsqueeze(1)) @ root_rot
            n = len(pos)
            stacked = tracked_rot.transpose(-1, -2).reshape(n, -1, 3) @ root_rot
            tracked_rot = stacked.view(n, -1, 3, 3).transpose(-1, -2)
        lead = q.shape[:-1]
        return tracked_pos.reshape(*lead, -1, 3), tracked_rot.reshape(*lead, -1, 3, 3)

    def _geoms(self, pos: Tensor, rot: Tensor) -> tuple[Tensor, Tensor]:
        body_rot = rot.index_select(1, self._geom_body)
        return pos.index_select(1, self._geom_body) + _apply(body_rot, self._geom_pos), body_rot @ self._geom_rot

    def geom_poses(self, q: Tensor) -> tuple[Tensor, Tensor]:
        """World positions ``[..., ngeom, 3]`` and rotations ``[..., ngeom, 3, 3]`` of ``collision_geoms``."""
        pos, rot = self._geoms(*self._slots(self._flat(q)))
        lead = q.shape[:-1]
        return pos.reshape(*lead, -1, 3), rot.reshape(*lead, -1, 3, 3)

    def clearance(self, q: Tensor, distmax: float = DEFAULT_DISTMAX) -> Tensor:
        """Signed distances ``[..., npairs]`` between the geoms of ``collision_pairs`` (negative: overlap).

        Exact below ``distmax`` (up to the box–cylinder proxy, see the module docstring); a pair that is
        farther may report any lower bound of its distance that is >= ``distmax``. ``inf`` computes all.
        """
        if not self._pairs:
            return q.new_zeros(*q.shape[:-1], 0)
        pos, rot = self._slots(self._flat(q))
        points = pos.index_select(1, self._point_body) + _apply(rot.index_select(1, self._point_body), self._point_pos)
        geom_pos, geom_rot = self._geoms(pos, rot)
        columns = [group(points, geom_pos, geom_rot, distmax) for group in self._pairs]
        return torch.cat(columns, -1).index_select(1, self._pair_unorder).reshape(*q.shape[:-1], -1)
