format: mira-clip/1
name: listen_attentive_nod
family: listen
fps: 30
description: leans in and gives one small encouraging nod
keyframes:
  - t: 0.0
    q: {}
  - t: 0.8
    q: {astribot_torso_joint_3: 0.12, astribot_head_joint_1: 0.1, astribot_head_joint_2: 0.1}
  - t: 1.3
    q: {astribot_head_joint_2: 0.25}
  - t: 1.8
    q: {astribot_head_joint_2: 0.1}
  - t: 2.8
    q: {astribot_torso_joint_3: 0.0, astribot_torso_joint_4: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
