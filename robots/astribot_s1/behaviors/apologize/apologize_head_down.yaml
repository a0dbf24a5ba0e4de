format: mira-clip/1
name: apologize_head_down
family: apologize
fps: 30
description: hands together and the head lowered without a bow, slowly
keyframes:
  - t: 0.0
    q: {}
  - t: 0.9
    q: {astribot_arm_right_joint_1: 0.25, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.3, astribot_arm_right_joint_4: 1.4, astribot_arm_left_joint_1: -0.25, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.3, astribot_arm_left_joint_4: 1.4, astribot_head_joint_2: 0.5}
  - t: 2.4
    q: {astribot_head_joint_2: 0.55}
  - t: 3.2
    q: {astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0, astribot_arm_left_joint_1: -0.1, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.6, astribot_arm_left_joint_5: 0.0, astribot_arm_left_joint_6: 0.2, astribot_arm_left_joint_7: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
