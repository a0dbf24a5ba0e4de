<!--
  Astribot S1, chassis fixed, parallel-gripper variant: MIRA's own hand-written model.

  Kinematics (body names, parent tree, body frames, joint names/order/axes/ranges, gripper couplings)
  restate Astribot's published MJCF exactly, so FK matches it. The meshes are not used: links are drawn
  with primitive visual geoms (class "visual") and enclosed by named primitive collision geoms (class
  "collision"), because the upstream arm and torso geoms are visual-only and cannot self-collide.

  Frames worth knowing when reading the geoms below:
    chassis_base, astribot_torso_link_4, head_link_1: x forward, y robot-left, z up (the robot faces
      world -x, hence chassis_base's z rotation by pi).
    torso_link_1..3: x points down the column (the next joint is at -x), z is the pitch axis.
    arm link_3 / link_5: z runs down the upper arm / forearm; link_7: -y runs towards the hand;
      tool_link / gripper_base: z runs out of the palm, fingers open and close along x.

  Actuation: one position actuator per arm/torso/head joint, named after its joint (ctrl = target angle).
  Each gripper has a single position actuator on its tendon (the mean of the two driven joints L1 and R1),
  named after joint L1, as upstream does; the equality constraints slave the other four finger joints.
-->
<mujoco model="astribot_s1">
  <!-- Mass properties come only from the restated inertials, never from the primitive geoms. -->
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>

  <!-- 250 Hz control; implicitfast integrates actuator and joint damping implicitly. -->
  <option timestep="0.004" integrator="implicitfast"/>

  <visual>
    <global offwidth="1280" offheight="960"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
  </visual>

  <statistic center="0 0 0.85" extent="1.0"/>

  <asset>
    <texture type="2d" name="groundplane" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
             width="500" height="500"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
  </asset>

  <default>
    <!-- Upstream declares armature/damping in its actuator classes but never applies them to joints;
         applying them keeps the stiff position servos stable at the 4 ms step. -->
    <joint axis="0 0 1" armature="0.1" damping="10"/>
    <site size="0.005" rgba="0.4 0.9 0.4 1" group="4"/>

    <!-- Actuator classes: upstream gains and force limits (torso_size1, size3/2/1), except that the
         shoulder is 10x stiffer (upstream's kp=100 lets an outstretched arm sag ~6 deg under gravity) and
         the head is capped at 20 Nm (upstream reuses the torso's 465 Nm). -->
    <default class="torso">
      <position kp="10000" kv="1000" forcerange="-465 465" inheritrange="1"/>
    </default>
    <default class="head">
      <joint armature="0.01" damping="1"/>
      <position kp="100" kv="10" forcerange="-20 20" inheritrange="1"/>
    </default>
    <default class="arm_shoulder">
      <position kp="1000" kv="50" forcerange="-265 265" inheritrange="1"/>
    </default>
    <default class="arm_elbow">
      <position kp="500" kv="50" forcerange="-142 142" inheritrange="1"/>
    </default>
    <default class="arm_wrist">
      <position kp="200" kv="20" forcerange="-20 20" inheritrange="1"/>
    </default>
    <default class="gripper">
      <joint armature="0.02" damping="0.3"/>
      <!-- ctrl = finger angle of L1/R1 in rad; upstream's tendon gain 500 and damping 10, force capped
           so a closed hand cannot crush what it holds. -->
      <position kp="500" kv="10" forcerange="-20 20" ctrlrange="0 0.93"/>
    </default>

    <!-- Drawing only: never collides, shown in geom group 2. -->
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2"/>
      <default class="shell">
        <geom rgba="0.93 0.93 0.91 1"/>
      </default>
      <default class="mech">
        <geom rgba="0.22 0.23 0.26 1"/>
      </default>
      <default class="visor">
        <geom rgba="0.04 0.05 0.08 1"/>
      </default>
      <default class="glow">
        <geom rgba="0.35 0.85 1 1"/>
      </default>
    </default>

    <!-- Primitive self-collision hulls, shown in group 3. -->
    <default class="collision">
      <geom type="capsule" contype="1" conaffinity="1" group="3" rgba="1 0.45 0.1 0.35"/>
      <!-- Finger pads keep upstream's boxes and contact parameters, which are tuned for grasping. -->
      <default class="finger">
        <geom type="box" size="0.005 0.0135 0.03" friction="1.7" solimp="0.95 0.99 0.001" solref="0.004 1"
              priority="1"/>
      </default>
      <default class="palm">
        <geom type="box" size="0.02 0.0135 0.01" pos="0 0 0.07" friction="0.7" solimp="0.95 0.99 0.001"
              solref="0.004 1" priority="1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="key" pos="-1.5 -1 3" dir="0.45 0.3 -1" directional="true" diffuse="0.6 0.6 0.6"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="groundplane"/>
    <!-- Offscreen-render cameras: "front" faces the robot (which looks along world -x), "side" sees its left. -->
    <camera name="front" pos="-2.7 0 1.0" xyaxes="0 -1 0 0.08 0 1" fovy="45"/>
    <camera name="side" pos="0 -2.7 1.0" xyaxes="1 0 0 0 0.08 1" fovy="45"/>

    <body name="chassis_base" pos="0 0 0.097" euler="0 0 3.14159">
      <inertial pos="-0.0076187 -0.0020711 0.013725" quat="0.019455 0.708067 -0.0183173 0.70564" mass="6.7123"
                diaginertia="0.148701 0.08243 0.079229"/>
      <site name="astribot_chassis_imu_site"/>
      <geom class="shell" type="cylinder" size="0.315 0.075" pos="0 0 0.02"/>
      <geom class="mech" type="cylinder" size="0.32 0.012" pos="0 0 -0.05"/>
      <geom class="mech" type="cylinder" size="0.2 0.004" pos="0 0 0.096"/>
      <geom class="glow" type="box" size="0.01 0.12 0.008" pos="0.302 0 0.03"/>
      <!-- Encloses the shell and the four wheels. -->
      <geom name="col_chassis" class="collision" type="cylinder" size="0.335 0.095"/>

      <!-- Wheels are rigid here (chassis fixed); kept as bodies for their mass and for the tree. -->
      <body name="wheel_RF_Link" pos="0.216347 -0.216347 -0.015" quat="0.270599 0.65328 -0.2706 0.653282">
        <inertial pos="2.7624e-07 -1.7583e-07 0.014539" quat="0.270598 0.653281 -0.270598 0.653281"
                  mass="0.56418" diaginertia="0.0015639 0.000831884 0.000831876"/>
        <geom class="mech" type="cylinder" size="0.07 0.02"/>
      </body>
      <body name="wheel_LF_Link" pos="0.216347 0.216347 -0.015" quat="0.270599 -0.65328 -0.2706 -0.653282">
        <inertial pos="2.7617e-07 -1.7589e-07 0.014539" quat="0.270598 0.653281 -0.270598 0.653281"
                  mass="0.56418" diaginertia="0.0015639 0.000831884 0.000831876"/>
        <geom class="mech" type="cylinder" size="0.07 0.02"/>
      </body>
      <body name="wheel_RR_Link" pos="-0.216347 -0.211347 -0.015" quat="0.65328 0.270597 -0.653283 0.270598">
        <inertial pos="-2.7619e-07 1.7583e-07 0.014539" quat="0.270598 0.653281 -0.270598 0.653281"
                  mass="0.56418" diaginertia="0.0015639 0.000831884 0.000831876"/>
        <geom class="mech" type="cylinder" size="0.07 0.02"/>
      </body>
      <body name="wheel_LR_Link" pos="-0.216347 0.211347 -0.015" quat="0.65328 -0.270597 -0.653283 -0.270598">
        <inertial pos="0.0019998 -0.0070713 0.014539" quat="0.653281 0.270598 -0.653281 0.270598"
                  mass="0.56418" diaginertia="0.0015639 0.000831884 0.000831876"/>
        <geom class="mech" type="cylinder" size="0.07 0.02"/>
      </body>

      <!-- Torso column: ankle (joint 1), knee (joint 2), hip (joint 3) pitch; waist yaw (joint 4). -->
      <body name="astribot_torso_link_1" pos="0 0 0.12" quat="0.499998 -0.5 0.5 0.500002">
        <inertial pos="-0.15249 0.00021066 -0.0033476" quat="0.488335 0.4894 0.510843 0.510936" mass="7.3766"
                  diaginertia="0.148533 0.14268 0.0286014"/>
        <joint name="astribot_torso_joint_1" class="torso" range="-0.04 1.61"/>
        <geom class="mech" type="cylinder" size="0.075 0.08"/>
        <geom class="shell" type="capsule" size="0.078" fromto="-0.04 0 0 -0.34 0 0"/>
        <geom name="col_lower_leg" class="collision" size="0.09" fromto="-0.04 0 0 -0.34 0 0"/>

        <body name="astribot_torso_link_2" pos="-0.38 0 0">
          <inertial pos="-0.22214 0.028873 0.00059024" quat="0.0851505 0.715372 -0.0840248 0.688427"
                    mass="5.6183" diaginertia="0.0175257 0.0129591 0.00795872"/>
          <joint name="astribot_torso_joint_2" class="torso" range="-2.59 0.06"/>
          <geom class="mech" type="cylinder" size="0.075 0.085"/>
          <!-- The upper leg bulges backwards (+y here), like its centre of mass. -->
          <geom class="shell" type="capsule" size="0.078" fromto="-0.04 0.015 0 -0.35 0.015 0"/>
          <geom name="col_upper_leg" class="collision" size="0.09" fromto="-0.04 0.015 0 -0.35 0.015 0"/>

          <body name="astribot_torso_link_3" pos="-0.39 0 0">
            <inertial pos="-0.017519 0.00059523 0.00025821" quat="0.00834705 0.708024 0.00970003 0.706073"
                      mass="0.49013" diaginertia="0.000380401 0.000365211 0.000222118"/>
            <joint name="astribot_torso_joint_3" class="torso" range="-0.611 2.58"/>
            <!-- Hip housing across the pitch axis: what hands in front of the hips must clear. -->
            <geom class="mech" type="capsule" size="0.075" fromto="0 0 -0.07 0 0 0.07"/>
            <geom name="col_pelvis" class="collision" size="0.085" fromto="0 0 -0.07 0 0 0.07"/>

            <body name="astribot_torso_link_4" quat="0.499998 0.5 -0.500002 -0.5">
              <inertial pos="0.0012784 -5.5993e-05 0.27195" quat="0.996969 0.00493705 -0.0512405 -0.0583368"
                        mass="4.53954" diaginertia="0.0365744 0.0324277 0.0165454"/>
              <joint name="astribot_torso_joint_4" class="torso" range="-1.53 1.53"/>
              <geom class="mech" type="capsule" size="0.08" fromto="0 0 0.03 0 0 0.17"/>
              <geom class="shell" type="ellipsoid" size="0.095 0.11 0.105" pos="0 0 0.27"/>
              <geom class="glow" type="box" size="0.004 0.05 0.006" pos="0.094 0 0.3"/>
              <geom class="shell" type="capsule" size="0.045" fromto="0 -0.085 0.375 0 0.085 0.375"/>
              <geom name="col_abdomen" class="collision" size="0.09" fromto="0 0 0.04 0 0 0.17"/>
              <geom name="col_chest" class="collision" type="box" size="0.1 0.115 0.11" pos="0 0 0.27"/>
              <geom name="col_shoulder_bar" class="collision" size="0.05" fromto="0 -0.085 0.375 0 0.085 0.375"/>

              <body name="astribot_head_link_1" pos="0 0 0.46765">
                <inertial pos="3.191e-05 -0.00038566 -0.0257991" quat="0.710346 -0.0335656 0.0294335 0.702436"
                          mass="0.139106" diaginertia="4.79716e-05 4.56699e-05 3.77084e-05"/>
                <joint name="astribot_head_joint_1" class="head" range="-1.57 1.57"/>
                <geom class="mech" type="capsule" size="0.03" fromto="0 0 -0.04 0 0 0.02"/>
                <geom name="col_neck" class="collision" size="0.035" fromto="0 0 -0.04 0 0 0.02"/>

                <!-- Head frame: x forward, y down, z robot-left; the head sits 0.15 m above the pivot. -->
                <body name="astribot_head_link_2" quat="0.707105 -0.707108 0 0">
                  <inertial pos="0.00705824 -0.144726 -0.00061724" quat="0.696314 0.714797 -0.0643815 -0.00814535"
                            mass="0.970124" diaginertia="0.00559994 0.00544762 0.00147305"/>
                  <joint name="astribot_head_joint_2" class="head" range="-1.22 1.22"/>
                  <camera name="astribot_head" pos="0.09 0 0.08" xyaxes="0 0 -1 0 -1 0" fovy="60"/>
                  <geom class="shell" type="ellipsoid" size="0.095 0.105 0.1" pos="0 -0.15 0"/>
                  <geom class="visor" type="ellipsoid" size="0.04 0.07 0.085" pos="0.065 -0.155 0"/>
                  <geom class="glow" type="sphere" size="0.011" pos="0.096 -0.165 0.035"/>
                  <geom class="glow" type="sphere" size="0.011" pos="0.096 -0.165 -0.035"/>
                  <geom class="glow" type="capsule" size="0.004" fromto="0.1 -0.128 0.02 0.1 -0.128 -0.02"/>
                  <geom name="col_head" class="collision" type="sphere" size="0.11" pos="0 -0.15 0"/>
                  <body name="astribot_head_camera_base_link" pos="0.09 0 0.08" quat="0 0 -1 0"/>
                </body>
              </body>

              <!-- Left arm. link_1/link_2 are the two shoulder joints at one point; link_3 is the upper
                   arm, link_4 the elbow, link_5 the forearm, link_6/link_7 the two-axis wrist. -->
              <body name="astribot_arm_left_link_1" pos="-2.29129e-09 0.150002 0.399354"
                    quat="0.579228 -0.40558 -0.40558 -0.579228">
                <inertial pos="-3.38727e-10 -8.2617e-10 -0.0532426" quat="0.707107 0 0 0.707107" mass="0.209778"
                          diaginertia="0.000323596 0.000323124 7.65561e-05"/>
                <joint name="astribot_arm_left_joint_1" class="arm_shoulder" range="-3.1 3.1"/>
                <!-- Shoulder motor between the chest-side mount and the joint. -->
                <geom class="mech" type="cylinder" size="0.042 0.025" pos="0 0 -0.025"/>
                <geom name="col_left_shoulder_motor" class="collision" size="0.045" fromto="0 0 -0.04 0 0 0"/>
                <body name="astribot_arm_left_link_2" quat="0.707105 0.707108 0 0">
                  <inertial pos="-0.0121217 0.0368181 -0.01357" quat="0.791518 0.59161 0.1486 -0.0376264"
                            mass="0.457087" diaginertia="0.000807391 0.00073487 0.00052421"/>
                  <joint name="astribot_arm_left_joint_2" class="arm_shoulder" range="-1.53 0.46"/>
                  <geom class="shell" type="sphere" size="0.055" pos="0 0.025 0"/>
                  <geom name="col_left_shoulder" class="collision" type="sphere" size="0.06" pos="0 0.025 0"/>
                  <body name="astribot_arm_left_link_3" pos="0 0.05 0" quat="0.499998 0.5 -0.500002 -0.5">
                    <inertial pos="0.011039 0.000213501 0.240357" quat="0.998444 -0.0037731 0.0555468 0.00311159"
                              mass="0.494215" diaginertia="0.00242787 0.00227335 0.000529931"/>
                    <joint name="astribot_arm_left_joint_3" class="arm_shoulder" range="-3.1 3.1"/>
                    <!-- Tapers towards the elbow, which sits 3 cm off the upper-arm axis. -->
                    <geom class="shell" type="capsule" size="0.045" fromto="0 0 0.05 0.015 0 0.25"/>
                    <geom name="col_left_upper_arm" class="collision" size="0.05" fromto="0 0 0.08 0.015 0 0.25"/>
                    <body name="astribot_arm_left_link_4" pos="0.03 0 0.309" quat="0.707105 -0.707108 0 0">
                      <inertial pos="7.03915e-06 -0.0168079 -2.59557e-05" quat="0.499707 0.500293 -0.499963 0.500037"
                                mass="0.0997012" diaginertia="0.000116272 9.25243e-05 6.45973e-05"/>
                      <joint name="astribot_arm_left_joint_4" class="arm_elbow" range="-0.06 2.61"/>
                      <geom class="mech" type="cylinder" size="0.045 0.032"/>
                      <geom name="col_left_elbow" class="collision" type="sphere" size="0.055"/>
                      <body name="astribot_arm_left_link_5" quat="0.707105 0.707108 0 0">
                        <inertial pos="-0.000298311 -6.59706e-05 0.195471" quat="0.999978 -0.00282806 0.00595135 0.000919051"
                                  mass="0.294855" diaginertia="0.000598295 0.000503604 0.00018486"/>
                        <joint name="astribot_arm_left_joint_5" class="arm_elbow" range="-2.56 2.56"/>
                        <geom class="shell" type="capsule" size="0.04" fromto="0 0 0.05 0 0 0.235"/>
                        <geom name="col_left_forearm" class="collision" size="0.045" fromto="0 0 0.07 0 0 0.225"/>
                        <body name="astribot_arm_left_link_6" pos="0 0 0.277" quat="0.707105 -0.707108 0 0">
                          <inertial pos="-1.38286e-05 -2.85328e-08 -1.00704e-08" quat="0.500001 0.499999 0.499999 0.500001"
                                    mass="0.0256707" diaginertia="1.67925e-05 1.38505e-05 6.16131e-06"/>
                          <joint name="astribot_arm_left_joint_6" class="arm_wrist" range="-0.76 0.76"/>
                          <body name="astribot_arm_left_link_7" quat="0.707105 0 0.707108 0">
                            <inertial pos="0.000159114 -0.00122462 0.0544212" quat="0.996987 -0.0775686 -0.000749819 0.000654519"
                                      mass="0.738617" diaginertia="0.00194624 0.00124628 0.000900314"/>
                            <joint name="astribot_arm_left_joint_7" class="arm_wrist" range="-1.53 1.53"/>
                            <site name="arm_left_tool" pos="0 -0.15 0"/>
                            <site name="force_torque_sensor_left"/>
                            <geom class="mech" type="sphere" size="0.04"/>
                            <geom class="mech" type="cylinder" size="0.038 0.02" pos="0 -0.03 0" euler="1.5707963 0 0"/>
                            <geom name="col_left_wrist" class="collision" size="0.045" fromto="0 0 0 0 -0.04 0"/>
                            <body name="astribot_arm_left_tool_link" pos="0 -0.048 0" euler="1.5707963 0 0">
                              <camera name="astribot_arm_left_effector" pos="0 0.16 -0.05" euler="0.5 3.14159 0" fovy="60"/>
                              <body name="astribot_gripper_left_base">
                                <inertial pos="0 0 0.04" quat="0 0 0 1" mass="0.4" diaginertia="0.001 0.001 0.001"/>
                                <geom class="mech" type="capsule" size="0.038" fromto="-0.03 0 0.042 0.03 0 0.042"/>
                                <!-- Upstream's only base geom is the small palm pad; the capsule encloses the hand. -->
                                <geom name="col_left_hand" class="collision" size="0.045" fromto="-0.03 0 0.045 0.03 0 0.045"/>
                                <geom name="col_left_palm" class="palm"/>
                                <body name="astribot_gripper_left_Link_L1" pos="0.0145 0 0.0511">
                                  <inertial pos="0.0238640864176058 9.47687900128855e-11 0.0229075443586898" quat="0 0 0 1"
                                            mass="0.03" diaginertia="0.001 0.001 0.001"/>
                                  <joint name="astribot_gripper_left_joint_L1" class="gripper" axis="0 -1 0" range="0 0.93"
                                         damping="5"/>
                                  <geom class="mech" type="capsule" size="0.006" fromto="0 0 0 0.04125 0 0.03638"/>
                                  <body name="astribot_gripper_left_Link_L11" pos="0.04125 0 0.036379080527138">
                                    <inertial pos="0.00580213800883545 -8.25165165516798e-05 0.0308700387872592" quat="0 0 0 1"
                                              mass="0.067" diaginertia="0.001 0.001 0.001"/>
                                    <joint name="astribot_gripper_left_joint_L11" class="gripper" axis="0 1 0" range="0 1"/>
                                    <geom class="shell" type="box" size="0.005 0.0135 0.03" pos="-0.003 0 0.036"/>
                                    <geom name="col_left_finger_l" class="finger" pos="-0.003 0 0.036"/>
                                  </body>
                                </body>
                                <body name="astribot_gripper_left_Link_L2" pos="0.0325 0 0.0511">
                                  <inertial pos="0.0140847588556024 1.38103934263007e-10 0.0136360450679544" quat="0 0 0 1"
                                            mass="0.03" diaginertia="0.001 0.001 0.001"/>
                                  <joint name="astribot_gripper_left_joint_L2" class="gripper" axis="0 1 0" range="-1 0"/>
                                </body>
                                <body name="astribot_gripper_left_Link_R1" pos="-0.0145 0 0.0511">
                                  <inertial pos="-0.0238640864176057 -9.47685797632123e-11 0.0229075443586915" quat="0 0 0 1"
                                            mass="0.03" diaginertia="0.001 0.001 0.001"/>
                                  <joint name="astribot_gripper_left_joint_R1" class="gripper" axis="0 1 0" range="0 0.93"
                                         damping="5"/>
                                  <geom class="mech" type="capsule" size="0.006" fromto="0 0 0 -0.04125 0 0.03638"/>
                                  <body name="astribot_gripper_left_Link_R11" pos="-0.04125 0 0.0363790805271382" euler="0 0.03 0">
                                    <inertial pos="-0.00580213800888738 8.25165165509265e-05 0.030870038787216" quat="0 0 0 1"
                                              mass="0.067" diaginertia="0.001 0.001 0.001"/>
                                    <joint name="astribot_gripper_left_joint_R11" class="gripper" axis="0 1 0" range="-1 0"/>
                                    <geom class="shell" type="box" size="0.005 0.0135 0.03" pos="0.003 0 0.036"/>
                                    <geom name="col_left_finger_r" class="finger" pos="0.003 0 0.036" friction="0.7"/>
                                  </body>
                                </body>
                                <body name="astribot_gripper_left_Link_R2" pos="-0.0325 0 0.0511">
                                  <inertial pos="-0.0140847588556023 -1.38096956128494e-10 0.0136360450679544" quat="0 0 0 1"
                                            mass="0.03" diaginertia="0.001 0.001 0.001"/>
                                  <joint name="astribot_gripper_left_joint_R2" class="gripper" axis="0 1 0" range="0 1"/>
                                </body>
                              </body>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>

              <!-- Right arm: mirror of the left. -->
              <body name="astribot_arm_right_link_1" pos="-2.29129e-09 -0.150002 0.399354"
                    quat="0.579228 0.40558 -0.40558 0.579228">
                <inertial pos="-3.38727e-10 -8.2617e-10 -0.0532426" quat="0.707107 0 0 0.707107" mass="0.209778"
                          diaginertia="0.000323596 0.000323124 7.65561e-05"/>
                <joint name="astribot_arm_right_joint_1" class="arm_shoulder" range="-3.1 3.1"/>
                <geom class="mech" type="cylinder" size="0.042 0.025" pos="0 0 -0.025"/>
                <geom name="col_right_shoulder_motor" class="collision" size="0.045" fromto="0 0 -0.04 0 0 0"/>
                <body name="astribot_arm_right_link_2" quat="0.707105 0.707108 0 0">
                  <inertial pos="-0.0121217 0.0368181 -0.01357" quat="0.791518 0.59161 0.1486 -0.0376264"
                            mass="0.457087" diaginertia="0.000807391 0.00073487 0.00052421"/>
                  <joint name="astribot_arm_right_joint_2" class="arm_shoulder" range="-1.53 0.46"/>
                  <geom class="shell" type="sphere" size="0.055" pos="0 0.025 0"/>
                  <geom name="col_right_shoulder" class="collision" type="sphere" size="0.06" pos="0 0.025 0"/>
                  <body name="astribot_arm_right_link_3" pos="0 0.05 0" quat="0.499998 0.5 -0.500002 -0.5">
                    <inertial pos="0.011039 0.000213501 0.240357" quat="0.998444 -0.0037731 0.0555468 0.00311159"
                              mass="0.494215" diaginertia="0.00242787 0.00227335 0.000529931"/>
                    <joint name="astribot_arm_right_joint_3" class="arm_shoulder" range="-3.1 3.1"/>
                    <geom class="shell" type="capsule" size="0.045" fromto="0 0 0.05 0.015 0 0.25"/>
                    <geom name="col_right_upper_arm" class="collision" size="0.05" fromto="0 0 0.08 0.015 0 0.25"/>
                    <body name="astribot_arm_right_link_4" pos="0.03 0 0.309" quat="0.707105 -0.707108 0 0">
                      <inertial pos="7.03915e-06 -0.0168079 -2.59557e-05" quat="0.499707 0.500293 -0.499963 0.500037"
                                mass="0.0997012" diaginertia="0.000116272 9.25243e-05 6.45973e-05"/>
                      <joint name="astribot_arm_right_joint_4" class="arm_elbow" range="-0.06 2.61"/>
                      <geom class="mech" type="cylinder" size="0.045 0.032"/>
                      <geom name="col_right_elbow" class="collision" type="sphere" size="0.055"/>
                      <body name="astribot_arm_right_link_5" quat="0.707105 0.707108 0 0">
                        <inertial pos="-0.000298311 -6.59706e-05 0.195471" quat="0.999978 -0.00282806 0.00595135 0.000919051"
                                  mass="0.294855" diaginertia="0.000598295 0.000503604 0.00018486"/>
                        <joint name="astribot_arm_right_joint_5" class="arm_elbow" range="-2.56 2.56"/>
                        <geom class="shell" type="capsule" size="0.04" fromto="0 0 0.05 0 0 0.235"/>
                        <geom name="col_right_forearm" class="collision" size="0.045" fromto="0 0 0.07 0 0 0.225"/>
                        <body name="astribot_arm_right_link_6" pos="0 0 0.277" quat="0.707105 -0.707108 0 0">
                          <inertial pos="-1.38286e-05 -2.85328e-08 -1.00704e-08" quat="0.500001 0.499999 0.499999 0.500001"
                                    mass="0.0256707" diaginertia="1.67925e-05 1.38505e-05 6.16131e-06"/>
                          <joint name="astribot_arm_right_joint_6" class="arm_wrist" range="-0.76 0.76"/>
                          <body name="astribot_arm_right_link_7" quat="0.707105 0 0.707108 0">
                            <inertial pos="0.000159114 -0.00122462 0.0544212" quat="0.996987 -0.0775686 -0.000749819 0.000654519"
                                      mass="0.738617" diaginertia="0.00194624 0.00124628 0.000900314"/>
                            <joint name="astribot_arm_right_joint_7" class="arm_wrist" range="-1.53 1.53"/>
                            <site name="arm_right_tool" pos="0 -0.15 0"/>
                            <site name="force_torque_sensor_right"/>
                            <geom class="mech" type="sphere" size="0.04"/>
                            <geom class="mech" type="cylinder" size="0.038 0.02" pos="0 -0.03 0" euler="1.5707963 0 0"/>
                            <geom name="col_right_wrist" class="collision" size="0.045" fromto="0 0 0 0 -0.04 0"/>
                            <body name="astribot_arm_right_tool_link" pos="0 -0.048 0" euler="1.5707963 0 0">
                              <camera name="astribot_arm_right_effector" pos="0 0.16 -0.05" euler="0.5 3.14159 0" fovy="60"/>
                              <body name="astribot_gripper_right_base">
                                <inertial pos="0 0 0.04" quat="0 0 0 1" mass="0.4" diaginertia="0.001 0.001 0.001"/>
                                <geom class="mech" type="capsule" size="0.038" fromto="-0.03 0 0.042 0.03 0 0.042"/>
                                <geom name="col_right_hand" class="collision" size="0.045" fromto="-0.03 0 0.045 0.03 0 0.045"/>
                                <geom name="col_right_palm" class="palm"/>
                                <body name="astribot_gripper_right_Link_L1" pos="0.0145 0 0.0511">
                                  <inertial pos="0.0238640864176058 9.47687900128855e-11 0.0229075443586898" quat="0 0 0 1"
                                            mass="0.03" diaginertia="0.001 0.001 0.001"/>
                                  <joint name="astribot_gripper_right_joint_L1" class="gripper" axis="0 -1 0" range="0 0.93"
                                         damping="5"/>
                                  <geom class="mech" type="capsule" size="0.006" fromto="0 0 0 0.04125 0 0.03638"/>
                                  <body name="astribot_gripper_right_Link_L11" pos="0.04125 0 0.036379080527138">
                                    <inertial pos="0.00580213800883545 -8.25165165516798e-05 0.0308700387872592" quat="0 0 0 1"
                                              mass="0.067" diaginertia="0.001 0.001 0.001"/>
                                    <joint name="astribot_gripper_right_joint_L11" class="gripper" axis="0 1 0" range="0 1"/>
                                    <geom class="shell" type="box" size="0.005 0.0135 0.03" pos="-0.003 0 0.036"/>
                                    <geom name="col_right_finger_l" class="finger" pos="-0.003 0 0.036"/>
                                  </body>
                                </body>
                                <body name="astribot_gripper_right_Link_L2" pos="0.0325 0 0.0511">
                                  <inertial pos="0.0140847588556024 1.38103934263007e-10 0.0136360450679544" quat="0 0 0 1"
                                            mass="0.03" diaginertia="0.001 0.001 0.001"/>
                                  <joint name="astribot_gripper_right_joint_L2" class="gripper" axis="0 1 0" range="-1 0"/>
                                </body>
                                <body name="astribot_gripper_right_Link_R1" pos="-0.0145 0 0.0511">
                                  <inertial pos="-0.0238640864176057 -9.47685797632123e-11 0.0229075443586915" quat="0 0 0 1"
                                            mass="0.03" diaginertia="0.001 0.001 0.001"/>
                                  <joint name="astribot_gripper_right_joint_R1" class="gripper" axis="0 1 0" range="0 0.93"
                                         damping="5"/>
                                  <geom class="mech" type="capsule" size="0.006" fromto="0 0 0 -0.04125 0 0.03638"/>
                                  <body name="astribot_gripper_right_Link_R11" pos="-0.04125 0 0.0363790805271382" euler="0 0.03 0">
                                    <inertial pos="-0.00580213800888738 8.25165165509265e-05 0.030870038787216" quat="0 0 0 1"
                                              mass="0.067" diaginertia="0.001 0.001 0.001"/>
                                    <joint name="astribot_gripper_right_joint_R11" class="gripper" axis="0 1 0" range="-1 0"/>
                                    <geom class="shell" type="box" size="0.005 0.0135 0.03" pos="0.003 0 0.036"/>
                                    <geom name="col_right_finger_r" class="finger" pos="0.003 0 0.036" friction="0.7"/>
                                  </body>
                                </body>
                                <body name="astribot_gripper_right_Link_R2" pos="-0.0325 0 0.0511">
                                  <inertial pos="-0.0140847588556023 -1.38096956128494e-10 0.0136360450679544" quat="0 0 0 1"
                                            mass="0.03" diaginertia="0.001 0.001 0.001"/>
                                  <joint name="astribot_gripper_right_joint_R2" class="gripper" axis="0 1 0" range="0 1"/>
                                </body>
                              </body>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <!-- Gripper opening: mean of the two driven finger joints (they are equal under the couplings). -->
    <fixed name="gripper_left_split">
      <joint joint="astribot_gripper_left_joint_R1" coef="0.5"/>
      <joint joint="astribot_gripper_left_joint_L1" coef="0.5"/>
    </fixed>
    <fixed name="gripper_right_split">
      <joint joint="astribot_gripper_right_joint_R1" coef="0.5"/>
      <joint joint="astribot_gripper_right_joint_L1" coef="0.5"/>
    </fixed>
  </tendon>

  <equality>
    <!-- Parallel-linkage couplings as upstream: R1 = L1 = L11 = R2 = -L2 = -R11. -->
    <joint joint1="astribot_gripper_left_joint_R1" joint2="astribot_gripper_left_joint_L1"
           solimp="0.95 0.99 0.001" solref="0.005 1"/>
    <joint joint1="astribot_gripper_left_joint_R1" joint2="astribot_gripper_left_joint_R2"
           solimp="0.95 0.99 0.001" solref="0.005 1"/>
    <joint joint1="astribot_gripper_left_joint_R1" joint2="astribot_gripper_left_joint_R11" polycoef="0 -1 0 0 0"/>
    <joint joint1="astribot_gripper_left_joint_L1" joint2="astribot_gripper_left_joint_L2" polycoef="0 -1 0 0 0"
           solimp="0.95 0.99 0.001" solref="0.005 1"/>
    <joint joint1="astribot_gripper_left_joint_L1" joint2="astribot_gripper_left_joint_L11" polycoef="0 1 0 0 0"/>
    <joint joint1="astribot_gripper_right_joint_R1" joint2="astribot_gripper_right_joint_L1"
           solimp="0.95 0.99 0.001" solref="0.005 1"/>
    <joint joint1="astribot_gripper_right_joint_R1" joint2="astribot_gripper_right_joint_R2"
           solimp="0.95 0.99 0.001" solref="0.005 1"/>
    <joint joint1="astribot_gripper_right_joint_R1" joint2="astribot_gripper_right_joint_R11" polycoef="0 -1 0 0 0"/>
    <joint joint1="astribot_gripper_right_joint_L1" joint2="astribot_gripper_right_joint_L2" polycoef="0 -1 0 0 0"
           solimp="0.95 0.99 0.001" solref="0.005 1"/>
    <joint joint1="astribot_gripper_right_joint_L1" joint2="astribot_gripper_right_joint_L11" polycoef="0 1 0 0 0"/>
  </equality>

  <contact>
    <!-- Inside each gripper, as upstream: the linkage bars overlap the base and each other. -->
    <exclude body1="astribot_gripper_left_base" body2="astribot_gripper_left_Link_L1"/>
    <exclude body1="astribot_gripper_left_base" body2="astribot_gripper_left_Link_L2"/>
    <exclude body1="astribot_gripper_left_Link_L1" body2="astribot_gripper_left_Link_L2"/>
    <exclude body1="astribot_gripper_left_Link_L1" body2="astribot_gripper_left_Link_L11"/>
    <exclude body1="astribot_gripper_left_Link_L2" body2="astribot_gripper_left_Link_L11"/>
    <exclude body1="astribot_gripper_left_base" body2="astribot_gripper_left_Link_R1"/>
    <exclude body1="astribot_gripper_left_base" body2="astribot_gripper_left_Link_R2"/>
    <exclude body1="astribot_gripper_left_Link_R1" body2="astribot_gripper_left_Link_R2"/>
    <exclude body1="astribot_gripper_left_Link_R1" body2="astribot_gripper_left_Link_R11"/>
    <exclude body1="astribot_gripper_left_Link_R2" body2="astribot_gripper_left_Link_R11"/>
    <exclude body1="astribot_gripper_right_base" body2="astribot_gripper_right_Link_L1"/>
    <exclude body1="astribot_gripper_right_base" body2="astribot_gripper_right_Link_L2"/>
    <exclude body1="astribot_gripper_right_Link_L1" body2="astribot_gripper_right_Link_L2"/>
    <exclude body1="astribot_gripper_right_Link_L1" body2="astribot_gripper_right_Link_L11"/>
    <exclude body1="astribot_gripper_right_Link_L2" body2="astribot_gripper_right_Link_L11"/>
    <exclude body1="astribot_gripper_right_base" body2="astribot_gripper_right_Link_R1"/>
    <exclude body1="astribot_gripper_right_base" body2="astribot_gripper_right_Link_R2"/>
    <exclude body1="astribot_gripper_right_Link_R1" body2="astribot_gripper_right_Link_R2"/>
    <exclude body1="astribot_gripper_right_Link_R1" body2="astribot_gripper_right_Link_R11"/>
    <exclude body1="astribot_gripper_right_Link_R2" body2="astribot_gripper_right_Link_R11"/>
    <!-- Our hand capsule, unlike upstream's palm pad, reaches the finger roots. -->
    <exclude body1="astribot_gripper_left_base" body2="astribot_gripper_left_Link_L11"/>
    <exclude body1="astribot_gripper_left_base" body2="astribot_gripper_left_Link_R11"/>
    <exclude body1="astribot_gripper_right_base" body2="astribot_gripper_right_Link_L11"/>
    <exclude body1="astribot_gripper_right_base" body2="astribot_gripper_right_Link_R11"/>

    <!-- Neighbours MuJoCo's parent-child filter misses: the chassis is welded to the world (which
         disables that filter), and zero-length bodies (torso_link_3, head_link_1, arm link_2/4/6) put
         one body between links whose hulls meet at the shared joint. -->
    <exclude body1="chassis_base" body2="astribot_torso_link_1"/>
    <exclude body1="astribot_torso_link_2" body2="astribot_torso_link_4"/>
    <exclude body1="astribot_torso_link_4" body2="astribot_head_link_2"/>
    <exclude body1="astribot_torso_link_4" body2="astribot_arm_left_link_2"/>
    <exclude body1="astribot_arm_left_link_1" body2="astribot_arm_left_link_3"/>
    <exclude body1="astribot_arm_left_link_3" body2="astribot_arm_left_link_5"/>
    <exclude body1="astribot_arm_left_link_5" body2="astribot_arm_left_link_7"/>
    <exclude body1="astribot_torso_link_4" body2="astribot_arm_right_link_2"/>
    <exclude body1="astribot_arm_right_link_1" body2="astribot_arm_right_link_3"/>
    <exclude body1="astribot_arm_right_link_3" body2="astribot_arm_right_link_5"/>
    <exclude body1="astribot_arm_right_link_5" body2="astribot_arm_right_link_7"/>
  </contact>

  <actuator>
    <position name="astribot_torso_joint_1" class="torso" joint="astribot_torso_joint_1"/>
    <position name="astribot_torso_joint_2" class="torso" joint="astribot_torso_joint_2"/>
    <position name="astribot_torso_joint_3" class="torso" joint="astribot_torso_joint_3"/>
    <position name="astribot_torso_joint_4" class="torso" joint="astribot_torso_joint_4"/>
    <position name="astribot_head_joint_1" class="head" joint="astribot_head_joint_1"/>
    <position name="astribot_head_joint_2" class="head" joint="astribot_head_joint_2"/>
    <position name="astribot_arm_left_joint_1" class="arm_shoulder" joint="astribot_arm_left_joint_1"/>
    <position name="astribot_arm_left_joint_2" class="arm_shoulder" joint="astribot_arm_left_joint_2"/>
    <position name="astribot_arm_left_joint_3" class="arm_shoulder" joint="astribot_arm_left_joint_3"/>
    <position name="astribot_arm_left_joint_4" class="arm_elbow" joint="astribot_arm_left_joint_4"/>
    <position name="astribot_arm_left_joint_5" class="arm_elbow" joint="astribot_arm_left_joint_5"/>
    <position name="astribot_arm_left_joint_6" class="arm_wrist" joint="astribot_arm_left_joint_6"/>
    <position name="astribot_arm_left_joint_7" class="arm_wrist" joint="astribot_arm_left_joint_7"/>
    <position name="astribot_gripper_left_joint_L1" class="gripper" tendon="gripper_left_split"/>
    <position name="astribot_arm_right_joint_1" class="arm_shoulder" joint="astribot_arm_right_joint_1"/>
    <position name="astribot_arm_right_joint_2" class="arm_shoulder" joint="astribot_arm_right_joint_2"/>
    <position name="astribot_arm_right_joint_3" class="arm_shoulder" joint="astribot_arm_right_joint_3"/>
    <position name="astribot_arm_right_joint_4" class="arm_elbow" joint="astribot_arm_right_joint_4"/>
    <position name="astribot_arm_right_joint_5" class="arm_elbow" joint="astribot_arm_right_joint_5"/>
    <position name="astribot_arm_right_joint_6" class="arm_wrist" joint="astribot_arm_right_joint_6"/>
    <position name="astribot_arm_right_joint_7" class="arm_wrist" joint="astribot_arm_right_joint_7"/>
    <position name="astribot_gripper_right_joint_L1" class="gripper" tendon="gripper_right_split"/>
  </actuator>

  <sensor>
    <gyro name="astribot_chassis_base_imu_gyro" site="astribot_chassis_imu_site"/>
    <accelerometer name="astribot_chassis_base_imu_acc" site="astribot_chassis_imu_site"/>
    <force name="astribot_arm_left_force_sensor" site="force_torque_sensor_left"/>
    <torque name="astribot_arm_left_torque_sensor" site="force_torque_sensor_left"/>
    <force name="astribot_arm_right_force_sensor" site="force_torque_sensor_right"/>
    <torque name="astribot_arm_right_torque_sensor" site="force_torque_sensor_right"/>
    <tendonpos name="gripper_left_tendon_length" tendon="gripper_left_split"/>
    <tendonpos name="gripper_right_tendon_length" tendon="gripper_right_split"/>
  </sensor>
</mujoco>
