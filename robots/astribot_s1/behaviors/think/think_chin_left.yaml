format: mira-clip/1
name: think_chin_left
family: think
fps: 30
description: left hand to the chin, head tilted down in thought
keyframes:
  - t: 0.0
    q: {}
  - t: 0.9
    q: {astribot_arm_left_joint_1: -0.7, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.1, astribot_arm_left_joint_4: 2.3, astribot_head_joint_1: -0.25, astribot_head_joint_2: 0.1}
  - t: 2.2
    q: {astribot_head_joint_1: -0.3, astribot_head_joint_2: 0.15}
  - t: 3.0
    q: {astribot_head_joint_1: -0.25, astribot_head_joint_2: 0.1}
  - t: 3.8
    q: {astribot_arm_left_joint_1: -0.1, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.6, astribot_arm_left_joint_5: 0.0, astribot_arm_left_joint_6: 0.2, astribot_arm_left_joint_7: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
