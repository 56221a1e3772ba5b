#!/usr/bin/env python3
"""Writes taloslike.urdf: an adult-size humanoid of 95 kg with TALOS's public leg kinematics,
masses and torque limits (README.md says which numbers are public and which estimated), and its
description robot.yaml (what the URDF cannot say). --mjcf writes the same robot as MJCF (the
tests compare the two; it is generated into the build tree, not stored).
Run:  python3 models/taloslike/generate.py > models/taloslike/taloslike.urdf
      python3 models/taloslike/generate.py --description > models/taloslike/robot.yaml
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import humanoid_mjcf as h  # noqa: E402

ARM_SPLIT = {"shoulder_pitch": 0.14, "shoulder_roll": 0.12, "upper_arm": 0.28, "forearm": 0.2,
             "wrist_yaw": 0.08, "wrist_pitch": 0.12, "gripper": 0.06}  # of one arm (estimate)
ARM_MASS = 11.85  # kg: 95 kg minus the public masses of the legs, pelvis, torso and head, / 2

ROBOT = h.Robot(
    name="taloslike",
    thigh=0.380, shank=0.325, ankle_to_sole=0.107,   # public
    hip_lateral=0.085, hip_drop=0.27105,             # public: feet 0.17 m apart
    sole=(0.21, 0.13, 0.02),                         # estimate
    chest_from_waist=(0.0, 0.0, 0.0722),             # public
    head_from_chest=(0.0, 0.0, 0.316),               # public
    shoulder_from_chest=(0.0, 0.23, 0.20),           # estimate
    upper_arm=0.29, forearm=0.29, wrist_to_hand=0.11,  # estimates (HRP-2-like x 1.15)
    masses=dict(
        waist=13.54, hip_yaw=1.89, hip_roll=2.38, thigh=6.83, shank=3.64, ankle=1.24,
        foot=1.59,                                   # public
        chest_yaw=3.02, chest=17.55, head_yaw=0.66, head=1.40,  # public
        **{k: round(ARM_MASS * f, 4) for k, f in ARM_SPLIT.items()}),
    limits=dict(
        hip_yaw=(-90, 20), hip_roll=(-30, 30), hip_pitch=(-120, 40), knee=(0, 150),
        ankle_pitch=(-75, 44), ankle_roll=(-30, 30),  # public (right side)
        chest_yaw=(-75, 75), chest_pitch=(-15, 45), head_yaw=(-75, 75), head_pitch=(-15, 45),
        shoulder_pitch=(-180, 60), shoulder_roll=(-95, 10), shoulder_yaw=(-90, 90),
        elbow=(-135, 0), wrist_yaw=(-90, 90), wrist_pitch=(-90, 60), hand=(-60, 60)),
    efforts=dict(
        hip_yaw=100, hip_roll=160, hip_pitch=160, knee=300, ankle_pitch=160, ankle_roll=100,
        chest_yaw=78, chest_pitch=78, head_yaw=4, head_pitch=8,   # public
        shoulder_pitch=120, shoulder_roll=120, shoulder_yaw=80, elbow=80, wrist_yaw=30,
        wrist_pitch=30, hand=20),                                 # estimates
    armature=dict(legs=0.2, chest=0.2, head=0.01, arms=0.05, hand=0.005),  # estimates
    half_sit_leg=(0.0, 0.0, -23.5, 49.2, -25.7, 0.0),  # public half-sitting (rounded)
    half_sit_arm=(15.0, -10.0, 0.0, -30.0, 0.0, 0.0),
    size_scale=1.15,
)

if __name__ == "__main__":
    if sys.argv[1:] == ["--mjcf"]:
        print(h.write(ROBOT))
    elif sys.argv[1:] == ["--description"]:
        print(h.write_description(ROBOT, "taloslike.urdf"))
    elif not sys.argv[1:]:
        print(h.write_urdf(ROBOT))
    else:
        sys.exit("usage: generate.py [--mjcf | --description]")
