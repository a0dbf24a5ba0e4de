format: mira-clip/1
name: confused_shrug
family: confused
fps: 30
description: both forearms open outward in a shrug with the head cocked
keyframes:
  - t: 0.0
    q: {}
  - t: 0.7
    q: {astribot_arm_right_joint_1: 0.35, astribot_arm_right_joint_2: -0.45, astribot_arm_right_joint_4: 1.5, astribot_arm_right_joint_5: -0.8, astribot_arm_left_joint_1: -0.35, astribot_arm_left_joint_2: -0.45, astribot_arm_left_joint_4: 1.5, astribot_arm_left_joint_5: 0.8, astribot_head_joint_1: -0.25, astribot_head_joint_2: -0.1, astribot_torso_joint_3: -0.05}
  - t: 1.5
    q: {astribot_head_joint_1: -0.3, astribot_head_joint_2: 0.0}
  - t: 2.3
    q: {astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0, astribot_arm_left_joint_1: -0.1, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.6, astribot_arm_left_joint_5: 0.0, astribot_arm_left_joint_6: 0.2, astribot_arm_left_joint_7: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0, astribot_torso_joint_3: 0.0, astribot_torso_joint_4: 0.0}
