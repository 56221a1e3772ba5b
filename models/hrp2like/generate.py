#!/usr/bin/env python3
"""Writes hrp2like.xml: an HRP-2-like humanoid for MuJoCo 2.2.2.

Public HRP-2 numbers (README.md, "What is public and what is estimated") fix the kinematics of the legs, chest and head; the arm
lengths, link masses, inertias and most joint limits are estimates (see README.md). Every body
frame is world-aligned at q = 0, so the joint axes are plain x (roll), y (pitch), z (yaw).
Run:  python3 models/hrp2like/generate.py > models/hrp2like/hrp2like.xml
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from humanoid_mjcf import X, Y, Z, MjcfWriter, box_inertia, fmt, mirror  # noqa: E402

THIGH = 0.300
SHANK = 0.300
ANKLE_TO_SOLE = 0.105
HIP_LATERAL = 0.095
SOLE_X, SOLE_Y, SOLE_THICKNESS = 0.2172, 0.138, 0.02
CHEST_FROM_WAIST = (0.032, 0.0, 0.3507)
HEAD_FROM_CHEST = (0.0, 0.0, 0.2973)
SHOULDER_FROM_CHEST = (0.008, 0.250, 0.181)  # estimate
UPPER_ARM, FOREARM, WRIST_TO_HAND = 0.250, 0.250, 0.100  # estimates

HALF_SIT_LEG = (0.0, 0.0, -26.0, 50.0, -24.0, 0.0)  # degrees
HALF_SIT_RARM = (15.0, -10.0, 0.0, -30.0, 0.0, 0.0)  # degrees, then the hand in radians
HALF_SIT_HAND = 0.1


def waist_height():
    """Waist height that puts the soles exactly on z = 0 in the half-sitting pose (hip joints
    lie at the waist height; thigh and shank tilt by the accumulated pitch angles)."""
    hip, knee = math.radians(HALF_SIT_LEG[2]), math.radians(HALF_SIT_LEG[3])
    return THIGH * math.cos(hip) + SHANK * math.cos(hip + knee) + ANKLE_TO_SOLE


def leg(w, side):
    s = 1.0 if side == "left" else -1.0
    arm_leg = 0.1  # kg·m², reduction-geared leg motors
    p = f"{side}_"
    # name, axis, right-side range (deg), effort
    w.body(p + "hip_yaw_link", (0, s * HIP_LATERAL, 0), 0.6, (0, 0, 0.02), (0.08, 0.08, 0.06),
           (p + "hip_yaw", Z, mirror((-45, 30), side, Z), 150, arm_leg))
    w.body(p + "hip_roll_link", (0, 0, 0), 1.0, (0, 0, 0), (0.1, 0.1, 0.1),
           (p + "hip_roll", X, mirror((-35, 20), side, X), 250, arm_leg))
    w.body(p + "thigh", (0, 0, 0), 3.8, (0, 0, -0.12), (0.12, 0.12, THIGH),
           (p + "hip_pitch", Y, (-125, 42), 300, arm_leg))
    w.line(f'<geom name="{p}thigh" type="capsule" fromto="0 0 -0.03 0 0 {-THIGH + 0.03:.6g}" '
           f'size="0.055"/>')
    w.body(p + "shank", (0, 0, -THIGH), 2.6, (0, 0, -0.13), (0.1, 0.1, SHANK),
           (p + "knee", Y, (0, 150), 300, arm_leg))
    w.line(f'<geom name="{p}shank" type="capsule" fromto="0 0 -0.03 0 0 {-SHANK + 0.05:.6g}" '
           f'size="0.05"/>')
    w.body(p + "ankle_link", (0, 0, -SHANK), 0.4, (0, 0, 0), (0.06, 0.06, 0.06),
           (p + "ankle_pitch", Y, (-75, 42), 250, arm_leg))
    w.body(p + "foot", (0, 0, 0), 1.1, (0.01, 0, -0.08), (SOLE_X, SOLE_Y, 0.05),
           (p + "ankle_roll", X, (-20, 20), 150, arm_leg))
    # The sole box: its bottom face is the sole (ANKLE_TO_SOLE below the ankle axes).
    w.line(f'<geom name="{p}sole" class="sole" type="box" '
           f'size="{SOLE_X / 2:.6g} {SOLE_Y / 2:.6g} {SOLE_THICKNESS / 2:.6g}" '
           f'pos="0 0 {-ANKLE_TO_SOLE + SOLE_THICKNESS / 2:.6g}"/>')
    w.line(f'<geom name="{p}ankle" type="box" size="0.05 0.045 0.04" pos="0 0 -0.045"/>')
    w.line(f'<site name="{p}sole" pos="0 0 {-ANKLE_TO_SOLE:.6g}" size="0.01"/>')
    for tag in ["body"] * 6:
        w.close(tag)


def arm(w, side):
    s = 1.0 if side == "left" else -1.0
    p = f"{side}_"
    a = 0.03  # kg·m² armature of the arm motors
    sx, sy, sz = SHOULDER_FROM_CHEST
    w.body(p + "shoulder_pitch_link", (sx, s * sy, sz), 0.7, (0, 0, 0), (0.08, 0.08, 0.08),
           (p + "shoulder_pitch", Y, (-180, 60), 100, a))
    w.line(f'<geom name="{p}shoulder" type="sphere" size="0.055"/>')
    w.body(p + "shoulder_roll_link", (0, 0, 0), 0.6, (0, 0, 0), (0.08, 0.08, 0.08),
           (p + "shoulder_roll", X, mirror((-95, 10), side, X), 100, a))
    w.body(p + "upper_arm", (0, 0, 0), 1.4, (0, 0, -0.12), (0.09, 0.09, UPPER_ARM),
           (p + "shoulder_yaw", Z, mirror((-90, 90), side, Z), 70, a))
    w.line(f'<geom name="{p}upper_arm" type="capsule" fromto="0 0 -0.05 0 0 {-UPPER_ARM + 0.03:.6g}" '
           f'size="0.045"/>')
    w.body(p + "forearm", (0, 0, -UPPER_ARM), 1.0, (0, 0, -0.11), (0.08, 0.08, FOREARM),
           (p + "elbow", Y, (-135, 0), 70, a))
    w.line(f'<geom name="{p}forearm" type="capsule" fromto="0 0 0 0 0 {-FOREARM + 0.04:.6g}" '
           f'size="0.04"/>')
    w.body(p + "wrist_yaw_link", (0, 0, -FOREARM), 0.4, (0, 0, 0), (0.06, 0.06, 0.06),
           (p + "wrist_yaw", Z, mirror((-90, 90), side, Z), 50, a))
    w.body(p + "wrist_pitch_link", (0, 0, 0), 0.6, (0, 0, -0.06), (0.05, 0.08, 0.12),
           (p + "wrist_pitch", Y, (-90, 60), 50, a))
    w.line(f'<geom name="{p}palm" type="box" size="0.025 0.04 0.06" pos="0 0 -0.06"/>')
    w.line(f'<site name="{p}hand" pos="0 0 {-WRIST_TO_HAND:.6g}" size="0.015"/>')
    w.body(p + "gripper", (0, s * 0.02, -0.06), 0.3, (0, 0, -0.04), (0.03, 0.02, 0.08),
           (p + "hand", X if side == "right" else (-1, 0, 0), (-60, 60), 20, 0.005))
    # (the left gripper axis is -x, so the same hand angle opens both grippers alike)
    w.line(f'<geom name="{p}finger" type="box" size="0.012 0.01 0.04" pos="0 0 -0.04"/>')
    for tag in ["body"] * 7:
        w.close(tag)


def main():
    w = MjcfWriter()
    z0 = waist_height()
    w.open('<body name="waist" pos="0 0 %.15g">' % z0)
    w.line('<freejoint name="root"/>')
    w.line(f'<inertial pos="-0.01 0 0.12" mass="9" diaginertia="{fmt(box_inertia(9, (0.2, 0.3, 0.35)))}"/>')
    w.line('<geom name="waist" type="box" size="0.09 0.14 0.1" pos="-0.01 0 0.07"/>')
    w.line('<geom name="trunk" type="box" size="0.08 0.11 0.08" pos="0 0 0.25"/>')
    leg(w, "right")
    leg(w, "left")
    cx, cy, cz = CHEST_FROM_WAIST
    w.body("chest_yaw_link", (cx, cy, cz), 1.0, (0, 0, 0), (0.1, 0.1, 0.06),
           ("chest_yaw", Z, (-45, 45), 200, 0.1))
    w.body("chest", (0, 0, 0), 17.0, (-0.02, 0, 0.13), (0.25, 0.3, 0.3),
           ("chest_pitch", Y, (-5, 60), 200, 0.1))
    w.line('<geom name="chest" type="box" size="0.12 0.15 0.13" pos="-0.02 0 0.13"/>')
    w.line('<site name="torso" pos="0 0 0" size="0.02"/>')
    hx, hy, hz = HEAD_FROM_CHEST
    w.body("head_yaw_link", (hx, hy, hz), 0.3, (0, 0, 0), (0.05, 0.05, 0.05),
           ("head_yaw", Z, (-45, 45), 20, 0.01))
    w.body("head", (0, 0, 0), 1.7, (0.01, 0, 0.1), (0.18, 0.16, 0.22),
           ("head_pitch", Y, (-30, 45), 20, 0.01))
    w.line('<geom name="head" type="box" size="0.1 0.08 0.12" pos="0.01 0 0.125"/>')
    w.line('<site name="head" pos="0 0 0.1" size="0.02"/>')
    w.close("body")
    w.close("body")
    arm(w, "right")
    arm(w, "left")
    w.close("body")
    w.close("body")
    w.close("body")

    half_legs = [math.radians(a) for a in HALF_SIT_LEG]
    rarm = [math.radians(a) for a in HALF_SIT_RARM] + [HALF_SIT_HAND]
    # mirror: roll and yaw joints change sign (shoulder roll, shoulder yaw, wrist yaw, hand)
    larm = [rarm[0], -rarm[1], -rarm[2], rarm[3], -rarm[4], rarm[5], rarm[6]]
    key = [0, 0, z0, 1, 0, 0, 0] + half_legs + half_legs + [0, 0, 0, 0] + rarm + larm

    out = []
    out.append('<!-- Generated by models/hrp2like/generate.py: edit that file, not this one. -->')
    out.append('<mujoco model="hrp2like">')
    out.append('  <compiler angle="degree" inertiafromgeom="false" autolimits="true"/>')
    out.append('  <!-- 1 ms: contact time constant 0.02 s = 20 steps (stable flat-foot contact); '
               'five substeps per 5 ms control period. -->')
    out.append('  <option timestep="0.001" integrator="Euler" cone="pyramidal"/>')
    out.append('  <size nkey="1"/>')
    out.append('  <visual><global offwidth="1280" offheight="720"/><quality shadowsize="2048"/></visual>')
    out.append('  <default>')
    out.append('    <joint damping="0" limited="true"/>')
    out.append('    <!-- Robot geoms: contype 2 / conaffinity 1 never collide with each other, '
               'only with the floor (contype 1 / conaffinity 2). -->')
    out.append('    <geom contype="2" conaffinity="1" condim="3" friction="1 0.005 0.0001" '
               'rgba="0.75 0.75 0.8 1"/>')
    out.append('    <default class="sole"><geom rgba="0.25 0.25 0.3 1"/></default>')
    out.append('    <motor ctrllimited="true"/>')
    out.append('  </default>')
    out.append('  <asset>')
    out.append('    <texture name="grid" type="2d" builtin="checker" rgb1="0.3 0.35 0.4" '
               'rgb2="0.2 0.25 0.3" width="512" height="512"/>')
    out.append('    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>')
    out.append('  </asset>')
    out.append('  <worldbody>')
    out.append('    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" diffuse="0.8 0.8 0.8"/>')
    out.append('    <light name="fill" pos="2 -2 3" dir="-1 1 -1" diffuse="0.3 0.3 0.3"/>')
    out.append('    <geom name="floor" type="plane" size="20 20 0.1" material="grid" '
               'contype="1" conaffinity="2" condim="3" friction="1 0.005 0.0001"/>')
    out.append('    <camera name="side" pos="0.3 -3.2 1.0" xyaxes="1 0 0 0 0.2 1"/>')
    out.append('    <camera name="front" pos="3.2 0 1.0" xyaxes="0 1 0 -0.2 0 1"/>')
    for l in w.lines:
        out.append("    " + l)
    out.append('  </worldbody>')
    out.append('  <actuator>')
    for name, effort in w.joints:
        out.append(f'    <motor name="{name}" joint="{name}" gear="1" '
                   f'ctrlrange="{-effort} {effort}"/>')
    out.append('  </actuator>')
    out.append('  <keyframe>')
    out.append(f'    <key name="half_sitting" qpos="{fmt(key, 15)}"/>')
    out.append('  </keyframe>')
    out.append('</mujoco>')
    print("\n".join(out))


if __name__ == "__main__":
    main()
