"""Retargeting to the S1: skeleton maps, the body frame, limits, clearance, gesture following; CLI; BEAT dataset."""

from __future__ import annotations

import argparse
import struct
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from mira.cli.data import cmd_data_retarget
from mira_common.collision import SelfCollisionChecker
from mira_common.robot import RobotDescription
from models.data.beat import build_dataset, cut_window, read_textgrid, window_starts
from models.data.bvh import Motion, axis_quaternion, quat_multiply, read_bvh, resample, rest_pose, thinned_rate
from models.data.motion_file import AUDIO_RATE_HZ, MotionClip
from models.data.retarget.human import human_pose
from models.data.retarget.retargeter import Retargeted, Retargeter, RetargetSettings
from models.data.retarget.skeleton import SKELETON_MAPS, detect_skeleton_map
from models.data.retarget.take import read_speech

SHARED = Path(__file__).resolve().parents[3].parent / "shared"
BEAT_SAMPLE = SHARED / "data" / "beat_sample"
CMU_TAKE = Path("/usr/share/assimp/models/BVH/01_01.bvh")  # Debian's assimp-testmodels
needs_cmu = pytest.mark.skipif(not CMU_TAKE.exists(), reason=f"{CMU_TAKE} is absent (assimp-testmodels)")
MIN_WRIST_CORRELATION = 0.5


@pytest.fixture(scope="module")
def retargeter(robot: RobotDescription) -> Retargeter:
    return Retargeter(robot, RetargetSettings.from_config())


def _cmu_copy(path: Path, motion_lines: int) -> Path:
    """The first ``motion_lines`` frames of the CMU take, as a complete BVH of its own."""
    head, _, motion = CMU_TAKE.read_text().partition("MOTION\n")
    lines = motion.splitlines()
    frames = "\n".join(lines[2 : 2 + motion_lines])
    path.write_text(f"{head}MOTION\nFrames: {motion_lines}\n{lines[1]}\n{frames}\n")
    return path


def _check_clip(result: Retargeted, robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    """Joint limits, the per-frame velocity budget, clearance on every frame, wrists that follow the person."""
    q = result.q
    assert np.isfinite(q).all()
    assert np.all(q >= robot.lower) and np.all(q <= robot.upper)
    step = np.abs(np.diff(q, axis=0))
    assert np.all(step <= robot.velocity_limit / result.settings.fps + 1e-9)  # the robot's own limits
    assert np.all(step <= result.settings.safety.velocity_scale * robot.velocity_limit / result.settings.fps + 1e-9)
    assert not any(checker.check(frame) for frame in q)
    assert result.colliding_frames == 0 and result.frames_below_clearance == 0
    assert result.clearance_m.min() >= result.settings.safety.min_clearance_m - 1e-6
    for side, r in result.wrist_height_correlation().items():
        assert r > MIN_WRIST_CORRELATION, side


def test_skeleton_families_are_told_apart() -> None:
    for mapping in SKELETON_MAPS:
        assert detect_skeleton_map((*sorted(mapping.names()), "Extra")) is mapping
    with pytest.raises(ValueError, match="unknown skeleton"):
        detect_skeleton_map(("Hips", "Spine", "Head"))


@needs_cmu
def test_t_pose_targets_arms_out_to_their_own_side(retargeter: Retargeter) -> None:
    """The bind pose (a T-pose facing forward): upright torso, level head, left hand far out on the S1's left."""
    skeleton = read_bvh(CMU_TAKE).skeleton
    mapping = detect_skeleton_map(skeleton.names)
    targets = retargeter.targets(human_pose(rest_pose(skeleton), mapping, 1.0), mapping)
    assert_allclose(targets["torso"][0], retargeter.base_rotation, atol=1e-9)
    to_base = retargeter.base_rotation.T
    wrists = (targets["arms"][0, :, 1] - retargeter.base) @ to_base.T  # base frame: x forward, y left, z up
    arm = retargeter.shoulder_midpoint[2]
    assert wrists[0, 1] > 0.5 and wrists[1, 1] < -0.5  # left is +y: nothing mirrored
    assert_allclose(wrists[:, 2], arm, atol=0.06)  # at shoulder height
    assert_allclose(np.abs(wrists[:, 0]), 0.0, atol=0.08)  # neither forward nor back


@needs_cmu
def test_head_turning_left_turns_the_s1_head_left(retargeter: Retargeter) -> None:
    skeleton = read_bvh(CMU_TAKE).skeleton
    mapping = detect_skeleton_map(skeleton.names)
    pose = rest_pose(skeleton)
    pose.quaternions[0, skeleton.index(mapping.head)] = axis_quaternion(1, np.radians(30.0))  # about the file's up
    head = retargeter.targets(human_pose(pose, mapping, 1.0), mapping)["head"][0]
    forward = retargeter.base_rotation.T @ head[:, 0]  # head_link_2's x looks ahead
    assert_allclose(forward, [np.cos(np.radians(30)), np.sin(np.radians(30)), 0.0], atol=1e-9)


@needs_cmu
def test_body_frame_ignores_where_the_person_faces() -> None:
    motion = resample(read_bvh(CMU_TAKE), 30).segment(0, 40)
    mapping = detect_skeleton_map(motion.skeleton.names)
    yaw = axis_quaternion(1, np.radians(90.0))  # about the file's up axis
    turned_root = quat_multiply(yaw, motion.quaternions[:, 0])
    quaternions = motion.quaternions.copy()
    quaternions[:, 0] = turned_root
    translations = motion.translations.copy()
    translations[:, 0] = translations[:, 0] @ np.array([[0, 0, -1], [0, 1, 0], [1, 0, 0]]).T  # the same turn
    turned = Motion(motion.skeleton, motion.fps, quaternions, translations)
    a, b = human_pose(motion, mapping, 1.0), human_pose(turned, mapping, 1.0)
    assert_allclose(a.joints, b.joints, atol=1e-9)
    assert_allclose(a.torso, b.torso, atol=1e-9)


@needs_cmu
def test_cmu_segment(retargeter: Retargeter, robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    result = retargeter.retarget(resample(read_bvh(CMU_TAKE), 30).segment(0, 60))
    assert result.q.shape == (60, robot.nq)
    assert result.mapping.family == "cmu"
    _check_clip(result, robot, checker)


@needs_cmu
def test_command_writes_clip_table_and_preview(
    tmp_path: Path, robot: RobotDescription, capsys: pytest.CaptureFixture[str]
) -> None:
    bvh = _cmu_copy(tmp_path / "short.bvh", 120)  # 1 s at 120 fps
    args = argparse.Namespace(bvh=str(bvh), wav=None, out=str(tmp_path / "out"), preview=True)
    assert cmd_data_retarget(args) == 0
    printed = capsys.readouterr().out
    assert "colliding" in printed and "short" in printed
    clip = MotionClip.load(tmp_path / "out" / "short.npz")
    assert clip.q.shape == (30, robot.nq) and clip.fps == 30.0 and clip.joint_names == robot.joint_names
    assert clip.source == "bvh:short.bvh" and clip.audio is None
    assert clip.meta["colliding_frames"] == 0 and len(clip.meta["min_clearance_m"]) == 30
    assert clip.meta["retarget"]["safety"]["min_clearance_m"] == pytest.approx(0.02)
    png = (tmp_path / "out" / "short_preview.png").read_bytes()
    assert png.startswith(b"\x89PNG\r\n\x1a\n")


def _float_wav(path: Path, audio: np.ndarray, rate: int) -> Path:
    """A mono 32-bit float WAV as BEAT writes them (format tag 3)."""
    data = audio.astype("<f4").tobytes()
    fmt = struct.pack("<HHIIHH", 3, 1, rate, 4 * rate, 4, 32)
    chunks = b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", len(data)) + data
    path.write_bytes(b"RIFF" + struct.pack("<I", 4 + len(chunks)) + b"WAVE" + chunks)
    return path


def test_read_speech_reads_float_wav(tmp_path: Path) -> None:
    t = np.arange(32_000) / 32_000
    tone = (0.5 * np.sin(2 * np.pi * 440 * t)).astype(np.float32)
    audio = read_speech(_float_wav(tmp_path / "tone.wav", tone, 32_000))
    assert audio.dtype == np.float32 and len(audio) == AUDIO_RATE_HZ
    assert np.sqrt(np.mean(audio**2)) == pytest.approx(0.5 / np.sqrt(2), rel=0.02)


def test_windows_of_a_synthetic_clip() -> None:
    frames, nq = 250, 32
    q = np.tile(np.arange(frames, dtype=np.float32)[:, None], (1, nq))
    audio = np.arange(round(frames / 30 * AUDIO_RATE_HZ), dtype=np.float32)
    clip = MotionClip(q=q, fps=30.0, joint_names=tuple(f"j{i}" for i in range(nq)), audio=audio)
    starts = window_starts(frames)
    assert starts.tolist() == [0, 100]  # 150 is too late: its target would end past frame 250
    assert window_starts(frames, stride=50).tolist() == [0, 50, 100, 150]
    window, sound = cut_window(clip, 0)
    assert window.shape == (110, nq)
    assert window[:11, 0].tolist() == [0] * 11 and window[-1, 0] == 99  # prefix padded with the first frame
    per_frame = AUDIO_RATE_HZ / 30
    assert len(sound) == round(110 * per_frame)
    silence = round(10 * per_frame)
    assert not sound[:silence].any() and sound[silence] == 0.0 and sound[silence + 1] == 1.0
    window, sound = cut_window(clip, 100)
    assert window[0, 0] == 90 and window[-1, 0] == 199
    assert_allclose(sound, audio[round(90 * per_frame) :][: len(sound)])
    with pytest.raises(ValueError):
        cut_window(clip, 151)


TEXTGRID = """File type = "ooTextFile"
Object class = "TextGrid"

xmin = 0
xmax = 1.2
tiers? <exists>
size = 2
item []:
    item [1]:
        class = "IntervalTier"
        name = "phones"
        xmin = 0
        xmax = 1.2
        intervals: size = 1
        intervals [1]:
            xmin = 0
            xmax = 1.2
            text = "HH"
    item [2]:
        class = "IntervalTier"
        name = "words"
        xmin = 0
        xmax = 1.2
        intervals: size = 3
        intervals [1]:
            xmin = 0
            xmax = 0.4
            text = ""
        intervals [2]:
            xmin = 0.4
            xmax = 0.8
            text = "hello"
        intervals [3]:
            xmin = 0.8
            xmax = 1.2
            text = "there"
"""


@needs_cmu
def test_dataset_walk(tmp_path: Path, retargeter: Retargeter, capsys: pytest.CaptureFixture[str]) -> None:
    root, out = tmp_path / "beat", tmp_path / "clips"
    (root / "1_wayne").mkdir(parents=True)
    _cmu_copy(root / "1_wayne" / "1_wayne_0_1_1.bvh", 480)  # 4 s: 120 frames at 30 fps, one window
    (root / "1_wayne" / "1_wayne_0_1_1.TextGrid").write_text(TEXTGRID)
    (root / "1_wayne" / "broken.bvh").write_text("HIERARCHY\nROOT Hips\n{\n")
    assert read_textgrid(root / "1_wayne" / "1_wayne_0_1_1.TextGrid") == [(0.4, 0.8, "hello"), (0.8, 1.2, "there")]
    windows = build_dataset(root, out, retargeter)
    assert "skipped 1_wayne/broken" in capsys.readouterr().err
    clip = MotionClip.load(out / "1_wayne" / "1_wayne_0_1_1.npz")
    assert len(clip.q) == 120 and clip.meta["words"] == [[0.4, 0.8, "hello"], [0.8, 1.2, "there"]]
    with np.load(windows) as index:
        assert str(index["format"]) == "mira-windows/1"
        assert index["clips"].tolist() == ["1_wayne/1_wayne_0_1_1.npz"] and not index["clip_has_audio"].any()
        assert index["start"].tolist() == [0] and index["clip"].tolist() == [0]
        assert int(index["prefix"]) == 10 and int(index["target"]) == 100
        assert index["audio_start"].tolist() == [round(-10 * AUDIO_RATE_HZ / 30)]
    mtime = (out / "1_wayne" / "1_wayne_0_1_1.npz").stat().st_mtime_ns
    build_dataset(root, out, retargeter)  # done takes are skipped, not redone
    assert (out / "1_wayne" / "1_wayne_0_1_1.npz").stat().st_mtime_ns == mtime
    assert "1_wayne_0_1_1: " not in capsys.readouterr().out


@pytest.mark.shared
@pytest.mark.skipif(not BEAT_SAMPLE.is_dir(), reason=f"{BEAT_SAMPLE} is absent")
def test_beat_sample_ten_seconds(
    retargeter: Retargeter, robot: RobotDescription, checker: SelfCollisionChecker
) -> None:
    motion = read_bvh(BEAT_SAMPLE / "2_scott_0_1_1.bvh")
    speech = read_speech(BEAT_SAMPLE / "2_scott_0_1_1.wav")
    rate = thinned_rate(motion, len(speech) / AUDIO_RATE_HZ)
    assert rate == 15.0  # the sample holds every 8th frame of its 120 fps take
    result = retargeter.retarget(replace(motion, fps=rate).segment(0, 150))  # 10 s
    assert result.mapping.family == "beat" and len(result.q) == 299
    _check_clip(result, robot, checker)
