"""Self-collision queries over the robot's primitive collision geoms."""

from __future__ import annotations

import copy
from dataclasses import dataclass

import mujoco
import numpy as np

from mira_common.robot import RobotDescription


@dataclass(frozen=True)
class Contact:
    """One contact between two robot collision geoms; ``distance`` < 0 means penetration."""

    geom1: str
    geom2: str
    distance: float


class SelfCollisionChecker:
    """Kinematic self-collision check of joint configurations (no dynamics, one reused ``MjData``).

    ``margin`` > 0 also reports near-contacts closer than ``margin``. It is applied to a private copy
    of the model, so the caller's model (and its physics) is left untouched. MuJoCo's box-box routine
    (finger and palm pads, chest) finds near-contacts only approximately, to a few mm; use
    ``min_clearance`` for exact distances.
    """

    def __init__(self, model: mujoco.MjModel, description: RobotDescription, margin: float = 0.0) -> None:
        if margin < 0.0:
            raise ValueError(f"margin must be >= 0, got {margin}")
        if model.nq != description.nq:
            raise ValueError(f"model has nq={model.nq}, description has {description.nq} joints")
        self.margin = margin
        geom_id = {
            name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name) for name in description.collision_geoms
        }
        unknown = sorted(name for name, gid in geom_id.items() if gid < 0)
        if unknown:
            raise ValueError(f"collision geoms missing from the model: {unknown}")
        if margin > 0.0:
            model = copy.copy(model)
            ids = list(geom_id.values())
            model.geom_margin[ids] = margin
            # The broad- and mid-phase prune with the per-body margin the compiler derived from the geoms.
            bodies = model.geom_bodyid[ids]
            model.body_margin[bodies] = np.maximum(model.body_margin[bodies], margin)
        self._model = model
        self._data = mujoco.MjData(model)
        self._names = {gid: name for name, gid in geom_id.items()}
        pairs = [(geom_id[a], geom_id[b]) for a, b in description.collision_pairs]
        self._pair_set = frozenset((min(a, b), max(a, b)) for a, b in pairs)
        self._pair_g1 = np.array([a for a, _ in pairs], dtype=np.int64)
        self._pair_g2 = np.array([b for _, b in pairs], dtype=np.int64)
        self._pair_rbound = model.geom_rbound[self._pair_g1] + model.geom_rbound[self._pair_g2]
        self._fromto = np.zeros(6)

    def _set(self, q: np.ndarray) -> None:
        self._data.qpos[:] = q
        mujoco.mj_kinematics(self._model, self._data)

    def check(self, q: np.ndarray) -> list[Contact]:
        """All contacts between configured collision pairs at ``q`` with distance <= margin."""
        self._set(q)
        mujoco.mj_collision(self._model, self._data)
        if self._data.ncon == 0:
            return []
        # Whole-array reads: iterating MjContact structs from Python costs far more than the collision.
        found = self._data.contact
        contacts = []
        for (g1, g2), dist in zip(found.geom.tolist(), found.dist.tolist(), strict=True):
            # Only self-collision pairs: floor contacts and filtered pairs are dropped here.
            if (min(g1, g2), max(g1, g2)) in self._pair_set and dist <= self.margin:
                contacts.append(Contact(self._names[g1], self._names[g2], dist))
        return contacts

    def min_clearance(self, q: np.ndarray, distmax: float = 0.2) -> tuple[float, str, str]:
        """Smallest signed distance over the configured pairs at ``q``, with that pair's geom names.

        Distances are exact (``mj_geomDistance``) up to ``distmax``; if no pair is closer than
        ``distmax``, returns ``(distmax, "", "")``.
        """
        self._set(q)
        xpos = self._data.geom_xpos
        # Bounding-sphere lower bounds let the exact (costly) distance skip pairs that cannot win.
        bound = np.linalg.norm(xpos[self._pair_g1] - xpos[self._pair_g2], axis=1) - self._pair_rbound
        best, best_pair = distmax, ("", "")
        for k in np.argsort(bound):
            if bound[k] >= best:
                break
            g1, g2 = int(self._pair_g1[k]), int(self._pair_g2[k])
            dist = mujoco.mj_geomDistance(self._model, self._data, g1, g2, distmax, self._fromto)
            if dist < best:
                best, best_pair = dist, (self._names[g1], self._names[g2])
        return best, *best_pair
