format: mira-clip/1
name: idle_breathe
family: idle
fps: 30
description: slow breathing, the chest and head rise and settle twice
keyframes:
  - t: 0.0
    q: {}
  - t: 1.0
    q: {astribot_torso_joint_3: -0.03, astribot_head_joint_2: -0.04, astribot_arm_right_joint_1: 0.15, astribot_arm_left_joint_1: -0.15}
  - t: 2.0
    q: {astribot_torso_joint_3: 0.0, astribot_torso_joint_4: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0, astribot_arm_right_joint_1: 0.1, astribot_arm_left_joint_1: -0.1}
  - t: 3.0
    q: {astribot_torso_joint_3: -0.03, astribot_head_joint_2: -0.04, astribot_arm_right_joint_1: 0.15, astribot_arm_left_joint_1: -0.15}
  - t: 4.0
    q: {astribot_torso_joint_3: 0.0, astribot_torso_joint_4: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0, astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0, astribot_arm_left_joint_1: -0.1, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.6, astribot_arm_left_joint_5: 0.0, astribot_arm_left_joint_6: 0.2, astribot_arm_left_joint_7: 0.0}
