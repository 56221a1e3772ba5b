// The whole-body controller with long-term balance constraints (Sherikov, Dimitrov, Wieber,
// Humanoids 2014). Every control tick it builds one hierarchy over
//   x = [q̈ | λ_left μ_left | λ_right μ_right | c̈₀ ẑ Δp̂]   (layout.hpp)
// from the measured state, solves it warm-started with the hls solver, and returns the joint
// torques τ = M₁q̈ + h₁ − J_{c,1}ᵀ f (eq. 1), the contact wrenches and the planned footsteps.
// The hierarchy is data (hierarchy.hpp): task instances of registered types (registry.hpp,
// task.hpp), each on a level with a weight. docs/wbc.md.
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

// When a reaching task needs the robot to walk (stepping on demand, docs/wbc.md). Every enabled
// site_position task with a target in force asks for steps while its site is further than
// `reached` from the target and either the target is out of reach — its horizontal distance from
// the top of the site's chain (the shoulder, for a hand) exceeds the horizontal reach its height
// leaves, sqrt((reach_fraction L)² − dz²) with L the chain's length in the model, at least
// min_horizontal_reach (± hysteresis) — or the site has stopped getting closer (less than
// stall_speed for stall_time).
struct Stepping {
  double reach_fraction = 0.85;
  double min_horizontal_reach = 0.3;  // m
  double hysteresis = 0.02;           // m
  double reached = 0.02;              // m
  double stall_speed = 0.02;          // m/s
  double stall_time = 0.5;            // s
};

// Turning (docs/wbc.md "Turning"): every tick, before the preview is updated, the controller
// decides the heading the footsteps turn towards (walk::Preview::set_heading). A task's velocity
// command (walk_velocity) gives a yaw rate; otherwise a reaching task (site_position) whose
// target lies further than `distance` horizontally from the top of its chain (the shoulder)
// turns the robot to face it from the CoM, until it is within distance - hysteresis (a far target
// comes first; it is also TickInputs::walk_target, which walk_velocity may walk towards). With
// neither, each step lands parallel to its stance foot. A target within `behind` rad of straight
// behind is turned towards the same way round as long as it stays there, so that noise never flips
// the direction.
struct Turning {
  bool enabled = false;
  double distance = 0.5;    // m
  double hysteresis = 0.1;  // m
  double behind = 0.3;      // rad
};

// Estimate of a constant horizontal disturbance of the CoM dynamics (docs/wbc.md, "CoM
// disturbance estimate"): a CoM that is not where the model puts it, a constant external force,
// a mass error. A first-order momentum observer on the measured CoM velocity,
//   v̂' = a_m + d̂,   d̂ = gain (ċ − v̂),
// with a_m the CoM acceleration the model was asked for (com_coupling), so d̂ → d with the time
// constant 1/gain for a constant d. The preview then runs on the CoM shifted by d̂/ω² (the offset
// that explains d at equal CoP) and com_coupling asks the model for c̈₀ − d̂, so the preview's
// c̈₀ and CoPs are the real robot's. A one-tick velocity change that the model does not explain by
// more than `impulse` (a push, an impact) moves v̂ with it instead of entering d̂; |d̂|/ω² is
// clipped to max_offset (anti-windup: v̂ follows). gain 0 (the default) disables it (d̂ = 0).
struct ComDisturbance {
  double gain = 0.0;         // 1/s (0: off, the default)
  double max_offset = 0.03;  // m, |d̂|/ω² at most this
  double impulse = 0.03;     // m/s per tick
};

// Estimate of the joint accelerations the model does not explain (docs/wbc.md, "Joint
// disturbance estimate"): a torque the model misses (a mass or CoM error, friction) makes the
// actuated joints accelerate by q̈ + d instead of the solved q̈. Per actuated joint a first-order
// momentum observer on the measured velocity,
//   v̂' = q̈ (solved),   d̂ = gain (v − v̂),
// and the torques are those of q̈ − d̂ (τ −= M_aa d̂), so the real joints follow the solved q̈
// and the PD tasks lose their steady-state errors. A one-tick velocity change that the model does
// not explain by more than `impulse` (a push, an impact) moves v̂ instead of entering d̂; |d̂_j| is
// clipped to max_acceleration (anti-windup: v̂ follows). gain 0 disables it (the paper).
struct JointDisturbance {
  double gain = 0.5;               // 1/s
  double max_acceleration = 10.0;  // rad/s², per joint
  double impulse = 0.05;           // rad/s per tick
};

// Filter of the measured velocity v the controller uses (docs/wbc.md, "Velocity filter"): a
// predictor-corrector on the previous tick's solved q̈,
//   v̂ ← v̂ + dt q̈;   v̂ ← v̂ + gain (v − v̂),
// so a velocity that follows the model is not delayed and white measurement noise is reduced to
// sqrt(gain / (2 − gain)) of its σ (0.58 for the default 0.5). gain 1: v unfiltered (the paper).
struct VelocityFilter {
  double gain = 0.5;  // in (0, 1]
};

struct ControllerConfig {
  // gait.adaptive: the step timing is decided every tick by `timing` (walk::StepTimer) and the
  // robot steps on demand (`stepping`); false (the default): the paper's fixed timeline.
  walk::GaitConfig gait;
  walk::StepTimingConfig timing;
  Stepping stepping;
  Turning turning;
  walk::PreviewConfig preview;
  ComDisturbance com_disturbance;
  VelocityFilter velocity_filter;
  JointDisturbance joint_disturbance;
  // Take the preview's CoM height from the state at reset() (CoM above the soles) instead of
  // preview.com_height; the com_height task holds the same value.
  bool com_height_from_state = true;
  Hierarchy hierarchy = Hierarchy::paper();
  Limits limits;
  hls::Options solver;               // solver.max_iterations is the per-tick iteration cap
  double last_level_damping = 1e-8;  // Tikhonov weight of the lowest level (unique solution)

  ControllerConfig();
  // Throws TaskError (task and field named) for a bad task of the hierarchy, std::invalid_argument
  // naming the field for the rest.
  void validate() const;
};

struct ContactWrench {
  bool in_contact = false;
  Eigen::Vector3d force_world = Eigen::Vector3d::Zero();   // on the foot, world frame
  Eigen::Vector3d moment_world = Eigen::Vector3d::Zero();  // about the sole origin, world frame
  Eigen::Vector2d cop_world = Eigen::Vector2d::Zero();     // valid if force_world.z() > 0
};

struct TickReport {
  bool ok = true;           // false: fallback torques (status says which)
  std::string_view status;  // "ok", "iteration limit", "fallback: ..." (static strings)
  double solve_ms = 0.0;    // solver only
  int iterations = 0;       // active-set changes this tick
  bool iteration_limit = false;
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
  // foot) and the gait's heading now (TickInputs::heading).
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
  const ContactState& contacts() const { return contacts_; }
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
  // Replaces the velocity command of a walk_velocity task from now on; false if there is no such
  // enabled task. Throws std::invalid_argument for a non-finite command.
  bool set_velocity_command(std::string_view task, const VelocityCommand& command);
  // The hierarchy as solved: levels with their tasks (name, type, rows, kind, weight, parameters)
  // and the disabled tasks (summary.json, `poise run --print-hierarchy`).
  TaskParams hierarchy_description() const;

  const hls::Problem& problem() const { return problem_; }  // this tick's hierarchy
  const hls::Solution& solution() const;
  const VariableLayout& layout() const { return layout_; }
  const ControllerConfig& config() const { return config_; }
  const walk::Preview& preview() const { return *preview_; }
  const robot::Data& robot_data() const { return *data_; }
  const walk::Footholds& footholds() const { return footholds_; }
  // Where each foot actually landed, in order (the first two: the initial feet).
  const std::vector<walk::Footstep>& footstep_record() const { return footstep_record_; }
  // Name of the task owning general row `row` of level `level` ("" if none); for diagnostics.
  std::string_view row_owner(int level, int row) const;

 private:
  struct Impl;
  void build_tasks();
  void layout_problem();
  void find_reachers();
  void update_contacts_and_footholds(double t);
  bool walk_demand(double t_rel);
  void choose_step_timing(double t_rel, const walk::SwingState* swing);
  void find_walk_target();
  void decide_heading(double t_rel);
  void estimate_com_disturbance(double t);
  const Eigen::VectorXd& filter_velocity(double t, const Eigen::VectorXd& v);
  void estimate_joint_disturbance(double t, const Eigen::VectorXd& v);
  void fill_problem(double t);
  void extract_solution();
  void fallback(std::string_view status);

  robot::Model model_;
  ControllerConfig config_;
  VariableLayout layout_;
  std::unique_ptr<robot::Data> data_;
  std::unique_ptr<walk::Preview> preview_;  // owns the gait plan (Preview::timeline())
  std::unique_ptr<walk::StepTimer> timer_;  // adaptive gait only
  std::unique_ptr<Impl> impl_;
  hls::Problem problem_;
  Eigen::VectorXd tau_, qdd_;
  ContactState contacts_;
  walk::Footholds footholds_;
  std::vector<walk::Footstep> footstep_record_;
  TickReport report_;
};

}  // namespace poise::wbc
