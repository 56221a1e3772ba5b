#include "poise/wbc/hierarchy.hpp"

#include <stdexcept>

#include "poise/wbc/registry.hpp"

namespace poise::wbc {

namespace {

// The hand task's max_error (m), by gait. Saturated, the hand's PD (critical damping
// kd = 2 sqrt(kp)) pulls at kp max_error / kd = sqrt(kp) max_error / 2: 0.24 m/s at kp 10 and
// 0.15 m, about the fixed gait's fastest walk (0.2 m per 0.8 s step); 0.40 m/s at 0.25 m, within
// the adaptive gait's (0.2 m per 0.4 s step at its fastest cadence). Not more: at 0.3 m the harder
// pull back after a push made the mirror of Test 2 (pushes -y at 2.5 s, +x at 7 s) fall at 3.9 s.
constexpr double kFixedGaitHandMaxError = 0.15;
constexpr double kAdaptiveGaitHandMaxError = 0.25;

// Hierarchy::standard(): the trunk's placement among the weighted objectives and the hand's
// stiffness (a 17 cm change of target is closed to 3 cm in 0.7 s: Test 2's waypoints change
// 0.15 m at a time and are held 1.65-1.75 s, a push included).
constexpr double kStandardTorsoLevel = 4.0;
constexpr double kStandardTorsoWeight = 1.0;
constexpr double kStandardHandKp = 20.0;
// The pelvis' tilt, weighted below the trunk's so that a push may still pitch both (the hip
// strategy). Within `tolerance` (a reach leans the pelvis by about 0.1 rad) only the damping
// acts, lightly, so that it does not slow the reach.
constexpr double kStandardPelvisKp = 30.0;
constexpr double kStandardPelvisKd = 3.0;
constexpr double kStandardPelvisWeight = 0.3;
constexpr double kStandardPelvisTolerance = 0.1;
// m/s asked towards a target out of reach: about 0.5 m/s walked in steady state, against the
// preview's CoP centring at walk_velocity's weight.
constexpr double kStandardApproachSpeed = 1.0;

}  // namespace

Hierarchy Hierarchy::paper(bool adaptive_gait) {
  // Levels of the thesis' split of the paper's hierarchy (docs/wbc.md): 0 simple bounds,
  // 1 whole-body constraints, 2 capturability, 3 orientations, 4 weighted objectives. The order
  // within a level is the order of the rows in the problem.
  // clang-format off
  static const std::vector<TaskSpec> table = {
    // name                  type                 enabled level weight  parameters
    {"joint_limits",         "joint_limits",       true,  0,    1.0},   // eq. 9
    {"contact_bounds",       "contact_bounds",     true,  0,    1.0},   // eq. 5
    {"cop_bounds",           "cop_bounds",         true,  0,    1.0},   // eq. 11
    {"step_bounds",          "step_bounds",        true,  0,    1.0},   // eq. 12
    {"dynamics",             "dynamics",           true,  1,    1.0},   // eq. 2
    {"torque_limits",        "torque_limits",      true,  1,    1.0},
    {"contacts_held",        "contacts_held",      true,  1,    1.0},   // eq. 8
    {"cop_in_sole",          "cop_in_sole",        true,  1,    1.0},   // eq. 7
    {"torsional_friction",   "torsional_friction", true,  1,    1.0},   // eq. 6
    {"com_height",           "com_height",         true,  1,    1.0,   {{"kp", 30.0}}},
    {"com_coupling",         "com_coupling",       true,  1,    1.0},   // eq. 15
    {"swing_coupling",       "swing_coupling",     true,  1,    1.0},   // eq. 16, translation
    // Not in the paper, off: keeps c̈₀ physical after hard pushes, but the first step then lands
    // at the lateral bound and the robot walks sideways (docs/wbc.md).
    {"current_cop",          "current_cop",        false, 3,    1.0},
    // Not in the paper, off: the torsion a sole can hold shrinks as its CoP nears an edge
    // (the rectangular sole's contact wrench cone; on for the soak's adaptive gait).
    {"surface_torsion",      "surface_torsion",    false, 1,    1.0},
    {"capturability",        "capturability",      true,  2,    1.0},   // eq. 14
    {"torso_orientation",    "site_orientation",   true,  3,    1.0,    // eq. 18
     {{"site", "torso"}, {"reference", "initial_yaw"}, {"kp", 30.0}}},
    {"swing_orientation",    "swing_orientation",  true,  3,    1.0,   {{"kp", 100.0}}},  // eq. 16
    // Not in the paper, off: the angular momentum decays, so that a push is not answered by
    // swinging the arms; with the adaptive gait it helps hard pushes (docs/wbc.md).
    {"angular_momentum",     "angular_momentum",   false, 4,    0.1},
    {"hand",                 "site_position",      true,  4,    1.0,    // eq. 17
     {{"site", "right_hand"}, {"kp", 10.0}, {"max_error", kFixedGaitHandMaxError},
      {"ki", 10.0}, {"integral_zone", 0.15}, {"integral_limit", 0.03}}},
    {"posture",              "posture",            true,  4,    0.05,   // eq. 19
     {{"keyframe", "half_sitting"}, {"kp", 10.0}, {"released_kd", 4.0}}},
    {"swing_jerk",           "swing_jerk",         true,  4,    1e-5},  // eq. 20
    {"cop_centering",        "cop_centering",      true,  4,    100.0}, // eq. 21
    {"cop_velocity",         "cop_velocity",       true,  4,    0.01},  // eq. 22
    {"contact_forces",       "contact_forces",     true,  4,    1e-7},
  };
  // clang-format on
  Hierarchy h;
  for (const TaskSpec& spec : table)
    h.add(spec);
  if (adaptive_gait)
    h.at("hand").params["max_error"] = kAdaptiveGaitHandMaxError;
  return h;
}

Hierarchy Hierarchy::standard() {
  Hierarchy h = paper(true);
  // Damped angular momentum: the arms are not swung to answer a push, and hard pushes are held
  // by steps and the trunk (docs/wbc.md, "Push recovery").
  h.at("angular_momentum").enabled = true;
  // The rectangular sole's torsion limit: a sole whose CoP is near an edge is not asked for the
  // full torsion of eq. 6, so the real foot does not pivot about that edge.
  h.at("surface_torsion").enabled = true;
  // The trunk's orientation as a weighted objective (it may pitch against a push: the hip
  // strategy) and turning with the feet when the robot turns.
  TaskSpec& torso = h.at("torso_orientation");
  torso.level = kStandardTorsoLevel;
  torso.weight = kStandardTorsoWeight;
  torso.params["reference"] = "heading";
  h.at("hand").params["kp"] = kStandardHandKp;
  // The pelvis kept level among the weighted objectives: with only the torso site's orientation
  // held, the chest joints let the pelvis tilt, the hips rise and a knee straighten to its
  // limit, after which the foot can no longer reach the ground (docs/wbc.md, "The default
  // controller").
  h.add("pelvis_orientation", "site_orientation",
        {{"site", "root"},
         {"axes", {"roll", "pitch"}},
         {"kp", kStandardPelvisKp},
         {"kd", kStandardPelvisKd},
         {"tolerance", kStandardPelvisTolerance}},
        kStandardTorsoLevel, kStandardPelvisWeight);
  // Walking by command, and towards a reaching target too far to reach (facing it, with
  // ControllerConfig::turning): the robot goes there at a walking speed instead of being pulled
  // by the hand's saturated PD. Without a command it asks the CoM to stop.
  h.add("walk", "walk_velocity", {{"approach_speed", kStandardApproachSpeed}});
  return h;
}

TaskSpec& Hierarchy::add(std::string name, std::string type, TaskParams params,
                         std::optional<double> level, std::optional<double> weight) {
  const TaskType& t = TaskRegistry::global().at(type);
  TaskSpec spec;
  spec.name = std::move(name);
  spec.type = std::move(type);
  spec.level = level.value_or(t.level);
  spec.weight = weight.value_or(t.weight);
  spec.params = params.is_null() ? TaskParams::object() : std::move(params);
  return add(std::move(spec));
}

TaskSpec& Hierarchy::add(TaskSpec spec) {
  if (spec.name.empty())
    throw std::invalid_argument("wbc::Hierarchy::add: a task needs a name");
  if (find(spec.name) != nullptr) {
    throw std::invalid_argument("wbc::Hierarchy::add: a task named '" + spec.name +
                                "' is already in the hierarchy");
  }
  if (spec.params.is_null())
    spec.params = TaskParams::object();
  tasks_.push_back(std::move(spec));
  return tasks_.back();
}

TaskSpec* Hierarchy::find(std::string_view name) {
  for (TaskSpec& t : tasks_) {
    if (t.name == name)
      return &t;
  }
  return nullptr;
}

const TaskSpec* Hierarchy::find(std::string_view name) const {
  return const_cast<Hierarchy*>(this)->find(name);
}

TaskSpec& Hierarchy::at(std::string_view name) {
  if (TaskSpec* t = find(name))
    return *t;
  std::string list;
  for (const TaskSpec& t : tasks_)
    list += (list.empty() ? "" : ", ") + t.name;
  throw std::invalid_argument("no task named '" + std::string(name) +
                              "' in the hierarchy; its tasks: " + list);
}

const TaskSpec& Hierarchy::at(std::string_view name) const {
  return const_cast<Hierarchy*>(this)->at(name);
}

bool Hierarchy::remove(std::string_view name) {
  for (auto it = tasks_.begin(); it != tasks_.end(); ++it) {
    if (it->name == name) {
      tasks_.erase(it);
      return true;
    }
  }
  return false;
}

}  // namespace poise::wbc
