format: mira-clip/1
name: celebrate_fist_pump
family: celebrate
fps: 30
description: both arms up, then the right fist pumps while the head bobs
keyframes:
  - t: 0.0
    q: {}
  - t: 1.3
    q: {astribot_arm_right_joint_1: 2.2, astribot_arm_right_joint_2: -0.5, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.5, astribot_arm_left_joint_1: -2.2, astribot_arm_left_joint_2: -0.5, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.5, astribot_head_joint_2: -0.2}
  - t: 1.7
    q: {astribot_arm_right_joint_1: 1.5, astribot_arm_right_joint_4: 1.5, astribot_head_joint_2: 0.0}
  - t: 2.1
    q: {astribot_arm_right_joint_1: 2.2, astribot_arm_right_joint_4: 0.5, astribot_head_joint_2: -0.2}
  - t: 2.5
    q: {astribot_arm_right_joint_1: 1.5, astribot_arm_right_joint_4: 1.5, astribot_head_joint_2: 0.0}
  - t: 3.8
    q: {astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0, astribot_arm_left_joint_1: -0.1, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.6, astribot_arm_left_joint_5: 0.0, astribot_arm_left_joint_6: 0.2, astribot_arm_left_joint_7: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
