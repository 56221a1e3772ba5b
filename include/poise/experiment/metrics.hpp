// What one closed-loop run is judged by: per-tick samples in, summary out (summary.json).
//
// Pure functions on plain data, so they are tested on synthetic logs without a robot, a
// simulator or a controller. The runner (runner.hpp) fills one TickSample per control tick
// into a buffer sized before the loop.
#pragma once

#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "poise/scenario/scenario.hpp"
#include "poise/walk/gait.hpp"

namespace poise::experiment {

// The hand counts as having reached a waypoint when it comes this close to it.
inline constexpr double kReachTolerance = 0.03;  // m
// A gaze (site_orientation with look_at) counts as on its point within this angle.
inline constexpr double kGazeTolerance = 0.1;  // rad

// One control tick, as the experiment sees it (world frame throughout).
struct TickSample {
  double t = 0.0;  // s, time of the state the controller saw
  Eigen::Vector3d com_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d hand_world = Eigen::Vector3d::Zero();  // the scenario's hand site
  int waypoint = -1;                                     // active waypoint; -1: no target
  // Support as the controller holds it: a foot is held when it is a support (not swinging).
  bool left_held = true;
  bool right_held = true;
  Eigen::Vector3d left_sole_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d right_sole_world = Eigen::Vector3d::Zero();
  double left_sole_yaw = 0.0;  // rad, about world z
  double right_sole_yaw = 0.0;
  double torso_yaw = 0.0;  // rad, of the torso site's x axis about world z
  // Solver and tick costs.
  double solve_ms = 0.0;
  double tick_ms = 0.0;  // whole control tick: robot update + controller tick
  // The same on the control thread's CPU time (time the thread was preempted not counted).
  double solve_cpu_ms = 0.0;
  double tick_cpu_ms = 0.0;
  int iterations = 0;
  bool iteration_limit = false;
  bool budget = false;  // the solve reached the controller's solve_budget
  // Problem size of this tick.
  int variables = 0;
  int equalities = 0;
  int inequalities = 0;
  bool controller_ok = true;  // false: the controller fell back (no valid solve)
  // The largest |d̂_j| of the joint disturbance estimate, rad/s² (wbc::TickReport).
  double joint_disturbance_max = 0.0;
  // The step timer's choice this tick (adaptive gait; NaN margin with the fixed gait): its plan's
  // capturability margin (m) and whether that plan needs the recovery step bounds.
  double timing_margin = std::numeric_limits<double>::quiet_NaN();
  bool recovery_reach = false;
};

// A foot that touched down: a completed step.
struct Footstep {
  double t = 0.0;                       // s, first tick at which the foot is held again
  walk::Foot foot = walk::Foot::kLeft;  // walk::to_string: "left" | "right"
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();  // sole centre at touchdown
  double yaw = 0.0;                                          // rad
};

struct TargetResult {
  double t = 0.0;  // s, time the target jumps here
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();
  // First time, while this waypoint is the active target, that the hand is within
  // kReachTolerance of it; empty if never.
  std::optional<double> reached_time;
  // Smallest hand-target distance while this waypoint is the active target (m); +inf if the
  // run ended before the waypoint's time.
  double min_error = 0.0;
};

// One task of the controller at one tick, as the task itself measures it (wbc::TaskStatus).
struct TaskSample {
  bool active = false;     // had a target / constrained at this tick
  double error = 0.0;      // objectives: error norm (m or rad); NaN when it has none
  double violation = 0.0;  // inequalities: how far beyond the limit, m
  int waypoint = -1;       // the waypoint in force
};

// The ticks of one task with a status (targets, constraints), aligned with the run's ticks.
struct TaskTrack {
  std::string name, type;
  // Its reference's waypoints (times, and positions when they are points), for per-waypoint
  // results; `tolerance` is what counts as reached (m or rad).
  std::vector<double> waypoint_times;
  std::vector<Eigen::Vector3d> waypoint_positions;
  double tolerance = kReachTolerance;
  std::vector<TaskSample> samples;
};

struct TaskResult {
  std::string name, type;
  int active_ticks = 0;
  double max_violation = 0.0;                // m, over the run
  std::optional<double> max_violation_time;  // s; empty if never violated
  std::optional<double> final_error;         // at the last tick, if active then
  std::optional<double> mean_error;          // over the active ticks
  std::vector<TargetResult> targets;         // per waypoint (reached: error <= tolerance)
};

struct TimeStats {
  double mean_ms = 0.0;
  double median_ms = 0.0;
  double p99_ms = 0.0;
  double p999_ms = 0.0;  // 99.9th percentile
  double max_ms = 0.0;
};

struct ProblemSize {
  int variables_min = 0, variables_max = 0;
  int equalities_min = 0, equalities_max = 0;
  int inequalities_min = 0, inequalities_max = 0;
};

struct PushRecord {
  double t = 0.0;          // s, scenario time
  double applied_t = 0.0;  // s, tick at which it was applied (first tick >= t); <0 if never
  Eigen::Vector3d impulse_world = Eigen::Vector3d::Zero();
  std::string site;
  // Filled by summarize() from the ticks (empty without a hand target or if never applied):
  // the hand's distance to its active target at the push tick, and the first tick after the
  // push at which the hand is back within kReachTolerance of that same waypoint after having
  // left it (the push tick itself when it never left; empty if it never came back or the
  // waypoint changed first).
  std::optional<double> hand_error_at_push;
  std::optional<double> hand_back_time;
  // Filled by summarize() with the adaptive gait (empty otherwise, or if never applied): the
  // first tick at or after the push from which the step timer's plan is capturable within the
  // nominal step bounds (margin >= 0, no recovery reach) for kRecoveredHold, and the touchdowns
  // after the push up to that tick (0: the push needed no step it would not have taken anyway).
  std::optional<double> recovered_time = std::nullopt;
  int recovery_steps = 0;
};

// How long the step timer's plan must stay capturable within the nominal bounds for a push to
// count as recovered (PushRecord::recovered_time): the margin across dips to a few mm at each
// lift-off, so an instant of margin >= 0 in the middle of a recovery is not its end.
inline constexpr double kRecoveredHold = 0.3;  // s

// Fills each push's recovered_time and recovery_steps (see PushRecord) from the ticks and the
// touchdowns; leaves them empty where no tick has a step-timer margin (the fixed gait).
void step_recovery(const std::vector<TickSample>& ticks, const std::vector<Footstep>& footsteps,
                   std::vector<PushRecord>& pushes);

// Fills each push's hand_error_at_push and hand_back_time (see PushRecord) from the ticks.
void hand_recovery(const std::vector<TickSample>& ticks, const scenario::HandTarget& target,
                   std::vector<PushRecord>& pushes);

// How the run ended, as the simulator saw it.
struct RunEnd {
  bool fell = false;
  double fall_time = 0.0;
  std::string fall_reason;
};

struct Summary {
  std::string scenario;
  std::string simulation;  // "physics" | "ideal"
  std::string hand_site;   // "right_hand" | "left_hand" | "" without a target
  double duration = 0.0;   // s, scenario duration
  double simulated = 0.0;  // s, time of the last tick (earlier after a fall)
  int ticks = 0;
  Eigen::Vector2d sole_half_size = Eigen::Vector2d::Zero();  // m, for drawing footsteps

  bool fell = false;
  std::optional<double> fall_time;
  std::string fall_reason;

  int steps = 0;  // completed steps (touchdowns)
  std::vector<Footstep> footsteps;

  std::optional<double> final_hand_error;  // m, at the last tick; empty without a target
  std::vector<TargetResult> targets;

  TimeStats solver;
  double mean_iterations = 0.0;
  int max_iterations = 0;
  int iteration_limit_ticks = 0;
  int budget_ticks = 0;             // ticks whose solve reached the solve budget
  int fallback_ticks = 0;           // ticks whose controller report was not ok
  long torque_clamped_ticks = 0;    // ticks at which the simulator clamped a torque (runner)
  long nonfinite_torque_ticks = 0;  // ticks whose controller torques were not all finite (runner)
  // The run's random seed and the robot's total mass, nominal (the controller's model) and
  // simulated (after the scenario's model errors); set by the runner.
  std::uint64_t seed = 0;
  double nominal_mass = 0.0;    // kg
  double simulated_mass = 0.0;  // kg
  TimeStats tick;
  TimeStats solver_cpu, tick_cpu;  // of TickSample::solve_cpu_ms, tick_cpu_ms
  // Ticks longer than the control period (the spacing of the ticks' times).
  int tick_overruns = 0;

  ProblemSize problem;

  Eigen::Vector3d com_initial_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_final_world = Eigen::Vector3d::Zero();
  double com_displacement = 0.0;      // m, horizontal distance initial -> final
  double com_max_displacement = 0.0;  // m, largest horizontal distance from the initial CoM
  // First time the CoM's ground projection is outside the convex hull of the held soles (in
  // single support of a dynamic walk this happens routinely: a diagnostic, not a failure).
  std::optional<double> com_outside_support_time;
  // First time it is outside the convex hull of both soles wherever they are (held or swinging):
  // the CoM has left the region the feet span, the sign of a loss of balance.
  std::optional<double> com_outside_feet_time;

  std::vector<PushRecord> pushes;

  std::vector<TaskResult> tasks;  // the controller's tasks with a status
  nlohmann::json hierarchy;  // the hierarchy as solved (wbc::Controller::hierarchy_description)
};

// Linear interpolation between closest ranks (numpy's default): p in [0, 100].
// Throws std::invalid_argument for an empty list or p outside [0, 100].
double percentile(std::vector<double> values, double p);

// Touchdowns: a foot that was not held at the previous tick and is held at this one.
std::vector<Footstep> detect_footsteps(const std::vector<TickSample>& ticks);

// Hand-target results per waypoint of `target`.
std::vector<TargetResult> target_results(const std::vector<TickSample>& ticks,
                                         const scenario::HandTarget& target);

// Is the point (x, y) inside the convex hull of the held soles' rectangles (half extents
// `sole_half_size` in the sole frame)? Points on the boundary count as inside.
bool inside_support(const Eigen::Vector2d& point_world, const TickSample& tick,
                    const Eigen::Vector2d& sole_half_size);
// Same for the convex hull of both soles, held or not.
bool inside_feet(const Eigen::Vector2d& point_world, const TickSample& tick,
                 const Eigen::Vector2d& sole_half_size);

// Per-task results from a track (ticks: the run's, for the times).
TaskResult task_result(const std::vector<TickSample>& ticks, const TaskTrack& track);

// Everything above, for one run. `sole_half_size`: the sole rectangle's half extents (x, y).
Summary summarize(const std::vector<TickSample>& ticks, const scenario::Scenario& scenario,
                  scenario::SimulationMode simulation, const RunEnd& end,
                  const std::vector<PushRecord>& pushes, const Eigen::Vector2d& sole_half_size,
                  const std::vector<TaskTrack>& tasks = {});

nlohmann::json to_json(const Summary& summary);

// The hand targets reached (TargetResult::reached_time set): summary.json's targets_reached.
int targets_reached(const Summary& summary);

}  // namespace poise::experiment
