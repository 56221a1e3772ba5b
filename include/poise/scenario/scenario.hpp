// Scenario files: what one closed-loop experiment does (duration, simulation mode, robot model,
// hand target waypoints, pushes, controller overrides), read from YAML into plain structs.
//
// The structs know nothing about the controller or the simulator; the experiment module maps
// them onto wbc::ControllerConfig and sim::SimConfig. Every key, its type and its default is
// documented in docs/scenarios.md; the controller keys are listed once, in controller_keys().
//
// World frame: the robot starts in half-sitting at the origin facing +x, feet at y = +-0.095,
// z up. Times are in s from the start of the run, positions in m, impulses in N*s.
#pragma once

#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace poise::scenario {

enum class SimulationMode { kPhysics, kIdeal };

// The controller's gait: the paper's fixed timeline, or step timing decided every tick.
enum class GaitMode { kFixed, kAdaptive };

// The robot sites a scenario may name, spelled like the YAML values. The same set as robot::Site:
// a copy, because scenario does not depend on robot (docs/architecture.md) and so cannot name the
// robot module's type. experiment::to_robot_site (experiment/runner.hpp) is the one conversion;
// tests/experiment/test_runner.cpp checks that both lists and their spellings agree.
enum class SiteName { kLeftSole, kRightSole, kRightHand, kLeftHand, kTorso, kHead };

const char* to_string(SimulationMode mode);  // "physics" | "ideal"
const char* to_string(SiteName site);        // "left_sole", "right_hand", ...
const char* to_string(GaitMode mode);        // "fixed" | "adaptive"
// Throw std::invalid_argument listing the valid spellings.
SimulationMode parse_simulation_mode(std::string_view text);
SiteName parse_site_name(std::string_view text);
GaitMode parse_gait_mode(std::string_view text);

// The hand target jumps to `position_world` at time `t` and stays there until the next waypoint.
struct Waypoint {
  double t = 0.0;                                            // s
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();  // m
  bool operator==(const Waypoint&) const = default;
};

// The task of the controller's hierarchy that `hand_target` drives unless it names another: the
// paper's hand task (the `hand` entry of wbc::Hierarchy::paper()).
inline constexpr const char* kDefaultTargetTask = "hand";

struct HandTarget {
  SiteName site = SiteName::kRightHand;   // right_hand | left_hand
  std::vector<Waypoint> waypoints;        // at least one, strictly increasing t
  std::string task = kDefaultTargetTask;  // the task whose `site` and `target` these become

  // Index of the waypoint in force at time t; -1 before the first waypoint's time.
  int active_index(double t) const;
  bool operator==(const HandTarget&) const = default;
};

// An instantaneous push: a change of momentum `impulse_world` applied at the site at time t.
struct Push {
  double t = 0.0;                                           // s
  Eigen::Vector3d impulse_world = Eigen::Vector3d::Zero();  // N*s
  SiteName site = SiteName::kTorso;
  bool operator==(const Push&) const = default;
};

// One task of `controller.tasks` or `controller.hierarchy` as the file gives it: the keys every
// task has (type, enabled, level, weight) and the rest, the task type's own parameters, as JSON
// (numbers, true/false, null, texts, lists, maps). The scenario module does not know the task
// types; the experiment module checks the entries against the controller's registry and names
// the line of a bad value through `lines`.
struct TaskEntry {
  std::string name;
  std::string field;  // where it is: "controller.tasks.hand", "controller.hierarchy[3].gaze"
  int line = 0;       // 1-based line of the entry; 0: unknown
  std::optional<std::string> type;
  std::optional<bool> enabled;
  std::optional<double> level;  // controller.tasks only (in the hierarchy: its list's index)
  std::optional<double> weight;
  nlohmann::json params = nlohmann::json::object();
  std::map<std::string, int> lines;  // parameter path ("kp", "target.waypoints[1].t") -> line

  // The line of a parameter path: that of its longest known prefix, else the entry's.
  int line_of(const std::string& path) const;
  bool operator==(const TaskEntry&) const = default;
};

// controller.solve_budget: the deadline of each tick's solve (wbc::SolveBudget); a key not given
// keeps the controller's default, 0 turns that budget off.
struct SolveBudgetKeys {
  std::optional<double> time_ms;   // ms, >= 0
  std::optional<int> iterations;   // active-set changes, >= 0
  std::optional<bool> wall_clock;  // clock: wall (true) | cpu (false, the thread's CPU time)
  bool operator==(const SolveBudgetKeys&) const = default;
};

// Optional overrides of the controller's configuration. An empty optional keeps the
// controller's own default (documented in docs/wbc.md and docs/scenarios.md). Everything about a
// task (on/off, level, weight, parameters) is a TaskEntry of `tasks` or `hierarchy`; the keys
// here are the controller's settings that belong to no task.
struct ControllerOverrides {
  std::optional<GaitMode> gait;  // adaptive (the default controller) | fixed (the paper's)
  std::optional<bool> turning;   // footsteps turn towards far targets / commanded yaw rates
  // horizon and step timing
  std::optional<int> preview_intervals;          // N
  std::optional<double> preview_interval;        // T, s
  std::optional<double> step_duration;           // s, single support + transitional double support
  std::optional<double> tds_duration;            // s, transitional double support
  std::optional<double> initial_double_support;  // s, before the first step
  std::optional<double> step_height;             // m
  std::optional<double> step_length;             // m, longest forward step (stance-foot frame)
  std::optional<double> max_step_turn;           // rad, largest yaw of a step from its stance foot
  std::optional<double> com_height;              // m, reference height of the point-mass model
  // solver
  std::optional<int> max_iterations;  // active-set changes per solve
  std::optional<SolveBudgetKeys> solve_budget;
  // CoM disturbance estimate (wbc::ComDisturbance)
  std::optional<double> com_disturbance_gain;                // 1/s, 0: off
  std::optional<double> com_disturbance_max_offset;          // m
  std::optional<double> joint_disturbance_gain;              // 1/s, 0: off (wbc::JointDisturbance)
  std::optional<double> joint_disturbance_max_acceleration;  // rad/s², per joint
  std::optional<bool> joint_disturbance_hold_in_contact;
  std::optional<double> velocity_filter;  // gain in (0, 1] (wbc::VelocityFilter)
  // The hierarchy: `hierarchy` replaces the controller's default table (a list of levels, each
  // a list of tasks), then `tasks` changes or adds tasks by name, in file order.
  std::optional<std::vector<std::vector<TaskEntry>>> hierarchy;
  std::vector<TaskEntry> tasks;

  bool empty() const;
  bool operator==(const ControllerOverrides&) const = default;
};

// One documented controller key: its YAML name, value type ("int", "number", "gait":
// fixed | adaptive) and meaning. With `tasks` and `hierarchy` (task_keys()) these are the valid
// `controller:` keys.
struct ControllerKey {
  const char* name;
  const char* type;
  const char* meaning;
};
const std::vector<ControllerKey>& controller_keys();
// The keys every task entry may have besides its type's parameters: type, enabled, level,
// weight (and name in a hierarchy list).
const std::vector<std::string>& task_keys();

// The simulated robot's imperfections (`simulation:` in its map form; docs/scenarios.md). The
// experiment maps them onto sim::ModelErrors and sim::DisturbanceConfig; names of bodies are
// checked there, against the model, and reported with `origin` ("<file>:<line>: <field>").
struct MassError {
  std::string body = "all";  // a body of the model, or "all"
  double scale = 1.0;        // > 0, used when !random
  bool random = false;       // a factor per body from U(random_min, random_max)
  double random_min = 1.0, random_max = 1.0;
  std::string origin;
  bool operator==(const MassError&) const = default;
};

struct ComShift {
  std::string body;
  Eigen::Vector3d offset_body = Eigen::Vector3d::Zero();  // m, in the body's frame
  std::string origin;
  bool operator==(const ComShift&) const = default;
};

struct ModelErrors {
  std::vector<MassError> mass;
  std::vector<ComShift> com_shift;
  double friction = 1.0;  // scale of every contact's friction
  std::string friction_origin;
  double torque_limits = 1.0;  // scale of the simulated actuators' torque limits
  std::string torque_limits_origin;
  bool empty() const;
  bool operator==(const ModelErrors&) const = default;
};

// Standard deviations of the Gaussian noise on the measured state, per component and tick.
struct SensorNoise {
  double q = 0.0;              // rad: joint angles and the base orientation (rotation vector)
  double v = 0.0;              // rad/s: joint velocities and the base angular velocity
  double base_position = 0.0;  // m
  double base_velocity = 0.0;  // m/s, base linear velocity
  bool any() const { return q > 0.0 || v > 0.0 || base_position > 0.0 || base_velocity > 0.0; }
  bool operator==(const SensorNoise&) const = default;
};

struct TorqueNoise {
  double absolute = 0.0;  // N·m
  double relative = 0.0;  // fraction of the torque
  bool any() const { return absolute > 0.0 || relative > 0.0; }
  bool operator==(const TorqueNoise&) const = default;
};

struct Imperfections {
  std::uint64_t seed = 0;  // every random draw of the run (`poise run --seed` overrides)
  ModelErrors model_errors;
  SensorNoise sensor_noise;
  int delay = 0;  // control ticks between computing a command and its acting, 0..1000
  TorqueNoise torque_noise;
  bool any() const;  // anything but the seed
  bool operator==(const Imperfections&) const = default;
};

struct Scenario {
  std::string name;              // `name:` or the file's stem
  std::string description;       // free text, optional
  std::filesystem::path source;  // absolute path of the file read ("" when parsed from text)
  double duration = 15.0;        // s
  SimulationMode simulation = SimulationMode::kPhysics;
  Imperfections imperfections;  // the rest of `simulation:` in its map form
  std::filesystem::path robot;  // absolute model path; empty = the project's default model
  std::optional<HandTarget> hand_target;  // absent: no hand objective
  std::vector<Push> pushes;               // sorted by t
  ControllerOverrides controller;
  bool operator==(const Scenario&) const = default;
};

// Reads and validates a scenario file. Relative paths inside resolve against the file's folder.
// A `base:` file is read first and this file's top-level keys replace its values.
// Throws std::runtime_error if the file cannot be read, std::invalid_argument for bad content;
// messages read "<file>:<line>: <field>: expected <what>, got <value>".
Scenario load(const std::filesystem::path& file);

// Same from YAML text; `origin` names the text in messages and anchors relative paths
// (its parent folder), and gives the default name (its stem).
Scenario parse(const std::string& yaml_text, const std::filesystem::path& origin);

// The scenario as YAML that parse() reads back to the same scenario (numbers in their shortest
// exact form; the robot path absolute; no `base:`). For generated scenarios (the soak run).
std::string to_yaml(const Scenario& scenario);

// The valid top-level keys, in documentation order.
const std::vector<std::string>& top_level_keys();
// The valid keys of `simulation:` in its map form, in documentation order.
const std::vector<std::string>& simulation_keys();

// How many `base:` files may chain (a cycle is reported as such before this).
inline constexpr int kMaxBaseDepth = 8;

}  // namespace poise::scenario
