format: mira-clip/1
name: apologize_deep
family: apologize
fps: 30
description: a deep bow with the head down, hands together at the waist
keyframes:
  - t: 0.0
    q: {}
  - t: 0.7
    q: {astribot_arm_right_joint_1: 0.15, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.3, astribot_arm_right_joint_4: 1.2, astribot_arm_left_joint_1: -0.15, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.3, astribot_arm_left_joint_4: 1.2}
  - t: 1.5
    q: {astribot_torso_joint_3: 0.45, astribot_head_joint_2: 0.35}
  - t: 2.5
    q: {}
  - t: 3.2
    q: {astribot_torso_joint_3: 0.0, astribot_torso_joint_4: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
  - t: 3.8
    q: {astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0, astribot_arm_left_joint_1: -0.1, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.6, astribot_arm_left_joint_5: 0.0, astribot_arm_left_joint_6: 0.2, astribot_arm_left_joint_7: 0.0}
