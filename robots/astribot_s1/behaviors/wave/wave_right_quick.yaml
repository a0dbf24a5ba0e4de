format: mira-clip/1
name: wave_right_quick
family: wave
fps: 30
description: right hand at shoulder height, five quick small waves
keyframes:
  - t: 0.0
    q: {}
  - t: 0.9
    q: {astribot_arm_right_joint_1: 0.4, astribot_arm_right_joint_2: -1.1, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 1.725}
  - t: 1.15
    q: {astribot_arm_right_joint_4: 1.9, astribot_arm_right_joint_7: 0.15}
  - t: 1.4
    q: {astribot_arm_right_joint_4: 1.55, astribot_arm_right_joint_7: -0.15}
  - t: 1.65
    q: {astribot_arm_right_joint_4: 1.9, astribot_arm_right_joint_7: 0.15}
  - t: 1.9
    q: {astribot_arm_right_joint_4: 1.55, astribot_arm_right_joint_7: -0.15}
  - t: 2.15
    q: {astribot_arm_right_joint_4: 1.9, astribot_arm_right_joint_7: 0.15}
  - t: 2.4
    q: {astribot_arm_right_joint_4: 1.725, astribot_arm_right_joint_7: 0.0}
  - t: 3.3
    q: {astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0}
