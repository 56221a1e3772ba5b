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

// The robot sites a scenario may name. Same set as robot::Site; spelled like the YAML values.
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
};

struct HandTarget {
  SiteName site = SiteName::kRightHand;  // right_hand | left_hand
  std::vector<Waypoint> waypoints;       // at least one, strictly increasing t

  // Index of the waypoint in force at time t; -1 before the first waypoint's time.
  int active_index(double t) const;
};

// An instantaneous push: a change of momentum `impulse_world` applied at the site at time t.
struct Push {
  double t = 0.0;                                           // s
  Eigen::Vector3d impulse_world = Eigen::Vector3d::Zero();  // N*s
  SiteName site = SiteName::kTorso;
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
};

// Optional overrides of the controller's configuration. An empty optional keeps the
// controller's own default (documented in docs/wbc.md and docs/scenarios.md).
struct ControllerOverrides {
  // flags
  std::optional<bool> capturability;  // the terminal capturability constraint on/off
  std::optional<GaitMode> gait;       // fixed (the paper's, the default) | adaptive
  // horizon and step timing
  std::optional<int> preview_intervals;          // N
  std::optional<double> preview_interval;        // T, s
  std::optional<double> step_duration;           // s, single support + transitional double support
  std::optional<double> tds_duration;            // s, transitional double support
  std::optional<double> initial_double_support;  // s, before the first step
  std::optional<double> step_height;             // m
  std::optional<double> com_height;              // m, reference height of the point-mass model
  // gains
  std::optional<double> hand_kp;        // 1/s^2, hand position PD (kd critically damped)
  std::optional<double> posture_kp;     // 1/s^2, joint posture PD (kd critically damped)
  std::optional<double> torso_kp;       // 1/s^2, torso orientation PD
  std::optional<double> swing_kp;       // 1/s^2, swing foot orientation PD
  std::optional<double> com_height_kp;  // 1/s^2, CoM height PD
  // weights of the weighted objectives level
  std::optional<double> hand_weight;
  std::optional<double> posture_weight;
  std::optional<double> swing_jerk_weight;
  std::optional<double> cop_centering_weight;
  std::optional<double> cop_velocity_weight;
  // solver
  std::optional<int> max_iterations;  // active-set changes per solve
  // The hierarchy: `hierarchy` replaces the controller's default table (a list of levels, each
  // a list of tasks), then `tasks` changes or adds tasks by name, in file order.
  std::optional<std::vector<std::vector<TaskEntry>>> hierarchy;
  std::vector<TaskEntry> tasks;

  bool empty() const;
};

// One documented controller key: its YAML name, value type ("bool", "int", "number", "gait":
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

struct Scenario {
  std::string name;              // `name:` or the file's stem
  std::string description;       // free text, optional
  std::filesystem::path source;  // absolute path of the file read ("" when parsed from text)
  double duration = 15.0;        // s
  SimulationMode simulation = SimulationMode::kPhysics;
  std::filesystem::path robot;  // absolute model path; empty = the project's default model
  std::optional<HandTarget> hand_target;  // absent: no hand objective
  std::vector<Push> pushes;               // sorted by t
  ControllerOverrides controller;
};

// Reads and validates a scenario file. Relative paths inside resolve against the file's folder.
// Throws std::runtime_error if the file cannot be read, std::invalid_argument for bad content;
// messages read "<file>:<line>: <field>: expected <what>, got <value>".
Scenario load(const std::filesystem::path& file);

// Same from YAML text; `origin` names the text in messages and anchors relative paths
// (its parent folder), and gives the default name (its stem).
Scenario parse(const std::string& yaml_text, const std::filesystem::path& origin);

// The valid top-level keys, in documentation order.
const std::vector<std::string>& top_level_keys();

}  // namespace poise::scenario
