format: mira-clip/1
name: nod_triple
family: nod
fps: 30
description: three brisk small nods
keyframes:
  - t: 0.0
    q: {}
  - t: 0.2
    q: {astribot_head_joint_2: 0.18}
  - t: 0.4
    q: {astribot_head_joint_2: 0.05}
  - t: 0.6
    q: {astribot_head_joint_2: 0.18}
  - t: 0.8
    q: {astribot_head_joint_2: 0.05}
  - t: 1.0
    q: {astribot_head_joint_2: 0.18}
  - t: 1.2
    q: {astribot_head_joint_2: 0.0}
