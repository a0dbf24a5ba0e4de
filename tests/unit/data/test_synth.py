"""The synthetic co-speech corpus and its procedural gestures: format, determinism, safety, beats on peaks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.signal import argrelextrema

from mira.cli import main
from mira_common.collision import SelfCollisionChecker
from mira_common.robot import RobotDescription
from models.data import text
from models.data.gestures.generator import ProceduralGestureGenerator
from models.data.gestures.safety import MIN_CLEARANCE_M
from models.data.gestures.shapes import ARM_MIRROR
from models.data.gestures.style import READY_OFFSET, STYLES
from models.data.gestures.timing import ONSET_DIP_DEPTH, ONSET_DIP_S, onset_clock
from models.data.motion_file import AUDIO_RATE_HZ, FORMAT, MotionClip, load_clips
from models.data.synth import EspeakEngine, Voice, speak_clip
from models.rosco.features import ONSET, AudioFeatureConfig, extract_features
from models.rosco.metrics.beats import beat_align, beat_consistency
from models.rosco.metrics.evaluation import shuffled_audio
from models.rosco.metrics.onsets import audio_onsets
from models.rosco.metrics.replay import robot_positions

FPS = 30.0
TINY_HOURS = "0.003"
HANDS = ("astribot_gripper_left_base", "astribot_gripper_right_base")


@pytest.fixture(scope="module")
def corpora(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The same tiny corpus built twice, through the `mira` command."""
    folders = []
    for name in ("a", "b"):
        out = tmp_path_factory.mktemp("synth") / name
        assert main(["data", "synth", "--hours", TINY_HOURS, "--seed", "1", "--out", str(out)]) == 0
        folders.append(out)
    return folders[0], folders[1]


@pytest.fixture(scope="module")
def generator(robot: RobotDescription) -> ProceduralGestureGenerator:
    return ProceduralGestureGenerator(robot, seed=7)


@pytest.fixture(scope="module")
def lively(robot: RobotDescription) -> ProceduralGestureGenerator:
    return ProceduralGestureGenerator(robot, seed=7, style=STYLES["lively"])


def assert_safe(q: np.ndarray, robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    """Every frame: within limits, below 0.5 × the velocity limits, clear by MIN_CLEARANCE_M, grippers at home."""
    q = np.asarray(q, dtype=np.float64)
    assert np.all(np.isfinite(q))
    assert np.all((q >= robot.lower) & (q <= robot.upper))
    if len(q) > 1:
        speed = np.abs(np.diff(q, axis=0)) * FPS
        assert np.all(speed <= 0.5 * robot.velocity_limit), float((speed / robot.velocity_limit).max())
    clearance = min(checker.min_clearance(frame, distmax=0.05)[0] for frame in q)
    assert clearance >= MIN_CLEARANCE_M - 1e-6, clearance
    grippers = [*robot.groups["left_gripper"], *robot.groups["right_gripper"]]
    assert np.all(q[:, grippers] == robot.home[grippers].astype(np.float32))


def motion_beats(q: np.ndarray, robot: RobotDescription) -> np.ndarray:
    """BC's motion beats (models.rosco.metrics), on the hands: speed minima of order 7 above 0.3 × mean speed."""
    positions = robot_positions(q)
    beats = []
    for name in HANDS:
        speed = np.linalg.norm(np.diff(positions[:, robot.tracked_bodies.index(name)], axis=0), axis=1) * FPS
        if speed.mean() < 1e-3:
            continue
        minima = argrelextrema(speed, np.less, order=7)[0]
        beats.extend(((minima[speed[minima] > 0.3 * speed.mean()] + 0.5) / FPS).tolist())
    return np.sort(np.asarray(beats))


def beat_precision(beats: np.ndarray, onsets: np.ndarray, sigma_s: float = 0.05) -> float:
    """BC's Gaussian matching turned around: mean over motion beats of exp(-d² / 2σ²), d = nearest onset."""
    if len(beats) == 0 or len(onsets) == 0:
        return 0.0
    distance = np.abs(beats[:, None] - onsets[None, :]).min(axis=1)
    return float(np.exp(-(distance**2) / (2.0 * sigma_s**2)).mean())


def strong_onsets(audio: np.ndarray, share: float = 0.4) -> np.ndarray:
    """The metrics' audio onsets, keeping the `share` with the strongest onset strength (ROSCO feature 82).

    Why not BC itself: TTS speech has ~4.5 onsets/s, so BC's recall with σ = 0.3 s is saturated by any motion
    with a beat every second or so and hardly moves when the audio is shifted. Prosodic peaks are the strong
    onsets; asking how close each motion beat is to one, with a narrow σ, tells aligned from shifted.
    """
    onsets = audio_onsets(audio, AUDIO_RATE_HZ)
    strength = extract_features(audio)[:, ONSET]
    frames = np.clip(np.ceil(onsets * FPS).astype(int), 0, len(strength) - 2)
    peak = np.maximum(strength[frames], strength[frames + 1])  # the causal window sees an onset 0-1 frame late
    return onsets[peak >= np.quantile(peak, 1.0 - share)] if len(onsets) else onsets


def test_text_is_seeded_and_varied() -> None:
    assert text.pattern_count() >= 300
    first = [text.sentence(np.random.default_rng(3)) for _ in range(2)]
    assert first[0] == first[1]
    rng = np.random.default_rng(0)
    sentences = [text.sentence(rng) for _ in range(300)]
    assert len(set(sentences)) >= 250
    joined = " ".join(sentences)
    assert all(mark in joined for mark in ("?", "!", ",", "."))
    assert any(char.isdigit() for char in joined)
    lengths = [len(sentence.split()) for sentence in sentences]
    assert min(lengths) <= 2 and max(lengths) >= 12
    passage = text.passage(np.random.default_rng(1), min_words=40)
    assert sum(len(sentence.split()) for sentence in passage) >= 40


def test_tiny_corpus_has_every_split_in_the_clip_format(corpora: tuple[Path, Path], robot: RobotDescription) -> None:
    out = corpora[0]
    features = AudioFeatureConfig()
    for split in ("train", "val", "test"):
        files = sorted((out / split).glob("*.npz"))
        assert files, split
        for path in files:
            with np.load(path) as raw:
                assert str(raw["format"]) == FORMAT and "audio" in raw
            clip = MotionClip.load(path)
            assert clip.source == "synth" and clip.fps == FPS
            assert clip.joint_names == robot.joint_names
            audio = clip.load_audio()
            assert audio.dtype == np.float32 and audio.ndim == 1
            assert 3.0 <= clip.meta["speech_s"] <= 20.0
            assert len(clip.q) == features.frame_count(len(audio))  # frames align with ROSCO's features
            assert {"text", "engine", "voice", "rate_wpm", "pitch", "seed", "strokes"} <= clip.meta.keys()
            assert clip.meta["engine"] in ("espeak", "piper") and clip.meta["text"]
            # starts and ends at home: the corpus pads speech with silence and rests in it
            np.testing.assert_allclose(clip.q[[0, -1]], np.tile(robot.home, (2, 1)), atol=1e-6)
    assert (out / "corpus.json").is_file()


def test_same_seed_gives_byte_identical_clips(corpora: tuple[Path, Path]) -> None:
    first, second = (sorted(p.relative_to(out) for p in out.rglob("*.npz")) for out in corpora)
    assert first == second and len(first) >= 3
    for relative in first:
        a, b = (MotionClip.load(out / relative) for out in corpora)
        assert a.q.tobytes() == b.q.tobytes()
        assert a.load_audio().tobytes() == b.load_audio().tobytes()
        assert {k: v for k, v in a.meta.items() if k != "path"} == {k: v for k, v in b.meta.items() if k != "path"}


def test_every_corpus_frame_is_safe(
    corpora: tuple[Path, Path], robot: RobotDescription, checker: SelfCollisionChecker
) -> None:
    clips = load_clips(corpora[0])
    assert sum(clip.meta["strokes"] for clip in clips) > 0
    for clip in clips:
        assert_safe(clip.q, robot, checker)


def test_a_nonempty_output_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "keep.txt").write_text("not a corpus")
    assert main(["data", "synth", "--hours", TINY_HOURS, "--out", str(tmp_path)]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.txt"]


def test_strokes_land_on_prosodic_peaks(generator: ProceduralGestureGenerator, robot: RobotDescription) -> None:
    """BC's motion beats on the hands sit on strong audio onsets, far closer than with the audio shifted 0.5 s."""
    engine = EspeakEngine()
    beat_count, aligned, shifted = 0, 0.0, 0.0
    for seed in range(4):
        rng = np.random.default_rng(seed)
        voice = Voice(
            "espeak", ("en-us", "en-gb+m3", "en-us+f2", "en-gb-scotland")[seed], 150 + 15 * seed, 40 + 8 * seed
        )
        audio, _, _ = speak_clip(rng, {"espeak": engine}, voice, max_speech_s=15.0)
        beats = motion_beats(generator.generate(audio, seed=seed), robot)
        onsets = strong_onsets(audio)
        beat_count += len(beats)
        aligned += beat_precision(beats, onsets) * len(beats)
        shifted += np.mean([beat_precision(beats, onsets + shift) for shift in (-0.5, 0.5)]) * len(beats)
    # Pooled over every beat of the four clips: ~0.43 aligned against ~0.21 shifted (chance).
    assert beat_count >= 8
    assert aligned / beat_count > 1.3 * shifted / beat_count + 0.05, (beat_count, aligned, shifted)


@pytest.mark.parametrize("style", ["calm", "lively"])
def test_corpus_motion_scores_higher_on_its_own_speech(style: str, robot: RobotDescription) -> None:
    """The metric check of `mira eval rosco`, on fresh clips: BC and BeatAlign of the corpus's motion drop when it is
    scored against another clip's speech. Without this margin in the data, no model trained on it can show one.
    Both styles: the lively one's drift is blind to the audio, and must not take the margin away."""
    generator = ProceduralGestureGenerator(robot, seed=7, style=STYLES[style])
    engine = EspeakEngine()
    audios, positions = [], []
    for seed in range(6):
        voice = Voice("espeak", ("en-us", "en-gb+m3", "en-us+f2")[seed % 3], 150 + 10 * seed, 40 + 5 * seed)
        audio, _, _ = speak_clip(np.random.default_rng(seed), {"espeak": engine}, voice, max_speech_s=12.0)
        audios.append(audio)
        positions.append(robot_positions(generator.generate(audio, seed=seed)))

    def scores(partner_of: list[np.ndarray]) -> np.ndarray:
        return np.array(
            [
                [beat_consistency(p, FPS, audio_onsets(a)), beat_align(p, FPS, audio_onsets(a))]
                for p, a in zip(positions, partner_of, strict=True)
            ]
        ).mean(axis=0)

    own = scores(audios)
    other = scores([shuffled_audio(audios, i) for i in range(len(audios))])
    # BC ~0.23 against ~0.16, BeatAlign ~0.28 against ~0.23 here (its reference smoothing keeps only broad dips)
    assert own[0] > 1.15 * other[0], (own, other)
    assert own[1] > other[1] + 0.03, (own, other)


def test_onset_clock_slows_after_each_onset_and_catches_up() -> None:
    times = np.arange(0.0, 4.0, 0.001)
    onsets = np.array([1.0, 1.15, 2.5])
    clock = onset_clock(times, onsets)
    rate = np.diff(clock) / 0.001
    assert rate.min() > 0.0  # never backwards, even with onsets close together
    np.testing.assert_array_equal(clock[times <= 1.0], times[times <= 1.0])  # causal: nothing before an onset
    after = (times[1:] > 2.5) & (times[1:] < 2.5 + 3 * ONSET_DIP_S)
    slowest = times[1:][after][np.argmin(rate[after])]
    assert slowest == pytest.approx(2.5 + ONSET_DIP_S, abs=0.01)
    assert 1.0 - ONSET_DIP_DEPTH < rate[after].min() < 1.0 - 0.75 * ONSET_DIP_DEPTH  # the catch-up has begun
    assert abs(clock[-1] - times[-1]) < 0.01  # the time lost is repaid
    np.testing.assert_array_equal(onset_clock(times, np.zeros(0)), times)


def noise_bursts(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """White-noise bursts (0.1-0.35 s, varied level) at irregular times over a faint floor; and their onsets."""
    audio = 1e-4 * rng.standard_normal(10 * AUDIO_RATE_HZ)
    onsets = np.cumsum(rng.uniform(0.7, 1.3, size=8)) + 0.3
    for onset in onsets:
        start, length = round(onset * AUDIO_RATE_HZ), round(rng.uniform(0.1, 0.35) * AUDIO_RATE_HZ)
        audio[start : start + length] += rng.uniform(0.05, 0.5) * rng.standard_normal(length)
    return audio.astype(np.float32), onsets


def click_track() -> tuple[np.ndarray, np.ndarray]:
    """A decaying 1 kHz click every 0.75 s."""
    audio = np.zeros(9 * AUDIO_RATE_HZ)
    t = np.arange(round(0.02 * AUDIO_RATE_HZ)) / AUDIO_RATE_HZ
    click = 0.5 * np.sin(2 * np.pi * 1000.0 * t) * np.exp(-t / 0.005)
    onsets = 0.6 + 0.75 * np.arange(11)
    for onset in onsets:
        start = round(onset * AUDIO_RATE_HZ)
        audio[start : start + len(click)] += click
    return audio.astype(np.float32), onsets


@pytest.mark.parametrize("kind", ["noise_bursts", "click_track"])
def test_generator_follows_any_audio(
    kind: str, generator: ProceduralGestureGenerator, robot: RobotDescription, checker: SelfCollisionChecker
) -> None:
    audio, onsets = noise_bursts(np.random.default_rng(5)) if kind == "noise_bursts" else click_track()
    track = generator.plan(audio, seed=1)
    assert track.q.shape == (AudioFeatureConfig().frame_count(len(audio)), robot.nq)
    assert_safe(track.q, robot, checker)
    assert len(track.beats_s) >= 3
    # every planned beat is on an onset of the sound (within 2 frames)
    assert np.abs(track.beats_s[:, None] - onsets[None, :]).min(axis=1).max() <= 2.0 / FPS
    beats = motion_beats(track.q, robot)
    assert beat_precision(beats, onsets) > 1.3 * max(beat_precision(beats, onsets + shift) for shift in (-0.5, 0.5))
    np.testing.assert_array_equal(generator.generate(audio, seed=1), track.q)  # deterministic
    assert not np.array_equal(generator.generate(audio, seed=2), track.q)


def bursts_at(onsets: np.ndarray, levels: np.ndarray, duration_s: float, seed: int = 0) -> np.ndarray:
    """0.2 s white-noise bursts at `onsets` with the given peak levels, over a faint floor."""
    rng = np.random.default_rng(seed)
    audio = 1e-4 * rng.standard_normal(round(duration_s * AUDIO_RATE_HZ))
    for onset, level in zip(onsets, levels, strict=True):
        start = round(onset * AUDIO_RATE_HZ)
        audio[start : start + round(0.2 * AUDIO_RATE_HZ)] += level * rng.standard_normal(round(0.2 * AUDIO_RATE_HZ))
    return audio.astype(np.float32)


def test_rests_in_a_long_pause(generator: ProceduralGestureGenerator, robot: RobotDescription) -> None:
    """Two bursts of "speech" 3 s apart: in the middle of the silence both arms are still, near home."""
    onsets = np.concatenate([0.8 + 0.8 * np.arange(4), 6.8 + 0.8 * np.arange(4)])
    q = generator.generate(bursts_at(onsets, np.full(len(onsets), 0.3), 10.0), seed=4)
    middle = q[round(4.9 * FPS) : round(5.4 * FPS)]
    arms = [*robot.groups["left_arm"], *robot.groups["right_arm"]]
    assert np.abs(np.diff(middle[:, arms], axis=0)).max() * FPS < 0.02
    assert np.abs(middle[:, arms] - robot.home[arms]).max() <= 0.3 + 1e-6  # the relaxed rest bends the elbow


def test_louder_beats_get_bigger_gestures(generator: ProceduralGestureGenerator) -> None:
    onsets = 0.9 + 0.9 * np.arange(10)
    levels = np.tile([0.12, 0.5], 5)
    track = generator.plan(bursts_at(onsets, levels, 11.0), seed=2)
    loud = np.abs(track.beats_s[:, None] - onsets[levels > 0.3][None, :]).min(axis=1) < 0.1
    assert loud.any() and (~loud).any()
    assert track.amplitudes[loud].mean() > track.amplitudes[~loud].mean() + 0.1  # ~0.85 against ~0.67


@pytest.mark.parametrize("samples", [0, 100, 16_000, 48_000])
def test_silence_and_short_audio_keep_home(samples: int, generator: ProceduralGestureGenerator) -> None:
    q = generator.generate(np.zeros(samples, dtype=np.float32))
    assert q.shape == (AudioFeatureConfig().frame_count(samples), generator.robot.nq)
    np.testing.assert_allclose(q, np.tile(generator.robot.home, (len(q), 1)), atol=1e-6)


def test_shapes_from_clips_seed_the_library(robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    """Strokes cut from a motion clip (here one the generator made; in use, retargeted BEAT) are used, safely."""
    audio, _ = noise_bursts(np.random.default_rng(11))
    source = ProceduralGestureGenerator(robot, seed=3).generate(audio)
    clip = MotionClip(q=source, fps=FPS, joint_names=robot.joint_names, source="donor")
    generator = ProceduralGestureGenerator(robot, seed=3, shapes_from=[clip])
    assert generator.extracted and all(shape.name.startswith("donor@") for shape in generator.extracted)
    used = []
    for seed in range(4):
        track = generator.plan(audio, seed=seed)
        assert_safe(track.q, robot, checker)
        used += [name for name in track.shapes if name.startswith("donor@")]
    assert used
    with pytest.raises(ValueError, match="joints differ"):
        ProceduralGestureGenerator(robot, shapes_from=[MotionClip(q=source[:, :2], fps=FPS, joint_names=("a", "b"))])


def test_the_lively_style_is_safe_deterministic_and_strikes_on_the_onsets(
    lively: ProceduralGestureGenerator, robot: RobotDescription, checker: SelfCollisionChecker
) -> None:
    audio, onsets = noise_bursts(np.random.default_rng(5))
    track = lively.plan(audio, seed=1)
    assert_safe(track.q, robot, checker)
    assert len(track.beats_s) >= 3
    assert np.abs(track.beats_s[:, None] - onsets[None, :]).min(axis=1).max() <= 2.0 / FPS
    np.testing.assert_array_equal(lively.generate(audio, seed=1), track.q)


def test_the_lively_style_moves_more_and_holds_less_than_the_calm_one(
    generator: ProceduralGestureGenerator, lively: ProceduralGestureGenerator
) -> None:
    from models.rosco.metrics.corpus import motion_statistics

    audio, _ = noise_bursts(np.random.default_rng(5))
    calm, livelier = (
        motion_statistics([MotionClip(g.generate(audio, seed=1), FPS, g.robot.joint_names, "clip")])
        for g in (generator, lively)
    )
    assert livelier.wrist_speed.mean > 1.3 * calm.wrist_speed.mean
    assert livelier.hold_share < calm.hold_share


def test_the_lively_style_drifts_around_the_ready_pose_in_a_long_pause(
    lively: ProceduralGestureGenerator, robot: RobotDescription
) -> None:
    """Two bursts of "speech" 3 s apart: in the middle of the silence both arms only drift, far slower than while
    gesturing, around the ready rest in front of the chest."""
    onsets = np.concatenate([0.8 + 0.8 * np.arange(4), 6.8 + 0.8 * np.arange(4)])
    q = lively.generate(bursts_at(onsets, np.full(len(onsets), 0.3), 10.0), seed=4)
    arms = [*robot.groups["left_arm"], *robot.groups["right_arm"]]
    speed = np.abs(np.diff(q[:, arms], axis=0)).max(axis=1) * FPS
    middle = slice(round(4.9 * FPS), round(5.4 * FPS))
    assert speed[middle].max() < 0.5 * speed[: round(4.0 * FPS)].max()
    style = lively.style
    ready = np.concatenate([READY_OFFSET, READY_OFFSET * ARM_MIRROR])
    offset = q[middle][:, arms] - robot.home[arms] - style.ready * ready
    assert np.abs(offset).max() <= 0.3 + style.drift_rad + 1e-6  # the relaxed rest bends the elbow; the drift
