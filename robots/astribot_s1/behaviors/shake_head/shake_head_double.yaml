format: mira-clip/1
name: shake_head_double
family: shake_head
fps: 30
description: the head turns left-right twice
keyframes:
  - t: 0.0
    q: {}
  - t: 0.4
    q: {astribot_head_joint_1: 0.3}
  - t: 1.2
    q: {astribot_head_joint_1: -0.3}
  - t: 2.0
    q: {astribot_head_joint_1: 0.3}
  - t: 2.4
    q: {astribot_head_joint_1: 0.0}
