<!--
  biped12: a small test biped for gaitlab's tests, not a real robot. Twelve joints
  (six per leg: hip yaw about z, hip roll, hip pitch, knee, ankle pitch, ankle roll),
  no arms, names of its own (l_hip_yaw, ...), and NAO-sized soles so that the paper's
  pose regions fit on them. It exists so that nothing of one robot's joint list,
  couplings or geometry creeps into the code: every test that runs it runs code that
  knows it only from its two files.
  Frames as the NAO's: x forward, y left, z up, every body frame parallel to the
  torso's at the zero pose. Units: m, kg, kg m^2, rad.
-->
<mujoco model="biped12">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" iterations="30" ls_iterations="10">
    <flag warmstart="enable"/>
  </option>
  <size memory="2M"/>

  <default>
    <joint type="hinge" damping="0.3" armature="0.03" frictionloss="0.02"/>
    <geom group="1" contype="2" conaffinity="1" condim="3" friction="0.9 0.005 0.0001" rgba="0.8 0.7 0.5 1"/>
    <position kp="60" kv="2.0" timeconst="0.035" inheritrange="1" forcerange="-4 4"/>
    <default class="sole">
      <geom type="box" contype="4" conaffinity="5" condim="3" friction="1.0 0.005 0.0001" rgba="0.3 0.3 0.35 1"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" group="2" type="plane" size="10 10 0.1" contype="1" conaffinity="1" friction="1.0 0.005 0.0001" rgba="0.6 0.65 0.6 1"/>
    <body name="wall" mocap="true" pos="0.6 0 0.3">
      <geom name="wall" group="0" type="box" size="0.01 1.5 0.3" contype="1" conaffinity="1" rgba="0.7 0.6 0.5 1"/>
    </body>

    <body name="base" pos="0 0 0.31">
      <freejoint name="root"/>
      <inertial pos="0 0 0.03" mass="1.6" diaginertia="6e-3 5e-3 3e-3"/>
      <geom name="base" type="box" pos="0 0 0.03" size="0.05 0.07 0.07"/>
      <site name="imu_site" pos="0 0 0.02" size="0.005"/>
      <site name="sonar_l" pos="0.055 0.035 0.07" euler="0 0 0.3927" size="0.005"/>
      <site name="sonar_r" pos="0.055 -0.035 0.07" euler="0 0 -0.3927" size="0.005"/>

      <body name="l_hip" pos="0 0.05 -0.085">
        <joint name="l_hip_yaw" axis="0 0 1" range="-0.8 0.8"/>
        <inertial pos="0 0 0" mass="0.08" diaginertia="3e-5 3e-5 3e-5"/>
        <body name="l_hip_link">
          <joint name="l_hip_roll" axis="1 0 0" range="-0.4 0.8"/>
          <inertial pos="0 0 0" mass="0.1" diaginertia="3e-5 5e-5 5e-5"/>
          <body name="l_thigh">
            <joint name="l_hip_pitch" axis="0 1 0" range="-1.5 0.5"/>
            <inertial pos="0 0 -0.05" mass="0.35" diaginertia="4e-4 4e-4 2e-4"/>
            <geom name="l_thigh" type="capsule" fromto="0 0 -0.015 0 0 -0.085" size="0.03"/>
            <body name="l_shin" pos="0 0 -0.1">
              <joint name="l_knee" axis="0 1 0" range="-0.09 2.1"/>
              <inertial pos="0 0 -0.05" mass="0.3" diaginertia="4e-4 4e-4 2e-4"/>
              <geom name="l_shin" type="capsule" fromto="0 0 -0.015 0 0 -0.085" size="0.028"/>
              <body name="l_ankle_link" pos="0 0 -0.1">
                <joint name="l_ankle_pitch" axis="0 1 0" range="-1.1 0.9"/>
                <inertial pos="0 0 0" mass="0.1" diaginertia="3e-5 6e-5 5e-5"/>
                <body name="l_foot">
                  <joint name="l_ankle_roll" axis="1 0 0" range="-0.4 0.7"/>
                  <inertial pos="0.025 0 -0.032" mass="0.17" diaginertia="9e-5 3.5e-4 4e-4"/>
                  <geom name="l_sole" class="sole" pos="0.0275 0.006 -0.03519" size="0.0775 0.044 0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="r_hip" pos="0 -0.05 -0.085">
        <joint name="r_hip_yaw" axis="0 0 1" range="-0.8 0.8"/>
        <inertial pos="0 0 0" mass="0.08" diaginertia="3e-5 3e-5 3e-5"/>
        <body name="r_hip_link">
          <joint name="r_hip_roll" axis="1 0 0" range="-0.8 0.4"/>
          <inertial pos="0 0 0" mass="0.1" diaginertia="3e-5 5e-5 5e-5"/>
          <body name="r_thigh">
            <joint name="r_hip_pitch" axis="0 1 0" range="-1.5 0.5"/>
            <inertial pos="0 0 -0.05" mass="0.35" diaginertia="4e-4 4e-4 2e-4"/>
            <geom name="r_thigh" type="capsule" fromto="0 0 -0.015 0 0 -0.085" size="0.03"/>
            <body name="r_shin" pos="0 0 -0.1">
              <joint name="r_knee" axis="0 1 0" range="-0.09 2.1"/>
              <inertial pos="0 0 -0.05" mass="0.3" diaginertia="4e-4 4e-4 2e-4"/>
              <geom name="r_shin" type="capsule" fromto="0 0 -0.015 0 0 -0.085" size="0.028"/>
              <body name="r_ankle_link" pos="0 0 -0.1">
                <joint name="r_ankle_pitch" axis="0 1 0" range="-1.1 0.9"/>
                <inertial pos="0 0 0" mass="0.1" diaginertia="3e-5 6e-5 5e-5"/>
                <body name="r_foot">
                  <joint name="r_ankle_roll" axis="1 0 0" range="-0.7 0.4"/>
                  <inertial pos="0.025 0 -0.032" mass="0.17" diaginertia="9e-5 3.5e-4 4e-4"/>
                  <geom name="r_sole" class="sole" pos="0.0275 -0.006 -0.03519" size="0.0775 0.044 0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <weld name="stand" body1="base" relpose="0 0 -0.6 1 0 0 0" active="false"/>
  </equality>

  <actuator>
    <position name="l_hip_yaw" joint="l_hip_yaw"/>
    <position name="l_hip_roll" joint="l_hip_roll"/>
    <position name="l_hip_pitch" joint="l_hip_pitch"/>
    <position name="l_knee" joint="l_knee"/>
    <position name="l_ankle_pitch" joint="l_ankle_pitch"/>
    <position name="l_ankle_roll" joint="l_ankle_roll"/>
    <position name="r_hip_yaw" joint="r_hip_yaw"/>
    <position name="r_hip_roll" joint="r_hip_roll"/>
    <position name="r_hip_pitch" joint="r_hip_pitch"/>
    <position name="r_knee" joint="r_knee"/>
    <position name="r_ankle_pitch" joint="r_ankle_pitch"/>
    <position name="r_ankle_roll" joint="r_ankle_roll"/>
  </actuator>

  <sensor>
    <gyro name="imu_gyro" site="imu_site"/>
    <accelerometer name="imu_accel" site="imu_site"/>
  </sensor>
</mujoco>
