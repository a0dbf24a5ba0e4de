"""Table 2 metrics on constructed cases: beats on clicks, FID-G of known distributions, known collisions."""

from __future__ import annotations

import json
import wave
from pathlib import Path

import numpy as np
import pytest
from scipy.io import wavfile

from mira.cli import main
from mira_common.audio import float_to_pcm16, resample
from mira_common.collision import SelfCollisionChecker
from mira_common.robot import RobotDescription
from models.data.motion_file import AUDIO_RATE_HZ, MotionClip
from models.rosco.metrics.beats import beat_align, beat_consistency
from models.rosco.metrics.evaluation import evaluate_clips
from models.rosco.metrics.fid import clip_statistics, frechet_distance
from models.rosco.metrics.onsets import audio_onsets
from models.rosco.metrics.replay import robot_positions
from models.rosco.metrics.safety import chunk_boundary_smoothness, collision_rate, mean_acceleration

BEAT_SAMPLE = Path(__file__).resolve().parents[3].parent / "shared" / "data" / "beat_sample"
FPS = 30.0
DURATION_S = 10.0
PERIOD_S = 0.6  # one click (and one motion beat) every 0.6 s
FIRST_BEAT_S = 0.51  # off the frame grid: a minimum midway between two speed samples would tie
CLICKS_S = FIRST_BEAT_S + PERIOD_S * np.arange(15)


def click_track(seed: int = 0) -> np.ndarray:
    """Faint noise with a decaying 1 kHz click at every `CLICKS_S`."""
    rng = np.random.default_rng(seed)
    audio = 1e-3 * rng.standard_normal(int(DURATION_S * AUDIO_RATE_HZ))
    t = np.arange(int(0.02 * AUDIO_RATE_HZ)) / AUDIO_RATE_HZ
    click = 0.5 * np.sin(2 * np.pi * 1000.0 * t) * np.exp(-t / 0.005)
    for time_s in CLICKS_S:
        start = round(time_s * AUDIO_RATE_HZ)
        audio[start : start + len(click)] += click
    return audio.astype(np.float32)


def beat_phase(shift_s: float = 0.0) -> np.ndarray:
    """A slowly turning phase whose rate dips (0.6×) at every beat and peaks (1.4×) between beats.

    Speed along a path driven by this phase has its minima on the beats, at 0.6 of its mean: above
    BC's 0.3 threshold, so BC keeps them.
    """
    t = np.arange(int(DURATION_S * FPS)) / FPS
    rate = 2 * np.pi / 4.0
    beat = 2 * np.pi / PERIOD_S
    return rate * t - (0.4 * rate / beat) * np.sin(beat * (t - FIRST_BEAT_S - shift_s))


def gesture(robot: RobotDescription, shift_s: float = 0.0, amplitude: float = 1.0) -> np.ndarray:
    """Both arms circling (shoulder and elbow in quadrature) with speed minima on the beats + shift."""
    phase = beat_phase(shift_s)
    q = np.tile(robot.home, (len(phase), 1))
    index = {name: i for i, name in enumerate(robot.joint_names)}
    for side, sign in (("left", 1.0), ("right", -1.0)):
        joint = f"astribot_arm_{side}_joint_"
        q[:, index[joint + "1"]] += sign * amplitude * 0.4 * np.sin(phase)
        q[:, index[joint + "2"]] += amplitude * 0.3 * (np.cos(phase) - 1.0)
        q[:, index[joint + "4"]] += amplitude * 0.3 * np.sin(phase)
    return q


def path_with_speed(speed: np.ndarray, step_m: float = 1 / 64) -> np.ndarray:
    """One body moving along x with the given per-sample speeds (× step_m per frame): T+1 × 1 × 3 positions.

    With binary-fraction steps the positions' differences are exact, so no rounding makes extra minima.
    """
    return np.concatenate([[0.0], np.cumsum(speed)])[:, None, None] * np.array([step_m, 0.0, 0.0])


def crossed_arms(robot: RobotDescription) -> np.ndarray:
    """Both forearms swung across the chest until they pass through each other."""
    q = robot.home.copy()
    index = {name: i for i, name in enumerate(robot.joint_names)}
    for side, sign in (("left", 1.0), ("right", -1.0)):
        joint = f"astribot_arm_{side}_joint_"
        q[index[joint + "1"]] = -1.5 * sign
        q[index[joint + "2"]] = 0.4
        q[index[joint + "3"]] = -1.75 * sign
        q[index[joint + "4"]] = 0.65
    return q


def test_silence_has_no_onsets_and_no_beat_scores(robot: RobotDescription) -> None:
    onsets = audio_onsets(np.zeros(AUDIO_RATE_HZ * 2, dtype=np.float32), AUDIO_RATE_HZ)
    assert len(onsets) == 0
    positions = robot_positions(gesture(robot))
    assert np.isnan(beat_consistency(positions, FPS, onsets))
    assert np.isnan(beat_align(positions, FPS, onsets))


def test_beats_on_the_onsets_score_high_and_shifted_beats_lower(robot: RobotDescription) -> None:
    onsets = audio_onsets(click_track(), AUDIO_RATE_HZ)
    on_beat = robot_positions(gesture(robot))
    off_beat = robot_positions(gesture(robot, shift_s=PERIOD_S / 2))
    moving = np.linalg.norm(np.diff(on_beat, axis=0), axis=2).mean(axis=0) * FPS > 1e-3
    # BC averages over every tracked body, still ones (torso, head, shoulder roots) scoring 0.
    assert beat_consistency(on_beat, FPS, onsets) > 0.9 * moving.mean()
    assert beat_consistency(off_beat, FPS, onsets) < beat_consistency(on_beat, FPS, onsets) - 0.15
    # Not ~1: the reference onsets lag a click by one or two hops (32 ms) and find one in the start's padding.
    assert beat_align(on_beat, FPS, onsets) > 0.75
    assert beat_align(off_beat, FPS, onsets) < 0.15


def test_beat_scores_take_any_joint_positions() -> None:
    """Human joints work too: one point on a circle, speed dipping at the clicks, matches them all."""
    phase = beat_phase()
    point = np.stack([np.cos(phase), np.sin(phase), np.zeros_like(phase)], axis=1)[:, None, :]
    assert beat_consistency(point, FPS, CLICKS_S) > 0.95
    assert beat_align(point, FPS, CLICKS_S) > 0.9
    still = np.zeros((len(phase), 2, 3))
    assert beat_consistency(still, FPS, CLICKS_S) == 0.0
    assert beat_align(still, FPS, CLICKS_S) == 0.0


def test_fid_g_is_zero_for_one_set_and_grows_with_a_shift(robot: RobotDescription) -> None:
    def clip_features(amplitudes: np.ndarray) -> np.ndarray:
        return np.stack([clip_statistics(robot_positions(gesture(robot, amplitude=a))) for a in amplitudes])

    rng = np.random.default_rng(1)
    reference = clip_features(rng.uniform(0.6, 1.0, 8))
    near = clip_features(rng.uniform(0.6, 1.0, 8))
    far = clip_features(rng.uniform(0.2, 0.5, 8))
    assert reference.shape == (8, 4 * len(robot.tracked_bodies) * 3)
    assert frechet_distance(reference, reference) == pytest.approx(0.0, abs=1e-9)
    assert 0.0 < frechet_distance(near, reference) < frechet_distance(far, reference)
    assert frechet_distance(reference + 0.1, reference) == pytest.approx(0.01 * reference.shape[1], rel=1e-6)
    # Same mean, spread doubled: Σb = 4Σa, so Tr(Σa + Σb − 2(ΣaΣb)^½) = Tr(Σa).
    spread = reference.mean(axis=0) + 2.0 * (reference - reference.mean(axis=0))
    assert frechet_distance(reference, spread) == pytest.approx(np.trace(np.cov(reference, rowvar=False)), rel=1e-4)


def test_crossed_arms_count_as_self_collision_and_home_does_not(
    robot: RobotDescription, checker: SelfCollisionChecker
) -> None:
    cross = crossed_arms(robot)
    assert checker.check(cross), "the constructed pose must collide"
    assert not checker.check(robot.home)
    assert collision_rate(np.stack([robot.home] * 4)) == {"self": 0.0, "environment": 0.0, "frames": 4}
    rates = collision_rate(np.stack([robot.home] * 3 + [cross]))
    assert rates == {"self": 0.25, "environment": 0.0, "frames": 4}


def test_bowing_into_the_floor_is_an_environment_contact(robot: RobotDescription) -> None:
    bow = robot.home.copy()
    bow[robot.joint_names.index("astribot_torso_joint_2")] = -2.5
    bow[robot.joint_names.index("astribot_torso_joint_3")] = -0.6
    assert collision_rate(np.stack([robot.home, bow]))["environment"] == 0.5


def test_chunk_smoothness_finds_a_jump_at_the_commit_seams(robot: RobotDescription) -> None:
    q = gesture(robot)
    smooth = chunk_boundary_smoothness(q, FPS, commit_frames=15)
    assert 0.7 < smooth["ratio"] < 1.4
    jumped = q + 0.02 * (np.arange(len(q)) // 15)[:, None]
    seams = chunk_boundary_smoothness(jumped, FPS, commit_frames=15)
    assert seams["ratio"] > 5.0
    assert seams["acc_boundary"] > 2.0 * seams["acc_inside"]
    assert seams["acc_inside"] == pytest.approx(smooth["acc_inside"])
    # Seams elsewhere than the jumps: the jumps then fall inside chunks.
    assert chunk_boundary_smoothness(jumped, FPS, commit_frames=15, offset=7)["ratio"] < 1.0


def write_wav(path: Path, audio: np.ndarray) -> None:
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(AUDIO_RATE_HZ)
        out.writeframes(float_to_pcm16(audio))


def write_clips(folder: Path, robot: RobotDescription, shift_s: float) -> None:
    """Two clips: one with embedded audio, one naming its WAV."""
    folder.mkdir()
    audio = click_track()
    MotionClip(gesture(robot, shift_s), FPS, robot.joint_names, source="a", audio=audio).save(folder / "a")
    write_wav(folder / "b.wav", audio)
    MotionClip(gesture(robot, shift_s, 0.8), FPS, robot.joint_names, source="b", audio_path="b.wav").save(folder / "b")


def test_cli_prints_table_two_and_json_last(
    tmp_path: Path, robot: RobotDescription, capsys: pytest.CaptureFixture[str]
) -> None:
    write_clips(tmp_path / "pred", robot, shift_s=0.0)
    write_clips(tmp_path / "ref", robot, shift_s=PERIOD_S / 2)

    assert main(["eval", "motion", "--pred", str(tmp_path / "pred"), "--json"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].split()[:3] == ["Method", "BC", "↑"]
    assert "Ground Truth" not in "\n".join(lines)
    alone = json.loads(lines[-1])
    assert alone["reference"] is None
    assert alone["prediction"]["fid_g"] is None
    assert alone["prediction"]["clips"] == 2
    assert alone["prediction"]["beat_align"] > 0.75

    assert main(["eval", "motion", "--pred", str(tmp_path / "pred"), "--ref", str(tmp_path / "ref"), "--json"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[2].startswith("Ground Truth (GT)") and lines[3].startswith("pred")
    report = json.loads(lines[-1])
    prediction, reference = report["prediction"], report["reference"]
    assert prediction["bc"] > reference["bc"] and prediction["beat_align"] > reference["beat_align"]
    # Same poses, beats shifted by 0.3 s: the geometry distributions are close but not equal.
    assert 0.0 < prediction["fid_g"] < 0.05
    assert reference["fid_g"] is None
    assert prediction["collision_self"] == 0.0 and prediction["frames"] == 2 * len(gesture(robot))
    assert set(prediction["seam"]) == {"acc_boundary", "acc_inside", "jerk_boundary", "jerk_inside", "ratio"}


def test_same_sets_give_zero_fid_g(robot: RobotDescription) -> None:
    clips = [MotionClip(gesture(robot), FPS, robot.joint_names, source="a", audio=click_track())]
    table = evaluate_clips(clips, clips)
    assert table.prediction.fid_g == pytest.approx(0.0, abs=1e-9)


def test_cli_rejects_a_missing_prediction(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["eval", "motion", "--pred", str(tmp_path / "nothing")]) == 2
    assert "mira eval motion" in capsys.readouterr().err


@pytest.mark.shared
@pytest.mark.skipif(not BEAT_SAMPLE.is_dir(), reason=f"{BEAT_SAMPLE} is absent")
def test_speech_recordings_have_a_syllable_rate_of_onsets() -> None:
    recordings = sorted(BEAT_SAMPLE.glob("*.wav"))
    assert recordings, f"no .wav in {BEAT_SAMPLE}"
    for path in recordings:
        rate, data = wavfile.read(path)
        audio = data.astype(np.float32)
        if np.issubdtype(data.dtype, np.integer):
            audio /= float(np.iinfo(data.dtype).max) + 1
        audio = resample(audio if audio.ndim == 1 else audio.mean(axis=1), rate, AUDIO_RATE_HZ)
        per_second = len(audio_onsets(audio, AUDIO_RATE_HZ)) / (len(audio) / AUDIO_RATE_HZ)
        assert 2.0 < per_second < 8.0, path


def test_mean_acceleration_is_zero_for_constant_speed_and_sees_jitter() -> None:
    t = np.arange(60)[:, None, None] / 30.0
    steady = np.concatenate([t * np.array([0.2, 0.0, 0.0]), np.zeros((60, 1, 3))], axis=1)  # 0.2 m/s, and a still body
    assert mean_acceleration(steady, 30.0) == pytest.approx(0.0, abs=1e-9)
    jitter = steady + 0.001 * (-1.0) ** np.arange(60)[:, None, None]  # ±1 mm alternating on every axis
    # |Δ²| = 4 mm per axis, ‖·‖ = 4√3 mm, × 30² on both bodies
    assert mean_acceleration(jitter, 30.0) == pytest.approx(0.004 * np.sqrt(3) * 900, rel=1e-6)
    assert np.isnan(mean_acceleration(steady[:2], 30.0))


def test_paired_margins_are_per_clip_differences_with_their_error() -> None:
    from models.rosco.metrics.table import PairedMargin

    margin = PairedMargin.of([0.5, 0.6, 0.7, np.nan], [0.4, 0.4, 0.8, 0.1])  # a clip without onsets drops out
    assert (margin.ahead, margin.clips) == (2, 3)
    assert margin.mean == pytest.approx(0.2 / 3)
    assert margin.standard_error == pytest.approx(np.std([0.1, 0.2, -0.1], ddof=1) / np.sqrt(3))
    assert margin.format().startswith("+0.0667 ± ")
    assert PairedMargin.of([0.5], [0.4]).format() == "+0.1000 (one clip: no spread) (ahead on 1/1 clips)"
    with pytest.raises(ValueError, match="same clips"):
        PairedMargin.of([0.1], [0.1, 0.2])


def test_onset_dip_sees_motion_that_slows_at_the_onsets() -> None:
    from models.rosco.metrics.beats import onset_speed_dip

    fps, frames = 30.0, 300
    onsets = np.arange(1.0, 9.0, 0.5)
    speed = np.ones(frames - 1)
    samples = np.round(onsets * fps - 0.5).astype(int)
    speed[samples + 1] = speed[samples + 2] = 0.5  # half speed on the two samples after each onset
    along = path_with_speed(speed, 0.01 / 3)
    dip = onset_speed_dip(along, fps, onsets)
    assert dip == pytest.approx(-0.5 / np.mean(speed), rel=1e-6)  # after − before, over the mean speed
    assert onset_speed_dip(along, fps, onsets + 0.25) == pytest.approx(0.0, abs=1e-9)  # other speech: no dip
    assert np.isnan(onset_speed_dip(along, fps, np.array([20.0])))  # no onset inside the clip
    assert np.isnan(onset_speed_dip(np.zeros((frames, 1, 3)), fps, onsets))  # a still clip


def test_seam_beat_share_sees_motion_that_slows_at_every_commit_seam() -> None:
    from models.rosco.metrics.beats import seam_beat_share

    fps, frames, commit = 30.0, 301, 15

    def slowing_at(samples: np.ndarray) -> np.ndarray:
        speed = np.ones(frames - 1)
        speed[samples] = 0.25
        return path_with_speed(speed)

    seams = np.arange(commit, frames - 1, commit)
    assert seam_beat_share(slowing_at(seams - 1), fps, commit) == 1.0  # the step across each seam is slow
    assert seam_beat_share(slowing_at(seams - 8), fps, commit) == 0.0  # mid-chunk slow-downs
    rng = np.random.default_rng(0)
    anywhere = np.sort(rng.choice(np.arange(2, frames - 2), size=40, replace=False))
    assert seam_beat_share(slowing_at(anywhere), fps, commit) == pytest.approx(3 / commit, abs=0.12)
    assert seam_beat_share(slowing_at(seams - 8), fps, commit, offset=8) == 1.0  # chunks starting at frame 8
    assert np.isnan(seam_beat_share(slowing_at(np.array([], dtype=int)), fps, commit))  # constant speed: no beats


def test_beat_rate_and_hold_share_tell_strokes_with_holds_from_motion_that_never_stops() -> None:
    from models.rosco.metrics.beats import beat_rate, hold_share

    fps = 30.0
    # Ten 1-s blocks: moving 10 samples, holding 10, moving 10. Each hold is one flat minimum: one beat.
    block = np.concatenate([np.ones(10), np.zeros(10), np.ones(10)])
    strokes = path_with_speed(np.tile(block, 10))
    assert beat_rate(strokes, fps) == pytest.approx(1.0)
    assert hold_share(strokes, fps) == pytest.approx(1 / 3)
    # Never still: a minimum every other sample, thinned by BeatAlign's 0.25 s gap to one per 8 samples.
    wiggle = path_with_speed(np.tile([1.0, 0.5], 150))
    assert beat_rate(wiggle, fps) == pytest.approx(len(range(1, 300, 8)) / 10.0)
    assert hold_share(wiggle, fps) == 0.0
    still = np.zeros((301, 1, 3))
    assert beat_rate(still, fps) == 0.0
    assert np.isnan(hold_share(still, fps))
