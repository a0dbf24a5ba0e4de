format: mira-clip/1
name: greeting_open_arms
family: greeting
fps: 30
description: a quick head dip with both hands lifting open in welcome
keyframes:
  - t: 0.0
    q: {}
  - t: 0.6
    q: {astribot_arm_right_joint_1: 0.6, astribot_arm_right_joint_2: -0.5, astribot_arm_right_joint_4: 1.3, astribot_arm_left_joint_1: -0.6, astribot_arm_left_joint_2: -0.5, astribot_arm_left_joint_4: 1.3, astribot_head_joint_2: 0.25, astribot_torso_joint_3: 0.15}
  - t: 1.3
    q: {astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0, astribot_torso_joint_3: 0.0, astribot_torso_joint_4: 0.0}
  - t: 2.1
    q: {astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0, astribot_arm_left_joint_1: -0.1, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.6, astribot_arm_left_joint_5: 0.0, astribot_arm_left_joint_6: 0.2, astribot_arm_left_joint_7: 0.0}
