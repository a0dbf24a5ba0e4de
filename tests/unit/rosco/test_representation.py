"""The rich motion representation: layout, components against MuJoCo, statistics, exact inverses."""

from __future__ import annotations

import itertools
from pathlib import Path

import mujoco
import numpy as np
import pytest
import torch

from mira_common.robot import RobotDescription
from models.rosco.configuration import LossConfig, RoscoConfig
from models.rosco.kinematics import TorchKinematics
from models.rosco.representation import MIN_STD, MotionRepresentation, NormalizationStats

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def representation(robot: RobotDescription) -> MotionRepresentation:
    return MotionRepresentation(TorchKinematics.from_robot(robot))


def gesture_clip(robot: RobotDescription, frames: int, seed: int) -> np.ndarray:
    """A smooth trajectory around home within the limits; the grippers and the head's tilt stay still."""
    rng = np.random.default_rng(seed)
    t = np.arange(frames)[:, None] / 30.0
    amplitude = 0.15 * (robot.upper - robot.lower) * rng.uniform(0.2, 1.0, robot.nq)
    q = robot.home + amplitude * np.sin(2 * np.pi * rng.uniform(0.2, 1.5, robot.nq) * t + rng.uniform(0, 6, robot.nq))
    still = [
        *robot.groups["left_gripper"],
        *robot.groups["right_gripper"],
        robot.joint_names.index("astribot_head_joint_2"),
    ]
    q[:, still] = robot.home[still]
    return np.clip(q, robot.lower, robot.upper)


@pytest.fixture(scope="module")
def clips(robot: RobotDescription) -> list[np.ndarray]:
    return [gesture_clip(robot, frames, seed) for seed, frames in enumerate((90, 61, 150))]


@pytest.fixture(scope="module")
def stats(representation: MotionRepresentation, clips: list[np.ndarray]) -> NormalizationStats:
    return representation.fit_stats(clips)


def test_layout_is_q_dq_positions_rotations_of_the_37_tracked_bodies(
    representation: MotionRepresentation, robot: RobotDescription
) -> None:
    assert representation.dim == 32 + 32 + 37 * 3 + 37 * 6 == 397
    sizes = {name: part.stop - part.start for name, part in representation.slices.items()}
    assert sizes == {"q": 32, "dq": 32, "p_local": 111, "r6d": 222}
    parts = list(representation.slices.values())
    assert parts[0].start == 0 and parts[-1].stop == 397
    assert all(a.stop == b.start for a, b in itertools.pairwise(parts))
    assert representation.bodies == robot.tracked_bodies
    assert len(set(representation.names)) == len(representation.names) == 397
    assert representation.names[64:67] == tuple(f"p_local:astribot_torso_link_1.{a}" for a in "xyz")


def test_components_equal_mujoco_in_the_chassis_frame(
    representation: MotionRepresentation, model: mujoco.MjModel, robot: RobotDescription
) -> None:
    q = np.random.default_rng(0).uniform(robot.lower, robot.upper, size=(6, robot.nq))
    x = representation.features(torch.tensor(q)).numpy()
    assert x.shape == (6, 397)
    data = mujoco.MjData(model)
    tracked = [model.body(name).id for name in robot.tracked_bodies]
    root = model.body("chassis_base").id
    parts = representation.slices
    for t, frame in enumerate(q):
        data.qpos[:] = frame
        mujoco.mj_kinematics(model, data)
        to_root = data.xmat[root].reshape(3, 3).T
        positions = (data.xpos[tracked] - data.xpos[root]) @ to_root.T
        rotations = to_root @ data.xmat[tracked].reshape(-1, 3, 3)
        assert np.array_equal(x[t, parts["q"]], frame)
        assert np.abs(x[t, parts["p_local"]].reshape(-1, 3) - positions).max() < 1e-10
        six = x[t, parts["r6d"]].reshape(-1, 2, 3)  # per body: column 0, then column 1
        assert np.abs(six - rotations[:, :, :2].transpose(0, 2, 1)).max() < 1e-10


def test_dq_is_the_frame_difference_and_batches_are_independent(
    representation: MotionRepresentation, clips: list[np.ndarray]
) -> None:
    q = torch.tensor(np.stack([clips[0][:40], clips[1][:40]]))
    x = representation.features(q)
    dq = x[..., representation.slices["dq"]]
    assert torch.equal(dq[:, 0], torch.zeros_like(dq[:, 0]))
    assert torch.allclose(dq[:, 1:], q[:, 1:] - q[:, :-1], atol=1e-15)
    assert torch.allclose(x[1], representation.features(q[1]), atol=1e-15)
    # A streaming chunk continues its prefix: its first Δq comes from the prefix's last frame.
    chunk = representation.features(q[:, 20:], previous=q[:, 19])
    assert torch.allclose(chunk, x[:, 20:], atol=1e-12)


def test_statistics_follow_the_paper(
    representation: MotionRepresentation, clips: list[np.ndarray], stats: NormalizationStats
) -> None:
    frames = np.concatenate(clips)
    parts = representation.slices
    mean, std = stats.mean.numpy(), stats.std.numpy()
    q_std = np.maximum(frames.std(0), MIN_STD)
    assert np.allclose(mean[parts["q"]], frames.mean(0), atol=1e-12)
    assert np.allclose(std[parts["q"]], q_std, atol=1e-12)
    assert np.array_equal(mean[parts["dq"]], np.zeros(32)) and np.allclose(std[parts["dq"]], q_std, atol=1e-12)
    assert np.array_equal(mean[parts["r6d"]], np.zeros(222)) and np.array_equal(std[parts["r6d"]], np.ones(222))
    positions = np.concatenate([representation.features(torch.tensor(c)).numpy()[:, parts["p_local"]] for c in clips])
    assert np.allclose(mean[parts["p_local"]], positions.mean(0), atol=1e-12)
    assert np.allclose(std[parts["p_local"]], np.maximum(positions.std(0), MIN_STD), atol=1e-12)
    # Still joints, and bodies whose origin sits on the first joint's axis, get the floor, not ~0.
    assert std[parts["q"]][representation.joint_names.index("astribot_gripper_left_joint_L1")] == MIN_STD
    assert (std[parts["p_local"]][:3] == MIN_STD).all()  # torso_link_1's origin does not move
    with pytest.raises(ValueError, match="no training clips"):
        representation.fit_stats([])


@pytest.mark.parametrize(("dtype", "tolerance"), [(torch.float64, 1e-12), (torch.float32, 1e-5)])
def test_normalization_and_decode_are_exact_inverses(
    robot: RobotDescription,
    clips: list[np.ndarray],
    stats: NormalizationStats,
    dtype: torch.dtype,
    tolerance: float,
) -> None:
    representation = MotionRepresentation(TorchKinematics.from_robot(robot), stats=stats).to(dtype)
    q = torch.tensor(clips[2], dtype=dtype)
    raw = representation.features(q)
    assert (stats.denormalize(stats.normalize(raw)) - raw).abs().max() < tolerance
    x = representation.encode(q)
    assert x.dtype == dtype
    assert (representation.decode(x) - q).abs().max() < tolerance
    # Normalized q and p_local are standardized on the training split.
    part = representation.slices["q"]
    moving = stats.std[part] > MIN_STD
    assert (
        representation.encode(torch.tensor(np.concatenate(clips), dtype=dtype))[:, part].std(0, correction=0)[moving]
        - 1
    ).abs().max() < 1e-3


def test_the_dq_decode_keeps_consistent_frames_and_smooths_a_jittery_q_slice(
    robot: RobotDescription, clips: list[np.ndarray], stats: NormalizationStats
) -> None:
    representation = MotionRepresentation(TorchKinematics.from_robot(robot), stats=stats).to(torch.float64)
    truth = torch.tensor(clips[2][10:40])
    previous = torch.tensor(clips[2][9])
    x = representation.encode(truth, previous)
    # Frames whose q and Δq agree come back exactly, with or without the executed pose before them.
    assert (representation.decode_with_dq(x, previous, 16.0) - truth).abs().max() < 1e-9
    x_start = representation.encode(truth)
    assert (representation.decode_with_dq(x_start, None, 16.0) - truth).abs().max() < 1e-9
    # Per-frame noise on the q slice alone: the fit is nearer the truth and its frame steps far nearer.
    noisy = x.clone()
    noisy[:, representation.slices["q"]] += 0.02 * torch.randn(30, robot.nq, generator=torch.Generator().manual_seed(0))
    plain = representation.decode(noisy)
    fitted = representation.decode_with_dq(noisy, previous, 16.0)
    assert (fitted - truth).abs().mean() < 0.6 * (plain - truth).abs().mean()

    def step_error(q: torch.Tensor) -> float:
        return float(
            (torch.cat([previous[None], q]).diff(dim=0) - torch.cat([previous[None], truth]).diff(dim=0)).abs().mean()
        )

    assert step_error(fitted) < 0.2 * step_error(plain)
    # A tiny weight is the q slice; a huge one integrates Δq from the executed pose.
    assert (representation.decode_with_dq(noisy, previous, 1e-9) - plain).abs().max() < 1e-6
    integrated = previous + torch.cumsum(x[:, representation.slices["dq"]] * stats.std[representation.slices["q"]], 0)
    assert (representation.decode_with_dq(noisy, previous, 1e9) - integrated).abs().max() < 1e-5
    # The named decodes (`rosco.decode`, `loss.kinematics_decode`) are these two.
    assert torch.equal(representation.decode_as(noisy, "q", 16.0, previous), plain)
    assert torch.equal(representation.decode_as(noisy, "q_dq", 16.0, previous), fitted)
    with pytest.raises(ValueError, match="decode"):
        representation.decode_as(noisy, "dq", 16.0, previous)
    with pytest.raises(ValueError, match="dq_weight"):
        RoscoConfig.small(loss=LossConfig(dq_weight=0.0))


def test_statistics_round_trip_beside_a_checkpoint(
    representation: MotionRepresentation, stats: NormalizationStats, clips: list[np.ndarray], tmp_path: Path
) -> None:
    path = tmp_path / "checkpoint" / "motion.norm.npz"
    assert stats.save(path) == path and path.is_file()
    loaded = NormalizationStats.load(path)
    assert torch.equal(loaded.mean, stats.mean) and torch.equal(loaded.std, stats.std) and loaded.names == stats.names
    np.savez(tmp_path / "other.npz", format=np.array("something-else/1"), mean=np.zeros(1), std=np.ones(1))
    with pytest.raises(ValueError, match="expected mira-rosco-norm/1"):
        NormalizationStats.load(tmp_path / "other.npz")
    with_loaded = MotionRepresentation(representation.kinematics, stats=loaded)
    q = torch.tensor(clips[1])
    assert torch.equal(with_loaded.encode(q), MotionRepresentation(representation.kinematics, stats=stats).encode(q))


def test_mismatched_or_missing_statistics_are_refused(
    representation: MotionRepresentation, stats: NormalizationStats
) -> None:
    with pytest.raises(RuntimeError, match="no normalization statistics"):
        representation.encode(torch.zeros(2, 32, dtype=torch.float64))
    other = NormalizationStats(mean=stats.mean, std=stats.std, names=(*stats.names[:-1], "r6d:elsewhere.R21"))
    with pytest.raises(ValueError, match="another layout"):
        MotionRepresentation(representation.kinematics, stats=other)
    with pytest.raises(ValueError, match="std must be positive"):
        NormalizationStats(mean=stats.mean, std=torch.zeros_like(stats.std), names=stats.names)


def test_encode_is_differentiable(representation: MotionRepresentation, stats: NormalizationStats) -> None:
    q = torch.zeros(2, 5, 32, dtype=torch.float64, requires_grad=True)
    MotionRepresentation(representation.kinematics, stats=stats).encode(q).square().sum().backward()
    assert q.grad is not None and torch.isfinite(q.grad).all()


def loss_representation() -> MotionRepresentation:
    """The training representation, with statistics of a 0…1 joint range, for the loss terms' tests."""
    from mira_common.robot import load_robot
    from models.rosco.train import representation_for

    nq = load_robot().nq
    return representation_for(representation_for().fit_stats([np.zeros((4, nq)), np.ones((4, nq))]))


def moving_together(speeds: torch.Tensor, bodies: int, axis: int = 0) -> torch.Tensor:
    """Positions [1, T + 1, bodies, 3] of bodies moving together along `axis`, `speeds` [T] per frame."""
    positions = torch.zeros(1, len(speeds) + 1, bodies, 3)
    positions[:, 1:, :, axis] = speeds.cumsum(0)[None, :, None]
    return positions


def target_with_positions(representation: MotionRepresentation, positions: torch.Tensor) -> torch.Tensor:
    """A normalized target [B, T, D] whose body positions are `positions` [B, T, bodies, 3] (the rest 0)."""
    stats, part = representation.stats, representation.slices["p_local"]
    assert stats is not None
    target = torch.zeros(*positions.shape[:2], representation.dim)
    target[..., part] = (positions.flatten(-2) - stats.mean[part]) / stats.std[part]
    return target


def test_the_velocity_loss_sees_jitter_that_per_frame_error_hides() -> None:
    from models.rosco.losses import velocity

    representation = loss_representation()
    target = torch.zeros(1, 20, representation.dim)
    alternating = torch.tensor([(-1.0) ** t for t in range(20)])[None, :, None] * 0.1
    jitter, offset = target + alternating, target + 0.1  # the same per-frame error, 0.1
    assert velocity(target, target, representation) == 0.0
    assert velocity(offset, target, representation) == 0.0
    assert velocity(jitter, target, representation) > 0.01


def test_the_velocity_loss_is_relative_to_the_motions_own_speed() -> None:
    """Jitter of half a frame's motion costs the same in a slow motion as in a fast one."""
    from models.rosco.losses import VELOCITY_FLOOR, velocity

    representation = loss_representation()
    frames = torch.arange(30.0)[None, :, None]
    alternating = torch.tensor([(-1.0) ** t for t in range(30)])[None, :, None]

    def cost(step: float) -> float:
        target = torch.zeros(1, 30, representation.dim)
        target[..., representation.slices["q"]] = frames * step
        return velocity(target + alternating * step / 2, target, representation).item()

    slow, fast = cost(10 * VELOCITY_FLOOR), cost(100 * VELOCITY_FLOOR)
    assert slow == pytest.approx(fast, rel=0.02)
    assert slow > 0.9  # the jittered differences are off by a whole frame's motion


def test_the_speed_loss_rewards_where_the_motion_slows_not_which_way_it_goes() -> None:
    from models.rosco.losses import Kinematics, speed

    representation = loss_representation()
    frames, bodies = 24, len(representation.bodies)
    slowing = torch.full((frames - 1,), 0.01)
    slowing[8:11] = 0.002  # a dip, like the corpus's after an onset

    target = target_with_positions(representation, moving_together(slowing, bodies))
    q = torch.zeros(1, frames, representation.kinematics.nq)
    assert speed(Kinematics(q, moving_together(slowing, bodies)), target, representation).item() < 1e-6
    sideways = moving_together(slowing, bodies, axis=1)  # the same speeds in another direction
    assert speed(Kinematics(q, sideways), target, representation).item() < 1e-6
    steady = torch.full((frames - 1,), float(slowing.mean()))
    assert speed(Kinematics(q, moving_together(steady, bodies)), target, representation).item() > 0.05  # misses the dip


def test_the_signal_weighted_speed_loss_weighs_each_sample_by_its_timesteps_signal_share() -> None:
    from models.rosco.configuration import DiffusionConfig, LossConfig, RoscoConfig
    from models.rosco.diffusion import NoiseSchedule
    from models.rosco.losses import Kinematics, speed, speed_weights

    schedule = NoiseSchedule(DiffusionConfig())
    everything = torch.arange(schedule.steps)
    assert speed_weights(schedule, everything, LossConfig()) is None  # "uniform", the default
    signal = speed_weights(schedule, everything, LossConfig(speed_weighting="signal"))
    assert signal is not None
    assert float(signal.mean()) == pytest.approx(1.0, rel=1e-5)  # the term keeps its scale over t
    assert signal[0] > 1.9 and signal[-1] < 1e-3  # a clean sample counts ~2x, a pure-noise one not at all

    representation = loss_representation()
    frames, bodies = 12, len(representation.bodies)
    moving = torch.zeros(2, frames, bodies, 3)
    moving[0, :, :, 0] = torch.arange(float(frames))[:, None] * 0.01  # sample 0 moves, sample 1 rests
    target = target_with_positions(representation, torch.zeros_like(moving))  # both rest
    predicted = Kinematics(torch.zeros(2, frames, representation.kinematics.nq), moving)
    plain = speed(predicted, target, representation).item()
    assert plain > 0.0
    assert speed(predicted, target, representation, torch.tensor([2.0, 0.0])).item() == pytest.approx(2 * plain)
    assert speed(predicted, target, representation, torch.tensor([0.0, 2.0])).item() == 0.0
    with pytest.raises(ValueError, match="speed_weighting"):
        RoscoConfig.small(loss=LossConfig(speed_weighting="late"))  # type: ignore[arg-type]


def test_the_log_speed_loss_charges_motion_where_the_target_holds_still() -> None:
    from models.rosco.configuration import LossConfig, RoscoConfig
    from models.rosco.losses import Kinematics, speed

    representation = loss_representation()
    frames, bodies = 21, len(representation.bodies)
    strokes_and_hold = torch.full((frames - 1,), 0.02)
    strokes_and_hold[5:15] = 0.0  # the target holds still for half the window
    target = target_with_positions(representation, moving_together(strokes_and_hold, bodies))
    q = torch.zeros(1, frames, representation.kinematics.nq)

    def cost(speeds: torch.Tensor, error: str) -> float:
        return speed(Kinematics(q, moving_together(speeds, bodies)), target, representation, error=error).item()

    assert cost(strokes_and_hold, "log") < 1e-6
    drifting_hold = strokes_and_hold.clone()
    drifting_hold[5:15] = 0.003  # moves at 0.3 of the mean where the target holds
    weak_strokes = strokes_and_hold * 0.7  # holds, but its strokes are 30 % short
    # Squared, the drifting hold is the cheaper miss; in log speed it is the dearer one.
    assert cost(drifting_hold, "squared") < cost(weak_strokes, "squared")
    assert cost(drifting_hold, "log") > cost(weak_strokes, "log")
    with pytest.raises(ValueError, match="speed_error"):
        RoscoConfig.small(loss=LossConfig(speed_error="cubed"))  # type: ignore[arg-type]
