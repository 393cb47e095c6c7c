#!/usr/bin/python3
"""Writes kid.urdf and meshes/head.stl: frugal_kid, frugal's second humanoid, as a URDF.

A 1.3 m, 35 kg robot written the way a user's URDF comes: link frames at the joints, full inertia
tensors (a few with products of inertia), <limit effort velocity>, <dynamics damping friction>,
ros_control <transmission>s on the motorised joints only, URDF <mimic> grippers (one of them a mimic
of a mimic), passive toes (no transmission, effort 0), massless fixed frame links (IMU, camera) and
a fixed battery link with mass, one visual mesh given by a package:// URI, materials, no MuJoCo
extension, no floor, no sites, no keyframe. Everything frugal needs beyond this file (sole
rectangles, hand frames, nominal posture, servo gains, armature) lives in robot.json.

36 joints: legs 2 x 6 motorised + 2 passive toes, waist yaw, neck yaw, arms 2 x 6 (shoulder
pitch/roll/yaw, elbow, wrist yaw/pitch), grippers 2 x 4 (one motorised driver, three mimic followers).

Run:  /usr/bin/python3 models/kid/make_kid.py   (rewrites kid.urdf and meshes/head.stl beside this file)
Standard library only.
"""
import math
import os
import struct

NAME = "frugal_kid"

# Leg dimensions (m): pelvis origin to hip pitch axis, thigh, shank, ankle axis to sole.
HIP_Y, HIP_YAW_DROP, HIP_ROLL_DROP = 0.07, 0.06, 0.04
THIGH, SHANK, ANKLE_TO_SOLE = 0.27, 0.27, 0.06
# Sole box (on the foot link, heel to ball) and toe box (on the passive toe link), m.
SOLE_X, SOLE_Y, SOLE_H, SOLE_CX = 0.15, 0.09, 0.025, 0.015
TOE_X, TOE_H, TOE_HINGE_Z = 0.045, 0.02, 0.01   # toe hinge 1 cm above the sole plane
# Upper body (m).
WAIST_Z, TORSO_X, TORSO_Y, TORSO_Z = 0.07, 0.16, 0.26, 0.32
SHOULDER_Y, SHOULDER_Z, NECK_Z, HEAD_H = 0.155, 0.27, 0.33, 0.20
UPPER_ARM, FOREARM, WRIST_GAP = 0.20, 0.15, 0.02
FINGER_Y, FINGER_Z, PROXIMAL, DISTAL = 0.018, -0.065, 0.04, 0.03


def fmt(*v):
    return " ".join(f"{x:.6g}" for x in v)


def fmt_angle(*v):  # enough digits that pi/2 stays pi/2
    return " ".join(f"{x:.10g}" for x in v)


def box_inertia(m, lx, ly, lz):
    return (m * (ly * ly + lz * lz) / 12, m * (lx * lx + lz * lz) / 12, m * (lx * lx + ly * ly) / 12)


def cylinder_inertia(m, r, h):  # axis z
    side = m * (3 * r * r + h * h) / 12
    return (side, side, m * r * r / 2)


class Urdf:
    def __init__(self):
        self.parts = []
        self.joints = []   # (name, kind, mimic or None, effort)

    def add(self, text):
        self.parts.append(text)

    def link(self, name, mass=None, com=(0, 0, 0), inertia=None, products=(0, 0, 0), shapes=(), visual_only=()):
        """shapes: (geometry xml, xyz, rpy, material) used as both visual and collision;
        visual_only: the same tuple, visual only."""
        out = [f'  <link name="{name}">']
        if mass is not None:
            ixx, iyy, izz = inertia
            ixy, ixz, iyz = products
            out.append(f'    <inertial>\n      <origin xyz="{fmt(*com)}" rpy="0 0 0"/>\n      <mass value="{mass:.6g}"/>\n'
                       f'      <inertia ixx="{ixx:.6g}" ixy="{ixy:.6g}" ixz="{ixz:.6g}" iyy="{iyy:.6g}" iyz="{iyz:.6g}" izz="{izz:.6g}"/>\n'
                       f'    </inertial>')
        for geometry, xyz, rpy, material in list(shapes) + list(visual_only):
            out.append(f'    <visual>\n      <origin xyz="{fmt(*xyz)}" rpy="{fmt_angle(*rpy)}"/>\n      <geometry>{geometry}</geometry>\n'
                       f'      <material name="{material}"/>\n    </visual>')
        for geometry, xyz, rpy, _ in shapes:
            out.append(f'    <collision>\n      <origin xyz="{fmt(*xyz)}" rpy="{fmt_angle(*rpy)}"/>\n      <geometry>{geometry}</geometry>\n'
                       f'    </collision>')
        out.append('  </link>')
        self.add("\n".join(out))

    def joint(self, name, parent, child, xyz, axis=None, kind="revolute", lower=0.0, upper=0.0, effort=0.0,
              velocity=0.0, damping=None, friction=None, mimic=None, rpy=(0, 0, 0)):
        out = [f'  <joint name="{name}" type="{kind}">', f'    <parent link="{parent}"/>', f'    <child link="{child}"/>',
               f'    <origin xyz="{fmt(*xyz)}" rpy="{fmt_angle(*rpy)}"/>']
        if kind != "fixed":
            out.append(f'    <axis xyz="{fmt(*axis)}"/>')
            out.append(f'    <limit lower="{lower:.6g}" upper="{upper:.6g}" effort="{effort:.6g}" velocity="{velocity:.6g}"/>')
            if damping is not None or friction is not None:
                out.append(f'    <dynamics damping="{damping or 0:.6g}" friction="{friction or 0:.6g}"/>')
            if mimic:
                driver, multiplier, offset = mimic
                out.append(f'    <mimic joint="{driver}" multiplier="{multiplier:.6g}" offset="{offset:.6g}"/>')
            self.joints.append((name, kind, mimic, effort))
        out.append('  </joint>')
        self.add("\n".join(out))


def box(lx, ly, lz):
    return f'<box size="{fmt(lx, ly, lz)}"/>'


def cylinder(r, length):
    return f'<cylinder radius="{r:.6g}" length="{length:.6g}"/>'


def sphere(r):
    return f'<sphere radius="{r:.6g}"/>'


def leg(u, side):
    s = 1 if side == "l" else -1
    p = side + "_"
    roll = (-0.35, 0.6) if s > 0 else (-0.6, 0.35)
    yaw = (-0.4, 0.8) if s > 0 else (-0.8, 0.4)
    u.link(p + "hip_yaw_link", 0.5, (0, 0, -0.02), box_inertia(0.5, 0.06, 0.06, 0.06),
           shapes=[(cylinder(0.035, 0.03), (0, 0, 0), (0, 0, 0), "dark")])
    u.joint(p + "hip_yaw", "pelvis", p + "hip_yaw_link", (0, s * HIP_Y, -HIP_YAW_DROP), (0, 0, 1), lower=yaw[0],
            upper=yaw[1], effort=25, velocity=7, damping=0.1, friction=0.05)
    u.link(p + "hip_roll_link", 0.6, (0, 0, 0), box_inertia(0.6, 0.07, 0.06, 0.06),
           shapes=[(cylinder(0.035, 0.06), (0, 0, 0), (0, math.pi / 2, 0), "dark")])
    u.joint(p + "hip_roll", p + "hip_yaw_link", p + "hip_roll_link", (0, 0, -HIP_ROLL_DROP), (1, 0, 0), lower=roll[0],
            upper=roll[1], effort=40, velocity=7, damping=0.1, friction=0.05)
    u.link(p + "thigh", 2.2, (0, s * 0.005, -0.12), box_inertia(2.2, 0.08, 0.08, THIGH), products=(0, 2e-4, 0),
           shapes=[(cylinder(0.045, THIGH - 0.07), (0, 0, -THIGH / 2), (0, 0, 0), "shell")])
    u.joint(p + "hip_pitch", p + "hip_roll_link", p + "thigh", (0, 0, 0), (0, 1, 0), lower=-1.8, upper=0.6, effort=60,
            velocity=7, damping=0.1, friction=0.05)
    u.link(p + "shank", 1.5, (0, 0, -0.11), box_inertia(1.5, 0.07, 0.07, SHANK), products=(0, -1e-4, 0),
           shapes=[(cylinder(0.04, SHANK - 0.07), (0, 0, -SHANK / 2), (0, 0, 0), "shell")])
    u.joint(p + "knee", p + "thigh", p + "shank", (0, 0, -THIGH), (0, 1, 0), lower=0.0, upper=2.2, effort=60, velocity=8,
            damping=0.1, friction=0.05)
    u.link(p + "ankle_link", 0.25, (0, 0, 0), box_inertia(0.25, 0.05, 0.05, 0.05))
    u.joint(p + "ankle_pitch", p + "shank", p + "ankle_link", (0, 0, -SHANK), (0, 1, 0), lower=-1.0, upper=0.7, effort=40,
            velocity=9, damping=0.1, friction=0.05)
    sole_z = -ANKLE_TO_SOLE
    u.link(p + "foot", 0.7, (SOLE_CX, 0, sole_z + 0.02), box_inertia(0.7, SOLE_X, SOLE_Y, 0.04),
           shapes=[(box(SOLE_X, SOLE_Y, SOLE_H), (SOLE_CX, 0, sole_z + SOLE_H / 2), (0, 0, 0), "sole"),
                   (box(0.06, 0.06, 0.035), (0.0, 0, sole_z + SOLE_H + 0.0175), (0, 0, 0), "shell")])
    u.joint(p + "ankle_roll", p + "ankle_link", p + "foot", (0, 0, 0), (1, 0, 0), lower=-0.4, upper=0.4, effort=25,
            velocity=9, damping=0.1, friction=0.05)
    # Passive toe: no motor (effort 0, no transmission). It can only bend up (negative about +y);
    # standing, the floor and its upper limit hold it flat.
    toe_x = SOLE_CX + SOLE_X / 2
    u.link(p + "toe", 0.08, (TOE_X / 2, 0, TOE_H / 2 - TOE_HINGE_Z), box_inertia(0.08, TOE_X, SOLE_Y, TOE_H),
           shapes=[(box(TOE_X - 0.002, SOLE_Y, TOE_H), (TOE_X / 2 + 0.001, 0, TOE_H / 2 - TOE_HINGE_Z), (0, 0, 0), "sole")])
    u.joint(p + "toe", p + "foot", p + "toe", (toe_x, 0, sole_z + TOE_HINGE_Z), (0, 1, 0), lower=-0.8, upper=0.0, effort=0,
            velocity=20, damping=0.05, friction=0.02)


def arm(u, side):
    s = 1 if side == "l" else -1
    p = side + "_"
    roll = (-0.3, 2.5) if s > 0 else (-2.5, 0.3)
    u.link(p + "shoulder_pitch_link", 0.35, (0, s * 0.02, 0), box_inertia(0.35, 0.06, 0.06, 0.06),
           shapes=[(cylinder(0.035, 0.05), (0, s * 0.02, 0), (math.pi / 2, 0, 0), "dark")])
    u.joint(p + "shoulder_pitch", "torso", p + "shoulder_pitch_link", (0, s * SHOULDER_Y, SHOULDER_Z), (0, 1, 0), lower=-3.0,
            upper=1.0, effort=20, velocity=8, damping=0.05, friction=0.02)
    u.link(p + "shoulder_roll_link", 0.35, (0, 0, -0.02), box_inertia(0.35, 0.06, 0.06, 0.06))
    u.joint(p + "shoulder_roll", p + "shoulder_pitch_link", p + "shoulder_roll_link", (0, s * 0.04, 0), (1, 0, 0),
            lower=roll[0], upper=roll[1], effort=20, velocity=8, damping=0.05, friction=0.02)
    u.link(p + "upper_arm", 1.0, (0, 0, -0.07), cylinder_inertia(1.0, 0.035, UPPER_ARM - 0.04),
           shapes=[(cylinder(0.035, UPPER_ARM - 0.07), (0, 0, -(UPPER_ARM - 0.04) / 2), (0, 0, 0), "shell")])
    u.joint(p + "shoulder_yaw", p + "shoulder_roll_link", p + "upper_arm", (0, 0, -0.04), (0, 0, 1), lower=-1.6, upper=1.6,
            effort=12, velocity=8, damping=0.05, friction=0.02)
    u.link(p + "forearm", 0.7, (0, 0, -0.065), cylinder_inertia(0.7, 0.03, FOREARM), products=(0, 0, s * 5e-5),
           shapes=[(cylinder(0.03, FOREARM - 0.05), (0, 0, -FOREARM / 2), (0, 0, 0), "shell")])
    u.joint(p + "elbow", p + "upper_arm", p + "forearm", (0, 0, -(UPPER_ARM - 0.04)), (0, 1, 0), lower=-2.4, upper=0.0,
            effort=15, velocity=8, damping=0.05, friction=0.02)
    u.link(p + "wrist_yaw_link", 0.25, (0, 0, -0.01), box_inertia(0.25, 0.04, 0.04, 0.04),
           shapes=[(sphere(0.025), (0, 0, 0), (0, 0, 0), "dark")])
    u.joint(p + "wrist_yaw", p + "forearm", p + "wrist_yaw_link", (0, 0, -FOREARM), (0, 0, 1), lower=-1.6, upper=1.6,
            effort=5, velocity=10, damping=0.02, friction=0.01)
    u.link(p + "palm", 0.3, (0, 0, -0.035), box_inertia(0.3, 0.06, 0.03, 0.06),
           shapes=[(box(0.06, 0.03, 0.05), (0, 0, -0.035), (0, 0, 0), "dark")])
    u.joint(p + "wrist_pitch", p + "wrist_yaw_link", p + "palm", (0, 0, -WRIST_GAP), (0, 1, 0), lower=-1.2, upper=1.2,
            effort=5, velocity=10, damping=0.02, friction=0.01)
    # Gripper: finger a (driver, motorised) and finger b open across the palm (y); positive = open.
    # b = -a; a's tip = -0.5 a - 0.1; b's tip mimics b (a mimic of a mimic): -0.5 b + 0.1.
    axis = (s, 0, 0)
    for f, fy in (("a", s * FINGER_Y), ("b", -s * FINGER_Y)):
        u.link(p + "finger_" + f, 0.03, (0, 0, -PROXIMAL / 2), box_inertia(0.03, 0.015, 0.015, PROXIMAL),
               shapes=[(box(0.015, 0.012, PROXIMAL), (0, 0, -PROXIMAL / 2), (0, 0, 0), "dark")])
        u.link(p + "finger_" + f + "_tip", 0.015, (0, 0, -DISTAL / 2), box_inertia(0.015, 0.012, 0.012, DISTAL),
               shapes=[(box(0.012, 0.01, DISTAL), (0, 0, -DISTAL / 2), (0, 0, 0), "dark")])
    u.joint(p + "grip", p + "palm", p + "finger_a", (0, s * FINGER_Y, FINGER_Z), axis, lower=-0.2, upper=0.8, effort=3,
            velocity=6, damping=0.01, friction=0.005)
    u.joint(p + "grip_b", p + "palm", p + "finger_b", (0, -s * FINGER_Y, FINGER_Z), axis, lower=-0.8, upper=0.2, effort=3,
            velocity=6, damping=0.01, mimic=(p + "grip", -1.0, 0.0))
    u.joint(p + "grip_a_tip", p + "finger_a", p + "finger_a_tip", (0, 0, -PROXIMAL), axis, lower=-0.6, upper=0.1, effort=1,
            velocity=6, damping=0.005, mimic=(p + "grip", -0.5, -0.1))
    u.joint(p + "grip_b_tip", p + "finger_b", p + "finger_b_tip", (0, 0, -PROXIMAL), axis, lower=-0.1, upper=0.6, effort=1,
            velocity=6, damping=0.005, mimic=(p + "grip_b", -0.5, 0.1))


def upper_body(u):
    u.link("torso", 8.5, (-0.005, 0, 0.16), box_inertia(8.5, TORSO_X, TORSO_Y, TORSO_Z), products=(0, -0.002, 0),
           shapes=[(box(TORSO_X, TORSO_Y, TORSO_Z - 0.04), (0, 0, TORSO_Z / 2 + 0.02), (0, 0, 0), "shell"),
                   (cylinder(0.06, 0.04), (0, 0, 0.02), (0, 0, 0), "dark")])
    u.joint("waist_yaw", "pelvis", "torso", (0, 0, WAIST_Z), (0, 0, 1), lower=-1.0, upper=1.0, effort=40, velocity=6,
            damping=0.1, friction=0.05)
    # Fixed links: a battery pack with mass, an IMU and a camera frame without any.
    u.link("battery", 1.5, (0, 0, 0), box_inertia(1.5, 0.05, 0.18, 0.14),
           shapes=[(box(0.05, 0.18, 0.14), (0, 0, 0), (0, 0, 0), "accent")])
    u.joint("battery_mount", "torso", "battery", (-TORSO_X / 2 - 0.025, 0, 0.15), kind="fixed")
    u.link("imu_link")
    u.joint("imu_mount", "torso", "imu_link", (0, 0, 0.10), kind="fixed", rpy=(0, 0, math.pi))
    u.link("head", 1.8, (0.01, 0, HEAD_H / 2 - 0.005), box_inertia(1.8, 0.15, 0.14, HEAD_H - 0.02),
           shapes=[(box(0.14, 0.13, HEAD_H - 0.02), (0.01, 0, HEAD_H / 2), (0, 0, 0), "shell")],
           visual_only=[(f'<mesh filename="package://{NAME}/meshes/head.stl"/>', (0.01, 0, HEAD_H / 2), (0, 0, 0), "accent")])
    u.joint("neck_yaw", "torso", "head", (0, 0, NECK_Z), (0, 0, 1), lower=-1.2, upper=1.2, effort=5, velocity=8,
            damping=0.02, friction=0.01)
    u.link("camera_link")
    u.joint("camera_mount", "head", "camera_link", (0.08, 0, 0.11), kind="fixed", rpy=(-math.pi / 2, 0, -math.pi / 2))


def head_stl(path, a=0.078, b=0.07, c=0.1, n_lon=12, n_lat=8):
    """A closed low-poly ellipsoid (semi-axes a, b, c) as a binary STL."""
    def pt(i, j):
        th = math.pi * j / n_lat
        ph = 2 * math.pi * i / n_lon
        return (a * math.sin(th) * math.cos(ph), b * math.sin(th) * math.sin(ph), c * math.cos(th))
    tris = []
    for j in range(n_lat):
        for i in range(n_lon):
            p00, p10, p01, p11 = pt(i, j), pt(i + 1, j), pt(i, j + 1), pt(i + 1, j + 1)
            if j > 0:
                tris.append((p00, p01, p10))
            if j < n_lat - 1:
                tris.append((p10, p01, p11))
    with open(path, "wb") as f:
        f.write(b"frugal_kid head".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            u = [t[1][k] - t[0][k] for k in range(3)]
            v = [t[2][k] - t[0][k] for k in range(3)]
            nrm = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
            ln = math.sqrt(sum(x * x for x in nrm)) or 1
            f.write(struct.pack("<3f", *(x / ln for x in nrm)))
            for p in t:
                f.write(struct.pack("<3f", *p))
            f.write(struct.pack("<H", 0))
    return len(tris)


def transmissions(u):
    out = []
    for name, _, mimic, effort in u.joints:
        if mimic or effort == 0:   # mimic followers are moved by their driver, the toes by nothing
            continue
        out.append(f'  <transmission name="{name}_trans">\n    <type>transmission_interface/SimpleTransmission</type>\n'
                   f'    <joint name="{name}"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>\n'
                   f'    <actuator name="{name}_motor"><mechanicalReduction>1</mechanicalReduction></actuator>\n'
                   f'  </transmission>')
    return "\n".join(out)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    u = Urdf()
    u.link("pelvis", 5.5, (0, 0, 0.01), box_inertia(5.5, 0.14, 0.22, 0.10), products=(0, 0.001, 0),
           shapes=[(box(0.14, 0.22, 0.10), (0, 0, 0.01), (0, 0, 0), "shell")])
    # File order on purpose not the kinematic depth-first order: upper body, then legs.
    upper_body(u)
    arm(u, "l")
    arm(u, "r")
    leg(u, "l")
    leg(u, "r")
    materials = "\n".join(f'  <material name="{n}"><color rgba="{c}"/></material>' for n, c in
                          (("shell", "0.88 0.89 0.91 1"), ("dark", "0.22 0.24 0.28 1"), ("sole", "0.15 0.16 0.18 1"),
                           ("accent", "0.85 0.45 0.12 1")))
    text = (f'<?xml version="1.0"?>\n<!-- Generated by make_kid.py: edit that script, not this file. -->\n'
            f'<robot name="{NAME}">\n{materials}\n' + "\n".join(u.parts) + "\n" + transmissions(u) + "\n</robot>\n")
    with open(os.path.join(here, "kid.urdf"), "w") as f:
        f.write(text)
    os.makedirs(os.path.join(here, "meshes"), exist_ok=True)
    ntri = head_stl(os.path.join(here, "meshes", "head.stl"))
    n = len(u.joints)
    mimic = [j for j in u.joints if j[2]]
    passive = [j for j in u.joints if not j[2] and j[3] == 0]
    mass = sum(float(x.split('"')[1]) for x in text.split("<mass value=")[1:])
    height = HIP_YAW_DROP + HIP_ROLL_DROP + THIGH + SHANK + ANKLE_TO_SOLE + WAIST_Z + NECK_Z + HEAD_H
    print(f"wrote kid.urdf: {n} joints ({n - len(mimic) - len(passive)} motorised, {len(mimic)} mimic, "
          f"{len(passive)} passive), {mass:.2f} kg, {height:.2f} m tall with straight legs; meshes/head.stl: {ntri} triangles")


if __name__ == "__main__":
    main()
