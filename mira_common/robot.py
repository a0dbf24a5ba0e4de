"""Robot description: the validated ``robot.yaml`` (joint order, limits, home, collision pairs) plus its MJCF."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import mujoco
import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from mira_common.paths import robots_dir

DEFAULT_ROBOT_YAML: Path = robots_dir() / "astribot_s1" / "robot.yaml"

NUM_JOINTS = 32


class _Strict(BaseModel):
    # Typos in the YAML must fail loudly rather than silently fall back to defaults.
    model_config = ConfigDict(extra="forbid", frozen=True)


class JointSpec(_Strict):
    name: str = Field(min_length=1)
    group: str
    lower: float
    upper: float
    velocity_limit: float = Field(gt=0.0)

    @model_validator(mode="after")
    def _ordered_limits(self) -> JointSpec:
        if not self.lower < self.upper:
            raise ValueError(f"joint {self.name}: lower ({self.lower}) must be < upper ({self.upper})")
        return self


class SelfCollisionSpec(_Strict):
    geoms: list[str]
    pairs: list[tuple[str, str]]

    @model_validator(mode="after")
    def _consistent(self) -> SelfCollisionSpec:
        if len(set(self.geoms)) != len(self.geoms):
            raise ValueError("self_collision.geoms has duplicates")
        known, seen = set(self.geoms), set()
        for a, b in self.pairs:
            if a not in known or b not in known:
                raise ValueError(f"self_collision pair ({a}, {b}) names a geom not in self_collision.geoms")
            if a == b:
                raise ValueError(f"self_collision pair ({a}, {b}) pairs a geom with itself")
            key = frozenset((a, b))
            if key in seen:
                raise ValueError(f"self_collision pair ({a}, {b}) is listed twice")
            seen.add(key)
        return self


class RobotSpec(_Strict):
    """Schema of ``robot.yaml``."""

    schema_version: Literal[1]
    name: str = Field(min_length=1)
    mjcf: str = Field(min_length=1)
    joints: list[JointSpec]
    groups: list[str]
    home: dict[str, float]
    tracked_bodies: list[str]
    self_collision: SelfCollisionSpec

    @field_validator("joints")
    @classmethod
    def _joint_count(cls, joints: list[JointSpec]) -> list[JointSpec]:
        if len(joints) != NUM_JOINTS:
            raise ValueError(f"expected {NUM_JOINTS} joints, got {len(joints)}")
        names = [j.name for j in joints]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"duplicate joint names: {duplicates}")
        return joints

    @field_validator("groups", "tracked_bodies")
    @classmethod
    def _unique(cls, items: list[str]) -> list[str]:
        if len(set(items)) != len(items):
            raise ValueError("entries must be unique")
        return items

    @model_validator(mode="after")
    def _cross_checks(self) -> RobotSpec:
        for j in self.joints:
            if j.group not in self.groups:
                raise ValueError(f"joint {j.name}: unknown group {j.group!r} (groups: {self.groups})")
        names = {j.name for j in self.joints}
        missing, extra = sorted(names - self.home.keys()), sorted(self.home.keys() - names)
        if missing or extra:
            raise ValueError(f"home must give every joint exactly: missing {missing}, unknown {extra}")
        for j in self.joints:
            if not j.lower <= self.home[j.name] <= j.upper:
                raise ValueError(f"home of {j.name} = {self.home[j.name]} is outside its limits [{j.lower}, {j.upper}]")
        return self


def _frozen(values: list[float]) -> np.ndarray:
    # Descriptions are cached and shared, so their arrays must not be mutable.
    array = np.asarray(values, dtype=np.float64)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class RobotDescription:
    """Validated robot description; arrays are float64, shape ``(nq,)``, in the project's joint order."""

    name: str
    mjcf_path: Path
    joint_names: tuple[str, ...]
    groups: dict[str, tuple[int, ...]]
    lower: np.ndarray
    upper: np.ndarray
    velocity_limit: np.ndarray
    home: np.ndarray
    tracked_bodies: tuple[str, ...]
    collision_geoms: tuple[str, ...]
    collision_pairs: tuple[tuple[str, str], ...]

    @property
    def nq(self) -> int:
        return len(self.joint_names)

    def load_model(self) -> mujoco.MjModel:
        """Compile the MJCF and check that its joints are exactly ours: names, order and ranges."""
        model = mujoco.MjModel.from_xml_path(str(self.mjcf_path))
        names = tuple(model.joint(i).name for i in range(model.njnt))
        if names != self.joint_names or model.nq != self.nq:
            raise ValueError(f"{self.mjcf_path}: joints {names} (nq={model.nq}) differ from {self.joint_names}")
        if not np.allclose(model.jnt_range, np.stack([self.lower, self.upper], axis=1)):
            raise ValueError(f"{self.mjcf_path}: joint ranges differ from the description's limits")
        return model

    def clip(self, q: np.ndarray) -> np.ndarray:
        """Return ``q`` clipped into the position limits."""
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (self.nq,):
            raise ValueError(f"expected shape ({self.nq},), got {q.shape}")
        return np.clip(q, self.lower, self.upper)


def load_robot(path: Path | None = None) -> RobotDescription:
    """Load and validate a ``robot.yaml`` (default: the S1's); cached per resolved path."""
    return _load(Path(path or DEFAULT_ROBOT_YAML).resolve())


@functools.cache
def _load(path: Path) -> RobotDescription:
    spec = RobotSpec.model_validate(yaml.safe_load(path.read_text()))
    names = tuple(j.name for j in spec.joints)
    return RobotDescription(
        name=spec.name,
        mjcf_path=(path.parent / spec.mjcf).resolve(),
        joint_names=names,
        groups={g: tuple(i for i, j in enumerate(spec.joints) if j.group == g) for g in spec.groups},
        lower=_frozen([j.lower for j in spec.joints]),
        upper=_frozen([j.upper for j in spec.joints]),
        velocity_limit=_frozen([j.velocity_limit for j in spec.joints]),
        home=_frozen([spec.home[n] for n in names]),
        tracked_bodies=tuple(spec.tracked_bodies),
        collision_geoms=tuple(spec.self_collision.geoms),
        collision_pairs=tuple(spec.self_collision.pairs),
    )
