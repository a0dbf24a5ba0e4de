format: mira-clip/1
name: celebrate_cheer_wide
family: celebrate
fps: 30
description: both forearms raised wide, shaking with joy
keyframes:
  - t: 0.0
    q: {}
  - t: 0.6
    q: {astribot_arm_right_joint_1: 1, astribot_arm_right_joint_2: -0.6, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 1.5, astribot_arm_left_joint_1: -1, astribot_arm_left_joint_2: -0.6, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 1.5, astribot_head_joint_2: -0.15}
  - t: 0.9
    q: {astribot_arm_right_joint_4: 1.2, astribot_arm_left_joint_4: 1.2, astribot_torso_joint_4: 0.1}
  - t: 1.2
    q: {astribot_arm_right_joint_4: 1.7, astribot_arm_left_joint_4: 1.7, astribot_torso_joint_4: -0.1}
  - t: 1.5
    q: {astribot_arm_right_joint_4: 1.2, astribot_arm_left_joint_4: 1.2, astribot_torso_joint_4: 0.1}
  - t: 1.8
    q: {astribot_arm_right_joint_4: 1.5, astribot_arm_left_joint_4: 1.5, astribot_torso_joint_4: 0.0}
  - t: 2.6
    q: {astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0, astribot_arm_left_joint_1: -0.1, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.6, astribot_arm_left_joint_5: 0.0, astribot_arm_left_joint_6: 0.2, astribot_arm_left_joint_7: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
