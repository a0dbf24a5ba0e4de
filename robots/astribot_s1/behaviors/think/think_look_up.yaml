format: mira-clip/1
name: think_look_up
family: think
fps: 30
description: head turns up to one side, right hand to the chin, a slow waist turn
keyframes:
  - t: 0.0
    q: {}
  - t: 1.0
    q: {astribot_head_joint_1: -0.35, astribot_head_joint_2: -0.35, astribot_torso_joint_4: -0.1, astribot_arm_right_joint_1: 0.7, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.1, astribot_arm_right_joint_4: 2.3}
  - t: 2.0
    q: {astribot_head_joint_1: -0.4, astribot_head_joint_2: -0.4}
  - t: 3.2
    q: {astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0, astribot_torso_joint_3: 0.0, astribot_torso_joint_4: 0.0, astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0}
