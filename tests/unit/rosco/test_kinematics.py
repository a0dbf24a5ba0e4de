"""TorchKinematics against MuJoCo: body and geom poses (mj_kinematics), clearances (mj_geomDistance), gradients."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import torch

from mira_common.robot import RobotDescription
from models.rosco import clearance
from models.rosco.kinematics import TorchKinematics

torch.set_num_threads(1)

POSE_TOL = 1e-10  # m and rotation-matrix entries, float64 (the issue asks < 1e-5)
CLOSED_FORM_TOL = 1e-9  # m: capsule/sphere pairs (the issue asks < 1 mm)
SEARCHED_TOL = 1e-5  # m: pairs with a box or cylinder, found by a 12-step search, where apart
DISTMAX = 0.1
SPHERE, CAPSULE, CYLINDER, BOX = (
    mujoco.mjtGeom.mjGEOM_SPHERE,
    mujoco.mjtGeom.mjGEOM_CAPSULE,
    mujoco.mjtGeom.mjGEOM_CYLINDER,
    mujoco.mjtGeom.mjGEOM_BOX,
)


@pytest.fixture(scope="module")
def kin(robot: RobotDescription) -> TorchKinematics:
    return TorchKinematics.from_robot(robot)


def random_configurations(robot: RobotDescription, n: int, seed: int, spread: float = 1.0) -> np.ndarray:
    """``n`` configurations within the limits: uniform (spread 1) or around home (spread < 1)."""
    rng = np.random.default_rng(seed)
    q = robot.home + spread * (rng.uniform(size=(n, robot.nq)) - 0.5) * (robot.upper - robot.lower)
    return np.clip(
        q if spread < 1 else rng.uniform(robot.lower, robot.upper, size=(n, robot.nq)), robot.lower, robot.upper
    )


def mujoco_poses(model: mujoco.MjModel, configurations: np.ndarray) -> tuple[np.ndarray, ...]:
    data = mujoco.MjData(model)
    out: list[list[np.ndarray]] = [[], [], [], []]
    for q in configurations:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for arrays, value in zip(out, (data.xpos, data.xmat, data.geom_xpos, data.geom_xmat), strict=True):
            arrays.append(value.copy())
    return tuple(np.array(a) for a in out)


def test_body_poses_equal_mujoco_on_random_configurations(
    kin: TorchKinematics, model: mujoco.MjModel, robot: RobotDescription
) -> None:
    q = random_configurations(robot, 50, seed=0)
    xpos, xmat, _, _ = mujoco_poses(model, q)
    pos, rot = kin.all_bodies(torch.tensor(q).reshape(5, 10, -1))  # any leading dims
    assert pos.shape == (5, 10, model.nbody, 3) and rot.shape == (5, 10, model.nbody, 3, 3)
    assert np.abs(pos.reshape(50, -1, 3).numpy() - xpos).max() < POSE_TOL
    assert np.abs(rot.reshape(50, -1, 9).numpy() - xmat).max() < POSE_TOL

    tracked = [model.body(name).id for name in robot.tracked_bodies]
    pos, rot = kin(torch.tensor(q))
    assert pos.shape == (50, 37, 3)
    assert np.abs(pos.numpy() - xpos[:, tracked]).max() < POSE_TOL
    assert np.abs(rot.reshape(50, -1, 9).numpy() - xmat[:, tracked]).max() < POSE_TOL

    # In a moving body's frame: R_root^T (p - x_root), R_root^T R.
    root = model.body("astribot_torso_link_4").id
    to_root = xmat[:, root].reshape(50, 3, 3).transpose(0, 2, 1)
    pos, rot = kin(torch.tensor(q), root="astribot_torso_link_4")
    expected_pos = np.einsum("nij,nbj->nbi", to_root, xpos[:, tracked] - xpos[:, root : root + 1])
    expected_rot = np.einsum("nij,nbjk->nbik", to_root, xmat[:, tracked].reshape(50, -1, 3, 3))
    assert np.abs(pos.numpy() - expected_pos).max() < POSE_TOL
    assert np.abs(rot.numpy() - expected_rot).max() < POSE_TOL


def test_float32_kinematics_stay_within_1e_5(model: mujoco.MjModel, robot: RobotDescription) -> None:
    q = random_configurations(robot, 20, seed=1)
    xpos, xmat, _, _ = mujoco_poses(model, q)
    single = TorchKinematics.from_robot(robot).to(torch.float32)
    pos, rot = single.all_bodies(torch.tensor(q, dtype=torch.float32))
    assert pos.dtype == torch.float32
    assert np.abs(pos.double().numpy() - xpos).max() < 1e-5
    assert np.abs(rot.double().reshape(20, -1, 9).numpy() - xmat).max() < 1e-5
    with pytest.raises(TypeError, match=r"use \.to"):
        single(torch.tensor(q))
    with pytest.raises(ValueError, match="expected q"):
        single(torch.zeros(3, robot.nq + 1))


def test_collision_geom_poses_equal_mujoco(
    kin: TorchKinematics, model: mujoco.MjModel, robot: RobotDescription
) -> None:
    q = random_configurations(robot, 20, seed=2)
    _, _, geom_xpos, geom_xmat = mujoco_poses(model, q)
    ids = [model.geom(name).id for name in robot.collision_geoms]
    pos, rot = kin.geom_poses(torch.tensor(q))
    assert np.abs(pos.numpy() - geom_xpos[:, ids]).max() < POSE_TOL
    assert np.abs(rot.reshape(20, -1, 9).numpy() - geom_xmat[:, ids]).max() < POSE_TOL


BRANCHY = """
<mujoco>
  <worldbody>
    <body name="base" pos="0.1 0 0.5" euler="0.3 0 0.2">
      <joint name="lift" type="slide" axis="0 0.6 0.8"/>
      <geom size="0.02"/>
      <body name="a" pos="0 0.2 0" quat="0.9 0.1 0.3 0.2">
        <joint name="a" axis="1 1 0" pos="0.05 0 0.02" ref="0.4"/>
        <geom size="0.02"/>
        <body name="a1" pos="0.1 0 0"><joint name="a1" axis="0 0 1"/><geom size="0.02"/></body>
        <body name="a2" pos="0 0.1 0"><joint name="a2" type="slide" axis="1 0 0" ref="0.1"/><geom size="0.02"/></body>
      </body>
      <body name="b" pos="0 -0.2 0">
        <body name="b1" pos="0.1 0 0" euler="0 1 0">
          <joint name="b1" axis="0 1 0" pos="0 0 0.1"/><geom size="0.02"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def test_hinge_and_slide_joints_with_anchors_and_refs_equal_mujoco() -> None:
    model = mujoco.MjModel.from_xml_string(BRANCHY)
    kin = TorchKinematics(model, tracked_bodies=["a1", "b1"])
    q = np.random.default_rng(3).uniform(-2.0, 2.0, size=(30, model.nq))
    xpos, xmat, _, _ = mujoco_poses(model, q)
    pos, rot = kin.all_bodies(torch.tensor(q))
    assert np.abs(pos.numpy() - xpos).max() < POSE_TOL
    assert np.abs(rot.reshape(30, -1, 9).numpy() - xmat).max() < POSE_TOL


def test_unsupported_joints_and_geoms_are_refused() -> None:
    ball = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><joint type="ball"/><geom size="0.1"/></body></worldbody></mujoco>'
    )
    with pytest.raises(ValueError, match="only hinge and slide"):
        TorchKinematics(ball, tracked_bodies=[])
    ellipsoid = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><joint/><geom name="e" type="ellipsoid" size="0.1 0.2 0.3"/></body>'
        "</worldbody></mujoco>"
    )
    with pytest.raises(ValueError, match="spheres, capsules, boxes or cylinders"):
        TorchKinematics(ellipsoid, tracked_bodies=[], collision_geoms=["e"])


def test_forward_kinematics_gradients(kin: TorchKinematics, robot: RobotDescription) -> None:
    q = torch.tensor(random_configurations(robot, 1, seed=4), requires_grad=True)
    assert torch.autograd.gradcheck(lambda q: (*kin(q), *kin(q, root="astribot_torso_link_4")), (q,))


def pair_types(model: mujoco.MjModel, robot: RobotDescription) -> list[frozenset[int]]:
    return [frozenset(int(model.geom_type[model.geom(n).id]) for n in pair) for pair in robot.collision_pairs]


def mujoco_distances(model: mujoco.MjModel, robot: RobotDescription, configurations: np.ndarray) -> np.ndarray:
    data, fromto = mujoco.MjData(model), np.zeros(6)
    pairs = [(model.geom(a).id, model.geom(b).id) for a, b in robot.collision_pairs]
    out = np.empty((len(configurations), len(pairs)))
    for i, q in enumerate(configurations):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        out[i] = [mujoco.mj_geomDistance(model, data, a, b, DISTMAX, fromto) for a, b in pairs]
    return out


def test_clearance_equals_mj_geom_distance(
    kin: TorchKinematics, model: mujoco.MjModel, robot: RobotDescription
) -> None:
    # Uniform configurations penetrate a lot; configurations near home give near misses of every kind.
    q = np.concatenate([random_configurations(robot, 25, seed=5), random_configurations(robot, 25, 6, spread=0.5)])
    expected = mujoco_distances(model, robot, q)
    ours = kin.clearance(torch.tensor(q), distmax=DISTMAX).numpy()
    assert ours.shape == expected.shape
    assert np.array_equal(kin.clearance(torch.tensor(q).reshape(5, 10, -1)).reshape(50, -1).numpy(), ours)

    types = pair_types(model, robot)
    closed_form = np.array([t <= {SPHERE, CAPSULE} for t in types])
    proxied = np.array([t == {BOX, CYLINDER} for t in types])
    defined = expected < DISTMAX
    apart = defined & (expected >= 0.0)

    # Capsules and spheres: equal wherever MuJoCo reports a distance, penetration included.
    exact = defined & closed_form
    assert exact.sum() > 500
    assert np.abs(ours - expected)[exact].max() < CLOSED_FORM_TOL
    # Capsule/sphere–box, capsule/sphere–cylinder, box–box: equal where apart (penetration depths differ).
    searched = apart & ~closed_form & ~proxied
    for kind in ({SPHERE, BOX}, {CAPSULE, BOX}, {CAPSULE, CYLINDER}, {BOX}):
        selected = searched & np.array([t == kind for t in types])
        assert selected.sum() >= 5, kind
        assert np.abs(ours - expected)[selected].max() < SEARCHED_TOL, kind
    # Box–cylinder uses the box's bounding capsule: never farther than MuJoCo, at most the chest's 4.9 cm closer.
    conservative = apart & proxied
    assert conservative.sum() > 0
    assert (ours[conservative] <= expected[conservative] + 1e-9).all()
    assert (ours[conservative] >= expected[conservative] - 0.049).all()
    # Pairs beyond distmax stay beyond it (a lower bound there, not the distance).
    beyond = ~defined & ~proxied
    assert (ours[beyond] >= DISTMAX - 1e-9).all()
    # Pruning only skips work: with no distmax the close pairs are the same.
    unpruned = kin.clearance(torch.tensor(q), distmax=float("inf")).numpy()
    assert np.abs(unpruned - ours)[defined].max() < 1e-12


def test_clearance_gradients(
    kin: TorchKinematics, model: mujoco.MjModel, robot: RobotDescription, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Finite differences need a search converged to rounding; the gradient itself never depends on it.
    monkeypatch.setattr(clearance, "_SEARCH_STEPS", 60)
    q = random_configurations(robot, 3, seed=7, spread=0.5)
    distances = kin.clearance(torch.tensor(q), distmax=float("inf")).numpy()
    close = torch.tensor((distances > 0.002) & (distances < 0.08))  # apart, away from kinks at contact
    searched = torch.tensor([not t <= {SPHERE, CAPSULE} for t in pair_types(model, robot)])
    assert close.sum() > 40 and (close & searched).sum() > 5

    def selected(q: torch.Tensor) -> torch.Tensor:
        return kin.clearance(q, distmax=float("inf"))[close]

    assert torch.autograd.gradcheck(selected, (torch.tensor(q, requires_grad=True),), atol=1e-6)


def test_clearance_gradients_are_finite_when_penetrating(kin: TorchKinematics, robot: RobotDescription) -> None:
    q = torch.tensor(random_configurations(robot, 20, seed=8), dtype=torch.float32, requires_grad=True)
    single = TorchKinematics.from_robot(robot).to(torch.float32)
    clearance = single.clearance(q)
    assert (clearance < 0).sum() > 20
    torch.relu(0.03 - clearance).square().sum().backward()
    assert q.grad is not None and torch.isfinite(q.grad).all() and q.grad.abs().sum() > 0
