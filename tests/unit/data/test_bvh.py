"""BVH parsing: hierarchy and channel layout, FK by hand, every rotation order, resampling, axes, real files."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from models.data.bvh import (
    Y_UP_TO_ROBOT,
    forward_kinematics,
    parse_bvh,
    read_bvh,
    resample,
    thinned_rate,
    to_robot_axes,
)

SHARED = Path(__file__).resolve().parents[3].parent / "shared"
BEAT_TAKE = SHARED / "data" / "beat_sample" / "2_scott_0_1_1.bvh"
CMU_DIR = Path("/usr/share/assimp/models/BVH")  # Debian's assimp-testmodels
CMU_FILES = sorted(CMU_DIR.glob("*.bvh"))

TINY = """HIERARCHY
ROOT root
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT arm
  {
    OFFSET 0 10 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 0 0 0 0 0 0 0 0
1 2 3 90 0 0 90 0 0
"""


def _elementary(axis: str, degrees: float) -> np.ndarray:
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return {
        "X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


def _one_joint(channels: str, values: str | list[str], frames: int = 1, dt: float = 1 / 30) -> str:
    """A root with ``channels`` and an end site 1 unit along its x; ``values``: one line, or one per frame."""
    lines = "\n".join([values] * frames) if isinstance(values, str) else "\n".join(values)
    count = len(channels.split())
    return (
        f"HIERARCHY\nROOT r\n{{\n OFFSET 0 0 0\n CHANNELS {count} {channels}\n End Site\n {{\n  OFFSET 1 0 0\n"
        f" }}\n}}\nMOTION\nFrames: {frames}\nFrame Time: {dt}\n{lines}\n"
    )


def test_hierarchy_channels_and_end_sites() -> None:
    motion = parse_bvh(TINY)
    skeleton = motion.skeleton
    assert skeleton.names == ("root", "arm", "arm.end")
    assert skeleton.parents == (-1, 0, 1)
    assert skeleton.channels[1] == ("Xrotation", "Yrotation", "Zrotation") and skeleton.channels[2] == ()
    assert skeleton.n_channels == 9
    np.testing.assert_array_equal(skeleton.offsets[2], [0, 5, 0])
    assert motion.fps == 2.0 and motion.n_frames == 2 and motion.truncated_from is None


def test_forward_kinematics_by_hand() -> None:
    positions, rotations = forward_kinematics(parse_bvh(TINY))
    np.testing.assert_allclose(positions[0], [[0, 0, 0], [0, 10, 0], [0, 15, 0]], atol=1e-12)
    # Frame 1: root at (1, 2, 3) turned 90° about Z (y -> -x); the arm then turns 90° about its X (y -> z).
    np.testing.assert_allclose(positions[1], [[1, 2, 3], [-9, 2, 3], [-9, 2, 8]], atol=1e-12)
    np.testing.assert_allclose(rotations[1, 1], _elementary("Z", 90) @ _elementary("X", 90), atol=1e-12)


@pytest.mark.parametrize("order", ["".join(p) for p in itertools.permutations("XYZ")])
def test_rotation_channels_compose_in_listed_order(order: str) -> None:
    angles = {"X": 23.0, "Y": -41.0, "Z": 67.0}
    channels = " ".join(f"{axis}rotation" for axis in order)
    motion = parse_bvh(_one_joint(channels, " ".join(str(angles[a]) for a in order)))
    expected = _elementary(order[0], angles[order[0]]) @ _elementary(order[1], angles[order[1]])
    expected = expected @ _elementary(order[2], angles[order[2]])
    np.testing.assert_allclose(forward_kinematics(motion)[1][0, 0], expected, atol=1e-12)


def test_two_orders_of_the_same_angles_differ() -> None:
    xz = forward_kinematics(parse_bvh(_one_joint("Xrotation Zrotation", "90 90")))[0][0, 1]
    zx = forward_kinematics(parse_bvh(_one_joint("Zrotation Xrotation", "90 90")))[0][0, 1]
    np.testing.assert_allclose(xz, [0, 0, 1], atol=1e-12)  # Rx90 Rz90: x -> y -> z
    np.testing.assert_allclose(zx, [0, 1, 0], atol=1e-12)  # Rz90 Rx90: x stays x under Rx, then -> y


def test_position_channels_in_any_order_place_the_joint() -> None:
    motion = parse_bvh(_one_joint("Zposition Xposition Yposition", "3 1 2"))
    np.testing.assert_allclose(forward_kinematics(motion)[0][0, 0], [1, 2, 3])


def test_cut_short_file_keeps_complete_frames() -> None:
    text = TINY.replace("Frames: 2", "Frames: 5") + "1 2 3 0 0"  # a third line cut inside
    motion = parse_bvh(text)
    assert motion.n_frames == 2 and motion.truncated_from == 5


@pytest.mark.parametrize(
    "text",
    [
        TINY.replace("1 2 3 90 0 0 90 0 0\n", "1 2 3 90 0\n0 0 0 0 0 0 0 0 0\n"),  # a short line inside
        TINY.replace("MOTION", "MOTIONS"),
        TINY.replace("CHANNELS 3 Xrotation", "CHANNELS 3 Wrotation"),
        TINY.replace("  }\n}\nMOTION", "  }\nMOTION"),
    ],
    ids=["short-frame", "no-frames-header", "bad-channel", "unclosed"],
)
def test_malformed_files_are_rejected(text: str) -> None:
    with pytest.raises(ValueError):
        parse_bvh(text)


def test_resample_integer_ratio_is_a_subsample() -> None:
    values = [f"{k} 0 0" for k in range(9)]
    motion = parse_bvh(_one_joint("Zrotation Xrotation Yrotation", values, frames=9, dt=0.008333))
    assert motion.fps == 120.0  # the printed 0.008333 snaps to 120 fps
    out = resample(motion, 30)
    assert out.n_frames == 3
    np.testing.assert_allclose(out.quaternions, motion.quaternions[[0, 4, 8]])


def test_resample_slerps_between_frames() -> None:
    values = [f"{10 * k} 0 0" for k in range(11)]  # 10° per frame about Z at 100 fps
    out = resample(parse_bvh(_one_joint("Zrotation Xrotation Yrotation", values, frames=11, dt=0.01)), 30)
    assert out.n_frames == 4  # 0, 1/30, 2/30, 3/30 s of a 0.1 s motion
    x_axis = forward_kinematics(out)[0][:, 1]  # the end site, 1 unit along the joint's x
    angles = np.degrees(np.arctan2(x_axis[:, 1], x_axis[:, 0]))
    np.testing.assert_allclose(angles, [0, 100 / 3, 200 / 3, 100], atol=1e-9)


def test_y_up_to_robot_axes() -> None:
    # BEAT/CMU: +Y up, the skeleton faces +Z, its left side is +X; the robot: x forward, y left, z up.
    np.testing.assert_allclose(to_robot_axes(np.eye(3), 0.01), [[0, 0.01, 0], [0, 0, 0.01], [0.01, 0, 0]])
    assert np.linalg.det(Y_UP_TO_ROBOT) == pytest.approx(1.0)  # a rotation: nothing is mirrored


def test_thinned_rate() -> None:
    lines = ["0 0 0"] * 10
    cut = _one_joint("Zrotation Xrotation Yrotation", lines, frames=10, dt=1 / 120).replace("Frames: 10", "Frames: 80")
    motion = parse_bvh(cut)
    assert thinned_rate(motion, take_duration_s=80 / 120) == 15.0
    assert thinned_rate(motion, take_duration_s=5.0) is None  # the take is not what the header says
    whole = parse_bvh(_one_joint("Zrotation Xrotation Yrotation", lines, frames=10, dt=1 / 120))
    assert thinned_rate(whole, take_duration_s=10 / 120) is None


@pytest.mark.skipif(not CMU_FILES, reason=f"no BVH files in {CMU_DIR} (Debian package assimp-testmodels)")
@pytest.mark.parametrize("path", CMU_FILES, ids=lambda p: p.name)
def test_assimp_bvh_files_parse(path: Path) -> None:
    motion = read_bvh(path)
    declared = int(path.read_text().split("Frames:")[1].split()[0])
    assert motion.n_frames == declared and motion.truncated_from is None
    assert motion.fps in (100.0, 120.0)
    positions, _ = forward_kinematics(motion.segment(0, 10))
    assert np.isfinite(positions).all()


@pytest.mark.shared
@pytest.mark.skipif(not BEAT_TAKE.exists(), reason=f"{BEAT_TAKE} is absent")
def test_beat_sample_parses() -> None:
    motion = read_bvh(BEAT_TAKE)
    skeleton = motion.skeleton
    assert sum(1 for c in skeleton.channels if c) == 75  # BEAT's 75 joints, plus their end sites
    assert skeleton.n_channels == 75 * 3 + 3
    assert motion.fps == 120.0 and motion.truncated_from == 7669 and motion.n_frames == 957
