"""A parametrised humanoid for MuJoCo 2.2.2, built the way models/hrp2like/generate.py builds
the HRP-2-like one: 30 hinges (legs 6 each, chest yaw and pitch, head yaw and pitch, arms 7 each
with a gripper), every body frame world-aligned at q = 0, joint axes x (roll), y (pitch),
z (yaw), actuator order = dof order (right leg, left leg, chest, head, right arm, left arm), the
same joint and site names, a box sole per foot and a standing keyframe `half_sitting` with both
soles on z = 0. Each robot's generate.py gives its numbers (`Robot`) and calls `write(robot)`
(MJCF), or `write_urdf(robot)` and `write_description(robot, urdf_name)` (a URDF and the robot
description that completes it: sites, keyframe angles, armature). `tree(robot, out)` writes the
bodies, joints, geoms and sites once, into an MjcfWriter or a UrdfWriter, so both files hold the
same robot (tests/robot/test_urdf.cpp compares the two models).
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

    def geom(self, name, kind, size, pos=None, fromto=None, cls=None):
        """A collision geom: box (half sizes), sphere (radius), capsule (radius, fromto)."""
        text = f'<geom name="{name}"' + (f' class="{cls}"' if cls else '') + f' type="{kind}"'
        if fromto is not None:
            text += f' fromto="{fmt(fromto)}"'
        text += f' size="{fmt(size)}"'
        if pos is not None:
            text += f' pos="{fmt(pos)}"'
        self.line(text + '/>')

    def site(self, name, pos, size):
        self.line(f'<site name="{name}" pos="{fmt(pos)}" size="{size:.6g}"/>')

    def root(self, name, z, mass, com, inertia_box):
        """The floating root body, its origin z above the floor in the standing keyframe."""
        self.open(f'<body name="{name}" pos="0 0 %.15g">' % z)
        self.line('<freejoint name="root"/>')
        self.line(f'<inertial pos="{fmt(com)}" mass="{mass:.6g}" '
                  f'diaginertia="{fmt(box_inertia(mass, inertia_box))}"/>')


class UrdfWriter:
    """The same calls as MjcfWriter (root, body, geom, site, close), written as URDF links and
    joints in the order of the tree (so MuJoCo's importer gives the same dof order). A body's
    frame is its joint's origin; angles in radians; the numbers printed like the MJCF's (6
    significant digits) so that both files compile to the same model. Sites have no URDF
    element: they are collected in `sites` (name -> (link, pos)) for the robot description."""

    def __init__(self):
        self.lines = []
        self.stack = []
        self.joints = []   # (name, effort N·m), dof order
        self.armature = []  # (joint name, armature key)
        self.sites = {}
        self.link_open = False

    def _end_link(self):
        if self.link_open:
            self.lines.append('  </link>')
            self.link_open = False

    def _link(self, name, mass, com, box):
        ixx, iyy, izz = box_inertia(mass, box)
        self.lines += [f'  <link name="{name}">',
                       '    <inertial>',
                       f'      <origin xyz="{fmt(com)}" rpy="0 0 0"/>',
                       f'      <mass value="{mass:.6g}"/>',
                       f'      <inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" '
                       f'iyz="0" izz="{izz:.6g}"/>',
                       '    </inertial>']
        self.link_open = True
        self.stack.append(name)

    def root(self, name, z, mass, com, inertia_box):
        self._link(name, mass, com, inertia_box)

    def body(self, name, pos, mass, com, box, joint):
        jname, axis, rng, effort, armature = joint
        parent = self.stack[-1]
        self._end_link()
        lo, hi = (math.radians(a) for a in rng)
        self.lines += [f'  <joint name="{jname}" type="revolute">',
                       f'    <parent link="{parent}"/>',
                       f'    <child link="{name}"/>',
                       f'    <origin xyz="{fmt(pos)}" rpy="0 0 0"/>',
                       f'    <axis xyz="{fmt(axis)}"/>',
                       f'    <limit lower="{lo:.17g}" upper="{hi:.17g}" effort="{effort:.6g}" '
                       f'velocity="{VELOCITY_PLACEHOLDER:g}"/>',
                       '  </joint>']
        self.joints.append((jname, effort))
        self._link(name, mass, com, box)

    def geom(self, name, kind, size, pos=None, fromto=None, cls=None):
        if not self.link_open:
            raise ValueError(f"geom {name}: write the geoms of a link before its children")
        if kind == "box":
            shape = f'<box size="{fmt([2 * v for v in size])}"/>'
        elif kind == "sphere":
            shape = f'<sphere radius="{size[0]:.6g}"/>'
        elif kind == "capsule":  # URDF has no capsule: the cylinder between the two ends
            a, b = fromto[:3], fromto[3:]
            if a[0] != b[0] or a[1] != b[1]:
                raise ValueError(f"geom {name}: only capsules along z become URDF cylinders")
            pos = (a[0], a[1], (a[2] + b[2]) / 2)
            shape = f'<cylinder radius="{size[0]:.6g}" length="{abs(b[2] - a[2]):.6g}"/>'
        else:
            raise ValueError(f"geom {name}: no URDF shape for {kind}")
        origin = f'      <origin xyz="{fmt(pos or (0, 0, 0))}" rpy="0 0 0"/>'
        # The visual only gives the colour: MuJoCo discards URDF visuals by default and paints
        # the collision shapes that follow with the last visual's material.
        self.lines += [f'    <visual name="{name}_visual">', origin,
                       f'      <geometry>{shape}</geometry>',
                       f'      <material name="{cls or "body"}"/>',
                       '    </visual>',
                       f'    <collision name="{name}">', origin,
                       f'      <geometry>{shape}</geometry>',
                       '    </collision>']

    def site(self, name, pos, size):
        self.sites[name] = (self.stack[-1], tuple(pos))

    def close(self, tag="body"):
        self.stack.pop()


# URDF's <limit> requires a velocity; neither MuJoCo nor Poise reads it and no source gives the
# robot's joint speeds, so every joint gets this placeholder (rad/s).
VELOCITY_PLACEHOLDER = 10.0


class Writer:
    """One Robot written into `out` (an MjcfWriter or a UrdfWriter): its sizes scaled, its
    joints' limits, efforts and armature keys."""

    def __init__(self, robot, out):
        self.r = robot
        self.s = robot.size_scale
        self.out = out

    def __getattr__(self, name):  # root, body, geom, site, close: the output's
        return getattr(self.out, name)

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
    w.geom(p + "thigh", "capsule", (0.055 * w.s,),
           fromto=(0, 0, -0.03 * w.s, 0, 0, -r.thigh + 0.03 * w.s))
    w.body(p + "shank", (0, 0, -r.thigh), m["shank"], (0, 0, -0.43 * r.shank),
           (0.1 * w.s, 0.1 * w.s, r.shank), w.joint(side, "knee", Y, "legs"))
    w.geom(p + "shank", "capsule", (0.05 * w.s,),
           fromto=(0, 0, -0.03 * w.s, 0, 0, -r.shank + 0.05 * w.s))
    w.body(p + "ankle_link", (0, 0, -r.shank), m["ankle"], (0, 0, 0), w.sized(0.06, 0.06, 0.06),
           w.joint(side, "ankle_pitch", Y, "legs"))
    w.body(p + "foot", (0, 0, 0), m["foot"], (0.01 * w.s, 0, -0.75 * r.ankle_to_sole),
           (sx, sy, 0.05 * w.s), w.joint(side, "ankle_roll", X, "legs"))
    w.geom(p + "sole", "box", (sx / 2, sy / 2, sz / 2), pos=(0, 0, -r.ankle_to_sole + sz / 2),
           cls="sole")
    ankle_box = min(0.04 * w.s, 0.4 * (r.ankle_to_sole - sz))
    w.geom(p + "ankle", "box", (0.05 * w.s, 0.045 * w.s, ankle_box),
           pos=(0, 0, -r.ankle_to_sole + sz + ankle_box))
    w.site(p + "sole", (0, 0, -r.ankle_to_sole), 0.01)
    for _ in range(6):
        w.close()


def arm(w, side):
    r, s = w.r, (1.0 if side == "left" else -1.0)
    m, p = r.masses, f"{side}_"
    sx, sy, sz = r.shoulder_from_chest
    w.body(p + "shoulder_pitch_link", (sx, s * sy, sz), m["shoulder_pitch"], (0, 0, 0),
           w.sized(0.08, 0.08, 0.08), w.joint(side, "shoulder_pitch", Y, "arms"))
    w.geom(p + "shoulder", "sphere", (0.055 * w.s,))
    w.body(p + "shoulder_roll_link", (0, 0, 0), m["shoulder_roll"], (0, 0, 0),
           w.sized(0.08, 0.08, 0.08), w.joint(side, "shoulder_roll", X, "arms"))
    w.body(p + "upper_arm", (0, 0, 0), m["upper_arm"], (0, 0, -0.48 * r.upper_arm),
           (0.09 * w.s, 0.09 * w.s, r.upper_arm), w.joint(side, "shoulder_yaw", Z, "arms"))
    w.geom(p + "upper_arm", "capsule", (0.045 * w.s,),
           fromto=(0, 0, -0.05 * w.s, 0, 0, -r.upper_arm + 0.03 * w.s))
    w.body(p + "forearm", (0, 0, -r.upper_arm), m["forearm"], (0, 0, -0.44 * r.forearm),
           (0.08 * w.s, 0.08 * w.s, r.forearm), w.joint(side, "elbow", Y, "arms"))
    w.geom(p + "forearm", "capsule", (0.04 * w.s,),
           fromto=(0, 0, 0, 0, 0, -r.forearm + 0.04 * w.s))
    w.body(p + "wrist_yaw_link", (0, 0, -r.forearm), m["wrist_yaw"], (0, 0, 0),
           w.sized(0.06, 0.06, 0.06), w.joint(side, "wrist_yaw", Z, "arms"))
    w.body(p + "wrist_pitch_link", (0, 0, 0), m["wrist_pitch"], (0, 0, -0.6 * r.wrist_to_hand),
           w.sized(0.05, 0.08, 0.12), w.joint(side, "wrist_pitch", Y, "arms"))
    w.geom(p + "palm", "box", w.sized(0.025, 0.04, 0.06), pos=(0, 0, -0.6 * r.wrist_to_hand))
    w.site(p + "hand", (0, 0, -r.wrist_to_hand), 0.015)
    hand = w.joint(side, "hand", X if side == "right" else (-1, 0, 0), "hand")
    w.body(p + "gripper", (0, s * 0.02 * w.s, -0.6 * r.wrist_to_hand), m["gripper"],
           w.sized(0, 0, -0.04), w.sized(0.03, 0.02, 0.08), hand)
    w.geom(p + "finger", "box", w.sized(0.012, 0.01, 0.04), pos=(0, 0, -0.04 * w.s))
    for _ in range(7):
        w.close()


def tree(r, out):
    """Writes robot `r`'s bodies, joints, geoms and sites into `out`."""
    w = Writer(r, out)
    m, s = r.masses, r.size_scale
    waist_box = (0.2 * s, 2 * r.hip_lateral + 0.11 * s, 0.35 * s)
    w.root("waist", waist_height(r), m["waist"], (-0.01 * s, 0, 0.12 * s), waist_box)
    # The pelvis box reaches down to the hips when they hang below the pelvis origin.
    waist_half_z = max(0.1 * s, (r.hip_drop + 0.1 * s) / 2)
    w.geom("waist", "box", (0.09 * s, r.hip_lateral + 0.045 * s, waist_half_z),
           pos=(-0.01 * s, 0, 0.07 * s - r.hip_drop / 2))
    w.geom("trunk", "box", w.sized(0.08, 0.11, 0.08), pos=(0, 0, 0.25 * s))
    leg(w, "right")
    leg(w, "left")
    w.body("chest_yaw_link", r.chest_from_waist, m["chest_yaw"], (0, 0, 0),
           w.sized(0.1, 0.1, 0.06), ("chest_yaw", Z, r.limits["chest_yaw"],
                                      r.efforts["chest_yaw"], r.armature["chest"]))
    w.body("chest", (0, 0, 0), m["chest"], w.sized(-0.02, 0, 0.13), w.sized(0.25, 0.3, 0.3),
           ("chest_pitch", Y, r.limits["chest_pitch"], r.efforts["chest_pitch"],
            r.armature["chest"]))
    w.geom("chest", "box", w.sized(0.12, 0.15, 0.13), pos=w.sized(-0.02, 0, 0.13))
    w.site("torso", (0, 0, 0), 0.02)
    w.body("head_yaw_link", r.head_from_chest, m["head_yaw"], (0, 0, 0),
           w.sized(0.05, 0.05, 0.05), ("head_yaw", Z, r.limits["head_yaw"], r.efforts["head_yaw"],
                                        r.armature["head"]))
    w.body("head", (0, 0, 0), m["head"], w.sized(0.01, 0, 0.1), w.sized(0.18, 0.16, 0.22),
           ("head_pitch", Y, r.limits["head_pitch"], r.efforts["head_pitch"],
            r.armature["head"]))
    w.geom("head", "box", w.sized(0.1, 0.08, 0.12), pos=w.sized(0.01, 0, 0.125))
    w.site("head", (0, 0, 0.1 * s), 0.02)
    w.close()
    w.close()
    arm(w, "right")
    arm(w, "left")
    w.close()
    w.close()
    w.close()


def half_sitting(r):
    """The joint angles of the standing keyframe, radians, in dof order."""
    legs = [math.radians(a) for a in r.half_sit_leg]
    rarm = [math.radians(a) for a in r.half_sit_arm] + [r.half_sit_hand]
    larm = [rarm[0], -rarm[1], -rarm[2], rarm[3], -rarm[4], rarm[5], rarm[6]]
    return legs + legs + [0, 0, 0, 0] + rarm + larm


def write(r):
    """The MJCF text of robot `r`."""
    w = MjcfWriter()
    tree(r, w)
    s = r.size_scale
    z0 = waist_height(r)
    key = [0, 0, z0, 1, 0, 0, 0] + half_sitting(r)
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


def write_urdf(r):
    """The URDF text of robot `r`: the links, joints (with their efforts) and collision shapes of
    write(r)'s MJCF. What URDF cannot say (the free root joint, motors, sites, the standing
    keyframe, armature, the floor) is in the robot description (write_description)."""
    w = UrdfWriter()
    tree(r, w)
    w._end_link()
    out = ['<?xml version="1.0"?>',
           f'<!-- Generated by models/{r.name}/generate.py: edit that file, not this one. -->',
           f'<robot name="{r.name}">',
           '  <material name="body"><color rgba="0.75 0.75 0.8 1"/></material>',
           '  <material name="sole"><color rgba="0.25 0.25 0.3 1"/></material>']
    out += w.lines
    out.append('</robot>')
    return "\n".join(out)


ARMATURE_GROUPS = {"legs": "legs", "chest": "torso", "head": "neck", "arms": "arms"}


def write_description(r, urdf_name):
    """The robot description (robot.yaml) that completes write_urdf(r): the sites as body and
    offset, the standing keyframe's joint angles (degrees) and the armature per joint group."""
    w = UrdfWriter()
    tree(r, w)
    angles = dict(zip([name for name, _ in w.joints], half_sitting(r)))
    out = [f'# Generated by models/{r.name}/generate.py: edit that file, not this one.',
           f'# The {r.name} robot from its URDF; this description gives what a URDF cannot say',
           '# (docs/robot.md, "A robot description"). The roles\' sites are points of the links,',
           '# the soles and joint groups follow from the tree, the walking geometry is derived',
           f'# (`poise info models/{r.name}/robot.yaml` prints it, `derived`).',
           f'name: {r.name}',
           f'model: {urdf_name}',
           'keyframe: half_sitting',
           '# The standing keyframe, degrees (joints left out: 0); the root height puts the soles',
           '# on the floor.',
           'keyframe_joints:']
    for name, _ in w.joints:
        if angles[name] != 0:
            out.append(f'  {name}: {math.degrees(angles[name]):.15g}')
    out.append('sites:')
    for role in ["left_sole", "right_sole", "right_hand", "left_hand", "torso", "head"]:
        link, pos = w.sites[role]
        out.append(f'  {role}: {{body: {link}, offset: [{", ".join(f"{v:.6g}" for v in pos)}]}}')
    out.append('# kg·m², per joint group or joint (URDF has no armature).')
    out.append('armature:')
    for key, group in ARMATURE_GROUPS.items():
        out.append(f'  {group}: {r.armature[key]:.6g}')
    for side in ["right", "left"]:
        out.append(f'  {side}_hand: {r.armature["hand"]:.6g}')
    return "\n".join(out)
