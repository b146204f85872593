<!--
  NAO H25 V5 humanoid for MuJoCo 3.17 (standard MJCF; opens unchanged in MuJoCo's viewer).

  Source of every number: shared data sheet "NAO H25 (V4 / V5 / V6)":
    kinematics    section 1.2 (joint offsets and axes, identical for V4-V6)
    joint limits  section 2.1, doc values mirrored per side
    masses, CoM   section 3.2 (V5, ros-naoqi nao_description U5), inertia about the CoM
    efforts       section 2.1, URDF effort column (ALMotion's model limits), as forcerange
    FSRs          section 4.1 (positions in the ankle frame, z = -45.11 mm)
    sole          section 4.2 recommendation: box x -50..105 mm, y -38..50 mm (outer side
                  positive), bottom 45.19 mm below the ankle
    sonars        section 5.2: doc chest positions, URDF beam yaw +-22.5 deg
    IMU           section 6: accelerometer at (-8.0, 6.06, 27.0) mm in the torso frame
  Frames: every body frame is parallel to the Torso frame at the zero pose (x forward,
  y left, z up). Units: m, kg, kg m^2, rad.
  The two HipYawPitch joints share one motor: one actuator on LHipYawPitch and an
  equality constraint RHipYawPitch = LHipYawPitch.
  Servos: a position actuator per joint whose command passes a first-order filter
  (timeconst) before a PD loop; the whole reaches 63 % of a step in about 0.08 s
  (the paper's motor response), checked by a test.
  Geom groups: 0 obstacles the sonars see (the wall), 1 the robot, 2 the floor.
  Collision: soles collide with the world and with each other; limbs collide with the
  world only (no self-collision of the limbs).
-->
<mujoco model="nao_h25_v5">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" iterations="30" ls_iterations="10">
    <flag warmstart="enable"/>
  </option>
  <size memory="2M"/>

  <default>
    <joint type="hinge" damping="0.3" armature="0.03" frictionloss="0.02"/>
    <geom group="1" contype="2" conaffinity="1" condim="3" friction="0.9 0.005 0.0001" rgba="0.85 0.85 0.9 1"/>
    <position kp="60" kv="2.0" timeconst="0.035" inheritrange="1"/>
    <default class="sole">
      <geom type="box" contype="4" conaffinity="5" condim="3" friction="1.0 0.005 0.0001" rgba="0.3 0.3 0.35 1"/>
    </default>
    <default class="fsr">
      <site type="sphere" size="0.004" rgba="1 0.2 0.2 1"/>
    </default>
    <default class="arm">
      <joint armature="0.005" damping="0.2"/>
      <position kp="20" kv="0.45"/>
    </default>
    <default class="hand">
      <joint damping="0.01" armature="0.001" frictionloss="0"/>
      <position kp="2" kv="0.06"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" group="2" type="plane" size="10 10 0.1" contype="1" conaffinity="1" friction="1.0 0.005 0.0001" rgba="0.6 0.65 0.6 1"/>
    <!-- The obstacle the sonars measure against; placed at run time (mocap body). -->
    <body name="wall" mocap="true" pos="0.6 0 0.3">
      <geom name="wall" group="0" type="box" size="0.01 1.5 0.3" contype="1" conaffinity="1" rgba="0.7 0.6 0.5 1"/>
    </body>

    <body name="torso" pos="0 0 0.31">
      <freejoint name="root"/>
      <inertial pos="-0.00413 0 0.04342" mass="1.04956" fullinertia="3.0836e-03 2.8835e-03 1.5924e-03 1.4312e-05 -3.3021e-05 -2.7079e-05"/>
      <geom name="torso" type="box" pos="-0.005 0 0.02" size="0.045 0.06 0.085"/>
      <site name="imu" pos="-0.008 0.00606 0.027" size="0.005"/>
      <site name="SonarLeft" pos="0.0537 0.0341 0.0698" euler="0 0 0.3927" size="0.005"/>
      <site name="SonarRight" pos="0.0537 -0.0341 0.0698" euler="0 0 -0.3927" size="0.005"/>

      <body name="Neck" pos="0 0 0.1265">
        <joint name="HeadYaw" class="arm" axis="0 0 1" range="-2.0857 2.0857"/>
        <inertial pos="-0.00001 0 -0.02742" mass="0.07842" fullinertia="1.6032e-05 1.7039e-05 5.5337e-06 1.5700e-09 3.1628e-09 -5.2950e-08"/>
        <body name="Head">
          <joint name="HeadPitch" class="arm" axis="0 1 0" range="-0.6720 0.5149"/>
          <inertial pos="-0.00112 0 0.05258" mass="0.60533" fullinertia="9.5777e-04 8.1684e-04 9.8498e-04 8.7881e-06 5.3370e-06 -2.9958e-05"/>
          <geom name="head" type="sphere" pos="0 0 0.055" size="0.065"/>
        </body>
      </body>

      <body name="LShoulder" pos="0 0.098 0.1">
        <joint name="LShoulderPitch" class="arm" axis="0 1 0" range="-2.0857 2.0857"/>
        <inertial pos="-0.00165 -0.02663 0.00014" mass="0.09304" fullinertia="1.8302e-05 1.3901e-05 2.0186e-05 2.0601e-06 1.8878e-09 -3.6659e-07"/>
        <body name="LBicep">
          <joint name="LShoulderRoll" class="arm" axis="0 0 1" range="-0.3142 1.3265"/>
          <inertial pos="0.02455 0.00563 0.0033" mass="0.15777" fullinertia="8.7181e-05 2.7471e-04 2.4181e-04 -2.5338e-05 -1.4213e-05 4.7144e-07"/>
          <geom name="LBicep" type="capsule" fromto="0.01 0.005 0 0.095 0.015 0" size="0.025"/>
          <body name="LElbow" pos="0.105 0.015 0">
            <joint name="LElbowYaw" class="arm" axis="1 0 0" range="-2.0857 2.0857"/>
            <inertial pos="-0.02744 0 -0.00014" mass="0.06483" fullinertia="5.5959e-06 2.6618e-05 2.7629e-05 4.2100e-09 2.9224e-07 -1.8400e-09"/>
            <body name="LForeArm">
              <joint name="LElbowRoll" class="arm" axis="0 0 1" range="-1.5446 -0.0349"/>
              <inertial pos="0.02556 0.00281 0.00076" mass="0.07761" fullinertia="2.4675e-05 3.8384e-05 3.5971e-05 3.2315e-06 1.5822e-06 1.3919e-07"/>
              <body name="l_wrist" pos="0.05595 0 0">
                <joint name="LWristYaw" class="arm" axis="1 0 0" range="-1.8238 1.8238"/>
                <inertial pos="0.03434 -0.00088 0.00308" mass="0.18533" fullinertia="6.8648e-05 1.3576e-04 1.3323e-04 1.1546e-07 -2.8725e-06 2.6754e-06"/>
                <geom name="LForeArm" type="capsule" fromto="-0.045 0 0 0.07 0 -0.005" size="0.025"/>
                <!-- The hand's mass is in l_wrist (data sheet 1.2); this body only carries the gripper joint. -->
                <body name="l_gripper" pos="0.05775 0 -0.01231">
                  <joint name="LHand" class="hand" axis="1 0 0" range="0 1"/>
                  <inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="RShoulder" pos="0 -0.098 0.1">
        <joint name="RShoulderPitch" class="arm" axis="0 1 0" range="-2.0857 2.0857"/>
        <inertial pos="-0.00165 0.02663 0.00014" mass="0.09304" fullinertia="1.8302e-05 1.3901e-05 2.0186e-05 -2.0601e-06 1.8878e-09 3.6659e-07"/>
        <body name="RBicep">
          <joint name="RShoulderRoll" class="arm" axis="0 0 1" range="-1.3265 0.3142"/>
          <inertial pos="0.02455 -0.00563 0.0033" mass="0.15777" fullinertia="1.0340e-04 2.7077e-04 2.5453e-04 5.4885e-05 -1.3264e-05 9.1671e-06"/>
          <geom name="RBicep" type="capsule" fromto="0.01 -0.005 0 0.095 -0.015 0" size="0.025"/>
          <body name="RElbow" pos="0.105 -0.015 0">
            <joint name="RElbowYaw" class="arm" axis="1 0 0" range="-2.0857 2.0857"/>
            <inertial pos="-0.02744 0 -0.00014" mass="0.06483" fullinertia="5.5959e-06 2.6618e-05 2.7629e-05 4.2100e-09 2.9224e-07 -1.8400e-09"/>
            <body name="RForeArm">
              <joint name="RElbowRoll" class="arm" axis="0 0 1" range="0.0349 1.5446"/>
              <inertial pos="0.02556 -0.00281 0.00076" mass="0.07761" fullinertia="2.4733e-05 3.8472e-05 3.5932e-05 -3.2418e-06 9.0645e-07 -1.3880e-07"/>
              <body name="r_wrist" pos="0.05595 0 0">
                <joint name="RWristYaw" class="arm" axis="1 0 0" range="-1.8238 1.8238"/>
                <inertial pos="0.03434 0.00088 0.00308" mass="0.18533" fullinertia="6.8648e-05 1.3576e-04 1.3323e-04 1.1317e-05 -2.8725e-06 3.6800e-06"/>
                <geom name="RForeArm" type="capsule" fromto="-0.045 0 0 0.07 0 -0.005" size="0.025"/>
                <body name="r_gripper" pos="0.05775 0 -0.01231">
                  <joint name="RHand" class="hand" axis="1 0 0" range="0 1"/>
                  <inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="LPelvis" pos="0 0.05 -0.085">
        <joint name="LHipYawPitch" axis="0 0.70710678 -0.70710678" range="-1.145303 0.740810"/>
        <inertial pos="-0.00781 -0.01114 0.02661" mass="0.06981" fullinertia="2.3407e-05 4.7636e-05 4.9702e-05 1.0792e-06 -1.7600e-06 2.7606e-06"/>
        <body name="LHip">
          <joint name="LHipRoll" axis="1 0 0" range="-0.379472 0.790477"/>
          <inertial pos="-0.01549 0.00029 -0.00515" mass="0.14053" fullinertia="2.3844e-05 6.0825e-05 5.4369e-05 -6.5361e-07 7.1289e-06 -2.1407e-07"/>
          <body name="LThigh">
            <joint name="LHipPitch" axis="0 1 0" range="-1.535889 0.484090"/>
            <inertial pos="0.00138 0.00221 -0.05373" mass="0.38968" fullinertia="5.0984e-04 4.6536e-04 3.0110e-04 2.1130e-06 5.6413e-05 -7.9103e-06"/>
            <geom name="LThigh" type="capsule" fromto="0 0 -0.015 0 0 -0.085" size="0.035"/>
            <body name="LTibia" pos="0 0 -0.1">
              <joint name="LKneePitch" axis="0 1 0" range="-0.092346 2.112528"/>
              <inertial pos="0.00453 0.00225 -0.04936" mass="0.30142" fullinertia="4.4617e-04 3.8808e-04 1.8552e-04 3.7058e-06 -3.0901e-05 6.0195e-06"/>
              <geom name="LTibia" type="capsule" fromto="0 0 -0.015 0 0 -0.085" size="0.03"/>
              <body name="LAnklePitch" pos="0 0 -0.1029">
                <joint name="LAnklePitch" axis="0 1 0" range="-1.189516 0.922747"/>
                <inertial pos="0.00045 0.00029 0.00685" mass="0.13416" fullinertia="3.2203e-05 6.7943e-05 5.4827e-05 -8.8321e-09 4.2755e-06 2.8485e-07"/>
                <body name="l_ankle">
                  <joint name="LAnkleRoll" axis="1 0 0" range="-0.397880 0.769001"/>
                  <inertial pos="0.02542 0.0033 -0.03239" mass="0.17184" fullinertia="8.7291e-05 3.5302e-04 4.1285e-04 8.7192e-06 -2.1056e-06 3.7346e-07"/>
                  <geom name="LSole" class="sole" pos="0.0275 0.006 -0.03519" size="0.0775 0.044 0.01"/>
                  <site name="LSole" pos="0 0 -0.04519" size="0.003"/>
                  <site name="LFsrFL" class="fsr" pos="0.07025 0.0299 -0.04511"/>
                  <site name="LFsrFR" class="fsr" pos="0.07025 -0.0231 -0.04511"/>
                  <site name="LFsrRL" class="fsr" pos="-0.03025 0.0299 -0.04511"/>
                  <site name="LFsrRR" class="fsr" pos="-0.02965 -0.0191 -0.04511"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="RPelvis" pos="0 -0.05 -0.085">
        <joint name="RHipYawPitch" axis="0 0.70710678 0.70710678" range="-1.145303 0.740810"/>
        <inertial pos="-0.00781 0.01114 0.02661" mass="0.06981" fullinertia="3.1877e-05 5.1836e-05 5.3966e-05 -1.0715e-06 -1.7729e-06 -7.0066e-06"/>
        <body name="RHip">
          <joint name="RHipRoll" axis="1 0 0" range="-0.790477 0.379472"/>
          <inertial pos="-0.01549 -0.00029 -0.00515" mass="0.14053" fullinertia="2.3848e-05 6.0824e-05 5.4373e-05 6.1209e-07 7.1023e-06 2.1239e-07"/>
          <body name="RThigh">
            <joint name="RHipPitch" axis="0 1 0" range="-1.535889 0.484090"/>
            <inertial pos="0.00138 -0.00221 -0.05373" mass="0.38968" fullinertia="5.1061e-04 4.6650e-04 3.0133e-04 -2.0280e-06 5.6989e-05 7.0956e-06"/>
            <geom name="RThigh" type="capsule" fromto="0 0 -0.015 0 0 -0.085" size="0.035"/>
            <body name="RTibia" pos="0 0 -0.1">
              <joint name="RKneePitch" axis="0 1 0" range="-0.103083 2.120198"/>
              <inertial pos="0.00453 -0.00225 -0.04936" mass="0.30142" fullinertia="4.4692e-04 3.8771e-04 1.8374e-04 -3.9687e-06 -3.9401e-05 -5.0003e-06"/>
              <geom name="RTibia" type="capsule" fromto="0 0 -0.015 0 0 -0.085" size="0.03"/>
              <body name="RAnklePitch" pos="0 0 -0.1029">
                <joint name="RAnklePitch" axis="0 1 0" range="-1.186448 0.932056"/>
                <inertial pos="0.00045 -0.00029 0.00685" mass="0.13416" fullinertia="3.2202e-05 6.7988e-05 5.4875e-05 4.6832e-08 4.2882e-06 -2.7109e-07"/>
                <body name="r_ankle">
                  <joint name="RAnkleRoll" axis="1 0 0" range="-0.768992 0.397935"/>
                  <inertial pos="0.02542 -0.0033 -0.03239" mass="0.17184" fullinertia="8.7151e-05 3.5216e-04 4.1213e-04 -8.5399e-06 -2.3518e-06 -4.8171e-07"/>
                  <geom name="RSole" class="sole" pos="0.0275 -0.006 -0.03519" size="0.0775 0.044 0.01"/>
                  <site name="RSole" pos="0 0 -0.04519" size="0.003"/>
                  <site name="RFsrFL" class="fsr" pos="0.07025 0.0231 -0.04511"/>
                  <site name="RFsrFR" class="fsr" pos="0.07025 -0.0299 -0.04511"/>
                  <site name="RFsrRL" class="fsr" pos="-0.03025 0.0191 -0.04511"/>
                  <site name="RFsrRR" class="fsr" pos="-0.02965 -0.0299 -0.04511"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <!-- One motor drives both HipYawPitch joints (data sheet 1.2). -->
    <joint name="HipYawPitchCoupling" joint1="RHipYawPitch" joint2="LHipYawPitch" polycoef="0 1 0 0 0" solref="0.005 1"/>
    <!-- Holds the torso in the air ("on a stand") when activated; off in normal use. -->
    <weld name="stand" body1="torso" relpose="0 0 -0.6 1 0 0 0" active="false"/>
  </equality>

  <actuator>
    <position name="HeadYaw" joint="HeadYaw" class="arm" forcerange="-1.547 1.547"/>
    <position name="HeadPitch" joint="HeadPitch" class="arm" forcerange="-1.532 1.532"/>
    <position name="LShoulderPitch" joint="LShoulderPitch" class="arm" forcerange="-1.329 1.329"/>
    <position name="LShoulderRoll" joint="LShoulderRoll" class="arm" forcerange="-1.7835 1.7835"/>
    <position name="LElbowYaw" joint="LElbowYaw" class="arm" forcerange="-1.547 1.547"/>
    <position name="LElbowRoll" joint="LElbowRoll" class="arm" forcerange="-1.532 1.532"/>
    <position name="LWristYaw" joint="LWristYaw" class="arm" forcerange="-0.4075 0.4075"/>
    <position name="LHipYawPitch" joint="LHipYawPitch" forcerange="-3.348 3.348"/>
    <position name="LHipRoll" joint="LHipRoll" forcerange="-3.348 3.348"/>
    <position name="LHipPitch" joint="LHipPitch" forcerange="-3.023 3.023"/>
    <position name="LKneePitch" joint="LKneePitch" forcerange="-3.023 3.023"/>
    <position name="LAnklePitch" joint="LAnklePitch" forcerange="-3.023 3.023"/>
    <position name="LAnkleRoll" joint="LAnkleRoll" forcerange="-3.348 3.348"/>
    <position name="RHipRoll" joint="RHipRoll" forcerange="-3.348 3.348"/>
    <position name="RHipPitch" joint="RHipPitch" forcerange="-3.0226 3.0226"/>
    <position name="RKneePitch" joint="RKneePitch" forcerange="-3.0226 3.0226"/>
    <position name="RAnklePitch" joint="RAnklePitch" forcerange="-3.0226 3.0226"/>
    <position name="RAnkleRoll" joint="RAnkleRoll" forcerange="-3.348 3.348"/>
    <position name="RShoulderPitch" joint="RShoulderPitch" class="arm" forcerange="-1.329 1.329"/>
    <position name="RShoulderRoll" joint="RShoulderRoll" class="arm" forcerange="-1.783 1.783"/>
    <position name="RElbowYaw" joint="RElbowYaw" class="arm" forcerange="-1.547 1.547"/>
    <position name="RElbowRoll" joint="RElbowRoll" class="arm" forcerange="-1.532 1.532"/>
    <position name="RWristYaw" joint="RWristYaw" class="arm" forcerange="-0.4075 0.4075"/>
    <position name="LHand" joint="LHand" class="hand" forcerange="-0.292 0.292"/>
    <position name="RHand" joint="RHand" class="hand" forcerange="-0.292 0.292"/>
  </actuator>

  <sensor>
    <gyro name="gyro" site="imu"/>
    <accelerometer name="accelerometer" site="imu"/>
  </sensor>
</mujoco>
