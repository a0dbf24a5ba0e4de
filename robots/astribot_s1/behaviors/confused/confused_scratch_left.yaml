format: mira-clip/1
name: confused_scratch_left
family: confused
fps: 30
description: left hand beside the head, a little scratch, head turned away
keyframes:
  - t: 0.0
    q: {}
  - t: 0.8
    q: {astribot_arm_left_joint_1: -0.9, astribot_arm_left_joint_2: 0.0, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 2.1, astribot_arm_left_joint_6: 0.2, astribot_head_joint_1: -0.3, astribot_head_joint_2: -0.05}
  - t: 1.1
    q: {astribot_arm_left_joint_6: 0.5}
  - t: 1.4
    q: {astribot_arm_left_joint_6: 0.1}
  - t: 1.7
    q: {astribot_arm_left_joint_6: 0.5}
  - t: 2.0
    q: {astribot_arm_left_joint_6: 0.2}
  - t: 2.8
    q: {astribot_arm_left_joint_1: -0.1, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.6, astribot_arm_left_joint_5: 0.0, astribot_arm_left_joint_6: 0.2, astribot_arm_left_joint_7: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
