<!-- Small floating-base test robot for the model layer: a free base, two 3-joint legs with box feet,
     a 3-joint left arm, a 2-joint right arm with a welded (dof-less) hand body, offset inertias,
     joint damping, springs and armature. Not a humanoid; just enough structure to exercise every path. -->
<mujoco model="tiny">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" gravity="0.3 -0.2 -9.81"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="base" pos="0 0 0.8">
      <freejoint name="root"/>
      <inertial pos="0.02 -0.01 0.05" mass="8" fullinertia="0.12 0.10 0.08 0.01 -0.005 0.002"/>
      <geom type="box" size="0.1 0.15 0.1" contype="0" conaffinity="0"/>
      <body name="l_thigh" pos="0 0.1 -0.1">
        <joint name="l_hip" axis="0 1 0" range="-1.5 1.0" damping="2" armature="0.05"/>
        <inertial pos="0 0 -0.2" mass="3" diaginertia="0.03 0.03 0.005"/>
        <body name="l_shank" pos="0 0 -0.4">
          <joint name="l_knee" axis="0 1 0" range="0 2.2" damping="1" armature="0.03" stiffness="5" springref="0.3"/>
          <inertial pos="0.01 0 -0.18" mass="2.5" diaginertia="0.025 0.025 0.004"/>
          <body name="l_foot" pos="0 0 -0.38">
            <joint name="l_ankle" axis="1 0.2 0" range="-0.6 0.6" armature="0.01"/>
            <inertial pos="0.03 0 -0.03" mass="1" fullinertia="0.002 0.004 0.005 0.0003 0 0"/>
            <geom type="box" size="0.11 0.06 0.02" pos="0.03 0 -0.04"/>
            <site name="lf_sole" pos="0.03 0 -0.06"/>
            <site name="lf_c0" pos="0.14 0.06 -0.06"/>
            <site name="lf_c1" pos="0.14 -0.06 -0.06"/>
            <site name="lf_c2" pos="-0.08 0.06 -0.06"/>
            <site name="lf_c3" pos="-0.08 -0.06 -0.06"/>
          </body>
        </body>
      </body>
      <body name="r_thigh" pos="0 -0.1 -0.1" euler="0.1 0 0.05">
        <joint name="r_hip" axis="0 1 0" range="-1.5 1.0" damping="2" armature="0.05"/>
        <inertial pos="0 0 -0.2" mass="3" diaginertia="0.03 0.03 0.005"/>
        <body name="r_shank" pos="0 0 -0.4">
          <joint name="r_knee" axis="0 1 0" range="0 2.2" damping="1" armature="0.03"/>
          <inertial pos="0 0 -0.18" mass="2.5" diaginertia="0.025 0.025 0.004"/>
          <body name="r_foot" pos="0 0 -0.38">
            <joint name="r_ankle" axis="1 0 0"/>
            <inertial pos="0.03 0 -0.03" mass="1" diaginertia="0.002 0.004 0.005"/>
            <geom type="box" size="0.11 0.06 0.02" pos="0.03 0 -0.04"/>
            <site name="rf_sole" pos="0.03 0 -0.06" euler="0 0 0.2"/>
            <site name="rf_c0" pos="0.14 0.06 -0.06"/>
            <site name="rf_c1" pos="0.14 -0.06 -0.06"/>
            <site name="rf_c2" pos="-0.08 0.06 -0.06"/>
            <site name="rf_c3" pos="-0.08 -0.06 -0.06"/>
          </body>
        </body>
      </body>
      <body name="l_upper_arm" pos="0 0.2 0.08">
        <joint name="l_shoulder_pitch" axis="0 1 0" range="-3 3" damping="0.5" armature="0.02"/>
        <joint name="l_shoulder_roll" axis="1 0 0" range="-0.5 2.5" armature="0.02"/>
        <inertial pos="0 0.02 -0.12" mass="1.5" diaginertia="0.01 0.01 0.002"/>
        <body name="l_forearm" pos="0 0 -0.28" quat="0.9 0.1 0.3 0.2">
          <joint name="l_elbow" axis="0 0.6 0.8" range="-2.5 0" damping="0.3" armature="0.01"/>
          <inertial pos="0 0 -0.1" mass="1" diaginertia="0.006 0.006 0.001"/>
          <site name="lh_palm" pos="0.01 0.02 -0.24" euler="0.3 -0.2 0.5"/>
        </body>
      </body>
      <body name="r_upper_arm" pos="0 -0.2 0.08">
        <joint name="r_shoulder_pitch" axis="0 1 0" range="-3 3" armature="0.02"/>
        <inertial pos="0 -0.02 -0.12" mass="1.5" diaginertia="0.01 0.01 0.002"/>
        <body name="r_forearm" pos="0 0 -0.28">
          <joint name="r_elbow" axis="0 1 0" damping="0.3"/>
          <inertial pos="0 0 -0.1" mass="1" diaginertia="0.006 0.006 0.001"/>
          <body name="r_hand" pos="0 0 -0.22" euler="0.4 0 0">
            <inertial pos="0 0.01 -0.03" mass="0.4" diaginertia="0.0005 0.0005 0.0002"/>
            <site name="rh_palm" pos="0 0 -0.05"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position joint="l_hip" kp="100"/>
    <velocity joint="l_hip" kv="5"/>
  </actuator>
  <!-- Soles level within 0.5 mm (hip pitch = −knee: the ankles only roll). -->
  <keyframe>
    <key name="stand" qpos="0.01 0.02 0.79  1 0 0 0   -0.6076 0.606 0.0009  -0.5878 0.5942 -0.0999  0.2 0.1 -0.4  0.1 -0.3"/>
  </keyframe>
</mujoco>
