format: mira-clip/1
name: shake_head_slow
family: shake_head
fps: 30
description: slow, wide, regretful headshake
keyframes:
  - t: 0.0
    q: {}
  - t: 0.5
    q: {astribot_head_joint_1: 0.4}
  - t: 1.5
    q: {astribot_head_joint_1: -0.4}
  - t: 2.5
    q: {astribot_head_joint_1: 0.4}
  - t: 3.0
    q: {astribot_head_joint_1: 0.0}
