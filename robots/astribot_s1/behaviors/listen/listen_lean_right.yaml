format: mira-clip/1
name: listen_lean_right
family: listen
fps: 30
description: leans in with the head turned slightly to its right
keyframes:
  - t: 0.0
    q: {}
  - t: 0.9
    q: {astribot_torso_joint_3: 0.22, astribot_head_joint_1: -0.25, astribot_head_joint_2: 0.15}
  - t: 2.2
    q: {astribot_head_joint_1: -0.312, astribot_head_joint_2: 0.2}
  - t: 3.2
    q: {astribot_torso_joint_3: 0.0, astribot_torso_joint_4: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
