format: mira-clip/1
name: nod_slow_deep
family: nod
fps: 30
description: two slow, deep, emphatic nods
keyframes:
  - t: 0.0
    q: {}
  - t: 0.4
    q: {astribot_head_joint_2: 0.32}
  - t: 0.8
    q: {astribot_head_joint_2: 0.05}
  - t: 1.2
    q: {astribot_head_joint_2: 0.32}
  - t: 1.6
    q: {astribot_head_joint_2: 0.0}
