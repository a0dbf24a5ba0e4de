format: mira-clip/1
name: celebrate_arms_up
family: celebrate
fps: 30
description: both arms thrown up in a V and pumped twice
keyframes:
  - t: 0.0
    q: {}
  - t: 1.3
    q: {astribot_arm_right_joint_1: 2.2, astribot_arm_right_joint_2: -0.5, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.5, astribot_arm_left_joint_1: -2.2, astribot_arm_left_joint_2: -0.5, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.5, astribot_head_joint_2: -0.2}
  - t: 1.6
    q: {astribot_arm_right_joint_4: 1, astribot_arm_left_joint_4: 1}
  - t: 1.9
    q: {astribot_arm_right_joint_4: 0.4, astribot_arm_left_joint_4: 0.4}
  - t: 2.2
    q: {astribot_arm_right_joint_4: 1, astribot_arm_left_joint_4: 1}
  - t: 2.5
    q: {astribot_arm_right_joint_4: 0.5, astribot_arm_left_joint_4: 0.5}
  - t: 3.8
    q: {astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0, astribot_arm_left_joint_1: -0.1, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.6, astribot_arm_left_joint_5: 0.0, astribot_arm_left_joint_6: 0.2, astribot_arm_left_joint_7: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
