format: mira-clip/1
name: idle_look_around
family: idle
fps: 30
description: the head drifts slowly left, then right, then back
keyframes:
  - t: 0.0
    q: {}
  - t: 1.5
    q: {astribot_head_joint_1: 0.3, astribot_head_joint_2: -0.03}
  - t: 3.0
    q: {astribot_head_joint_1: -0.25, astribot_head_joint_2: 0.03}
  - t: 4.5
    q: {astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
