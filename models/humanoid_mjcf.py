"""A parametrised humanoid for MuJoCo 2.2.2, built the way models/hrp2like/generate.py builds
the HRP-2-like one: 30 hinges (legs 6 each, chest yaw and pitch, head yaw and pitch, arms 7 each
with a gripper), every body frame world-aligned at q = 0, joint axes x (roll), y (pitch),
z (yaw), actuator order = dof order (right leg, left leg, chest, head, right arm, left arm), the
same joint and site names, a box sole per foot and a standing keyframe `half_sitting` with both
soles on z = 0. Each robot's generate.py gives its numbers (`Robot`) and calls `write(robot)`.
"""
import math
from dataclasses import dataclass, field


@dataclass
class Robot:
    name: str
    # Lengths, m.
    thigh: float
    shank: float
    ankle_to_sole: float
    hip_lateral: float            # hip yaw axis from the pelvis centre (feet 2x apart)
    hip_drop: float               # hip joints below the pelvis (root body) origin
    sole: tuple                   # (length x, width y, thickness), m
    chest_from_waist: tuple       # chest joint from the pelvis origin
    head_from_chest: tuple
    shoulder_from_chest: tuple    # left shoulder; the right one mirrored
    upper_arm: float
    forearm: float
    wrist_to_hand: float
    # Masses, kg.
    masses: dict                  # see MASS_KEYS
    # Joint limits, degrees, right side (roll and yaw mirrored on the left).
    limits: dict                  # see LIMIT_KEYS
    efforts: dict                 # N·m, per joint kind (LIMIT_KEYS)
    armature: dict                # kg·m²: legs, chest, head, arms, hand
    # Half-sitting: leg (hip yaw, roll, pitch, knee, ankle pitch, roll) and right arm angles
    # (degrees; the hand in rad). Soles flat: hip pitch + knee + ankle pitch = 0.
    half_sit_leg: tuple
    half_sit_arm: tuple
    half_sit_hand: float = 0.1
    # Link sizes for geoms and inertia boxes scale with this (1: HRP-2-like).
    size_scale: float = 1.0
    extra_comment: str = ""


MASS_KEYS = ["waist", "hip_yaw", "hip_roll", "thigh", "shank", "ankle", "foot", "chest_yaw",
             "chest", "head_yaw", "head", "shoulder_pitch", "shoulder_roll", "upper_arm",
             "forearm", "wrist_yaw", "wrist_pitch", "gripper"]
LIMIT_KEYS = ["hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll",
              "chest_yaw", "chest_pitch", "head_yaw", "head_pitch", "shoulder_pitch",
              "shoulder_roll", "shoulder_yaw", "elbow", "wrist_yaw", "wrist_pitch", "hand"]


def total_mass(r):
    m = r.masses
    leg = sum(m[k] for k in ["hip_yaw", "hip_roll", "thigh", "shank", "ankle", "foot"])
    arm = sum(m[k] for k in ["shoulder_pitch", "shoulder_roll", "upper_arm", "forearm",
                             "wrist_yaw", "wrist_pitch", "gripper"])
    return m["waist"] + 2 * leg + m["chest_yaw"] + m["chest"] + m["head_yaw"] + m["head"] + 2 * arm


def waist_height(r):
    """Pelvis height that puts the soles exactly on z = 0 in half-sitting."""
    hip, knee = math.radians(r.half_sit_leg[2]), math.radians(r.half_sit_leg[3])
    return (r.hip_drop + r.thigh * math.cos(hip) + r.shank * math.cos(hip + knee) +
            r.ankle_to_sole)


def box_inertia(mass, size):
    a, b, c = size
    return (mass / 12 * (b * b + c * c), mass / 12 * (a * a + c * c), mass / 12 * (a * a + b * b))


def fmt(values, digits=6):
    return " ".join(f"{v:.{digits}g}" for v in values)


X, Y, Z = (1, 0, 0), (0, 1, 0), (0, 0, 1)


def mirror(rng, side, axis):
    if side == "right" or axis == Y:
        return rng
    return (-rng[1], -rng[0])


class MjcfWriter:
    """Indented MJCF lines, and the actuated joints in dof order (also models/hrp2like)."""

    def __init__(self):
        self.lines = []
        self.depth = 0
        self.joints = []  # (name, effort N·m)

    def open(self, text):
        self.lines.append("  " * self.depth + text)
        self.depth += 1

    def close(self, tag="body"):
        self.depth -= 1
        self.lines.append("  " * self.depth + f"</{tag}>")

    def line(self, text):
        self.lines.append("  " * self.depth + text)

    def body(self, name, pos, mass, com, box, joint=None):
        """joint = (name, axis, (lo, hi) degrees, effort N·m, armature kg·m²)."""
        self.open(f'<body name="{name}" pos="{fmt(pos)}">')
        self.line(f'<inertial pos="{fmt(com)}" mass="{mass:.6g}" '
                  f'diaginertia="{fmt(box_inertia(mass, box))}"/>')
        if joint is not None:
            jname, axis, rng, effort, armature = joint
            self.line(f'<joint name="{jname}" axis="{fmt(axis)}" range="{fmt(rng)}" '
                      f'armature="{armature:.6g}"/>')
            self.joints.append((jname, effort))


class Writer(MjcfWriter):
    """An MjcfWriter for one Robot: its sizes scaled, its joints' limits and efforts."""

    def __init__(self, robot):
        super().__init__()
        self.r = robot
        self.s = robot.size_scale

    def sized(self, *values):
        return tuple(v * self.s for v in values)

    def joint(self, side, kind, axis, arm_key):
        r = self.r
        return (f"{side}_{kind}", axis, mirror(r.limits[kind], side, axis), r.efforts[kind],
                r.armature[arm_key])


def leg(w, side):
    r, s = w.r, (1.0 if side == "left" else -1.0)
    m, p = r.masses, f"{side}_"
    sx, sy, sz = r.sole
    w.body(p + "hip_yaw_link", (0, s * r.hip_lateral, -r.hip_drop), m["hip_yaw"],
           w.sized(0, 0, 0.02), w.sized(0.08, 0.08, 0.06), w.joint(side, "hip_yaw", Z, "legs"))
    w.body(p + "hip_roll_link", (0, 0, 0), m["hip_roll"], (0, 0, 0), w.sized(0.1, 0.1, 0.1),
           w.joint(side, "hip_roll", X, "legs"))
    w.body(p + "thigh", (0, 0, 0), m["thigh"], (0, 0, -0.4 * r.thigh),
           (0.12 * w.s, 0.12 * w.s, r.thigh), w.joint(side, "hip_pitch", Y, "legs"))
    w.line(f'<geom name="{p}thigh" type="capsule" fromto="0 0 {-0.03 * w.s:.6g} 0 0 '
           f'{-r.thigh + 0.03 * w.s:.6g}" size="{0.055 * w.s:.6g}"/>')
    w.body(p + "shank", (0, 0, -r.thigh), m["shank"], (0, 0, -0.43 * r.shank),
           (0.1 * w.s, 0.1 * w.s, r.shank), w.joint(side, "knee", Y, "legs"))
    w.line(f'<geom name="{p}shank" type="capsule" fromto="0 0 {-0.03 * w.s:.6g} 0 0 '
           f'{-r.shank + 0.05 * w.s:.6g}" size="{0.05 * w.s:.6g}"/>')
    w.body(p + "ankle_link", (0, 0, -r.shank), m["ankle"], (0, 0, 0), w.sized(0.06, 0.06, 0.06),
           w.joint(side, "ankle_pitch", Y, "legs"))
    w.body(p + "foot", (0, 0, 0), m["foot"], (0.01 * w.s, 0, -0.75 * r.ankle_to_sole),
           (sx, sy, 0.05 * w.s), w.joint(side, "ankle_roll", X, "legs"))
    w.line(f'<geom name="{p}sole" class="sole" type="box" size="{sx / 2:.6g} {sy / 2:.6g} '
           f'{sz / 2:.6g}" pos="0 0 {-r.ankle_to_sole + sz / 2:.6g}"/>')
    ankle_box = min(0.04 * w.s, 0.4 * (r.ankle_to_sole - sz))
    w.line(f'<geom name="{p}ankle" type="box" size="{0.05 * w.s:.6g} {0.045 * w.s:.6g} '
           f'{ankle_box:.6g}" pos="0 0 {-r.ankle_to_sole + sz + ankle_box:.6g}"/>')
    w.line(f'<site name="{p}sole" pos="0 0 {-r.ankle_to_sole:.6g}" size="0.01"/>')
    for _ in range(6):
        w.close()


def arm(w, side):
    r, s = w.r, (1.0 if side == "left" else -1.0)
    m, p = r.masses, f"{side}_"
    sx, sy, sz = r.shoulder_from_chest
    w.body(p + "shoulder_pitch_link", (sx, s * sy, sz), m["shoulder_pitch"], (0, 0, 0),
           w.sized(0.08, 0.08, 0.08), w.joint(side, "shoulder_pitch", Y, "arms"))
    w.line(f'<geom name="{p}shoulder" type="sphere" size="{0.055 * w.s:.6g}"/>')
    w.body(p + "shoulder_roll_link", (0, 0, 0), m["shoulder_roll"], (0, 0, 0),
           w.sized(0.08, 0.08, 0.08), w.joint(side, "shoulder_roll", X, "arms"))
    w.body(p + "upper_arm", (0, 0, 0), m["upper_arm"], (0, 0, -0.48 * r.upper_arm),
           (0.09 * w.s, 0.09 * w.s, r.upper_arm), w.joint(side, "shoulder_yaw", Z, "arms"))
    w.line(f'<geom name="{p}upper_arm" type="capsule" fromto="0 0 {-0.05 * w.s:.6g} 0 0 '
           f'{-r.upper_arm + 0.03 * w.s:.6g}" size="{0.045 * w.s:.6g}"/>')
    w.body(p + "forearm", (0, 0, -r.upper_arm), m["forearm"], (0, 0, -0.44 * r.forearm),
           (0.08 * w.s, 0.08 * w.s, r.forearm), w.joint(side, "elbow", Y, "arms"))
    w.line(f'<geom name="{p}forearm" type="capsule" fromto="0 0 0 0 0 '
           f'{-r.forearm + 0.04 * w.s:.6g}" size="{0.04 * w.s:.6g}"/>')
    w.body(p + "wrist_yaw_link", (0, 0, -r.forearm), m["wrist_yaw"], (0, 0, 0),
           w.sized(0.06, 0.06, 0.06), w.joint(side, "wrist_yaw", Z, "arms"))
    w.body(p + "wrist_pitch_link", (0, 0, 0), m["wrist_pitch"], (0, 0, -0.6 * r.wrist_to_hand),
           w.sized(0.05, 0.08, 0.12), w.joint(side, "wrist_pitch", Y, "arms"))
    w.line(f'<geom name="{p}palm" type="box" size="{fmt(w.sized(0.025, 0.04, 0.06))}" '
           f'pos="0 0 {-0.6 * r.wrist_to_hand:.6g}"/>')
    w.line(f'<site name="{p}hand" pos="0 0 {-r.wrist_to_hand:.6g}" size="0.015"/>')
    hand = w.joint(side, "hand", X if side == "right" else (-1, 0, 0), "hand")
    w.body(p + "gripper", (0, s * 0.02 * w.s, -0.6 * r.wrist_to_hand), m["gripper"],
           w.sized(0, 0, -0.04), w.sized(0.03, 0.02, 0.08), hand)
    w.line(f'<geom name="{p}finger" type="box" size="{fmt(w.sized(0.012, 0.01, 0.04))}" '
           f'pos="0 0 {-0.04 * w.s:.6g}"/>')
    for _ in range(7):
        w.close()


def write(r):
    """The MJCF text of robot `r`."""
    w = Writer(r)
    m, s = r.masses, r.size_scale
    z0 = waist_height(r)
    w.open('<body name="waist" pos="0 0 %.15g">' % z0)
    w.line('<freejoint name="root"/>')
    waist_box = (0.2 * s, 2 * r.hip_lateral + 0.11 * s, 0.35 * s)
    w.line(f'<inertial pos="{fmt((-0.01 * s, 0, 0.12 * s))}" mass="{m["waist"]:.6g}" '
           f'diaginertia="{fmt(box_inertia(m["waist"], waist_box))}"/>')
    # The pelvis box reaches down to the hips when they hang below the pelvis origin.
    waist_half_z = max(0.1 * s, (r.hip_drop + 0.1 * s) / 2)
    w.line(f'<geom name="waist" type="box" size="{fmt((0.09 * s, r.hip_lateral + 0.045 * s, waist_half_z))}" '
           f'pos="{fmt((-0.01 * s, 0, 0.07 * s - r.hip_drop / 2))}"/>')
    w.line(f'<geom name="trunk" type="box" size="{fmt(w.sized(0.08, 0.11, 0.08))}" '
           f'pos="{fmt((0, 0, 0.25 * s))}"/>')
    leg(w, "right")
    leg(w, "left")
    w.body("chest_yaw_link", r.chest_from_waist, m["chest_yaw"], (0, 0, 0),
           w.sized(0.1, 0.1, 0.06), ("chest_yaw", Z, r.limits["chest_yaw"],
                                      r.efforts["chest_yaw"], r.armature["chest"]))
    w.body("chest", (0, 0, 0), m["chest"], w.sized(-0.02, 0, 0.13), w.sized(0.25, 0.3, 0.3),
           ("chest_pitch", Y, r.limits["chest_pitch"], r.efforts["chest_pitch"],
            r.armature["chest"]))
    w.line(f'<geom name="chest" type="box" size="{fmt(w.sized(0.12, 0.15, 0.13))}" '
           f'pos="{fmt(w.sized(-0.02, 0, 0.13))}"/>')
    w.line('<site name="torso" pos="0 0 0" size="0.02"/>')
    w.body("head_yaw_link", r.head_from_chest, m["head_yaw"], (0, 0, 0),
           w.sized(0.05, 0.05, 0.05), ("head_yaw", Z, r.limits["head_yaw"], r.efforts["head_yaw"],
                                        r.armature["head"]))
    w.body("head", (0, 0, 0), m["head"], w.sized(0.01, 0, 0.1), w.sized(0.18, 0.16, 0.22),
           ("head_pitch", Y, r.limits["head_pitch"], r.efforts["head_pitch"],
            r.armature["head"]))
    w.line(f'<geom name="head" type="box" size="{fmt(w.sized(0.1, 0.08, 0.12))}" '
           f'pos="{fmt(w.sized(0.01, 0, 0.125))}"/>')
    w.line(f'<site name="head" pos="0 0 {0.1 * s:.6g}" size="0.02"/>')
    w.close()
    w.close()
    arm(w, "right")
    arm(w, "left")
    w.close()
    w.close()
    w.close()

    legs = [math.radians(a) for a in r.half_sit_leg]
    rarm = [math.radians(a) for a in r.half_sit_arm] + [r.half_sit_hand]
    larm = [rarm[0], -rarm[1], -rarm[2], rarm[3], -rarm[4], rarm[5], rarm[6]]
    key = [0, 0, z0, 1, 0, 0, 0] + legs + legs + [0, 0, 0, 0] + rarm + larm
    cam = 3.2 * s
    out = [f'<!-- Generated by models/{r.name}/generate.py: edit that file, not this one. -->',
           f'<mujoco model="{r.name}">',
           '  <compiler angle="degree" inertiafromgeom="false" autolimits="true"/>',
           '  <option timestep="0.001" integrator="Euler" cone="pyramidal"/>',
           '  <size nkey="1"/>',
           '  <visual><global offwidth="1280" offheight="720"/><quality shadowsize="2048"/>'
           '</visual>',
           '  <default>',
           '    <joint damping="0" limited="true"/>',
           '    <geom contype="2" conaffinity="1" condim="3" friction="1 0.005 0.0001" '
           'rgba="0.75 0.75 0.8 1"/>',
           '    <default class="sole"><geom rgba="0.25 0.25 0.3 1"/></default>',
           '    <motor ctrllimited="true"/>',
           '  </default>',
           '  <asset>',
           '    <texture name="grid" type="2d" builtin="checker" rgb1="0.3 0.35 0.4" '
           'rgb2="0.2 0.25 0.3" width="512" height="512"/>',
           '    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>',
           '  </asset>',
           '  <worldbody>',
           '    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" '
           'diffuse="0.8 0.8 0.8"/>',
           '    <light name="fill" pos="2 -2 3" dir="-1 1 -1" diffuse="0.3 0.3 0.3"/>',
           '    <geom name="floor" type="plane" size="20 20 0.1" material="grid" '
           'contype="1" conaffinity="2" condim="3" friction="1 0.005 0.0001"/>',
           f'    <camera name="side" pos="{fmt((0.3, -cam, z0 + 0.35 * s))}" xyaxes="1 0 0 0 0.2 1"/>',
           f'    <camera name="front" pos="{fmt((cam, 0, z0 + 0.35 * s))}" xyaxes="0 1 0 -0.2 0 1"/>']
    out += ["    " + l for l in w.lines]
    out.append('  </worldbody>')
    out.append('  <actuator>')
    for name, effort in w.joints:
        out.append(f'    <motor name="{name}" joint="{name}" gear="1" '
                   f'ctrlrange="{-effort:.6g} {effort:.6g}"/>')
    out.append('  </actuator>')
    out.append('  <keyframe>')
    out.append(f'    <key name="half_sitting" qpos="{fmt(key, 15)}"/>')
    out.append('  </keyframe>')
    out.append('</mujoco>')
    return "\n".join(out)
