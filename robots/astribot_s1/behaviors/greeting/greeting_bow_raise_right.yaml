format: mira-clip/1
name: greeting_bow_raise_right
family: greeting
fps: 30
description: a small bow while the right hand rises beside the head, then back up
keyframes:
  - t: 0.0
    q: {}
  - t: 0.9
    q: {astribot_torso_joint_3: 0.3, astribot_head_joint_2: 0.3, astribot_arm_right_joint_1: 0.5, astribot_arm_right_joint_2: -1.3, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 1.8}
  - t: 1.5
    q: {astribot_torso_joint_3: 0.3, astribot_head_joint_2: 0.3}
  - t: 2.1
    q: {astribot_torso_joint_3: 0.0, astribot_torso_joint_4: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
  - t: 3.0
    q: {astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0}
