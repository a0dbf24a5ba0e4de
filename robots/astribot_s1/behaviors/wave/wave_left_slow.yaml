format: mira-clip/1
name: wave_left_slow
family: wave
fps: 30
description: left hand raised high, three slow wide waves
keyframes:
  - t: 0.0
    q: {}
  - t: 0.9
    q: {astribot_arm_left_joint_1: -0.6, astribot_arm_left_joint_2: -1.35, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 1.725}
  - t: 1.3
    q: {astribot_arm_left_joint_4: 2.15, astribot_arm_left_joint_7: -0.3}
  - t: 1.7
    q: {astribot_arm_left_joint_4: 1.3, astribot_arm_left_joint_7: 0.3}
  - t: 2.1
    q: {astribot_arm_left_joint_4: 2.15, astribot_arm_left_joint_7: -0.3}
  - t: 2.5
    q: {astribot_arm_left_joint_4: 1.725, astribot_arm_left_joint_7: 0.0}
  - t: 3.4
    q: {astribot_arm_left_joint_1: -0.1, astribot_arm_left_joint_2: 0.2, astribot_arm_left_joint_3: -1.45, astribot_arm_left_joint_4: 0.6, astribot_arm_left_joint_5: 0.0, astribot_arm_left_joint_6: 0.2, astribot_arm_left_joint_7: 0.0}
