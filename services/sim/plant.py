"""The simulated robot under the controller: MuJoCo, driven by joint-position commands."""

from __future__ import annotations

import mujoco
import numpy as np

from mira_common.robot import RobotDescription


class Plant:
    """Applies one joint command per control tick and returns the measured joint positions.

    `dynamic`: the MJCF's position actuators track the command through MuJoCo dynamics, with gravity
    compensated as the real robot's controller does. `kinematic`: the robot is exactly where it is
    commanded (fast, for tests and replays).
    """

    def __init__(self, robot: RobotDescription, physics: str, control_dt: float) -> None:
        self.robot = robot
        self.model = robot.load_model()
        self.model.body_gravcomp[:] = 1.0
        self.physics = physics
        self.data = mujoco.MjData(self.model)
        self.data.qpos[:] = robot.home
        self.substeps = max(1, round(control_dt / self.model.opt.timestep))
        self._ctrl_map = self._actuator_map()
        self.data.ctrl[:] = self._ctrl_map @ robot.home
        mujoco.mj_forward(self.model, self.data)

    def _actuator_map(self) -> np.ndarray:
        """ctrl = M @ q: joint actuators take their joint's target, tendon actuators the tendon's."""
        # RobotDescription.load_model guarantees qpos order == robot.yaml joint order (all hinges).
        mapping = np.zeros((self.model.nu, self.robot.nq))
        for act in range(self.model.nu):
            target = self.model.actuator_trnid[act, 0]
            if self.model.actuator_trntype[act] == mujoco.mjtTrn.mjTRN_JOINT:
                mapping[act, self.model.jnt_qposadr[target]] = 1.0
            elif self.model.actuator_trntype[act] == mujoco.mjtTrn.mjTRN_TENDON:
                start, count = self.model.tendon_adr[target], self.model.tendon_num[target]
                for wrap in range(start, start + count):
                    joint = self.model.wrap_objid[wrap]
                    mapping[act, self.model.jnt_qposadr[joint]] = self.model.wrap_prm[wrap]
            else:
                raise ValueError(f"actuator {self.model.actuator(act).name}: unsupported transmission")
        return mapping

    def apply(self, q_cmd: np.ndarray) -> np.ndarray:
        if self.physics == "kinematic":
            self.data.qpos[:] = q_cmd
            self.data.qvel[:] = 0.0
            mujoco.mj_kinematics(self.model, self.data)
        else:
            self.data.ctrl[:] = self._ctrl_map @ q_cmd
            mujoco.mj_step(self.model, self.data, nstep=self.substeps)
        return self.data.qpos.copy()
