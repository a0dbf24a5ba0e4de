# MIRA robot description: Astribot S1 (chassis fixed, parallel grippers).
# Loaded and validated by mira_common.robot; the joint list order IS the project's joint order
# (equal to the MJCF qpos order).
schema_version: 1
name: astribot_s1
mjcf: astribot_s1.xml  # relative to this file

# Position limits are the MJCF ranges (upstream MJCF, wider than its URDF). Velocity limits (rad/s)
# are the URDF's; the URDF has none for the grippers, so they get a conservative 2.0 rad/s.
joints:
  # torso
  - {name: astribot_torso_joint_1, group: torso, lower: -0.04, upper: 1.61, velocity_limit: 6.0}
  - {name: astribot_torso_joint_2, group: torso, lower: -2.59, upper: 0.06, velocity_limit: 6.0}
  - {name: astribot_torso_joint_3, group: torso, lower: -0.611, upper: 2.58, velocity_limit: 6.0}
  - {name: astribot_torso_joint_4, group: torso, lower: -1.53, upper: 1.53, velocity_limit: 6.0}
  # head
  - {name: astribot_head_joint_1, group: head, lower: -1.57, upper: 1.57, velocity_limit: 4.0}
  - {name: astribot_head_joint_2, group: head, lower: -1.22, upper: 1.22, velocity_limit: 4.0}
  # left_arm
  - {name: astribot_arm_left_joint_1, group: left_arm, lower: -3.1, upper: 3.1, velocity_limit: 8.4}
  - {name: astribot_arm_left_joint_2, group: left_arm, lower: -1.53, upper: 0.46, velocity_limit: 8.4}
  - {name: astribot_arm_left_joint_3, group: left_arm, lower: -3.1, upper: 3.1, velocity_limit: 8.4}
  - {name: astribot_arm_left_joint_4, group: left_arm, lower: -0.06, upper: 2.61, velocity_limit: 15.0}
  - {name: astribot_arm_left_joint_5, group: left_arm, lower: -2.56, upper: 2.56, velocity_limit: 15.0}
  - {name: astribot_arm_left_joint_6, group: left_arm, lower: -0.76, upper: 0.76, velocity_limit: 16.8}
  - {name: astribot_arm_left_joint_7, group: left_arm, lower: -1.53, upper: 1.53, velocity_limit: 16.8}
  # left_gripper
  - {name: astribot_gripper_left_joint_L1, group: left_gripper, lower: 0.0, upper: 0.93, velocity_limit: 2.0}
  - {name: astribot_gripper_left_joint_L11, group: left_gripper, lower: 0.0, upper: 1.0, velocity_limit: 2.0}
  - {name: astribot_gripper_left_joint_L2, group: left_gripper, lower: -1.0, upper: 0.0, velocity_limit: 2.0}
  - {name: astribot_gripper_left_joint_R1, group: left_gripper, lower: 0.0, upper: 0.93, velocity_limit: 2.0}
  - {name: astribot_gripper_left_joint_R11, group: left_gripper, lower: -1.0, upper: 0.0, velocity_limit: 2.0}
  - {name: astribot_gripper_left_joint_R2, group: left_gripper, lower: 0.0, upper: 1.0, velocity_limit: 2.0}
  # right_arm
  - {name: astribot_arm_right_joint_1, group: right_arm, lower: -3.1, upper: 3.1, velocity_limit: 8.4}
  - {name: astribot_arm_right_joint_2, group: right_arm, lower: -1.53, upper: 0.46, velocity_limit: 8.4}
  - {name: astribot_arm_right_joint_3, group: right_arm, lower: -3.1, upper: 3.1, velocity_limit: 8.4}
  - {name: astribot_arm_right_joint_4, group: right_arm, lower: -0.06, upper: 2.61, velocity_limit: 15.0}
  - {name: astribot_arm_right_joint_5, group: right_arm, lower: -2.56, upper: 2.56, velocity_limit: 15.0}
  - {name: astribot_arm_right_joint_6, group: right_arm, lower: -0.76, upper: 0.76, velocity_limit: 16.8}
  - {name: astribot_arm_right_joint_7, group: right_arm, lower: -1.53, upper: 1.53, velocity_limit: 16.8}
  # right_gripper
  - {name: astribot_gripper_right_joint_L1, group: right_gripper, lower: 0.0, upper: 0.93, velocity_limit: 2.0}
  - {name: astribot_gripper_right_joint_L11, group: right_gripper, lower: 0.0, upper: 1.0, velocity_limit: 2.0}
  - {name: astribot_gripper_right_joint_L2, group: right_gripper, lower: -1.0, upper: 0.0, velocity_limit: 2.0}
  - {name: astribot_gripper_right_joint_R1, group: right_gripper, lower: 0.0, upper: 0.93, velocity_limit: 2.0}
  - {name: astribot_gripper_right_joint_R11, group: right_gripper, lower: -1.0, upper: 0.0, velocity_limit: 2.0}
  - {name: astribot_gripper_right_joint_R2, group: right_gripper, lower: 0.0, upper: 1.0, velocity_limit: 2.0}

groups: [torso, head, left_arm, left_gripper, right_arm, right_gripper]

# Neutral standing pose: torso upright, head level, arms relaxed and slightly adducted, elbows bent
# ~35 deg forward, hands in front of the hips; grippers slightly closed. The right arm mirrors the
# left (joints 1, 3, 5, 7 flip sign). Every collision pair keeps >= 3 cm clearance here.
# Finger joints satisfy the gripper couplings: L1 = L11 = R1 = R2 = -L2 = -R11.
home:
  astribot_torso_joint_1: 0.0
  astribot_torso_joint_2: 0.0
  astribot_torso_joint_3: 0.0
  astribot_torso_joint_4: 0.0
  astribot_head_joint_1: 0.0
  astribot_head_joint_2: 0.0
  astribot_arm_left_joint_1: -0.1
  astribot_arm_left_joint_2: 0.2
  astribot_arm_left_joint_3: -1.45
  astribot_arm_left_joint_4: 0.6
  astribot_arm_left_joint_5: 0.0
  astribot_arm_left_joint_6: 0.2
  astribot_arm_left_joint_7: 0.0
  astribot_gripper_left_joint_L1: 0.2
  astribot_gripper_left_joint_L11: 0.2
  astribot_gripper_left_joint_L2: -0.2
  astribot_gripper_left_joint_R1: 0.2
  astribot_gripper_left_joint_R11: -0.2
  astribot_gripper_left_joint_R2: 0.2
  astribot_arm_right_joint_1: 0.1
  astribot_arm_right_joint_2: 0.2
  astribot_arm_right_joint_3: 1.45
  astribot_arm_right_joint_4: 0.6
  astribot_arm_right_joint_5: 0.0
  astribot_arm_right_joint_6: 0.2
  astribot_arm_right_joint_7: 0.0
  astribot_gripper_right_joint_L1: 0.2
  astribot_gripper_right_joint_L11: 0.2
  astribot_gripper_right_joint_L2: -0.2
  astribot_gripper_right_joint_R1: 0.2
  astribot_gripper_right_joint_R11: -0.2
  astribot_gripper_right_joint_R2: 0.2

# Bodies whose pose depends on a joint: every body downstream of torso_joint_1 (37 bodies;
# world, chassis_base and the four wheel bodies are static).
tracked_bodies:
  - astribot_torso_link_1
  - astribot_torso_link_2
  - astribot_torso_link_3
  - astribot_torso_link_4
  - astribot_head_link_1
  - astribot_head_link_2
  - astribot_head_camera_base_link
  - astribot_arm_left_link_1
  - astribot_arm_left_link_2
  - astribot_arm_left_link_3
  - astribot_arm_left_link_4
  - astribot_arm_left_link_5
  - astribot_arm_left_link_6
  - astribot_arm_left_link_7
  - astribot_arm_left_tool_link
  - astribot_gripper_left_base
  - astribot_gripper_left_Link_L1
  - astribot_gripper_left_Link_L11
  - astribot_gripper_left_Link_L2
  - astribot_gripper_left_Link_R1
  - astribot_gripper_left_Link_R11
  - astribot_gripper_left_Link_R2
  - astribot_arm_right_link_1
  - astribot_arm_right_link_2
  - astribot_arm_right_link_3
  - astribot_arm_right_link_4
  - astribot_arm_right_link_5
  - astribot_arm_right_link_6
  - astribot_arm_right_link_7
  - astribot_arm_right_tool_link
  - astribot_gripper_right_base
  - astribot_gripper_right_Link_L1
  - astribot_gripper_right_Link_L11
  - astribot_gripper_right_Link_L2
  - astribot_gripper_right_Link_R1
  - astribot_gripper_right_Link_R11
  - astribot_gripper_right_Link_R2

# Robot collision geoms (MJCF class "collision"; the floor is not part of the robot) and every pair
# MuJoCo tests for self-collision: not in one rigid body, not parent-child, not excluded (347 pairs).
self_collision:
  geoms:
    - col_chassis
    - col_lower_leg
    - col_upper_leg
    - col_pelvis
    - col_abdomen
    - col_chest
    - col_shoulder_bar
    - col_neck
    - col_head
    - col_left_shoulder_motor
    - col_left_shoulder
    - col_left_upper_arm
    - col_left_elbow
    - col_left_forearm
    - col_left_wrist
    - col_left_hand
    - col_left_palm
    - col_left_finger_l
    - col_left_finger_r
    - col_right_shoulder_motor
    - col_right_shoulder
    - col_right_upper_arm
    - col_right_elbow
    - col_right_forearm
    - col_right_wrist
    - col_right_hand
    - col_right_palm
    - col_right_finger_l
    - col_right_finger_r
  pairs:
    - [col_chassis, col_upper_leg]
    - [col_chassis, col_pelvis]
    - [col_chassis, col_abdomen]
    - [col_chassis, col_chest]
    - [col_chassis, col_shoulder_bar]
    - [col_chassis, col_neck]
    - [col_chassis, col_head]
    - [col_chassis, col_left_shoulder_motor]
    - [col_chassis, col_left_shoulder]
    - [col_chassis, col_left_upper_arm]
    - [col_chassis, col_left_elbow]
    - [col_chassis, col_left_forearm]
    - [col_chassis, col_left_wrist]
    - [col_chassis, col_left_hand]
    - [col_chassis, col_left_palm]
    - [col_chassis, col_left_finger_l]
    - [col_chassis, col_left_finger_r]
    - [col_chassis, col_right_shoulder_motor]
    - [col_chassis, col_right_shoulder]
    - [col_chassis, col_right_upper_arm]
    - [col_chassis, col_right_elbow]
    - [col_chassis, col_right_forearm]
    - [col_chassis, col_right_wrist]
    - [col_chassis, col_right_hand]
    - [col_chassis, col_right_palm]
    - [col_chassis, col_right_finger_l]
    - [col_chassis, col_right_finger_r]
    - [col_lower_leg, col_pelvis]
    - [col_lower_leg, col_abdomen]
    - [col_lower_leg, col_chest]
    - [col_lower_leg, col_shoulder_bar]
    - [col_lower_leg, col_neck]
    - [col_lower_leg, col_head]
    - [col_lower_leg, col_left_shoulder_motor]
    - [col_lower_leg, col_left_shoulder]
    - [col_lower_leg, col_left_upper_arm]
    - [col_lower_leg, col_left_elbow]
    - [col_lower_leg, col_left_forearm]
    - [col_lower_leg, col_left_wrist]
    - [col_lower_leg, col_left_hand]
    - [col_lower_leg, col_left_palm]
    - [col_lower_leg, col_left_finger_l]
    - [col_lower_leg, col_left_finger_r]
    - [col_lower_leg, col_right_shoulder_motor]
    - [col_lower_leg, col_right_shoulder]
    - [col_lower_leg, col_right_upper_arm]
    - [col_lower_leg, col_right_elbow]
    - [col_lower_leg, col_right_forearm]
    - [col_lower_leg, col_right_wrist]
    - [col_lower_leg, col_right_hand]
    - [col_lower_leg, col_right_palm]
    - [col_lower_leg, col_right_finger_l]
    - [col_lower_leg, col_right_finger_r]
    - [col_upper_leg, col_neck]
    - [col_upper_leg, col_head]
    - [col_upper_leg, col_left_shoulder_motor]
    - [col_upper_leg, col_left_shoulder]
    - [col_upper_leg, col_left_upper_arm]
    - [col_upper_leg, col_left_elbow]
    - [col_upper_leg, col_left_forearm]
    - [col_upper_leg, col_left_wrist]
    - [col_upper_leg, col_left_hand]
    - [col_upper_leg, col_left_palm]
    - [col_upper_leg, col_left_finger_l]
    - [col_upper_leg, col_left_finger_r]
    - [col_upper_leg, col_right_shoulder_motor]
    - [col_upper_leg, col_right_shoulder]
    - [col_upper_leg, col_right_upper_arm]
    - [col_upper_leg, col_right_elbow]
    - [col_upper_leg, col_right_forearm]
    - [col_upper_leg, col_right_wrist]
    - [col_upper_leg, col_right_hand]
    - [col_upper_leg, col_right_palm]
    - [col_upper_leg, col_right_finger_l]
    - [col_upper_leg, col_right_finger_r]
    - [col_pelvis, col_neck]
    - [col_pelvis, col_head]
    - [col_pelvis, col_left_shoulder_motor]
    - [col_pelvis, col_left_shoulder]
    - [col_pelvis, col_left_upper_arm]
    - [col_pelvis, col_left_elbow]
    - [col_pelvis, col_left_forearm]
    - [col_pelvis, col_left_wrist]
    - [col_pelvis, col_left_hand]
    - [col_pelvis, col_left_palm]
    - [col_pelvis, col_left_finger_l]
    - [col_pelvis, col_left_finger_r]
    - [col_pelvis, col_right_shoulder_motor]
    - [col_pelvis, col_right_shoulder]
    - [col_pelvis, col_right_upper_arm]
    - [col_pelvis, col_right_elbow]
    - [col_pelvis, col_right_forearm]
    - [col_pelvis, col_right_wrist]
    - [col_pelvis, col_right_hand]
    - [col_pelvis, col_right_palm]
    - [col_pelvis, col_right_finger_l]
    - [col_pelvis, col_right_finger_r]
    - [col_abdomen, col_left_upper_arm]
    - [col_abdomen, col_left_elbow]
    - [col_abdomen, col_left_forearm]
    - [col_abdomen, col_left_wrist]
    - [col_abdomen, col_left_hand]
    - [col_abdomen, col_left_palm]
    - [col_abdomen, col_left_finger_l]
    - [col_abdomen, col_left_finger_r]
    - [col_abdomen, col_right_upper_arm]
    - [col_abdomen, col_right_elbow]
    - [col_abdomen, col_right_forearm]
    - [col_abdomen, col_right_wrist]
    - [col_abdomen, col_right_hand]
    - [col_abdomen, col_right_palm]
    - [col_abdomen, col_right_finger_l]
    - [col_abdomen, col_right_finger_r]
    - [col_chest, col_left_upper_arm]
    - [col_chest, col_left_elbow]
    - [col_chest, col_left_forearm]
    - [col_chest, col_left_wrist]
    - [col_chest, col_left_hand]
    - [col_chest, col_left_palm]
    - [col_chest, col_left_finger_l]
    - [col_chest, col_left_finger_r]
    - [col_chest, col_right_upper_arm]
    - [col_chest, col_right_elbow]
    - [col_chest, col_right_forearm]
    - [col_chest, col_right_wrist]
    - [col_chest, col_right_hand]
    - [col_chest, col_right_palm]
    - [col_chest, col_right_finger_l]
    - [col_chest, col_right_finger_r]
    - [col_shoulder_bar, col_left_upper_arm]
    - [col_shoulder_bar, col_left_elbow]
    - [col_shoulder_bar, col_left_forearm]
    - [col_shoulder_bar, col_left_wrist]
    - [col_shoulder_bar, col_left_hand]
    - [col_shoulder_bar, col_left_palm]
    - [col_shoulder_bar, col_left_finger_l]
    - [col_shoulder_bar, col_left_finger_r]
    - [col_shoulder_bar, col_right_upper_arm]
    - [col_shoulder_bar, col_right_elbow]
    - [col_shoulder_bar, col_right_forearm]
    - [col_shoulder_bar, col_right_wrist]
    - [col_shoulder_bar, col_right_hand]
    - [col_shoulder_bar, col_right_palm]
    - [col_shoulder_bar, col_right_finger_l]
    - [col_shoulder_bar, col_right_finger_r]
    - [col_neck, col_left_shoulder_motor]
    - [col_neck, col_left_shoulder]
    - [col_neck, col_left_upper_arm]
    - [col_neck, col_left_elbow]
    - [col_neck, col_left_forearm]
    - [col_neck, col_left_wrist]
    - [col_neck, col_left_hand]
    - [col_neck, col_left_palm]
    - [col_neck, col_left_finger_l]
    - [col_neck, col_left_finger_r]
    - [col_neck, col_right_shoulder_motor]
    - [col_neck, col_right_shoulder]
    - [col_neck, col_right_upper_arm]
    - [col_neck, col_right_elbow]
    - [col_neck, col_right_forearm]
    - [col_neck, col_right_wrist]
    - [col_neck, col_right_hand]
    - [col_neck, col_right_palm]
    - [col_neck, col_right_finger_l]
    - [col_neck, col_right_finger_r]
    - [col_head, col_left_shoulder_motor]
    - [col_head, col_left_shoulder]
    - [col_head, col_left_upper_arm]
    - [col_head, col_left_elbow]
    - [col_head, col_left_forearm]
    - [col_head, col_left_wrist]
    - [col_head, col_left_hand]
    - [col_head, col_left_palm]
    - [col_head, col_left_finger_l]
    - [col_head, col_left_finger_r]
    - [col_head, col_right_shoulder_motor]
    - [col_head, col_right_shoulder]
    - [col_head, col_right_upper_arm]
    - [col_head, col_right_elbow]
    - [col_head, col_right_forearm]
    - [col_head, col_right_wrist]
    - [col_head, col_right_hand]
    - [col_head, col_right_palm]
    - [col_head, col_right_finger_l]
    - [col_head, col_right_finger_r]
    - [col_left_shoulder_motor, col_left_elbow]
    - [col_left_shoulder_motor, col_left_forearm]
    - [col_left_shoulder_motor, col_left_wrist]
    - [col_left_shoulder_motor, col_left_hand]
    - [col_left_shoulder_motor, col_left_palm]
    - [col_left_shoulder_motor, col_left_finger_l]
    - [col_left_shoulder_motor, col_left_finger_r]
    - [col_left_shoulder_motor, col_right_shoulder_motor]
    - [col_left_shoulder_motor, col_right_shoulder]
    - [col_left_shoulder_motor, col_right_upper_arm]
    - [col_left_shoulder_motor, col_right_elbow]
    - [col_left_shoulder_motor, col_right_forearm]
    - [col_left_shoulder_motor, col_right_wrist]
    - [col_left_shoulder_motor, col_right_hand]
    - [col_left_shoulder_motor, col_right_palm]
    - [col_left_shoulder_motor, col_right_finger_l]
    - [col_left_shoulder_motor, col_right_finger_r]
    - [col_left_shoulder, col_left_elbow]
    - [col_left_shoulder, col_left_forearm]
    - [col_left_shoulder, col_left_wrist]
    - [col_left_shoulder, col_left_hand]
    - [col_left_shoulder, col_left_palm]
    - [col_left_shoulder, col_left_finger_l]
    - [col_left_shoulder, col_left_finger_r]
    - [col_left_shoulder, col_right_shoulder_motor]
    - [col_left_shoulder, col_right_shoulder]
    - [col_left_shoulder, col_right_upper_arm]
    - [col_left_shoulder, col_right_elbow]
    - [col_left_shoulder, col_right_forearm]
    - [col_left_shoulder, col_right_wrist]
    - [col_left_shoulder, col_right_hand]
    - [col_left_shoulder, col_right_palm]
    - [col_left_shoulder, col_right_finger_l]
    - [col_left_shoulder, col_right_finger_r]
    - [col_left_upper_arm, col_left_wrist]
    - [col_left_upper_arm, col_left_hand]
    - [col_left_upper_arm, col_left_palm]
    - [col_left_upper_arm, col_left_finger_l]
    - [col_left_upper_arm, col_left_finger_r]
    - [col_left_upper_arm, col_right_shoulder_motor]
    - [col_left_upper_arm, col_right_shoulder]
    - [col_left_upper_arm, col_right_upper_arm]
    - [col_left_upper_arm, col_right_elbow]
    - [col_left_upper_arm, col_right_forearm]
    - [col_left_upper_arm, col_right_wrist]
    - [col_left_upper_arm, col_right_hand]
    - [col_left_upper_arm, col_right_palm]
    - [col_left_upper_arm, col_right_finger_l]
    - [col_left_upper_arm, col_right_finger_r]
    - [col_left_elbow, col_left_wrist]
    - [col_left_elbow, col_left_hand]
    - [col_left_elbow, col_left_palm]
    - [col_left_elbow, col_left_finger_l]
    - [col_left_elbow, col_left_finger_r]
    - [col_left_elbow, col_right_shoulder_motor]
    - [col_left_elbow, col_right_shoulder]
    - [col_left_elbow, col_right_upper_arm]
    - [col_left_elbow, col_right_elbow]
    - [col_left_elbow, col_right_forearm]
    - [col_left_elbow, col_right_wrist]
    - [col_left_elbow, col_right_hand]
    - [col_left_elbow, col_right_palm]
    - [col_left_elbow, col_right_finger_l]
    - [col_left_elbow, col_right_finger_r]
    - [col_left_forearm, col_left_hand]
    - [col_left_forearm, col_left_palm]
    - [col_left_forearm, col_left_finger_l]
    - [col_left_forearm, col_left_finger_r]
    - [col_left_forearm, col_right_shoulder_motor]
    - [col_left_forearm, col_right_shoulder]
    - [col_left_forearm, col_right_upper_arm]
    - [col_left_forearm, col_right_elbow]
    - [col_left_forearm, col_right_forearm]
    - [col_left_forearm, col_right_wrist]
    - [col_left_forearm, col_right_hand]
    - [col_left_forearm, col_right_palm]
    - [col_left_forearm, col_right_finger_l]
    - [col_left_forearm, col_right_finger_r]
    - [col_left_wrist, col_left_finger_l]
    - [col_left_wrist, col_left_finger_r]
    - [col_left_wrist, col_right_shoulder_motor]
    - [col_left_wrist, col_right_shoulder]
    - [col_left_wrist, col_right_upper_arm]
    - [col_left_wrist, col_right_elbow]
    - [col_left_wrist, col_right_forearm]
    - [col_left_wrist, col_right_wrist]
    - [col_left_wrist, col_right_hand]
    - [col_left_wrist, col_right_palm]
    - [col_left_wrist, col_right_finger_l]
    - [col_left_wrist, col_right_finger_r]
    - [col_left_hand, col_right_shoulder_motor]
    - [col_left_hand, col_right_shoulder]
    - [col_left_hand, col_right_upper_arm]
    - [col_left_hand, col_right_elbow]
    - [col_left_hand, col_right_forearm]
    - [col_left_hand, col_right_wrist]
    - [col_left_hand, col_right_hand]
    - [col_left_hand, col_right_palm]
    - [col_left_hand, col_right_finger_l]
    - [col_left_hand, col_right_finger_r]
    - [col_left_palm, col_right_shoulder_motor]
    - [col_left_palm, col_right_shoulder]
    - [col_left_palm, col_right_upper_arm]
    - [col_left_palm, col_right_elbow]
    - [col_left_palm, col_right_forearm]
    - [col_left_palm, col_right_wrist]
    - [col_left_palm, col_right_hand]
    - [col_left_palm, col_right_palm]
    - [col_left_palm, col_right_finger_l]
    - [col_left_palm, col_right_finger_r]
    - [col_left_finger_l, col_left_finger_r]
    - [col_left_finger_l, col_right_shoulder_motor]
    - [col_left_finger_l, col_right_shoulder]
    - [col_left_finger_l, col_right_upper_arm]
    - [col_left_finger_l, col_right_elbow]
    - [col_left_finger_l, col_right_forearm]
    - [col_left_finger_l, col_right_wrist]
    - [col_left_finger_l, col_right_hand]
    - [col_left_finger_l, col_right_palm]
    - [col_left_finger_l, col_right_finger_l]
    - [col_left_finger_l, col_right_finger_r]
    - [col_left_finger_r, col_right_shoulder_motor]
    - [col_left_finger_r, col_right_shoulder]
    - [col_left_finger_r, col_right_upper_arm]
    - [col_left_finger_r, col_right_elbow]
    - [col_left_finger_r, col_right_forearm]
    - [col_left_finger_r, col_right_wrist]
    - [col_left_finger_r, col_right_hand]
    - [col_left_finger_r, col_right_palm]
    - [col_left_finger_r, col_right_finger_l]
    - [col_left_finger_r, col_right_finger_r]
    - [col_right_shoulder_motor, col_right_elbow]
    - [col_right_shoulder_motor, col_right_forearm]
    - [col_right_shoulder_motor, col_right_wrist]
    - [col_right_shoulder_motor, col_right_hand]
    - [col_right_shoulder_motor, col_right_palm]
    - [col_right_shoulder_motor, col_right_finger_l]
    - [col_right_shoulder_motor, col_right_finger_r]
    - [col_right_shoulder, col_right_elbow]
    - [col_right_shoulder, col_right_forearm]
    - [col_right_shoulder, col_right_wrist]
    - [col_right_shoulder, col_right_hand]
    - [col_right_shoulder, col_right_palm]
    - [col_right_shoulder, col_right_finger_l]
    - [col_right_shoulder, col_right_finger_r]
    - [col_right_upper_arm, col_right_wrist]
    - [col_right_upper_arm, col_right_hand]
    - [col_right_upper_arm, col_right_palm]
    - [col_right_upper_arm, col_right_finger_l]
    - [col_right_upper_arm, col_right_finger_r]
    - [col_right_elbow, col_right_wrist]
    - [col_right_elbow, col_right_hand]
    - [col_right_elbow, col_right_palm]
    - [col_right_elbow, col_right_finger_l]
    - [col_right_elbow, col_right_finger_r]
    - [col_right_forearm, col_right_hand]
    - [col_right_forearm, col_right_palm]
    - [col_right_forearm, col_right_finger_l]
    - [col_right_forearm, col_right_finger_r]
    - [col_right_wrist, col_right_finger_l]
    - [col_right_wrist, col_right_finger_r]
    - [col_right_finger_l, col_right_finger_r]
