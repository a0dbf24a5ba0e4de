"""Differentiable forward kinematics and self-clearance of the robot in torch, built from its MJCF.

ROSCO's kinematic loss (paper §4.3, L_kin) maps predicted joint positions to body positions and penalizes
small clearances between collision proxies. Both run inside the training loss, so they are batched over
any leading dims (batch, time) and differentiable, and both equal MuJoCo's (``mj_kinematics`` body poses,
``mj_geomDistance`` clearances): the loss then trains what the bridge and the sim later check.

This module holds the kinematic tree (hinge and slide joints, composed level by level) and `TorchKinematics`,
which also places the collision geoms; the signed distances between them, per geom-type pair, are
`models.rosco.clearance`.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
import torch
from torch import Tensor, nn

from mira_common.robot import RobotDescription, load_robot
from models.rosco.clearance import (
    AXIS_SEGMENT,
    BOX_EDGES,
    DEFAULT_DISTMAX,
    SEGMENT_TYPES,
    SOLID_TYPES,
    Directed,
    Geom,
    SegmentPairs,
    SolidPairs,
)


def _quat_to_mat(quat: np.ndarray) -> np.ndarray:
    out = np.empty(9)
    mujoco.mju_quat2Mat(out, np.asarray(quat, dtype=np.float64))
    return out.reshape(3, 3)


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _apply(rot: Tensor, vec: Tensor) -> Tensor:
    return (rot @ vec.unsqueeze(-1)).squeeze(-1)


def _even_view(parents: np.ndarray) -> slice | None:
    """Evenly spaced parent slots as a slice (one repeated parent: a broadcast view); ``None`` otherwise."""
    step = int(parents[1] - parents[0]) if len(parents) > 1 else 0
    if step < 0 or np.any(np.diff(parents) != step):
        return None
    start = int(parents[0])
    return slice(start, start + 1) if step == 0 else slice(start, start + step * (len(parents) - 1) + 1, step)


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
            Geom(
                type=int(model.geom_type[g]),
                body=int(slot[model.geom_bodyid[g]]),
                pos=model.geom_pos[g].copy(),
                rot=_quat_to_mat(model.geom_quat[g]),
                size=model.geom_size[g].copy(),
            )
            for g in ids
        ]
        unsupported = sorted(
            n for n, g in zip(self.collision_geoms, geoms, strict=True) if g.type not in SEGMENT_TYPES + SOLID_TYPES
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
        solid_rows: dict[tuple[int, tuple[tuple[int, int], ...]], list[tuple[int, int, int, list[Directed]]]] = {}
        box, cylinder = mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CYLINDER
        for column, names in enumerate(self.collision_pairs):
            a, b = (index[n] for n in names)
            type_a, type_b = geoms[a].type, geoms[b].type
            if type_a in SEGMENT_TYPES and type_b in SEGMENT_TYPES:
                (pa, ra), (pb, rb) = body_points(a, "axis"), body_points(b, "axis")
                segment_rows.append((column, a, b, pa + pb, ra + rb))
                continue
            if type_a == type_b == cylinder:
                raise ValueError(f"collision pair {names}: cylinder–cylinder distances are not supported")
            if type_a in SEGMENT_TYPES or (type_a == box and type_b == cylinder):
                a, b = b, a  # a: the solid searched; b: supplies segments (its axis, a box's bounding capsule)
            if geoms[a].type == geoms[b].type == box:
                segments = BOX_EDGES
                queries = [Directed(b, *body_points(a, "corners")), Directed(a, *body_points(b, "corners"))]
            else:
                segments, queries = AXIS_SEGMENT, [Directed(a, *body_points(b, "axis"))]
            solid_rows.setdefault((geoms[a].type, segments), []).append((column, a, b, queries))

        def bounds(pairs: Sequence[tuple[int, int]]) -> list[float]:
            return [geoms[a].bound_radius + geoms[b].bound_radius for a, b in pairs]

        self._pairs = nn.ModuleList()
        columns = [row[0] for row in segment_rows]
        if segment_rows:
            pairs = [(a, b) for _, a, b, _, _ in segment_rows]
            endpoints, radii = [row[3] for row in segment_rows], [row[4] for row in segment_rows]
            self._pairs.append(SegmentPairs(pairs, bounds(pairs), endpoints, radii))
        for (kind, segments), rows in solid_rows.items():
            pairs = [(a, b) for _, a, b, _ in rows]
            queries = [row[3] for row in rows]
            halves = [[geoms[d.target].half for d in directed] for directed in queries]
            self._pairs.append(SolidPairs(pairs, bounds(pairs), kind, segments, queries, halves))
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

        Exact below ``distmax`` (up to the box–cylinder proxy, see `models.rosco.clearance`); a pair that is
        farther may report any lower bound of its distance that is >= ``distmax``. ``inf`` computes all.
        """
        if not self._pairs:
            return q.new_zeros(*q.shape[:-1], 0)
        pos, rot = self._slots(self._flat(q))
        points = pos.index_select(1, self._point_body) + _apply(rot.index_select(1, self._point_body), self._point_pos)
        geom_pos, geom_rot = self._geoms(pos, rot)
        columns = [group(points, geom_pos, geom_rot, distmax) for group in self._pairs]
        return torch.cat(columns, -1).index_select(1, self._pair_unorder).reshape(*q.shape[:-1], -1)
