"""The robot as the web view draws it: the body tree of its MJCF, hinge axes and primitive visual geoms.

Poses are MuJoCo's (position, quaternion w-x-y-z) relative to the parent body; each hinge names its
index in the project's joint order, which is the order of `sim_state.q`. Geoms of `VISUAL_GROUPS`
only (the collision proxies are in another group); the floor plane is left out.
"""

from __future__ import annotations

from typing import Any

import mujoco

from mira_common.robot import RobotDescription

VISUAL_GROUPS = (0, 1, 2)
SHAPES = {
    int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid",
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
    int(mujoco.mjtGeom.mjGEOM_BOX): "box",
}


def _visual(model: mujoco.MjModel, geom: int) -> bool:
    return int(model.geom_type[geom]) in SHAPES and int(model.geom_group[geom]) in VISUAL_GROUPS


def robot_model(robot: RobotDescription) -> dict[str, Any]:
    model = mujoco.MjModel.from_xml_path(str(robot.mjcf_path))
    order = {name: index for index, name in enumerate(robot.joint_names)}
    bodies = []
    for body in range(1, model.nbody):
        joints = [j for j in range(model.njnt) if model.jnt_bodyid[j] == body]
        hinge = None
        if joints and model.jnt_type[joints[0]] == mujoco.mjtJoint.mjJNT_HINGE:
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joints[0])
            hinge = {"index": order[name], "axis": model.jnt_axis[joints[0]].tolist()} if name in order else None
        geoms = [
            {
                "shape": SHAPES[int(model.geom_type[g])],
                "size": model.geom_size[g].tolist(),
                "pos": model.geom_pos[g].tolist(),
                "quat": model.geom_quat[g].tolist(),
                "rgba": model.geom_rgba[g].tolist(),
            }
            for g in range(model.ngeom)
            if model.geom_bodyid[g] == body and _visual(model, g)
        ]
        bodies.append(
            {
                "name": mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body),
                "parent": int(model.body_parentid[body]) - 1,  # -1: the world
                "pos": model.body_pos[body].tolist(),
                "quat": model.body_quat[body].tolist(),
                "hinge": hinge,
                "geoms": geoms,
            }
        )
    return {"robot": robot.name, "joint_names": list(robot.joint_names), "home": robot.home.tolist(), "bodies": bodies}
