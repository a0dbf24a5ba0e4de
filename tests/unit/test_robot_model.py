"""The S1 model, its description loader and the self-collision checker."""

from __future__ import annotations

import copy
import itertools
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
import yaml
from pydantic import ValidationError

from mira_common.collision import Contact, SelfCollisionChecker
from mira_common.robot import DEFAULT_ROBOT_YAML, NUM_JOINTS, RobotDescription, load_robot
from services.bridge.scenarios import both_arms, pose

SHARED = Path(__file__).resolve().parents[2].parent / "shared"
REFERENCE = SHARED / "reference" / "astribot_s1"
KINEMATIC_REFERENCE = REFERENCE / "kinematic_reference.xml"
URDF = REFERENCE / "urdf" / "astribot_s1_urdf" / "astribot_whole_body.urdf"


def needs_reference(test: Callable[..., None]) -> Callable[..., None]:
    """Mark a test as reading ../shared and skip it when the reference files are absent."""
    skip = pytest.mark.skipif(not REFERENCE.is_dir(), reason=f"Astribot reference files not available at {REFERENCE}")
    return pytest.mark.shared(skip(test))


HOME_CLEARANCE = 0.03  # m, required between every self-collision pair at home
GRIPPER_VELOCITY_LIMIT = 2.0  # rad/s, our choice: the URDF gives none for the grippers


@pytest.fixture(scope="module")
def reference() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(KINEMATIC_REFERENCE))


def pair_set(contacts: list[Contact]) -> set[frozenset[str]]:
    return {frozenset((c.geom1, c.geom2)) for c in contacts}


def part(geom: str) -> str:
    return "left" if "_left_" in geom else "right" if "_right_" in geom else "body"


def colliding_pairs(model: mujoco.MjModel, robot: RobotDescription) -> set[frozenset[str]]:
    """Robot geom pairs that MuJoCo's collision filter lets through: different rigid (welded) bodies,
    not parent-child (a filter MuJoCo skips when either side is welded to the world), not excluded,
    and compatible contype/conaffinity."""
    spec = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    excluded = {frozenset((e.bodyname1, e.bodyname2)) for e in spec.excludes}
    weld, parent = model.body_weldid, model.body_parentid
    pairs = set()
    for a, b in itertools.combinations(robot.collision_geoms, 2):
        g1, g2 = model.geom(a).id, model.geom(b).id
        b1, b2 = model.geom_bodyid[g1], model.geom_bodyid[g2]
        w1, w2 = weld[b1], weld[b2]
        if w1 == w2:
            continue
        if w1 != 0 and w2 != 0 and (w1 == weld[parent[w2]] or w2 == weld[parent[w1]]):
            continue
        if frozenset((model.body(b1).name, model.body(b2).name)) in excluded:
            continue
        if not (
            model.geom_contype[g1] & model.geom_conaffinity[g2] or model.geom_contype[g2] & model.geom_conaffinity[g1]
        ):
            continue
        pairs.add(frozenset((a, b)))
    return pairs


def robot_frame(position: np.ndarray) -> np.ndarray:
    """World -> robot frame (x forward, y left, z up): the chassis is turned by pi about z."""
    return np.array([-position[0], -position[1], position[2]])


# --- model vs. reference and description -----------------------------------------------------------


def test_model_compiles_and_matches_yaml(robot: RobotDescription, model: mujoco.MjModel) -> None:
    assert model.nq == robot.nq == NUM_JOINTS
    assert tuple(model.joint(i).name for i in range(model.njnt)) == robot.joint_names
    np.testing.assert_array_equal(model.jnt_range[:, 0], robot.lower)
    np.testing.assert_array_equal(model.jnt_range[:, 1], robot.upper)
    assert model.opt.timestep == pytest.approx(0.004)


def test_front_camera_faces_the_robot(robot: RobotDescription, model: mujoco.MjModel) -> None:
    data = mujoco.MjData(model)
    data.qpos[:] = robot.home
    mujoco.mj_forward(model, data)
    camera = model.camera("front").id
    view = -data.cam_xmat[camera].reshape(3, 3)[:, 2]  # cameras look along their -z
    to_chest = data.xpos[model.body("astribot_torso_link_4").id] - data.cam_xpos[camera]
    assert view @ to_chest / np.linalg.norm(to_chest) > 0.95
    # It sees the robot's front: the robot's forward axis points back at the camera.
    forward = data.xmat[model.body("chassis_base").id].reshape(3, 3)[:, 0]
    assert forward @ view < -0.95


@needs_reference
def test_joints_match_reference(model: mujoco.MjModel, reference: mujoco.MjModel) -> None:
    assert reference.nq == model.nq
    assert [reference.joint(i).name for i in range(reference.njnt)] == [model.joint(i).name for i in range(model.njnt)]
    np.testing.assert_array_equal(model.jnt_range, reference.jnt_range)
    np.testing.assert_array_equal(model.jnt_axis, reference.jnt_axis)
    np.testing.assert_array_equal(model.jnt_type, reference.jnt_type)
    for i in range(model.nbody):  # same tree and body frames
        theirs = reference.body(model.body(i).name)
        assert reference.body(theirs.parentid[0]).name == model.body(model.body_parentid[i]).name
        np.testing.assert_allclose(model.body_pos[i], theirs.pos, atol=1e-9)
        np.testing.assert_allclose(model.body_quat[i], theirs.quat, atol=1e-9)


@needs_reference
def test_forward_kinematics_match_reference(
    robot: RobotDescription, model: mujoco.MjModel, reference: mujoco.MjModel
) -> None:
    names = [model.body(i).name for i in range(model.nbody)]
    assert set(names) == {reference.body(i).name for i in range(reference.nbody)}
    ref_ids = [reference.body(n).id for n in names]
    ours, theirs = mujoco.MjData(model), mujoco.MjData(reference)
    rng = np.random.default_rng(20240601)
    for q in rng.uniform(robot.lower, robot.upper, size=(200, robot.nq)):
        ours.qpos[:] = q
        theirs.qpos[:] = q
        mujoco.mj_kinematics(model, ours)
        mujoco.mj_kinematics(reference, theirs)
        np.testing.assert_allclose(ours.xpos, theirs.xpos[ref_ids], atol=1e-3, rtol=0)
        # Quaternions match up to sign: |<q1, q2>| = 1.
        dots = np.abs(np.sum(ours.xquat * theirs.xquat[ref_ids], axis=1))
        np.testing.assert_allclose(dots, 1.0, atol=1e-6)


@needs_reference
def test_velocity_limits_are_the_urdfs(robot: RobotDescription) -> None:
    # Regex, not an XML parser: the URDF's head joints sit inside a comment but keep their limits.
    pattern = re.compile(r'<joint name="([^"]+)" type="revolute">.*?velocity="([0-9.]+)"', re.DOTALL)
    urdf = {name: float(velocity) for name, velocity in pattern.findall(URDF.read_text())}
    for name, limit in zip(robot.joint_names, robot.velocity_limit, strict=True):
        assert limit == urdf.get(name, GRIPPER_VELOCITY_LIMIT), name
    assert sum(name in urdf for name in robot.joint_names) == 20  # torso 4 + head 2 + arms 14


def test_groups_partition_the_joints(robot: RobotDescription) -> None:
    assert list(robot.groups) == ["torso", "head", "left_arm", "left_gripper", "right_arm", "right_gripper"]
    assert sorted(i for indices in robot.groups.values() for i in indices) == list(range(robot.nq))
    assert [robot.joint_names[i] for i in robot.groups["left_arm"]] == [
        f"astribot_arm_left_joint_{k}" for k in range(1, 8)
    ]


def test_tracked_bodies_are_the_moving_bodies(robot: RobotDescription, model: mujoco.MjModel) -> None:
    moving = tuple(model.body(i).name for i in range(model.nbody) if model.body_weldid[i] != 0)
    assert robot.tracked_bodies == moving
    assert len(robot.tracked_bodies) == 37


def test_actuators_drive_joints_by_name(model: mujoco.MjModel) -> None:
    for a in range(model.nu):
        name = model.actuator(a).name
        if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT:
            assert model.joint(model.actuator_trnid[a, 0]).name == name
        else:  # each gripper is driven through its coupling tendon, actuator named after joint L1
            assert model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_TENDON
            assert name in ("astribot_gripper_left_joint_L1", "astribot_gripper_right_joint_L1")
    assert model.nu == 22  # 20 arm/torso/head joints + 2 grippers


# --- collision geometry ------------------------------------------------------------------------------


def test_collision_and_visual_geoms(robot: RobotDescription, model: mujoco.MjModel) -> None:
    colliding = [
        model.geom(g).name
        for g in range(model.ngeom)
        if (model.geom_contype[g] or model.geom_conaffinity[g]) and model.geom_bodyid[g] != 0
    ]
    assert tuple(colliding) == robot.collision_geoms
    primitives = {int(getattr(mujoco.mjtGeom, f"mjGEOM_{t}")) for t in ("CAPSULE", "SPHERE", "BOX", "CYLINDER")}
    for name in robot.collision_geoms:
        assert name.startswith("col_")
        assert model.geom(name).group[0] == 3
        assert int(model.geom_type[model.geom(name).id]) in primitives
    visual = [g for g in range(model.ngeom) if model.geom(g).name not in (*robot.collision_geoms, "floor")]
    assert all(model.geom_group[g] == 2 and model.geom_contype[g] == model.geom_conaffinity[g] == 0 for g in visual)
    # Every moving body heavier than 50 g (all links but linkage bars and zero-length frames) has a hull.
    with_hull = {model.body(model.geom_bodyid[model.geom(n).id]).name for n in robot.collision_geoms}
    heavy = {n for n in robot.tracked_bodies if model.body(n).mass[0] > 0.05}
    assert heavy <= with_hull


def test_yaml_pairs_are_the_pairs_mujoco_tests(robot: RobotDescription, model: mujoco.MjModel) -> None:
    listed = {frozenset(p) for p in robot.collision_pairs}
    assert len(listed) == len(robot.collision_pairs)
    expected = colliding_pairs(model, robot)
    assert listed == expected
    # Cross-check the filter against MuJoCo itself: with a huge contact margin every tested pair
    # yields a contact, except box-box pairs, whose routine ignores far-away boxes.
    inflated = copy.copy(model)
    inflated.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_OVERRIDE
    inflated.opt.o_margin = 3.0
    data = mujoco.MjData(inflated)
    data.qpos[:] = robot.home
    mujoco.mj_forward(inflated, data)
    names = set(robot.collision_geoms)
    seen = {frozenset((model.geom(g1).name, model.geom(g2).name)) for g1, g2 in data.contact.geom.tolist()}
    seen = {p for p in seen if p <= names}
    assert seen <= expected
    boxes = {n for n in names if model.geom_type[model.geom(n).id] == mujoco.mjtGeom.mjGEOM_BOX}
    assert all(p <= boxes for p in expected - seen)


# --- home pose --------------------------------------------------------------------------------------------


def test_home_is_inside_limits_and_collision_free(robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    assert np.all(robot.lower <= robot.home) and np.all(robot.home <= robot.upper)
    assert checker.check(robot.home) == []
    clearance, a, b = checker.min_clearance(robot.home)
    assert clearance >= HOME_CLEARANCE, (a, b)


def test_home_is_a_natural_standing_pose(robot: RobotDescription, model: mujoco.MjModel) -> None:
    data = mujoco.MjData(model)
    data.qpos[:] = robot.home
    mujoco.mj_forward(model, data)
    assert np.abs(data.efc_pos[data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY]).max() < 1e-9
    np.testing.assert_array_equal(robot.home[list(robot.groups["torso"] + robot.groups["head"])], 0.0)
    pelvis = robot_frame(data.xpos[model.body("astribot_torso_link_3").id])
    for hand in ("astribot_gripper_left_base", "astribot_gripper_right_base"):
        x, _, z = robot_frame(data.xpos[model.body(hand).id])
        assert 0.15 < x < 0.4 and pelvis[2] - 0.3 < z < pelvis[2]  # in front of the hips
    left = robot_frame(data.xpos[model.body("astribot_gripper_left_base").id])
    right = robot_frame(data.xpos[model.body("astribot_gripper_right_base").id])
    np.testing.assert_allclose(left, right * [1, -1, 1], atol=1e-4)  # symmetric (to upstream rounding)


def test_position_actuators_hold_home(robot: RobotDescription, model: mujoco.MjModel) -> None:
    data = mujoco.MjData(model)
    data.qpos[:] = robot.home
    for a in range(model.nu):
        if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT:
            data.ctrl[a] = robot.home[model.jnt_qposadr[model.actuator_trnid[a, 0]]]
        else:
            data.ctrl[a] = robot.home[robot.joint_names.index(model.actuator(a).name)]
    for _ in range(250):  # 1 s
        mujoco.mj_step(model, data)
    np.testing.assert_allclose(data.qpos, robot.home, atol=0.02)  # gravity sag stays around 1 deg
    assert SelfCollisionChecker(model, robot).check(data.qpos) == []


# --- self-collision checker ------------------------------------------------------------------------------


def test_crossed_forearms_collide(robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    q = both_arms(robot, j1=-0.8, j2=0.4, j3=-0.7, j4=1.4)
    contacts = checker.check(q)
    assert frozenset(("col_left_forearm", "col_right_forearm")) in pair_set(contacts)
    assert all({part(c.geom1), part(c.geom2)} == {"left", "right"} for c in contacts)
    assert all(c.distance <= 0.0 for c in contacts)
    clearance, a, b = checker.min_clearance(q)
    assert clearance < -0.05 and {a, b} == {"col_left_forearm", "col_right_forearm"}


def test_arm_into_chest_collides(robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    q = pose(robot, arm_left_joint_1=-0.6, arm_left_joint_2=0.3, arm_left_joint_3=-0.5, arm_left_joint_4=2.2)
    contacts = checker.check(q)
    assert frozenset(("col_chest", "col_left_hand")) in pair_set(contacts)
    assert all({part(c.geom1), part(c.geom2)} == {"body", "left"} for c in contacts)


@pytest.mark.parametrize(
    ("q_of", "expected"),
    [
        (
            lambda r: both_arms(r, j1=-0.5, j2=0.38, j3=-1.4, j4=1.77, j6=-0.34),
            {frozenset(("col_left_hand", "col_right_hand"))},
        ),
        (
            lambda r: pose(
                r, arm_left_joint_1=-1.9, arm_left_joint_2=-0.3, arm_left_joint_3=-1.4, arm_left_joint_4=2.1
            ),
            {frozenset(("col_head", "col_left_hand"))},
        ),
    ],
    ids=["hand-to-hand", "hand-to-head"],
)
def test_other_self_collisions(
    robot: RobotDescription,
    checker: SelfCollisionChecker,
    q_of: Callable[[RobotDescription], np.ndarray],
    expected: set[frozenset[str]],
) -> None:
    assert expected <= pair_set(checker.check(q_of(robot)))


def test_floor_contacts_are_ignored(
    robot: RobotDescription, model: mujoco.MjModel, checker: SelfCollisionChecker
) -> None:
    q = pose(robot, torso_joint_1=1.4)  # leaning far forward: the hands touch the floor
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    assert model.geom("floor").id in data.contact.geom
    assert checker.check(q) == []


def test_check_agrees_with_mj_forward(
    robot: RobotDescription, model: mujoco.MjModel, checker: SelfCollisionChecker
) -> None:
    data = mujoco.MjData(model)
    names = set(robot.collision_geoms)
    rng = np.random.default_rng(7)
    for q in rng.uniform(robot.lower, robot.upper, size=(50, robot.nq)):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        expected = sorted(
            (model.geom(g1).name, model.geom(g2).name, dist)
            for (g1, g2), dist in zip(data.contact.geom.tolist(), data.contact.dist.tolist(), strict=True)
            if {model.geom(g1).name, model.geom(g2).name} <= names
        )
        assert sorted((c.geom1, c.geom2, c.distance) for c in checker.check(q)) == expected


def test_margin_reports_near_contacts(robot: RobotDescription, model: mujoco.MjModel) -> None:
    near = SelfCollisionChecker(model, robot, margin=0.05)
    contacts = near.check(robot.home)
    assert contacts and all(0.0 < c.distance <= 0.05 for c in contacts)
    clearance, a, b = near.min_clearance(robot.home)
    assert frozenset((a, b)) in pair_set(contacts)
    assert min(c.distance for c in contacts) == pytest.approx(clearance, abs=1e-6)
    assert not model.geom_margin.any() and not model.body_margin.any()  # the caller's model is untouched
    with pytest.raises(ValueError, match="margin"):
        SelfCollisionChecker(model, robot, margin=-0.01)


def test_min_clearance_beyond_distmax(robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    assert checker.min_clearance(robot.home, distmax=0.01) == (0.01, "", "")


# --- loader -------------------------------------------------------------------------------------------------


def test_load_robot_is_cached_and_immutable(robot: RobotDescription) -> None:
    assert load_robot(DEFAULT_ROBOT_YAML) is robot
    assert robot.home.dtype == np.float64 and robot.home.shape == (NUM_JOINTS,)
    with pytest.raises(ValueError):
        robot.home[0] = 1.0


def test_clip(robot: RobotDescription) -> None:
    np.testing.assert_array_equal(robot.clip(robot.upper + 1.0), robot.upper)
    np.testing.assert_array_equal(robot.clip(robot.lower - 1.0), robot.lower)
    np.testing.assert_array_equal(robot.clip(robot.home), robot.home)
    with pytest.raises(ValueError, match="shape"):
        robot.clip(np.zeros(3))


def write_variant(tmp_path: Path, mutate: Callable[[dict[str, Any]], None]) -> Path:
    """A copy of robot.yaml, edited by ``mutate``, pointing at the real MJCF."""
    data = yaml.safe_load(DEFAULT_ROBOT_YAML.read_text())
    data["mjcf"] = str(load_robot().mjcf_path)
    mutate(data)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _drop_last_joint(data: dict[str, Any]) -> None:
    del data["home"][data["joints"].pop()["name"]]


def _home_outside_limits(data: dict[str, Any]) -> None:
    data["home"]["astribot_torso_joint_1"] = 2.0


def _unknown_group(data: dict[str, Any]) -> None:
    data["joints"][0]["group"] = "tail"


def _home_missing_joint(data: dict[str, Any]) -> None:
    del data["home"]["astribot_head_joint_1"]


def _inverted_limits(data: dict[str, Any]) -> None:
    data["joints"][4]["lower"] = 2.0


def _zero_velocity_limit(data: dict[str, Any]) -> None:
    data["joints"][5]["velocity_limit"] = 0.0


def _duplicate_joint(data: dict[str, Any]) -> None:
    data["joints"][1]["name"] = data["joints"][0]["name"]


def _unknown_key(data: dict[str, Any]) -> None:
    data["joints"][0]["effort"] = 100.0


def _pair_with_unknown_geom(data: dict[str, Any]) -> None:
    data["self_collision"]["pairs"].append(["col_head", "col_tail"])


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (_drop_last_joint, "expected 32 joints, got 31"),
        (_home_outside_limits, "outside its limits"),
        (_unknown_group, "unknown group 'tail'"),
        (_home_missing_joint, "missing \\['astribot_head_joint_1'\\]"),
        (_inverted_limits, "must be < upper"),
        (_zero_velocity_limit, "greater than 0"),
        (_duplicate_joint, "duplicate joint names"),
        (_unknown_key, "Extra inputs are not permitted"),
        (_pair_with_unknown_geom, "not in self_collision.geoms"),
    ],
    ids=lambda v: v.__name__.strip("_") if callable(v) else None,
)
def test_invalid_yaml_is_refused(tmp_path: Path, mutate: Callable[[dict[str, Any]], None], message: str) -> None:
    with pytest.raises(ValidationError, match=message):
        load_robot(write_variant(tmp_path, mutate))


def test_load_model_rejects_a_mismatched_joint_order(tmp_path: Path) -> None:
    def swap(data: dict[str, Any]) -> None:
        data["joints"][0], data["joints"][1] = data["joints"][1], data["joints"][0]

    description = load_robot(write_variant(tmp_path, swap))
    with pytest.raises(ValueError, match="differ"):
        description.load_model()
