format: mira-clip/1
name: shake_head_quick
family: shake_head
fps: 30
description: small quick headshakes
keyframes:
  - t: 0.0
    q: {}
  - t: 0.2
    q: {astribot_head_joint_1: 0.15}
  - t: 0.6
    q: {astribot_head_joint_1: -0.15}
  - t: 1.0
    q: {astribot_head_joint_1: 0.15}
  - t: 1.4
    q: {astribot_head_joint_1: -0.15}
  - t: 1.8
    q: {astribot_head_joint_1: 0.15}
  - t: 2.0
    q: {astribot_head_joint_1: 0.0}
