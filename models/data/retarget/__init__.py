"""Human motion capture (BVH) to S1 joint trajectories, in the manner of GMR: scaled landmarks, then mink IK.

Per take:

1. The BVH is resampled to 30 fps and put in the robot convention (metres, x forward, y left, z up).
2. The human's *body frame* per frame: origin at the pelvis joint, yaw = the heading of the hip joints
   smoothed over ``heading_window_s`` (weight shifts do not swing the robot, a subject turning around
   still faces forward). Chest and head rotations are taken relative to the skeleton's bind pose, which
   stands upright facing forward in BEAT and CMU files.
3. Targets on the S1, whose chassis is fixed: the torso base (``astribot_torso_link_4``, at the hip
   pitch axis) stays at home and turns like the human chest; the head turns like the human head. Each
   arm hangs from the S1's own shoulder, moved by that torso rotation: elbow, wrist and hand targets add
   the human's shoulder→elbow, elbow→wrist and wrist→hand vectors, each scaled by the ratio of the S1's
   link length (measured by FK at home) to the human's bone length (first frame). Directions are the
   person's, lengths the robot's.
4. mink per frame, warm-started from the previous frame: FrameTasks (torso pose, head orientation,
   elbow / wrist / hand positions), a small PostureTask towards home, ConfigurationLimit, VelocityLimit
   and the bridge's collision limit, over ``ik_iterations`` solves of dt / n each, so a frame moves at
   most ``velocity_scale × limit × dt``. The first frame is iterated longer: the clip starts at the
   person's first pose, reached from home under the same limits.
5. Every frame is verified with the exact self-collision distance; frames below the clearance are counted.

Modules: ``skeleton`` (which BVH joints are the landmarks), ``human`` (the body frame, step 2), ``retargeter``
(targets and IK, steps 3-5), ``take`` (a BVH and its speech to a ``mira-motion/1`` clip), ``preview`` (the
contact sheet). Import from those modules.
"""
