format: mira-clip/1
name: greeting_hand_on_chest
family: greeting
fps: 30
description: a deeper bow with the right hand laid on the chest
keyframes:
  - t: 0.0
    q: {}
  - t: 0.6
    q: {astribot_arm_right_joint_1: 0.3, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.1, astribot_arm_right_joint_4: 2.1}
  - t: 1.2
    q: {astribot_torso_joint_3: 0.45, astribot_head_joint_2: 0.3}
  - t: 1.8
    q: {}
  - t: 2.3
    q: {astribot_torso_joint_3: 0.0, astribot_torso_joint_4: 0.0, astribot_head_joint_1: 0.0, astribot_head_joint_2: 0.0}
  - t: 3.0
    q: {astribot_arm_right_joint_1: 0.1, astribot_arm_right_joint_2: 0.2, astribot_arm_right_joint_3: 1.45, astribot_arm_right_joint_4: 0.6, astribot_arm_right_joint_5: 0.0, astribot_arm_right_joint_6: 0.2, astribot_arm_right_joint_7: 0.0}
