#!/usr/bin/python3
"""Writes humanoid.xml: frugal's own 42-joint humanoid (MJCF, MuJoCo 2.2.2).

Dimensions follow published figures of JVRC-1 (thigh 0.389 m, shank 0.357 m, ankle-to-sole 0.108 m,
hip half-width 0.096 m, shoulder half-width 0.24 m, upper arm 0.305 m, forearm 0.239 m); joint layout
and torque limits follow RHPS-1 (legs 2x6, chest 2, head 2, arms 2x7, wrist pitch 2x1, hands 2x5 (thumb yaw/pitch, index, middle, little)).
Every body has an explicit inertial (box approximation of its shape) so that the dynamics do not
depend on geom-derived inertia. The servo gains and torque limits live in robot.json, not here.

Run:  /usr/bin/python3 models/humanoid/make_humanoid.py  (rewrites humanoid.xml beside this file)
"""
import math
import os

# Nominal standing posture (radians). Sagittal angles cancel so the feet stay flat.
HIP_PITCH, KNEE, ANKLE_PITCH = -0.3, 0.6, -0.3
THIGH, SHANK, ANKLE_TO_SOLE, HIP_DROP = 0.389, 0.357, 0.108, 0.03
SOLE_X, SOLE_Y, SOLE_CX = 0.22, 0.12, 0.03   # sole size and its center ahead of the ankle (m)
FOOT_H = 0.05                                  # height of the collision box of the foot (m)
STAND_Z = HIP_DROP + (THIGH * math.cos(HIP_PITCH) + SHANK * math.cos(HIP_PITCH + KNEE)) + ANKLE_TO_SOLE

STAND = {
    "hip_yaw": (0, 0), "hip_roll": (0, 0), "hip_pitch": (HIP_PITCH, HIP_PITCH), "knee": (KNEE, KNEE),
    "ankle_pitch": (ANKLE_PITCH, ANKLE_PITCH), "ankle_roll": (0, 0),
    # left arm: hand in front of the chest, elbow bent, room to move +-0.15 m sideways and up
    "shoulder_pitch": (-0.55, -0.25), "shoulder_roll": (0.10, -0.15), "shoulder_yaw": (-0.25, 0.0),
    "elbow_pitch": (-1.25, -0.6), "elbow_yaw": (0.0, 0.0), "wrist_roll": (0.0, 0.0),
    "wrist_yaw": (0.0, 0.0), "wrist_pitch": (0.0, 0.0),
    "thumb_yaw": (0.3, 0.3), "thumb_pitch": (0.2, 0.2), "index": (0.2, 0.2), "middle": (0.3, 0.3),
    "little": (0.4, 0.4),
}


def fmt(*v):
    return " ".join(f"{x:.6g}" for x in v)


def box_inertia(m, lx, ly, lz):
    return (m * (ly * ly + lz * lz) / 12, m * (lx * lx + lz * lz) / 12, m * (lx * lx + ly * ly) / 12)


def inertial(m, pos, dims):
    return f'<inertial pos="{fmt(*pos)}" mass="{m:.6g}" diaginertia="{fmt(*box_inertia(m, *dims))}"/>'


def joint(name, axis, lo, hi, cls):
    return f'<joint name="{name}" class="{cls}" axis="{fmt(*axis)}" range="{lo:.6g} {hi:.6g}"/>'


def leg(side):
    s = 1 if side == "l" else -1
    roll = (-0.4, 0.8) if s > 0 else (-0.8, 0.4)
    sole_z = -ANKLE_TO_SOLE
    corners = [(SOLE_CX + SOLE_X / 2, s * SOLE_Y / 2), (SOLE_CX + SOLE_X / 2, -s * SOLE_Y / 2),
               (SOLE_CX - SOLE_X / 2, -s * SOLE_Y / 2), (SOLE_CX - SOLE_X / 2, s * SOLE_Y / 2)]
    sites = "\n".join(f'              <site name="{side}f_c{i}" class="corner" pos="{fmt(x, y, sole_z)}"/>'
                      for i, (x, y) in enumerate(corners))
    return f"""
      <body name="{side}_hip_yaw_link" pos="{fmt(0, s * 0.096, -HIP_DROP)}">
        {inertial(1.0, (0, 0, 0), (0.08, 0.08, 0.08))}
        {joint(side + "_hip_yaw", (0, 0, 1), -0.8, 0.8, "hip_yaw")}
        <geom class="body" type="cylinder" size="0.045 0.03" pos="0 0 0.01" material="joint"/>
        <body name="{side}_hip_roll_link">
          {inertial(1.0, (0, 0, 0), (0.08, 0.08, 0.08))}
          {joint(side + "_hip_roll", (1, 0, 0), *roll, "hip_roll")}
          <geom class="body" type="cylinder" size="0.045 0.04" quat="0.7071068 0 0.7071068 0" material="joint"/>
          <body name="{side}_thigh">
            {inertial(3.0, (0, 0, -0.17), (0.1, 0.1, THIGH))}
            {joint(side + "_hip_pitch", (0, 1, 0), -2.0, 0.7, "hip_pitch")}
            <geom class="body" type="capsule" size="0.06" fromto="0 0 -0.03 0 0 {-THIGH + 0.04:.6g}" material="shell"/>
            <body name="{side}_shank" pos="0 0 {-THIGH:.6g}">
              {inertial(3.0, (0, 0, -0.16), (0.09, 0.09, SHANK))}
              {joint(side + "_knee", (0, 1, 0), 0.0, 2.4, "knee")}
              <geom class="body" type="cylinder" size="0.05 0.045" quat="0.7071068 0.7071068 0 0" material="joint"/>
              <geom class="body" type="capsule" size="0.05" fromto="0 0 -0.04 0 0 {-SHANK + 0.04:.6g}" material="shell"/>
              <body name="{side}_ankle_link" pos="0 0 {-SHANK:.6g}">
                {inertial(0.5, (0, 0, 0), (0.06, 0.06, 0.06))}
                {joint(side + "_ankle_pitch", (0, 1, 0), -1.0, 0.8, "ankle_pitch")}
                <geom class="body" type="cylinder" size="0.035 0.035" quat="0.7071068 0.7071068 0 0" material="joint"/>
                <body name="{side}_foot">
                  {inertial(1.5, (SOLE_CX, 0, sole_z + 0.035), (SOLE_X, SOLE_Y, 0.07))}
                  {joint(side + "_ankle_roll", (1, 0, 0), -0.6, 0.6, "ankle_roll")}
                  <geom class="body" type="box" size="0.05 0.04 0.03" pos="0.01 0 {sole_z + FOOT_H + 0.025:.6g}" material="shell"/>
                  <geom name="{side}f_box" class="foot" type="box" size="{fmt(SOLE_X / 2, SOLE_Y / 2, FOOT_H / 2)}" pos="{fmt(SOLE_CX, 0, sole_z + FOOT_H / 2)}"/>
                  <site name="{side}f_sole" class="frame" pos="{fmt(SOLE_CX, 0, sole_z)}"/>
{sites}
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>"""


def arm(side):
    s = 1 if side == "l" else -1
    roll = (-0.3, 2.6) if s > 0 else (-2.6, 0.3)
    # finger curl axes chosen so that positive angles close the hand on both sides (palm faces the body)
    curl = (-s, 0, 0)
    return f"""
        <body name="{side}_shoulder_pitch_link" pos="{fmt(0, s * 0.24, 0.40)}">
          {inertial(0.8, (0, 0, 0), (0.08, 0.08, 0.08))}
          {joint(side + "_shoulder_pitch", (0, 1, 0), -3.0, 1.0, "shoulder")}
          <geom class="body" type="cylinder" size="0.05 0.04" quat="0.7071068 0.7071068 0 0" material="joint"/>
          <body name="{side}_shoulder_roll_link">
            {inertial(0.8, (0, 0, -0.03), (0.08, 0.08, 0.08))}
            {joint(side + "_shoulder_roll", (1, 0, 0), *roll, "shoulder")}
            <body name="{side}_upper_arm">
              {inertial(2.0, (0, 0, -0.15), (0.08, 0.08, 0.305))}
              {joint(side + "_shoulder_yaw", (0, 0, 1), -1.8, 1.8, "shoulder")}
              <geom class="body" type="capsule" size="0.045" fromto="0 0 -0.02 0 0 -0.27" material="shell"/>
              <body name="{side}_elbow_link" pos="0 0 -0.305">
                {inertial(0.5, (0, 0, 0), (0.06, 0.06, 0.06))}
                {joint(side + "_elbow_pitch", (0, 1, 0), -2.5, 0.0, "elbow")}
                <geom class="body" type="cylinder" size="0.042 0.04" quat="0.7071068 0.7071068 0 0" material="joint"/>
                <body name="{side}_forearm">
                  {inertial(1.2, (0, 0, -0.11), (0.07, 0.07, 0.239))}
                  {joint(side + "_elbow_yaw", (0, 0, 1), -1.8, 1.8, "elbow")}
                  <geom class="body" type="capsule" size="0.038" fromto="0 0 -0.04 0 0 -0.21" material="shell"/>
                  <body name="{side}_wrist_roll_link" pos="0 0 -0.239">
                    {inertial(0.2, (0, 0, 0), (0.04, 0.04, 0.04))}
                    {joint(side + "_wrist_roll", (1, 0, 0), -0.8, 0.8, "wrist")}
                    <geom class="body" type="sphere" size="0.03" material="joint"/>
                    <body name="{side}_wrist_yaw_link">
                      {inertial(0.2, (0, 0, 0), (0.04, 0.04, 0.04))}
                      {joint(side + "_wrist_yaw", (0, 0, 1), -1.5, 1.5, "wrist")}
                      <body name="{side}_hand">
                        {inertial(0.5, (0, 0, -0.06), (0.05, 0.03, 0.1))}
                        {joint(side + "_wrist_pitch", (0, 1, 0), -1.2, 1.2, "wrist")}
                        <geom class="body" type="box" size="0.045 0.016 0.05" pos="0 0 -0.06" material="hand"/>
                        <site name="{side}h_palm" class="frame" pos="0 {-s * 0.016:.6g} -0.07"/>
                        <body name="{side}_thumb_link" pos="{fmt(0.04, -s * 0.012, -0.025)}">
                          {inertial(0.03, (0.01, 0, -0.005), (0.02, 0.02, 0.02))}
                          {joint(side + "_thumb_yaw", (0, 0, s), -0.3, 1.4, "hand")}
                          <geom class="body" type="capsule" size="0.011" fromto="0 0 0 0.02 0 -0.01" material="hand"/>
                          <body name="{side}_thumb_distal" pos="0.02 0 -0.01">
                            {inertial(0.02, (0.01, 0, -0.01), (0.02, 0.02, 0.03))}
                            {joint(side + "_thumb_pitch", curl, -0.2, 1.4, "hand")}
                            <geom class="body" type="capsule" size="0.009" fromto="0 0 0 0.015 0 -0.03" material="hand"/>
                          </body>
                        </body>
                        <body name="{side}_index_link" pos="0.032 0 -0.11">
                          {inertial(0.04, (0, 0, -0.03), (0.02, 0.02, 0.06))}
                          {joint(side + "_index", curl, -0.2, 1.6, "hand")}
                          <geom class="body" type="capsule" size="0.009" fromto="0 0 0 0 0 -0.06" material="hand"/>
                        </body>
                        <body name="{side}_middle_link" pos="0.01 0 -0.11">
                          {inertial(0.04, (0, 0, -0.03), (0.02, 0.02, 0.065))}
                          {joint(side + "_middle", curl, -0.2, 1.6, "hand")}
                          <geom class="body" type="capsule" size="0.009" fromto="0 0 0 0 0 -0.065" material="hand"/>
                        </body>
                        <body name="{side}_little_link" pos="-0.022 0 -0.11">
                          {inertial(0.05, (0, 0, -0.025), (0.04, 0.02, 0.055))}
                          {joint(side + "_little", curl, -0.2, 1.6, "hand")}
                          <geom class="body" type="box" size="0.02 0.009 0.028" pos="0 0 -0.028" material="hand"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>"""


def joint_names():
    legs = ["hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"]
    arms = ["shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow_pitch", "elbow_yaw", "wrist_roll",
            "wrist_yaw", "wrist_pitch", "thumb_yaw", "thumb_pitch", "index", "middle", "little"]
    # model order: pelvis children in document order (left leg, right leg, chest), then depth first
    names = [f"l_{j}" for j in legs] + [f"r_{j}" for j in legs] + ["chest_yaw", "chest_pitch"]
    names += ["head_yaw", "head_pitch"] + [f"l_{j}" for j in arms] + [f"r_{j}" for j in arms]
    return names


def stand_qpos():
    q = []
    for n in joint_names():
        if n[:2] in ("l_", "r_"):
            q.append(STAND[n[2:]][0 if n[0] == "l" else 1])
        else:
            q.append({"chest_yaw": 0.0, "chest_pitch": 0.0, "head_yaw": 0.0, "head_pitch": 0.1}[n])
    return [0, 0, STAND_Z, 1, 0, 0, 0] + q


def main():
    qpos = stand_qpos()
    xml = f"""<!-- Generated by make_humanoid.py: edit that script, not this file. -->
<mujoco model="frugal_humanoid">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <!-- 1 kHz; the servos are computed by frugal's simulator (explicit PD on top of the
       semi-implicit Euler step), the armature keeps them stable at this step. -->
  <option timestep="0.001" integrator="Euler" cone="elliptic" impratio="10"/>
  <size nkey="1"/>
  <visual>
    <global offwidth="1920" offheight="1440" azimuth="150" elevation="-15"/>
    <quality shadowsize="4096" offsamples="8"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <map znear="0.01" zfar="50"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.72 0.82 0.92" rgb2="0.95 0.96 0.98" width="512" height="512"/>
    <texture name="checker" type="2d" builtin="checker" rgb1="0.84 0.84 0.82" rgb2="0.70 0.72 0.74" width="512" height="512"/>
    <material name="floor" texture="checker" texrepeat="2 2" texuniform="true" reflectance="0.06"/>
    <material name="shell" rgba="0.86 0.87 0.90 1" specular="0.4" shininess="0.5"/>
    <material name="joint" rgba="0.22 0.24 0.28 1" specular="0.3"/>
    <material name="hand" rgba="0.30 0.32 0.36 1"/>
    <material name="accent" rgba="0.12 0.38 0.70 1" specular="0.4"/>
    <material name="sole" rgba="0.16 0.17 0.20 1"/>
  </asset>
  <default>
    <!-- Collision filter: the floor (type 1, affinity 1|2) touches the soles (type 1, affinity 1)
         and every other body geom (type 2, affinity 0); body parts never touch each other or the feet. -->
    <geom contype="2" conaffinity="0" condim="3" friction="0.9 0.005 0.0001"/>
    <joint limited="true" damping="0.1"/>
    <motor ctrllimited="false"/>
    <site size="0.01" rgba="0.9 0.2 0.2 1" group="4"/>
    <default class="body"><geom group="1"/></default>
    <default class="foot"><geom contype="1" conaffinity="1" material="sole" solref="0.004 1" solimp="0.95 0.99 0.001" group="1"/></default>
    <default class="corner"><site size="0.008" rgba="0.9 0.3 0.1 1"/></default>
    <default class="frame"><site size="0.012" rgba="0.1 0.7 0.2 1"/></default>
    <!-- Armature: reflected rotor inertia of geared servos (kg m^2). -->
    <default class="hip_yaw"><joint armature="0.05" damping="0.2"/></default>
    <default class="hip_roll"><joint armature="0.08" damping="0.2"/></default>
    <default class="hip_pitch"><joint armature="0.1" damping="0.2"/></default>
    <default class="knee"><joint armature="0.1" damping="0.2"/></default>
    <default class="ankle_pitch"><joint armature="0.06" damping="0.2"/></default>
    <default class="ankle_roll"><joint armature="0.05" damping="0.2"/></default>
    <default class="chest"><joint armature="0.1" damping="0.2"/></default>
    <default class="head"><joint armature="0.01" damping="0.05"/></default>
    <default class="shoulder"><joint armature="0.05" damping="0.1"/></default>
    <default class="elbow"><joint armature="0.03" damping="0.1"/></default>
    <default class="wrist"><joint armature="0.01" damping="0.05"/></default>
    <default class="hand"><joint armature="0.01" damping="0.01"/></default>
  </default>
  <worldbody>
    <light name="sun" directional="true" pos="0 0 5" dir="-0.3 0.4 -1" diffuse="0.55 0.55 0.55" specular="0.2 0.2 0.2" castshadow="true"/>
    <light name="fill" directional="true" pos="0 0 5" dir="0.5 -0.6 -0.6" diffuse="0.2 0.2 0.2" specular="0 0 0" castshadow="false"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor" contype="1" conaffinity="3" condim="3" friction="0.9 0.005 0.0001" solref="0.004 1" solimp="0.95 0.99 0.001"/>
    <body name="pelvis" pos="0 0 {STAND_Z:.12g}">
      <freejoint name="root"/>
      {inertial(10.0, (0, 0, 0), (0.2, 0.3, 0.15))}
      <geom class="body" type="box" size="0.09 0.14 0.07" material="shell"/>
      <geom class="body" type="box" size="0.092 0.142 0.02" pos="0 0 0.04" material="accent"/>
{leg("l")}
{leg("r")}
      <body name="chest_link" pos="0 0 0.10">
        {inertial(3.0, (0, 0, 0.02), (0.15, 0.25, 0.08))}
        {joint("chest_yaw", (0, 0, 1), -0.8, 0.8, "chest")}
        <geom class="body" type="cylinder" size="0.08 0.03" pos="0 0 0.01" material="joint"/>
        <body name="torso" pos="0 0 0.05">
          {inertial(14.0, (0, 0, 0.22), (0.22, 0.36, 0.45))}
          {joint("chest_pitch", (0, 1, 0), -0.3, 0.8, "chest")}
          <geom class="body" type="box" size="0.1 0.15 0.11" pos="0 0 0.11" material="shell"/>
          <geom class="body" type="box" size="0.115 0.19 0.11" pos="0 0 0.31" material="shell"/>
          <geom class="body" type="box" size="0.118 0.12 0.06" pos="0.004 0 0.31" material="accent"/>
          <site name="torso_site" class="frame" pos="0 0 0.22"/>
          <body name="neck_link" pos="0 0 0.47">
            {inertial(0.5, (0, 0, 0), (0.06, 0.06, 0.06))}
            {joint("head_yaw", (0, 0, 1), -1.2, 1.2, "head")}
            <geom class="body" type="cylinder" size="0.035 0.04" material="joint"/>
            <body name="head" pos="0 0 0.05">
              {inertial(3.0, (0.01, 0, 0.11), (0.2, 0.18, 0.22))}
              {joint("head_pitch", (0, 1, 0), -0.6, 0.8, "head")}
              <geom class="body" type="ellipsoid" size="0.1 0.09 0.115" pos="0.01 0 0.11" material="shell"/>
              <geom class="body" type="box" size="0.02 0.07 0.025" pos="0.09 0 0.12" material="joint"/>
            </body>
          </body>
{arm("l")}
{arm("r")}
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <!-- Torque motors, one per joint, in joint order. frugal's simulator computes the servo
         tau = clamp(kp (q_ref - q) + kv (qd_ref - qd) + tau_ff, +-tau_max) with gains and limits from
         robot.json (the clamp is on the sum, which a position+velocity actuator pair cannot do). -->
{chr(10).join(f'    <motor name="{n}" joint="{n}"/>' for n in joint_names())}
  </actuator>
  <keyframe>
    <key name="stand" qpos="{' '.join(f'{x:.12g}' for x in qpos)}"/>
  </keyframe>
</mujoco>
"""
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "humanoid.xml")
    with open(out, "w") as f:
        f.write(xml)
    print(f"wrote {out}: {len(joint_names())} joints, stand z = {STAND_Z:.6f} m")


if __name__ == "__main__":
    main()
