// The whole-body controller with long-term balance constraints (Sherikov, Dimitrov, Wieber,
// Humanoids 2014). Every control tick it builds one hierarchy over
//   x = [q̈ | λ_left μ_left | λ_right μ_right | c̈₀ ẑ Δp̂]   (layout.hpp)
// from the measured state, solves it warm-started with the hls solver, and returns the joint
// torques τ = M₁q̈ + h₁ − J_{c,1}ᵀ f (eq. 1), the contact wrenches and the planned footsteps.
// The hierarchy is data (hierarchy.hpp): task instances of registered types (registry.hpp,
// task.hpp), each on a level with a weight. docs/wbc.md.
//
// The controller builds and solves; what the problem is built from comes from two parts it runs
// first, each filling TickInputs: the estimation stage (estimators.hpp, StateEstimator: the
// velocity filter and the disturbance observers) and the gait component (gait_driver.hpp:
// footholds, contacts, the preview, stepping on demand and the step timer).
#pragma once

#include <Eigen/Core>

#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "poise/hls/problem.hpp"
#include "poise/hls/solver.hpp"
#include "poise/robot/data.hpp"
#include "poise/robot/model.hpp"
#include "poise/walk/gait.hpp"
#include "poise/walk/preview.hpp"
#include "poise/walk/step_timing.hpp"
#include "poise/wbc/estimators.hpp"
#include "poise/wbc/gait_driver.hpp"
#include "poise/wbc/hierarchy.hpp"
#include "poise/wbc/layout.hpp"
#include "poise/wbc/task.hpp"

namespace poise::wbc {

// The contact model shared by the contact tasks and the torques.
struct Limits {
  double friction = 0.7;             // μ_f of the pyramid edges
  double torsional_friction = 0.03;  // m, γ of eq. 6
  double sole_margin = 0.01;         // m, the CoP stays this far inside the sole box (eq. 7)
};

// A deadline for each tick's solve (docs/wbc.md, "The solve budget"). A solve that reaches it
// stops: the levels it certified hold exactly; the rest are the iterate's, which started from the
// previous tick's solution shifted with the horizon. 0 turns a budget off.
struct SolveBudget {
  // ms of the control thread's CPU time: inside the 5 ms control period with room for the rest
  // of the tick, and above every solve of the recorded soaks (3.3 ms at most), so that a run's
  // result does not depend on the machine's speed unless a solve is pathological.
  double time_ms = 4.0;
  int iterations = 400;  // active-set changes, warm attempt and cold restart together
  // time_ms on the wall clock instead of the thread's CPU time: for a real-time control thread
  // (time it is preempted then counts against the deadline; docs/wbc.md, "The solve budget").
  bool wall_clock = false;
  // Throws std::invalid_argument naming `where`.<field> for a negative or non-finite value.
  void validate(const std::string& where) const;
};

// Two profiles: ControllerConfig() is the default controller (the adaptive gait, turning, the
// standard hierarchy); ControllerConfig::paper() is the paper's (its fixed timeline, its footstep
// orientations, its hierarchy), kept to reproduce its tests (scenarios/paper/).
struct ControllerConfig {
  // gait.adaptive (the default): the step timing is decided every tick by `timing`
  // (walk::StepTimer) and the robot steps on demand (`stepping`); false: the paper's fixed
  // timeline.
  walk::GaitConfig gait;
  walk::StepTimingConfig timing;
  Stepping stepping;
  Turning turning;  // on by default; off: the paper's fixed footstep orientations
  walk::PreviewConfig preview;
  ComDisturbanceConfig com_disturbance;
  VelocityFilterConfig velocity_filter;
  JointDisturbanceConfig joint_disturbance;
  // Take the preview's CoM height from the state at reset() (CoM above the soles) instead of
  // preview.com_height; the com_height task holds the same value.
  bool com_height_from_state = true;
  Hierarchy hierarchy = Hierarchy::standard();
  Limits limits;
  hls::Options solver;  // solver.max_iterations caps each attempt (a cold restart has its own)
  // Overrides solver.time_budget and solver.iteration_budget.
  SolveBudget solve_budget;
  double last_level_damping = 1e-8;  // Tikhonov weight of the lowest level (unique solution)
  // The forward step length as a multiple of the robot's nominal one (the description's
  // step_length, walk::PreviewConfig's 0.2 m for the HRP-2-like): 2 in the default controller
  // (0.4 m: 0.57 m/s at most in the default's 0.7 s steps), 1 in the paper's.
  double forward_step_scale = 2.0;
  // The step duration (single + transitional double support) as a multiple of the robot's
  // nominal one (the description's step_duration, walk::GaitConfig's 0.8 s for the HRP-2-like),
  // on the preview's grid: 0.875 in the default controller (0.7 s steps for the HRP-2-like's
  // 0.8 s: 0.57 m/s at 0.4 m), 1 in the paper's.
  // Both scales are applied by the constructors and apply_robot(): set them before apply_robot;
  // changed afterwards, they change nothing.
  double step_duration_scale = 0.875;

  // The library's defaults; the walking geometry in `preview` and `gait` (step ranges, step
  // height, CoM height, CoP box, step duration) is then that of the shipped HRP-2-like model.
  ControllerConfig();
  // The paper's controller: fixed gait, no turning, Hierarchy::paper(), the paper's steps.
  static ControllerConfig paper();
  // The defaults for `model` (apply_robot()): the default controller, or the paper's.
  explicit ControllerConfig(const robot::Model& model);
  static ControllerConfig paper(const robot::Model& model);
  // Takes the robot-specific values from the model's description (robot::Model::walking(),
  // docs/robot.md): preview.step_x_range (its forward end times forward_step_scale),
  // step_lateral_range, recovery_step_x_range (containing the forward end),
  // recovery_step_lateral_range, step_height, com_height, cop_half_size, sole_half_size;
  // gait.single_support and transitional_double_support (step_duration times
  // step_duration_scale, double_support);
  // stepping.min_horizontal_reach and turning.distance (0.5 and 5/6 of the arm); the posture
  // task's keyframe (the standing one).
  void apply_robot(const robot::Model& model);
  // Throws TaskError (task and field named) for a bad task of the hierarchy, std::invalid_argument
  // naming the field for the rest.
  void validate() const;
  // The gait component's part of this configuration.
  GaitDriverConfig gait_driver() const;
};

struct ContactWrench {
  bool in_contact = false;
  Eigen::Vector3d force_world = Eigen::Vector3d::Zero();   // on the foot, world frame
  Eigen::Vector3d moment_world = Eigen::Vector3d::Zero();  // about the sole origin, world frame
  Eigen::Vector2d cop_world = Eigen::Vector2d::Zero();     // valid if force_world.z() > 0
};

struct TickReport {
  bool ok = true;             // false: fallback torques (status says which)
  std::string_view status;    // "ok", "iteration limit", "fallback: ..." (static strings)
  double solve_ms = 0.0;      // solver only, wall clock
  double solve_cpu_ms = 0.0;  // solver only, the thread's CPU time (what solve_budget counts)
  int iterations = 0;         // active-set changes this tick
  bool iteration_limit = false;
  // The solve reached ControllerConfig::solve_budget. Levels [0, certified_levels) of problem()
  // are certified (all of them when the solve was optimal). With the physical levels certified
  // (up to the last level with the dynamics task or a bound task) the iterate is used; otherwise
  // the previous torques are kept (ok = false).
  bool budget = false;
  int certified_levels = 0;
  // Problem size this tick: variables not fixed by a bound with l == u; general rows with l == u;
  // general rows and non-fixed bound rows with a finite side and l < u. Inert rows not counted.
  int variables = 0, equalities = 0, inequalities = 0;
  walk::Phase phase;
  std::vector<walk::Footstep> planned_footsteps;            // capacity max_steps(), world frame
  Eigen::Vector2d cop_world = Eigen::Vector2d::Zero();      // of the total contact wrench
  Eigen::Vector2d capture_point = Eigen::Vector2d::Zero();  // c + ċ/ω, measured
  std::vector<Eigen::Vector2d> previewed_cop;               // N entries, world, z_1..z_N
  std::array<ContactWrench, 2> wrenches;                    // [left, right]
  Eigen::VectorXd level_violation;                          // ||v_k|| per level
  // Adaptive gait: whether a reaching task asked for steps, and this tick's step timing decision.
  bool walk_demand = false;
  walk::StepTimingDecision timing;
  // The CoM disturbance estimate d̂ (m/s², world x, y) used this tick and its offset d̂/ω² (m).
  Eigen::Vector2d com_disturbance = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_offset = Eigen::Vector2d::Zero();
  // Largest |d̂_j| of the joint disturbance estimate this tick, rad/s².
  double joint_disturbance_max = 0.0;
  // The heading the footsteps turn towards this tick (inactive: each step parallel to its stance
  // foot) and the way the feet face now (TickInputs::heading), rad.
  walk::HeadingTarget heading_target;
  double heading = 0.0;
};

// One task of the solved hierarchy.
struct TaskInfo {
  std::string name, type;
  int level = 0;                  // index of its level in problem()
  double configured_level = 0.0;  // as configured (TaskSpec::level)
  double weight = 1.0;
  int first_row = 0;  // within its level's general rows, or bound rows
  int rows = 0;
  RowKind kind = RowKind::kEquality;
  TaskParams params;  // every parameter, defaults filled in
};

class Controller {
 public:
  // Builds every enabled task of config.hierarchy. Throws TaskError (a task's configuration, also
  // what needs the model: an unknown site), std::invalid_argument (the rest of the configuration,
  // a model without the needed sites/keyframe).
  Controller(const robot::Model& model, const ControllerConfig& config);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // Starts a run: initial footholds from the sole sites, timeline time origin t, tasks reset to
  // the state (initial orientations), cold solver.
  void reset(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v);

  // One control tick at time t (the clock the tasks' references use). After the first tick no
  // heap allocation happens. Never returns NaN torques.
  const TickReport& tick(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v);

  // TSID's addTask(task, weight, level): a task object of the caller's own, placed on `level`
  // (same meaning as TaskSpec::level). The problem is resized (allocates) and the next tick
  // starts cold. Throws std::invalid_argument if the name is taken or level/weight are bad.
  void add_task(std::string name, std::unique_ptr<Task> task, double level, double weight = 1.0,
                std::string type = "custom");

  const Eigen::VectorXd& tau() const { return tau_; }  // num_actuated
  const Eigen::VectorXd& qdd() const { return qdd_; }  // nv (for the ideal simulation)
  // Soles held in contact during this tick (the simulator's ideal mode and pushes need it).
  const robot::SoleContacts& contacts() const { return gait_->contacts(); }
  const TickReport& report() const { return report_; }

  // The tasks being solved, in hierarchy order (enabled ones only).
  int num_tasks() const;
  const TaskInfo& task_info(int i) const;
  int find_task(std::string_view name) const;  // -1 if no enabled task has that name
  Task& task(int i);
  const Task& task(int i) const;
  // How task i is met at this tick's state (the state of the last tick()).
  TaskStatus task_status(int i) const;
  // Replaces the point reference of a task (site_position target, site_orientation look_at) from
  // now on; false if there is no such enabled task or it has no point reference.
  bool set_target(std::string_view task, const Eigen::Vector3d& p_world);
  // Replaces the velocity command of a walk_velocity task from now on (an empty name: of every
  // task that takes one); false if there is no such enabled task. Throws std::invalid_argument
  // for a non-finite command.
  bool set_velocity_command(std::string_view task, const VelocityCommand& command);
  // The hierarchy as solved: levels with their tasks (name, type, rows, kind, weight, parameters)
  // and the disabled tasks (summary.json, `poise run --print-hierarchy`).
  TaskParams hierarchy_description() const;

  const hls::Problem& problem() const { return problem_; }  // this tick's hierarchy
  const hls::Solution& solution() const;
  // The guess this tick's solve started from (the previous solution and active set shifted with
  // the horizon, step 5 of tick()); both null when it started cold. Valid until the next tick.
  hls::WarmStart warm_start() const;
  const VariableLayout& layout() const { return layout_; }
  const ControllerConfig& config() const { return config_; }
  const walk::Preview& preview() const { return gait_->preview(); }
  const robot::Data& robot_data() const { return *data_; }
  const walk::Footholds& footholds() const { return gait_->footholds(); }
  // Where each foot actually landed, in order (the first two: the initial feet); the latest
  // kFootstepRecordCapacity landings (GaitDriver::footstep_record).
  const std::vector<walk::Footstep>& footstep_record() const { return gait_->footstep_record(); }
  const GaitDriver& gait() const { return *gait_; }

  // The estimation stage (estimators.hpp): by default Estimators with ControllerConfig's
  // velocity_filter, joint_disturbance and com_disturbance. A replacement is reset() at once and
  // at every reset(), and estimates from the next tick on; nullptr throws std::invalid_argument.
  void set_estimator(std::unique_ptr<StateEstimator> estimator);
  const StateEstimator& estimator() const { return *estimator_; }
  // Name of the task owning general row `row` of level `level` ("" if none); for diagnostics.
  std::string_view row_owner(int level, int row) const;

 private:
  struct Impl;
  void build_tasks();
  void layout_problem();
  void collect_walk_requests();
  const VelocityCommand* velocity_command() const;
  void fill_problem();
  void extract_solution();
  void fallback(std::string_view status);

  robot::Model model_;
  ControllerConfig config_;
  VariableLayout layout_;
  std::unique_ptr<robot::Data> data_;
  std::unique_ptr<GaitDriver> gait_;  // owns the preview and its gait plan
  std::unique_ptr<StateEstimator> estimator_;
  std::unique_ptr<Impl> impl_;
  hls::Problem problem_;
  Eigen::VectorXd tau_, qdd_;
  TickReport report_;
};

}  // namespace poise::wbc
