format: mira-clip/1
name: confused_chin_right
family: confused
fps: 30
description: cocks the head and brings the right hand to the chin
keyframes:
  - t: 0.0
    q: {}
  - t: 0.8
    q: {astribot_arm_right_joint_1: 0.7, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.1, astribot_arm_right_joint_4: 2.3, astribot_head_joint_1: 0.3, astribot_head_joint_2: -0.1}
  - t: 1.4
    q: {astribot_head_joint_1: 0.35, astribot_head_joint_2: 0.05}
  - t: 2.0
    q: {astribot_head_joint_1: 0.25, astribot_head_joint_2: -0.1}
  - t: 2.8
    q: {astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
