"""Behavior clips (``mira-clip/1``): keyframe files, their schema, and the frames they expand to."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from mira_common.blend import min_jerk
from mira_common.robot import RobotDescription

CLIP_FORMAT = "mira-clip/1"


class ClipError(ValueError):
    """A clip file (or library) that cannot be loaded; the message names the file."""


class _Strict(BaseModel):
    # Typos and NaNs in hand-written clips must fail loudly rather than play as something else.
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


class KeyframeSpec(_Strict):
    t: float = Field(ge=0.0, description="seconds from the clip's start")
    q: dict[str, float] = Field(description="joint name → angle (rad); unnamed joints hold the previous value")


class ClipSpec(_Strict):
    """Schema of one clip file."""

    format: str
    name: str = Field(pattern=r"^[a-z0-9_]+$")
    family: str = Field(pattern=r"^[a-z0-9_]+$")
    fps: int = Field(gt=0, le=1000)
    description: str = Field(min_length=1)
    keyframes: list[KeyframeSpec] = Field(min_length=2)

    @field_validator("format")
    @classmethod
    def _version(cls, value: str) -> str:
        if value != CLIP_FORMAT:
            raise ValueError(f"unsupported clip format {value!r}; this reader understands only {CLIP_FORMAT!r}")
        return value

    @model_validator(mode="after")
    def _timeline(self) -> ClipSpec:
        times = [k.t for k in self.keyframes]
        if times[0] != 0.0:
            raise ValueError(f"the first keyframe must be at t = 0, got {times[0]}")
        for a, b in itertools.pairwise(times):
            if not b > a:
                raise ValueError(f"keyframe times must strictly increase: {a} then {b}")
        # The last frame must fall on the frame grid, so every finite-difference step is exactly 1/fps.
        frames = times[-1] * self.fps
        if not math.isclose(frames, round(frames), abs_tol=1e-6):
            raise ValueError(f"duration {times[-1]} s is not a whole number of frames at {self.fps} fps")
        return self


@dataclass(frozen=True, eq=False)
class Clip:
    """An expanded clip: ``frames`` is ``(n, nq)`` float64 in robot.yaml joint order, sampled at ``fps``."""

    name: str
    family: str
    fps: int
    description: str
    frames: np.ndarray
    duration_s: float


def expand(spec: ClipSpec, robot: RobotDescription) -> np.ndarray:
    """Sample the keyframes at ``fps`` (both end frames included), per joint minimum-jerk between keyframes."""
    index = {name: i for i, name in enumerate(robot.joint_names)}
    unknown = sorted({name for k in spec.keyframes for name in k.q} - index.keys())
    if unknown:
        raise ValueError(f"unknown joint names: {unknown}")
    keys = np.empty((len(spec.keyframes), robot.nq))
    q = robot.home.copy()
    for row, keyframe in enumerate(spec.keyframes):
        for name, value in keyframe.q.items():
            q[index[name]] = value
        keys[row] = q
    times = np.array([k.t for k in spec.keyframes])
    n = round(times[-1] * spec.fps) + 1
    t = np.arange(n) / spec.fps
    # Segment of each sample; the last sample belongs to the last segment's end.
    seg = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    s = np.clip((t - times[seg]) / (times[seg + 1] - times[seg]), 0.0, 1.0)
    blend = min_jerk(s)[:, None]
    frames = keys[seg] + blend * (keys[seg + 1] - keys[seg])
    frames.setflags(write=False)
    return frames


def load_clip(path: Path, robot: RobotDescription) -> Clip:
    """Read, validate and expand one clip file; any problem raises ``ClipError`` naming the file."""
    try:
        data = yaml.safe_load(Path(path).read_text())
        spec = ClipSpec.model_validate(data)
        frames = expand(spec, robot)
    except ValidationError as error:
        # One line per problem, without pydantic's echo of the whole input.
        problems = "; ".join(f"{'.'.join(map(str, e['loc'])) or 'clip'}: {e['msg']}" for e in error.errors())
        raise ClipError(f"{path}: {problems}") from error
    except (OSError, yaml.YAMLError, ValueError) as error:
        raise ClipError(f"{path}: {error}") from error
    return Clip(
        name=spec.name,
        family=spec.family,
        fps=spec.fps,
        description=spec.description,
        frames=frames,
        duration_s=(len(frames) - 1) / spec.fps,
    )


def load_library(directory: Path, robot: RobotDescription) -> dict[str, tuple[Clip, ...]]:
    """Load every ``<family>/<clip>.yaml`` under ``directory``: family → clips sorted by name."""
    directory = Path(directory)
    paths = sorted(directory.glob("*/*.yaml"))
    if not paths:
        raise ClipError(f"{directory}: no clip files (<family>/<clip>.yaml)")
    library: dict[str, list[Clip]] = {}
    seen: dict[str, Path] = {}
    for path in paths:
        clip = load_clip(path, robot)
        if clip.family != path.parent.name:
            raise ClipError(f"{path}: family {clip.family!r} differs from its folder {path.parent.name!r}")
        if clip.name in seen:
            raise ClipError(f"{path}: clip name {clip.name!r} is already used by {seen[clip.name]}")
        seen[clip.name] = path
        library.setdefault(clip.family, []).append(clip)
    return {family: tuple(sorted(clips, key=lambda c: c.name)) for family, clips in sorted(library.items())}
