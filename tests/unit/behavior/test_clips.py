"""The behavior library: every clip loads and validates; bad files and unsafe clips are refused."""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mira_common.collision import SelfCollisionChecker
from mira_common.config.behavior import BehaviorConfig, ClipValidationConfig
from mira_common.paths import repo_root
from mira_common.robot import RobotDescription
from services.behavior.clip import Clip, ClipError, load_clip, load_library
from services.behavior.render import render_contact_sheet
from services.behavior.validation import format_reports, validate_clip, validate_library
from services.bridge.scenarios import both_arms, pose

FAMILIES = {
    "greeting", "wave", "listen", "confused", "apologize", "idle", "nod", "shake_head", "think", "celebrate",
}  # fmt: skip
CONFIG = ClipValidationConfig()

GOOD = """\
format: mira-clip/1
name: test_nod
family: nod
fps: 30
description: one nod
keyframes:
  - {t: 0.0, q: {}}
  - {t: 0.4, q: {astribot_head_joint_2: 0.2}}
  - {t: 0.8, q: {astribot_head_joint_2: 0.0}}
"""


@pytest.fixture(scope="module")
def library(robot: RobotDescription) -> dict[str, tuple[Clip, ...]]:
    return load_library(repo_root() / BehaviorConfig().library_dir, robot)


def test_every_family_has_three_clips(library: dict[str, tuple[Clip, ...]]) -> None:
    assert set(library) == FAMILIES
    assert all(len(clips) >= 3 for clips in library.values())


def test_clip_names_are_unique_and_sorted(library: dict[str, tuple[Clip, ...]]) -> None:
    names = [c.name for clips in library.values() for c in clips]
    assert len(names) == len(set(names))
    for clips in library.values():
        assert [c.name for c in clips] == sorted(c.name for c in clips)


def test_every_clip_passes_validation(
    library: dict[str, tuple[Clip, ...]], robot: RobotDescription, checker: SelfCollisionChecker
) -> None:
    reports = validate_library(library, robot, CONFIG, checker)
    assert len(reports) == sum(len(c) for c in library.values())
    assert all(r.ok for r in reports), format_reports(r for r in reports if not r.ok)


def test_good_file_expands_with_home_and_end_frames(tmp_path: Path, robot: RobotDescription) -> None:
    path = tmp_path / "good.yaml"
    path.write_text(GOOD)
    clip = load_clip(path, robot)
    assert clip.frames.shape == (25, robot.nq) and clip.frames.dtype == np.float64
    assert clip.duration_s == pytest.approx(0.8)
    np.testing.assert_allclose(clip.frames[0], robot.home)
    np.testing.assert_allclose(clip.frames[-1], robot.home)
    pitch = robot.joint_names.index("astribot_head_joint_2")
    assert clip.frames[12, pitch] == pytest.approx(0.2)  # keyframes are hit exactly (t = 0.4 is frame 12)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("format: mira-clip/1", "format: mira-clip/2", "unsupported clip format 'mira-clip/2'"),
        ("astribot_head_joint_2: 0.2", "astribot_head_joint_9: 0.2", "unknown joint names: ['astribot_head_joint_9']"),
        ("t: 0.8", "t: 0.4", "keyframe times must strictly increase"),
        ("astribot_head_joint_2: 0.2", "astribot_head_joint_2: .nan", "finite number"),
        ("fps: 30", "fps: 30\ncolour: red", "colour: Extra inputs are not permitted"),
        ("t: 0.8", "t: 0.81", "not a whole number of frames"),
    ],
)
def test_bad_file_is_refused_with_its_path(
    tmp_path: Path, robot: RobotDescription, old: str, new: str, message: str
) -> None:
    assert old in GOOD
    path = tmp_path / "bad.yaml"
    path.write_text(GOOD.replace(old, new, 1))
    with pytest.raises(ClipError, match=r"bad\.yaml") as error:
        load_clip(path, robot)
    assert message in str(error.value)


def test_library_refuses_family_outside_its_folder(tmp_path: Path, robot: RobotDescription) -> None:
    (tmp_path / "wave").mkdir()
    (tmp_path / "wave" / "test_nod.yaml").write_text(GOOD)
    with pytest.raises(ClipError, match="differs from its folder 'wave'"):
        load_library(tmp_path, robot)


def _clip(robot: RobotDescription, *poses: np.ndarray, steps: int = 30) -> Clip:
    """A clip from home through ``poses`` and back, linear in ``steps`` frames per leg at 30 fps."""
    waypoints = [robot.home, *poses, robot.home]
    legs = [np.linspace(a, b, steps, endpoint=False) for a, b in itertools.pairwise(waypoints)]
    frames = np.vstack([*legs, robot.home[None]])
    return Clip("synthetic", "test", 30, "synthetic", frames, (len(frames) - 1) / 30)


def test_validation_catches_self_collision(robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    crossed = both_arms(robot, j1=-0.8, j2=0.4, j3=-0.7, j4=1.4)
    report = validate_clip(_clip(robot, crossed, steps=60), robot, CONFIG, checker)
    assert not report.ok and report.min_clearance_m < 0
    assert any("clearance" in p for p in report.problems)


def test_validation_catches_excess_velocity(robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    report = validate_clip(_clip(robot, pose(robot, head_joint_1=1.0), steps=5), robot, CONFIG, checker)
    assert not report.ok and report.peak_velocity_ratio > CONFIG.velocity_fraction
    assert any("velocity limit" in p for p in report.problems)


def test_validation_catches_limits_and_non_neutral_ends(robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    beyond = pose(robot, head_joint_1=robot.upper[4] - 0.01)
    report = validate_clip(_clip(robot, beyond, steps=60), robot, CONFIG, checker)
    assert not report.ok and report.limit_margin_rad < CONFIG.limit_margin_rad
    assert any("from its limit" in p for p in report.problems)
    shifted = _clip(robot, pose(robot, head_joint_1=0.2), steps=30)
    shifted = dataclasses.replace(shifted, frames=shifted.frames[:40])
    assert any(p.startswith("last frame") for p in validate_clip(shifted, robot, CONFIG, checker).problems)


def test_validation_catches_non_finite(robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    frames = np.tile(robot.home, (10, 1))
    frames[3, 0] = np.nan
    report = validate_clip(Clip("nan", "test", 30, "nan", frames, 0.3), robot, CONFIG, checker)
    assert not report.ok and report.problems == ("non-finite value at frame 3",)


def test_contact_sheet_png(
    tmp_path: Path, library: dict[str, tuple[Clip, ...]], robot: RobotDescription, model: mujoco.MjModel
) -> None:
    clips = library["nod"][:2]
    out = tmp_path / "nod.png"
    sheet = render_contact_sheet(clips, robot, out, frames_per_clip=3, cell_width=64, cell_height=48, model=model)
    data = out.read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n")
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (height, width) == sheet.shape[:2] == (2 * 48 + 3 * 2, 3 * 64 + 4 * 2)
    assert sheet.std() > 0  # something was drawn
