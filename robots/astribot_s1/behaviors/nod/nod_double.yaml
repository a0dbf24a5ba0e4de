format: mira-clip/1
name: nod_double
family: nod
fps: 30
description: two quick agreeing nods
keyframes:
  - t: 0.0
    q: {}
  - t: 0.3
    q: {astribot_head_joint_2: 0.25}
  - t: 0.6
    q: {astribot_head_joint_2: 0.05}
  - t: 0.9
    q: {astribot_head_joint_2: 0.25}
  - t: 1.2
    q: {astribot_head_joint_2: 0.0}
