<!--
  ROBOTIS OP3 humanoid for MuJoCo 3.17 (standard MJCF; opens unchanged in MuJoCo's viewer).
  Written by the project from the shared data sheet "ROBOTIS OP3: data sheet for a second
  biped" (op3.md), with primitive shapes only.

  Source of every number (op3.md):
    kinematics    "Kinematic tree": every body offset as printed, right side mirrored
    masses, CoM   "Masses and inertias": mass, centre of mass and principal inertia of
                  every body as printed (principal axes taken along the body frame)
    servos        "Servos": kp 21.1 N m/rad, damping 1.084 N m s/rad (the servo's kd),
                  armature 0.045 kg m^2, friction loss 0.03 N m, torque limit 5 N m
    soles         "Feet": two boxes per foot, as printed, in the ankle frame below
  Choices of ours, where the data sheet is silent:
    joint axes    every leg joint turns about +x (roll), +y (pitch) or +z (yaw) on both
                  legs, as the NAO's do: a positive angle means the same motion on either
                  leg. The data sheet's l_hip_yaw (0 0 -1), l_hip_roll (-1 0 0),
                  l_ank_pitch (0 -1 0) and the right leg's flipped pitch axes are turned
                  round; an angle of the data sheet's model is ours times the sign of its
                  axis. Head and arm joints keep the data sheet's axes.
    joint ranges  the data sheet gives +-pi for every joint; the ranges below keep the
                  limbs from passing through each other or the torso (robots/op3/op3.toml
                  gives the reason per joint).
    shapes        boxes, capsules and a sphere placed over each body's centre of mass,
                  sized to the robot's published height (0.51 m): they carry no mass
                  (the masses are the inertials) and serve contact and drawing.
    force sensors four sites under each sole, 10.6 cm x 5.3 cm apart, centred 3 mm
                  outward of the ankle (the OP3 has none: a stand-in for the NAO's
                  FSRs); a force sensor's load is the sole's contact force split over
                  them, as on the NAO.
    sonars, IMU   two chest sites with the NAO's sonar beams (the OP3 has no sonar: a
                  stand-in, so that the paper's level-2 state exists) and the IMU at the
                  torso's centre, axes along the torso frame.
    servo filter  none: the data sheet's servo is a PD loop on the command (kp, and the
                  joint damping as kd), unlike the NAO model's filtered command.
    ankle frame   each *_ank_roll_link frame sits where the ankle's pitch and roll axes
                  cross, 0.0241 m ahead of the data sheet's origin along its own roll
                  axis (which changes nothing physical); its contents are shifted back by
                  as much. The force sensors, odometry and the walking engine's feet are
                  then that point, as the NAO's ankle frame is.
  Frames: every body frame is parallel to the torso frame at the zero pose (x forward,
  y left, z up). Units: m, kg, kg m^2, rad.
  Geom groups: 0 obstacles the sonars see (the wall), 1 the robot, 2 the floor.
  Collision: soles collide with the world and with each other; limbs collide with the
  world only (no self-collision of the limbs).
-->
<mujoco model="robotis_op3">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" iterations="30" ls_iterations="10">
    <flag warmstart="enable"/>
  </option>
  <size memory="2M"/>

  <default>
    <joint type="hinge" damping="1.084" armature="0.045" frictionloss="0.03"/>
    <geom group="1" contype="2" conaffinity="1" condim="3" friction="0.9 0.005 0.0001" rgba="0.25 0.25 0.28 1"/>
    <position kp="21.1" forcerange="-5 5" inheritrange="1"/>
    <default class="shell">
      <geom rgba="0.92 0.92 0.95 1"/>
    </default>
    <default class="sole">
      <geom type="box" contype="4" conaffinity="5" condim="3" friction="1.0 0.005 0.0001" rgba="0.3 0.3 0.35 1"/>
    </default>
    <default class="fsr">
      <site type="sphere" size="0.003" rgba="1 0.2 0.2 1"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" group="2" type="plane" size="10 10 0.1" contype="1" conaffinity="1" friction="1.0 0.005 0.0001" rgba="0.6 0.65 0.6 1"/>
    <!-- The obstacle the sonars measure against; placed at run time (mocap body). -->
    <body name="wall" mocap="true" pos="0.6 0 0.3">
      <geom name="wall" group="0" type="box" size="0.01 1.5 0.3" contype="1" conaffinity="1" rgba="0.7 0.6 0.5 1"/>
    </body>

    <body name="body_link" pos="0 0 0.28">
      <freejoint name="root"/>
      <inertial pos="-0.01501 0.00013 0.06582" mass="1.34928" diaginertia="0.00341 0.00317 0.00297"/>
      <geom name="torso" type="box" class="shell" pos="-0.015 0 0.07" size="0.045 0.052 0.062"/>
      <geom name="pelvis" type="box" pos="-0.005 0 0.002" size="0.035 0.05 0.012"/>
      <site name="imu" pos="-0.01 0 0.06" size="0.005"/>
      <site name="SonarLeft" pos="0.03 0.03 0.09" euler="0 0 0.3927" size="0.005"/>
      <site name="SonarRight" pos="0.03 -0.03 0.09" euler="0 0 -0.3927" size="0.005"/>

      <body name="head_pan_link" pos="-0.001 0 0.1365">
        <joint name="head_pan" axis="0 0 1" range="-1.5708 1.5708"/>
        <inertial pos="0.00233 0 0.00823" mass="0.01176" diaginertia="4.2e-6 3.6e-6 1.7e-6"/>
        <geom name="neck" type="cylinder" pos="0 0 0.01" size="0.012 0.012"/>
        <body name="head_tilt_link" pos="0.01 0.019 0.0285">
          <joint name="head_tilt" axis="0 -1 0" range="-0.8 0.8"/>
          <inertial pos="0.0023 -0.01863 0.0277" mass="0.13631" diaginertia="1.07e-4 8.7e-5 4.4e-5"/>
          <geom name="head" type="sphere" class="shell" pos="0.0 -0.019 0.035" size="0.048"/>
        </body>
      </body>

      <body name="l_sho_pitch_link" pos="-0.001 0.06 0.111">
        <joint name="l_sho_pitch" axis="0 1 0" range="-3.1416 3.1416"/>
        <inertial pos="0 0.00823 -0.00233" mass="0.01176" diaginertia="4.2e-6 3.6e-6 1.7e-6"/>
        <body name="l_sho_roll_link" pos="0.019 0.0285 -0.01">
          <joint name="l_sho_roll" axis="-1 0 0" range="-1.6 1.5"/>
          <inertial pos="-0.01844 0.04514 0.00028" mass="0.17758" diaginertia="2.35e-4 2.28e-4 3.0e-5"/>
          <geom name="l_upper_arm" type="capsule" class="shell" fromto="-0.0185 0.012 0 -0.0185 0.08 0" size="0.018"/>
          <body name="l_el_link" pos="0 0.0904 -0.0001">
            <joint name="l_el" axis="1 0 0" range="-0.3 1.6"/>
            <inertial pos="-0.019 0.07033 0.0038" mass="0.04127" diaginertia="6.9e-5 6.2e-5 1.2e-5"/>
            <geom name="l_forearm" type="capsule" class="shell" fromto="-0.019 0.01 0.002 -0.019 0.115 0.004" size="0.016"/>
          </body>
        </body>
      </body>

      <body name="r_sho_pitch_link" pos="-0.001 -0.06 0.111">
        <joint name="r_sho_pitch" axis="0 -1 0" range="-3.1416 3.1416"/>
        <inertial pos="0 -0.00823 -0.00233" mass="0.01176" diaginertia="4.2e-6 3.6e-6 1.7e-6"/>
        <body name="r_sho_roll_link" pos="0.019 -0.0285 -0.01">
          <joint name="r_sho_roll" axis="-1 0 0" range="-1.5 1.6"/>
          <inertial pos="-0.01844 -0.04514 0.00028" mass="0.17758" diaginertia="2.35e-4 2.28e-4 3.0e-5"/>
          <geom name="r_upper_arm" type="capsule" class="shell" fromto="-0.0185 -0.012 0 -0.0185 -0.08 0" size="0.018"/>
          <body name="r_el_link" pos="0 -0.0904 -0.0001">
            <joint name="r_el" axis="1 0 0" range="-1.6 0.3"/>
            <inertial pos="-0.019 -0.07033 0.0038" mass="0.04127" diaginertia="6.9e-5 6.2e-5 1.2e-5"/>
            <geom name="r_forearm" type="capsule" class="shell" fromto="-0.019 -0.01 0.002 -0.019 -0.115 0.004" size="0.016"/>
          </body>
        </body>
      </body>

      <body name="l_hip_yaw_link" pos="0 0.035 0">
        <joint name="l_hip_yaw" axis="0 0 1" range="-0.7854 0.7854"/>
        <inertial pos="-0.00157 0 -0.00774" mass="0.01181" diaginertia="4.3e-6 4.1e-6 1.5e-6"/>
        <body name="l_hip_roll_link" pos="-0.024 0 -0.0285">
          <joint name="l_hip_roll" axis="1 0 0" range="-0.35 0.8"/>
          <inertial pos="0.00388 0.00028 -0.01214" mass="0.17886" diaginertia="1.25e-4 1.09e-4 4.7e-5"/>
          <geom name="l_hip_servo" type="box" pos="0.012 0 -0.005" size="0.03 0.018 0.017"/>
          <body name="l_hip_pitch_link" pos="0.0241 0.019 0">
            <joint name="l_hip_pitch" axis="0 1 0" range="-1.6 0.6"/>
            <inertial pos="0.00059 -0.01901 -0.08408" mass="0.11543" diaginertia="1.05e-4 9.6e-5 2.5e-5"/>
            <geom name="l_thigh" type="capsule" class="shell" fromto="0 -0.019 -0.02 0 -0.019 -0.09" size="0.02"/>
            <body name="l_knee_link" pos="0 0 -0.11015">
              <joint name="l_knee" axis="0 1 0" range="-0.05 2.3"/>
              <inertial pos="0 -0.02151 -0.055" mass="0.04015" diaginertia="3.7e-5 2.8e-5 1.5e-5"/>
              <geom name="l_shank" type="capsule" class="shell" fromto="0 -0.019 -0.015 0 -0.019 -0.085" size="0.019"/>
              <body name="l_ank_pitch_link" pos="0 0 -0.11">
                <joint name="l_ank_pitch" axis="0 1 0" range="-1.2 1.0"/>
                <inertial pos="-0.02022 -0.01872 0.01214" mass="0.17886" diaginertia="1.25e-4 1.09e-4 4.7e-5"/>
                <geom name="l_ankle_servo" type="box" pos="-0.012 -0.019 0.005" size="0.03 0.018 0.017"/>
                <body name="l_ank_roll_link" pos="0 -0.019 0">
                  <joint name="l_ank_roll" axis="1 0 0" range="-0.6 0.6"/>
                  <inertial pos="-0.00037 0.01037 -0.0276" mass="0.06934" diaginertia="1.16e-4 7.9e-5 4.0e-5"/>
                  <geom name="l_sole" class="sole" pos="-0.0001 0.013 -0.0265" size="0.0635 0.028 0.004"/>
                  <geom name="l_sole_wide" class="sole" pos="-0.0001 0.0125 -0.0265" size="0.057 0.039 0.004"/>
                  <site name="l_fsr_fl" class="fsr" pos="0.0529 0.0295 -0.0303"/>
                  <site name="l_fsr_fr" class="fsr" pos="0.0529 -0.0235 -0.0303"/>
                  <site name="l_fsr_rl" class="fsr" pos="-0.0531 0.0295 -0.0303"/>
                  <site name="l_fsr_rr" class="fsr" pos="-0.0531 -0.0235 -0.0303"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="r_hip_yaw_link" pos="0 -0.035 0">
        <joint name="r_hip_yaw" axis="0 0 1" range="-0.7854 0.7854"/>
        <inertial pos="-0.00157 0 -0.00774" mass="0.01181" diaginertia="4.3e-6 4.1e-6 1.5e-6"/>
        <body name="r_hip_roll_link" pos="-0.024 0 -0.0285">
          <joint name="r_hip_roll" axis="1 0 0" range="-0.8 0.35"/>
          <inertial pos="0.00388 -0.00028 -0.01214" mass="0.17886" diaginertia="1.25e-4 1.09e-4 4.7e-5"/>
          <geom name="r_hip_servo" type="box" pos="0.012 0 -0.005" size="0.03 0.018 0.017"/>
          <body name="r_hip_pitch_link" pos="0.0241 -0.019 0">
            <joint name="r_hip_pitch" axis="0 1 0" range="-1.6 0.6"/>
            <inertial pos="0.00059 0.01901 -0.08408" mass="0.11543" diaginertia="1.05e-4 9.6e-5 2.5e-5"/>
            <geom name="r_thigh" type="capsule" class="shell" fromto="0 0.019 -0.02 0 0.019 -0.09" size="0.02"/>
            <body name="r_knee_link" pos="0 0 -0.11015">
              <joint name="r_knee" axis="0 1 0" range="-0.05 2.3"/>
              <inertial pos="0 0.02151 -0.055" mass="0.04015" diaginertia="3.7e-5 2.8e-5 1.5e-5"/>
              <geom name="r_shank" type="capsule" class="shell" fromto="0 0.019 -0.015 0 0.019 -0.085" size="0.019"/>
              <body name="r_ank_pitch_link" pos="0 0 -0.11">
                <joint name="r_ank_pitch" axis="0 1 0" range="-1.2 1.0"/>
                <inertial pos="-0.02022 0.01872 0.01214" mass="0.17886" diaginertia="1.25e-4 1.09e-4 4.7e-5"/>
                <geom name="r_ankle_servo" type="box" pos="-0.012 0.019 0.005" size="0.03 0.018 0.017"/>
                <body name="r_ank_roll_link" pos="0 0.019 0">
                  <joint name="r_ank_roll" axis="1 0 0" range="-0.6 0.6"/>
                  <inertial pos="-0.00037 -0.01037 -0.0276" mass="0.06934" diaginertia="1.16e-4 7.9e-5 4.0e-5"/>
                  <geom name="r_sole" class="sole" pos="-0.0001 -0.013 -0.0265" size="0.0635 0.028 0.004"/>
                  <geom name="r_sole_wide" class="sole" pos="-0.0001 -0.0125 -0.0265" size="0.057 0.039 0.004"/>
                  <site name="r_fsr_fl" class="fsr" pos="0.0529 0.0235 -0.0303"/>
                  <site name="r_fsr_fr" class="fsr" pos="0.0529 -0.0295 -0.0303"/>
                  <site name="r_fsr_rl" class="fsr" pos="-0.0531 0.0235 -0.0303"/>
                  <site name="r_fsr_rr" class="fsr" pos="-0.0531 -0.0295 -0.0303"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <!-- Holds the torso in the air ("on a stand") when activated; off in normal use. -->
    <weld name="stand" body1="body_link" relpose="0 0 -0.6 1 0 0 0" active="false"/>
  </equality>

  <actuator>
    <position name="head_pan" joint="head_pan"/>
    <position name="head_tilt" joint="head_tilt"/>
    <position name="l_sho_pitch" joint="l_sho_pitch"/>
    <position name="l_sho_roll" joint="l_sho_roll"/>
    <position name="l_el" joint="l_el"/>
    <position name="l_hip_yaw" joint="l_hip_yaw"/>
    <position name="l_hip_roll" joint="l_hip_roll"/>
    <position name="l_hip_pitch" joint="l_hip_pitch"/>
    <position name="l_knee" joint="l_knee"/>
    <position name="l_ank_pitch" joint="l_ank_pitch"/>
    <position name="l_ank_roll" joint="l_ank_roll"/>
    <position name="r_hip_yaw" joint="r_hip_yaw"/>
    <position name="r_hip_roll" joint="r_hip_roll"/>
    <position name="r_hip_pitch" joint="r_hip_pitch"/>
    <position name="r_knee" joint="r_knee"/>
    <position name="r_ank_pitch" joint="r_ank_pitch"/>
    <position name="r_ank_roll" joint="r_ank_roll"/>
    <position name="r_sho_pitch" joint="r_sho_pitch"/>
    <position name="r_sho_roll" joint="r_sho_roll"/>
    <position name="r_el" joint="r_el"/>
  </actuator>

  <sensor>
    <gyro name="gyro" site="imu"/>
    <accelerometer name="accelerometer" site="imu"/>
  </sensor>
</mujoco>
