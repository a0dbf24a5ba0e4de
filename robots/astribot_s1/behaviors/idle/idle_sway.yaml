format: mira-clip/1
name: idle_sway
family: idle
fps: 30
description: the waist sways gently side to side with a relaxed head
keyframes:
  - t: 0.0
    q: {}
  - t: 1.2
    q: {astribot_torso_joint_4: 0.08, astribot_head_joint_1: -0.05}
  - t: 2.4
    q: {astribot_torso_joint_4: -0.08, astribot_head_joint_1: 0.05}
  - t: 3.6
    q: {astribot_torso_joint_3: 0.0, astribot_torso_joint_4: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
