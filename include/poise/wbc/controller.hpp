// The whole-body controller with long-term balance constraints (Sherikov, Dimitrov, Wieber,
// Humanoids 2014). Every control tick it builds one hierarchy over
//   x = [q̈ | λ_left | μ_left | λ_right | μ_right | c̈₀ ẑ Δp̂]   (layout.hpp)
// from the measured state, solves it warm-started with the hls solver, and returns the joint
// torques τ = M₁q̈ + h₁ − J_{c,1}ᵀ f (eq. 1), the contact wrenches and the planned footsteps.
// Constraints and objectives are small units (units.hpp); the level each one sits on, its weight
// and whether it is used at all are configuration (ControllerConfig::levels). docs/wbc.md.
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
#include "poise/wbc/layout.hpp"

namespace poise::wbc {

struct HandTarget {
  robot::Site site = robot::Site::kRightHand;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
};

// Where one constraint/objective unit sits. Levels are 0-based priorities (0 highest). A weight
// multiplies the unit's squared residual (its rows are scaled by sqrt(weight)); it matters only
// among units sharing a level.
struct Placement {
  bool enabled = true;
  int level = 0;
  double weight = 1.0;
};

// The default hierarchy (REFERENCE §1, the thesis' split of the paper's levels):
//   0 simple bounds   1 whole-body constraints   2 capturability   3 orientations   4 objectives.
struct LevelMap {
  // Simple bounds (their rows go to the level's SimpleBounds).
  Placement joint_limits{true, 0, 1.0};    // eq. 9 on q̈
  Placement contact_bounds{true, 0, 1.0};  // λ ≥ 0 (eq. 5); λ = μ = 0 for a foot in the air
  Placement cop_bounds{true, 0, 1.0};      // eq. 11, ẑ in its support's CoP box
  Placement step_bounds{true, 0, 1.0};     // eq. 12, Δp̂ in its rectangle
  // Whole-body constraints.
  Placement dynamics{true, 1, 1.0};            // eq. 2, 6 rows
  Placement torque_limits{true, 1, 1.0};       // |τ| ≤ τ_max, nv-6 rows
  Placement contacts_held{true, 1, 1.0};       // eq. 8, 6 rows per foot (inert in the air)
  Placement cop_in_sole{true, 1, 1.0};         // eq. 7, 4 rows per foot
  Placement torsional_friction{true, 1, 1.0};  // eq. 6, 2 rows per foot
  Placement com_height{true, 1, 1.0};          // 1 row, PD to the reference height
  Placement com_coupling{true, 1, 1.0};        // eq. 15, 2 rows
  Placement swing_coupling{true, 1, 1.0};      // eq. 16 translation, 3 rows (inert in DS)
  // Not in the paper, off by default: the point-mass CoP now, z₀ = c − c̈₀/ω², in the current
  // support's CoP box (2 rows), on the orientations' level (3) when enabled. It keeps c̈₀
  // physical after hard pushes, but the weight shift before a lift-off then comes too late: the
  // first step lands at the lateral bound and the robot walks sideways (docs/wbc.md).
  Placement current_cop{false, 3, 1.0};
  // Long-term balance.
  Placement capturability{true, 2, 1.0};  // eq. 14, 2 rows
  // Orientations.
  Placement torso_orientation{true, 3, 1.0};  // eq. 18, 3 rows
  Placement swing_orientation{true, 3, 1.0};  // eq. 16 rotation, 3 rows (inert in DS)
  // Weighted objectives.
  // Not in the paper: the centroidal angular momentum decays (L̇ = −kd L), so that recovering
  // from a push does not swing the arms (docs/wbc.md).
  Placement angular_momentum{true, 4, 1.0};
  Placement hand{true, 4, 1.0};            // eq. 17, 3 rows
  Placement posture{true, 4, 1.0};         // eq. 19, nv-6 rows
  Placement swing_jerk{true, 4, 1.0};      // eq. 20, 3 rows
  Placement cop_centering{true, 4, 1.0};   // eq. 21, 2N rows
  Placement cop_velocity{true, 4, 1.0};    // eq. 22, 2N rows
  Placement contact_forces{true, 4, 1.0};  // λ, μ → small: splits the load in double support
};

struct Gains {
  // A negative kd means critically damped: kd = 2 sqrt(kp).
  double hand_kp = 10.0, hand_kd = -1.0;  // 1/s², 1/s
  double hand_max_error = 0.15;           // m; the PD sees the error clipped to this norm
  double posture_kp = 10.0, posture_kd = -1.0;
  double joint_damping_kd = 4.0;  // 1/s, joints with kp = 0 (legs, the hand's arm)
  double torso_kp = 30.0, torso_kd = -1.0;
  double swing_kp = 100.0, swing_kd = -1.0;  // swing-foot orientation
  double com_height_kp = 30.0, com_height_kd = -1.0;
  double angular_momentum_kd = 5.0;  // 1/s, L̇ = −kd L
};

struct Limits {
  double joint_limit_horizon = 0.05;  // s, T of eq. 9
  double friction = 0.7;              // μ_f of the pyramid edges
  double torsional_friction = 0.03;   // m, γ of eq. 6
  double sole_margin = 0.01;          // m, the CoP stays this far inside the sole box (eq. 7)
  double torque_scale = 1.0;          // multiplies the model's torque limits
};

// When the robot needs to walk for the hand (stepping on demand, docs/wbc.md). It walks while
// the hand is further than `reached` from its target and either the target is out of reach —
// its horizontal distance from the hand's shoulder exceeds the horizontal reach its height
// leaves, sqrt((reach_fraction L)² − dz²) with L the arm's length from the model, at least
// min_horizontal_reach (± hysteresis) — or the hand has stopped getting closer (less than
// stall_speed for stall_time).
struct Stepping {
  double reach_fraction = 0.95;
  double min_horizontal_reach = 0.3;  // m
  double hysteresis = 0.02;           // m
  double reached = 0.02;              // m
  double stall_speed = 0.02;          // m/s
  double stall_time = 0.5;            // s
};

struct ControllerConfig {
  // gait.adaptive (the default): the step timing is decided every tick by `timing`
  // (walk::StepTimer); false: the paper's fixed timeline.
  walk::GaitConfig gait;
  walk::StepTimingConfig timing;
  Stepping stepping;
  walk::PreviewConfig preview;
  bool capturability = true;   // the terminal constraint (level 2) on/off
  bool hand_objective = true;  // the hand objective (eq. 17) on/off
  // Take the preview's CoM height from the state at reset() (CoM above the soles) instead of
  // preview.com_height; the CoM height row holds the same value.
  bool com_height_from_state = true;
  LevelMap levels;
  Gains gains;
  Limits limits;
  hls::Options solver;               // solver.max_iterations is the per-tick iteration cap
  double last_level_damping = 1e-8;  // Tikhonov weight of the lowest level (unique solution)
  std::string posture_keyframe = "half_sitting";  // reference posture q_ref (model keyframe)

  ControllerConfig();  // sets the documented default weights (docs/wbc.md)
  // Throws std::invalid_argument naming the field for negative gains/weights, bad levels.
  void validate() const;
};

struct ContactState {
  bool left = true;
  bool right = true;
  bool of(walk::Foot foot) const { return foot == walk::Foot::kLeft ? left : right; }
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
  Eigen::Vector3d hand_error_world = Eigen::Vector3d::Zero();  // target − hand (0 w/o target),
                                                               // also with the objective off
  // Adaptive gait: whether walking was asked for, and the step timing decision of this tick.
  bool walk_demand = false;
  walk::StepTimingDecision timing;
};

class Controller {
 public:
  // Throws std::invalid_argument (bad config, model without the needed sites/keyframe).
  Controller(const robot::Model& model, const ControllerConfig& config);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // Starts a run: initial footholds from the sole sites, timeline time origin t, cold solver.
  void reset(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v);

  // One control tick. target may be nullptr (no hand objective this tick). After the first tick
  // no heap allocation happens. Never returns NaN torques.
  const TickReport& tick(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                         const HandTarget* target);

  const Eigen::VectorXd& tau() const { return tau_; }  // num_actuated
  const Eigen::VectorXd& qdd() const { return qdd_; }  // nv (for the ideal simulation)
  // Soles held in contact during this tick (the simulator's ideal mode and pushes need it).
  const ContactState& contacts() const { return contacts_; }
  const TickReport& report() const { return report_; }

  const hls::Problem& problem() const { return problem_; }  // this tick's hierarchy
  const hls::Solution& solution() const;
  const VariableLayout& layout() const { return layout_; }
  const ControllerConfig& config() const { return config_; }
  const walk::Preview& preview() const { return *preview_; }
  const robot::Data& robot_data() const { return *data_; }
  const walk::Footholds& footholds() const { return footholds_; }
  // Where each foot actually landed, in order (the first two: the initial feet).
  const std::vector<walk::Footstep>& footstep_record() const { return footstep_record_; }
  // Name of the unit owning general row `row` of level `level` ("" if none); for diagnostics.
  std::string_view row_owner(int level, int row) const;

 private:
  struct Impl;
  void build_units();
  void update_contacts_and_footholds(double t);
  void choose_step_timing(double t, const walk::SwingState* swing, const HandTarget* target);
  void fill_problem(const HandTarget* target);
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
