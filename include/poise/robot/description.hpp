// A robot description: the YAML file beside a model (`models/<robot>/robot.yaml`) that says what
// the controller needs to know about the robot and the model file cannot say by itself: which
// site plays which role, the soles, the standing keyframe, the joint groups and the walking
// geometry (docs/robot.md "Bringing your own robot"). Every walking value it leaves out is
// derived from the model (robot::Walking, Model::walking()).
//
// A bare model file stands for a description with the default roles, unless a robot.yaml in its
// folder names that model file: then that description is used (so a scenario naming the model
// file gets the robot's own walking geometry).
#pragma once

#include <Eigen/Core>

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace poise::robot {

// Names of the sites the controller uses, by role; change them to load another MJCF/URDF model
// (or give them in a description's `sites:`).
struct SiteMap {
  std::string left_sole = "left_sole";  // sole centre on the bottom face, z up, x forward
  std::string right_sole = "right_sole";
  std::string right_hand = "right_hand";
  std::string left_hand = "left_hand";
  std::string torso = "torso";
  std::string head = "head";
  bool operator==(const SiteMap&) const = default;
};

// One foot's sole: the box geom whose bottom face is the sole (found next to the sole site when
// `geom` is empty), or its size given (full length x width, m) for a foot that is not a box.
struct SoleSpec {
  std::string geom;
  std::optional<Eigen::Vector2d> size;
  bool operator==(const SoleSpec&) const = default;
};

// The walking geometry as the description gives it; an empty value is derived from the model.
struct WalkingSpec {
  std::optional<double> stance_width;                         // m, lateral distance of the feet
  std::optional<Eigen::Vector2d> step_length_range;           // m, forward step (min, max)
  std::optional<Eigen::Vector2d> step_width_range;            // m, lateral step (min, max)
  std::optional<Eigen::Vector2d> recovery_step_length_range;  // m, after a hard push
  std::optional<Eigen::Vector2d> recovery_step_width_range;   // m
  std::optional<double> step_height;                          // m, swing apex
  std::optional<double> com_height;                           // m, CoM above the soles
  std::optional<double> step_duration;                        // s, single + double support
  std::optional<double> double_support;                       // s, transitional double support
  std::optional<Eigen::Vector2d> cop_half_size;               // m, preview CoP box of one foot
  bool operator==(const WalkingSpec&) const = default;
};

// The joint groups the description may name (legs, arms, torso, neck); each a list of actuated
// joints. A group it leaves out is derived from the kinematic tree (Model::joint_group()).
inline constexpr std::array<std::string_view, 4> kJointGroups = {"legs", "arms", "torso", "neck"};

// A role's point given as a body of the model and an offset in its frame: Model::load adds a
// site `poise_<role>` there (an MJCF's body must be in the model file itself; a URDF's: a link).
struct BodyPoint {
  std::string body;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  bool operator==(const BodyPoint&) const = default;
};

struct Description {
  std::filesystem::path file;   // the robot.yaml read; empty for a bare model file
  std::filesystem::path model;  // the model file (MJCF or URDF), absolute
  std::string name;             // `name:` or the model file's stem
  SiteMap sites;
  std::map<std::string, BodyPoint> site_bodies;  // role -> body + offset (its site: poise_<role>)
  std::array<SoleSpec, 2> soles;                 // left, right
  std::string keyframe;                          // the standing keyframe; empty: the model's first
  // The standing keyframe's joint angles by joint name, degrees (m for a prismatic joint), for
  // a model without keyframes (a URDF, which needs it): Model::load adds the keyframe `keyframe`
  // ("standing" when empty) with these angles, the others at 0 and the root raised until the
  // soles stand on z = 0.
  std::map<std::string, double> keyframe_joints;
  std::map<std::string, std::vector<std::string>> joint_groups;  // as given
  // Joint armature, kg·m², by joint group (kJointGroups) or actuated joint name (a joint's own
  // value wins); Model::load sets it on the model (a URDF has none). Joints left out keep the
  // model's.
  std::map<std::string, double> armature;
  WalkingSpec walking;
  // m: the root body's origin below this height counts as a fall (the simulator's); empty: 0.6
  // of its standing height.
  std::optional<double> fall_height;
  // "<file>:<line>" of each key read (for errors found against the model), by field path.
  std::map<std::string, std::string> origins;
  bool operator==(const Description&) const = default;
  // Where `field` was written ("<file>:<line>: <field>"), or "<file>: <field>".
  std::string where(const std::string& field) const;
};

// Reads a robot description. Throws std::runtime_error when the file cannot be read and
// std::invalid_argument for bad content, "<file>:<line>: <field>: expected <what>, got <value>".
Description read_description(const std::filesystem::path& file);
// The same from YAML text; `origin` names it in messages and anchors the model path.
Description parse_description(const std::string& yaml_text, const std::filesystem::path& origin);

// The description a path stands for: a .yaml/.yml file is read; a model file gets the
// robot.yaml beside it if that names it, else the default roles.
Description describe(const std::filesystem::path& path);

// The valid top-level keys of a description, in documentation order.
const std::vector<std::string>& description_keys();
const std::vector<std::string>& walking_keys();

// One thing `poise info --check` found: what is wrong and how to fix it. `fatal`: the model cannot
// be loaded (Model::load throws); otherwise it loads but something is off.
struct CheckItem {
  bool fatal = true;
  std::string what;
  std::string fix;
};

// Everything wrong with the robot at `path` (a description or a model file), each with its fix;
// empty when it is ready to walk. Never throws for a bad file (that is one item).
std::vector<CheckItem> check_robot(const std::filesystem::path& path);

}  // namespace poise::robot
