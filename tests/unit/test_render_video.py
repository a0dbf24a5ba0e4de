"""`mira render`: a motion clip as an MP4 that ffprobe reads as one video and one audio stream of the clip's length."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from mira.cli import main
from mira.footage import load_footage
from mira_common.robot import RobotDescription
from models.data.motion_file import AUDIO_RATE_HZ, MotionClip

FPS = 30.0
FRAMES = 24  # 0.8 s: short, so the test renders fast


def streams(path: Path) -> list[dict]:
    probe = subprocess.run(
        ["ffprobe", "-v", "error", "-show_streams", "-of", "json", str(path)],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(probe.stdout)["streams"]


def decoded_audio(path: Path) -> np.ndarray:
    pcm = subprocess.run(
        ["ffmpeg", "-v", "error", "-i", str(path), "-f", "s16le", "-ac", "1", "-ar", str(AUDIO_RATE_HZ), "-"],
        capture_output=True,
        check=True,
    ).stdout
    return np.frombuffer(pcm, dtype="<i2") / 32768.0


def test_render_writes_one_video_and_one_audio_stream_of_the_clips_length(
    tmp_path: Path, robot: RobotDescription, capsys: pytest.CaptureFixture[str]
) -> None:
    q = np.tile(robot.home, (FRAMES, 1))
    q[:, robot.joint_names.index("astribot_arm_left_joint_1")] += np.linspace(0.0, 0.6, FRAMES)
    t = np.arange(round(FRAMES / FPS * AUDIO_RATE_HZ)) / AUDIO_RATE_HZ
    tone = (0.3 * np.sin(2 * np.pi * 440.0 * t)).astype(np.float32)
    clip = MotionClip(q, FPS, robot.joint_names, source="test", audio=tone).save(tmp_path / "clip")
    out = tmp_path / "clip.mp4"

    assert main(["render", str(clip), "--out", str(out), "--width", "160", "--height", "120"]) == 0

    assert f"{FRAMES} frames" in capsys.readouterr().out
    found = streams(out)
    assert sorted(s["codec_type"] for s in found) == ["audio", "video"]
    [video] = [s for s in found if s["codec_type"] == "video"]
    [audio] = [s for s in found if s["codec_type"] == "audio"]
    assert (video["codec_name"], video["width"], video["height"], int(video["nb_frames"])) == ("h264", 160, 120, FRAMES)
    assert float(video["duration"]) == pytest.approx(FRAMES / FPS, abs=1e-3)
    assert float(audio["duration"]) == pytest.approx(FRAMES / FPS, abs=0.01)
    heard = decoded_audio(out)
    assert np.sqrt(np.mean(heard**2)) == pytest.approx(np.sqrt(np.mean(tone**2)), rel=0.1)  # the tone, not silence


def test_a_demo_state_stream_plays_on_its_own_clock_with_the_session_audio(
    tmp_path: Path, robot: RobotDescription
) -> None:
    # The simulator's states come irregularly; the video samples them at its frame times.
    t = 100.0 + np.array([0.0, 0.4, 0.5, 1.0])
    q = np.tile(robot.home, (4, 1))
    q[:, 0] = [0.0, 0.4, 0.4, 0.9]
    path = tmp_path / "sim_state.npz"
    speech = np.ones(24_000, dtype=np.float32)  # 1 s at 24 kHz: resampled to 16 kHz
    np.savez(path, t=t, q=q, joint_names=np.asarray(robot.joint_names), audio=speech, audio_rate=24_000)

    footage = load_footage(path, robot)

    assert footage.duration_s == pytest.approx(1.0) and footage.frame_count(10.0) == 10
    np.testing.assert_allclose(footage.poses(10.0)[:, 0], [0.0, 0.1, 0.2, 0.3, 0.4, 0.4, 0.5, 0.6, 0.7, 0.8])
    assert footage.audio is not None and len(footage.audio) == AUDIO_RATE_HZ
