// Point-mass preview with automatic footsteps: the long-term balance part of the controller
// (Sherikov et al. 2014, sections III-V; docs/walk.md).
//
// Model, per horizontal axis: state x = (c, ċ, c̈), CoP z = c - c̈/ω², ω² = g/h (eq. 10). The
// preview covers N intervals. Interval 0 runs from the current time t to the next multiple of T
// (length T0 in (0, T]); intervals 1..N-1 last T each. The grid is absolute (multiples of T since
// t = 0) so that every CoP variable stays attached to one instant while t advances between
// boundaries: the problem changes continuously, support changes (which happen on grid points when
// the gait durations are multiples of T) never fall inside an interval, and the previous solution
// is an exact warm start. The input of interval k is the CoP at its end, z_{k+1}; the CoP moves
// linearly inside an interval (zero-order hold on ż, discretised exactly, docs/walk.md).
//
// Decision block w (size num_variables() = 2 + 2N + 2 max_steps()):
//   w = [ c̈₀ (x, y) | ẑ_0 .. ẑ_{N-1} (x, y each) | Δp̂_0 .. Δp̂_{K_max-1} (x, y each) ]
// - c̈₀: the CoM acceleration now (the coupling to the whole body, eq. 15).
// - ẑ_k: the CoP at the end of interval k, in the frame of its support (z_world = o_k + R_k ẑ_k):
//   SS: the stance foot; DS with both feet on the ground and aligned: the midpoint of the feet
//   with the box spanning both; DS after a landing still to come: that foot. The DS interval that
//   ends at a lift-off is bounded by the stance foot (docs/walk.md).
// - Δp̂_j: the j-th variable footstep (the next landings, in order) in the frame of the stance
//   foot of its step (alternating feet: the previous footstep, p_{j} = p_{j-1} + R_{j-1} Δp̂_j;
//   p_{-1} = the current stance foot or, in double support, the stance foot of the next step). A
//   slot whose step is not in the horizon is fixed at 0 by its bounds and has zero columns
//   everywhere, so the layout never changes size.
// Footstep orientations are decided before each update() (set_heading(), docs/walk.md
// "Turning"): each step turns from its stance foot's yaw towards the heading wanted at its
// landing, by at most max_step_turn; without a heading, by turn_per_step. The positions are then
// linear in Δp̂ with those rotations fixed (Herdt et al. 2010 split the problem the same way).
//
// The gait plan is the preview's own GaitTimeline (plan()); a re-timable plan may be changed
// between updates. capture_range() evaluates the capturability of a candidate plan in O(N)
// without changing the preview (docs/walk.md, "Step timing").
//
// After update() every quantity is an AffineRows (value = A w + b) or a simple bound on w. No heap
// allocation happens in update() or the accessors; footsteps() (a convenience) allocates.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "poise/walk/gait.hpp"

namespace poise::walk {

// The rotation by `yaw` about the vertical (columns: the turned x and y axes, world).
Eigen::Matrix2d yaw_rotation(double yaw);
// The angle in (-pi, pi].
double wrap_angle(double angle);

struct Footstep {
  Eigen::Vector2d p_world = Eigen::Vector2d::Zero();  // origin of the foot frame on the ground
  double yaw = 0.0;                                   // about the vertical, world frame
  Foot foot = Foot::kLeft;
  Eigen::Matrix2d R_world_foot() const;  // columns: the foot's x and y axes in the world
};

// The feet on the ground now. In single support only the stance foot's entry is used.
struct Footholds {
  Footstep left{Eigen::Vector2d(0.0, 0.095), 0.0, Foot::kLeft};
  Footstep right{Eigen::Vector2d(0.0, -0.095), 0.0, Foot::kRight};
  const Footstep& of(Foot foot) const { return foot == Foot::kLeft ? left : right; }
  Footstep& of(Foot foot) { return foot == Foot::kLeft ? left : right; }
};

// The swing foot's tracked point now (required in single support).
struct SwingState {
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_world = Eigen::Vector3d::Zero();
  double ground_height = 0.0;  // height of the tracked point when the foot stands on the ground
};

struct PreviewConfig {
  int intervals = 16;         // N
  double interval = 0.1;      // T, s; every GaitConfig duration must be a multiple of it
  double com_height = 0.814;  // h, m
  double gravity = 9.81;      // m/s²
  Eigen::Vector2d cop_half_size{0.0686, 0.029};    // CoP box of one foot, foot frame, m
  Eigen::Vector2d step_x_range{-0.2, 0.2};         // Δp̂ x, previous-foot frame, m
  Eigen::Vector2d step_lateral_range{0.19, 0.30};  // |Δp̂ y|, sign given by the landing foot, m
  // Recovery reach (adaptive gait): the step bounds the step timer may switch to when no plan
  // within the ranges above is capturable (a hard push; docs/walk.md "Recovery reach"). Each
  // must contain its nominal range; the lower lateral bound is the minimum step width, so that
  // the swing foot never crosses or hits the stance leg, in recovery too.
  Eigen::Vector2d recovery_step_x_range{-0.25, 0.35};       // m
  Eigen::Vector2d recovery_step_lateral_range{0.19, 0.40};  // m
  double step_height = 0.07;  // swing apex above ground_height, reached at mid-swing, m
  // Swings shorter than this rise proportionally less (a re-timed quick step must come down in
  // time; docs/walk.md), s.
  double step_height_duration = 0.7;
  double turn_per_step = 0.0;  // yaw of each planned step relative to the previous foot, rad
  // Turning (set_heading()): the largest yaw of a step relative to its stance foot, rad. The
  // lateral step bound grows with the angle so that the turned sole keeps foot_clearance from
  // the stance sole (soles of sole_half_size, the model's).
  double max_step_turn = 0.75;
  Eigen::Vector2d sole_half_size{0.1086, 0.069};  // m, half length and half width of a sole
  double foot_clearance = 0.02;                   // m between the soles of a turned step
  // Lower clamp of the remaining time l in the swing cubic: near touchdown (l -> 0) the cubic's
  // gains 6/l², 12/l³ would explode; below it the cubic acts as a fixed-gain tracker
  // (docs/walk.md).
  double swing_min_time = 0.04;  // s
  // A descending swing foot this close to the ground (m) is touching down: it lands where it is
  // (the step timer no longer postpones its landing), so the double support after its landing
  // is the box spanning both feet, as for a foothold, instead of the landing foot's own box.
  double touchdown_clearance = 0.02;
  // Feet whose yaws differ by at most this much (rad) count as aligned for the box spanning
  // both, shrunk by the angle times the half diagonal of a sole box (then inside their hull, at
  // any angle). A turning walk stops with the feet about 0.1 rad apart; beyond the tolerance
  // the robot stands with its CoP in one foot (docs/walk.md, "Which support bounds ẑ_k").
  double aligned_yaw_tolerance = 0.3;
};

// Which footstep bounds hold (docs/walk.md "Recovery reach"): per axis of the stance foot's
// frame, the nominal range or the recovery one.
struct StepReach {
  bool along = false;   // x: recovery_step_x_range instead of step_x_range
  bool across = false;  // y: recovery_step_lateral_range instead of step_lateral_range
  int extended() const { return (along ? 1 : 0) + (across ? 1 : 0); }
  bool contains(const StepReach& r) const { return (along || !r.along) && (across || !r.across); }
  friend bool operator==(const StepReach&, const StepReach&) = default;
};

// The heading the footsteps turn towards (Preview::set_heading). Step j aims at the yaw
// `yaw + yaw_rate (landing_j - now)`; it turns from its stance foot's yaw towards that by at
// most PreviewConfig::max_step_turn (the nearer way round).
struct HeadingTarget {
  bool active = false;    // false: every step turns by turn_per_step (the paper: 0)
  double yaw = 0.0;       // rad, world: the heading wanted now
  double yaw_rate = 0.0;  // rad/s
  friend bool operator==(const HeadingTarget&, const HeadingTarget&) = default;
};

// The smallest lateral distance (stance-foot frame) at which a sole turned by `turn` relative to
// the stance sole keeps `clearance` from it, for soles of `sole_half_size` (half length, half
// width): half width + clearance + the turned sole's half extent across, L |sin θ| + W cos θ.
double min_lateral_step(double turn, const Eigen::Vector2d& sole_half_size, double clearance);

// value = A w + b.
struct AffineRows {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  int rows() const { return static_cast<int>(A.rows()); }
  void resize(int rows, int cols);  // zero-filled
  Eigen::VectorXd value(const Eigen::VectorXd& w) const { return A * w + b; }
};

// The support in which the CoP at the end of one interval must lie.
struct CopSupport {
  Phase::Kind phase = Phase::Kind::kSingle;
  int footstep = -1;  // >= 0: the origin is variable footstep j (its current value); -1: fixed
  Eigen::Vector2d origin_world = Eigen::Vector2d::Zero();  // when footstep == -1
  // World offsets from the support's coordinates: the foot's rotation, times a shear for the
  // support spanning two staggered feet (docs/walk.md, "Which support bounds ẑ_k").
  Eigen::Matrix2d world_from_support = Eigen::Matrix2d::Identity();
  Eigen::Vector2d lower = Eigen::Vector2d::Zero();  // bounds of ẑ in the support's coordinates
  Eigen::Vector2d upper = Eigen::Vector2d::Zero();
};

// What a candidate plan allows for the capturability rows r = ċ_N + c̈_N/ω (eq. 14), along two
// ground axes (along and across a heading): the range [lower, upper] each component takes over
// the box of the plan's ẑ, Δp̂ bounds and c̈₀ within the given bounds (each component on its
// own: a necessary condition for both at once, exact when nothing rotates), and the
// sensitivity of r to the DCM now, ∂r/∂ξ₀ with ξ = c + ċ/ω.
struct CaptureRange {
  Eigen::Vector2d lower = Eigen::Vector2d::Zero();
  Eigen::Vector2d upper = Eigen::Vector2d::Zero();
  Eigen::Vector2d sensitivity = Eigen::Vector2d::Ones();
  int steps_in_horizon = 0;
  // Signed distance of r = 0 inside the range per axis, as a DCM offset now (m): how far the DCM
  // could move and the plan stay capturable; negative: by how much it is not capturable.
  Eigen::Vector2d dcm_margin() const;
  double margin() const { return dcm_margin().minCoeff(); }
};

// Exact discretisation of one interval of the point-mass model, per axis (docs/walk.md).
struct IntervalModel {
  Eigen::Matrix3d A_zoh;  // x+ = A_zoh x + B_zoh ż (ż constant over the interval)
  Eigen::Vector3d B_zoh;
  Eigen::Matrix3d A;  // x+ = A x + B z_end (z_end: the CoP at the end of the interval)
  Eigen::Vector3d B;
};
// Throws std::invalid_argument for omega <= 0 or duration <= 0.
IntervalModel discretize(double omega, double duration);

class Preview {
 public:
  // Throws std::invalid_argument naming the PreviewConfig / GaitConfig field: non-positive sizes,
  // inverted ranges, gait durations (and limits, when adaptive) that are not multiples of
  // `interval`, or a single support longer than (N-1) T (the current landing would leave the
  // horizon).
  Preview(const PreviewConfig& config, const GaitTimeline& timeline);

  const PreviewConfig& config() const { return config_; }
  const GaitTimeline& timeline() const { return timeline_; }
  // The plan, to be re-timed between updates (GaitConfig::adaptive). Its events in the horizon
  // must lie on the grid (multiples of `interval`): update() throws otherwise.
  GaitTimeline& plan() { return timeline_; }
  double omega() const { return omega_; }
  int intervals() const { return config_.intervals; }
  // Variable footstep slots: the most landings the horizon can hold (fixed gait: its steps;
  // adaptive: with the shortest single and double supports).
  int max_steps() const { return max_steps_; }
  int num_variables() const { return 2 + 2 * config_.intervals + 2 * max_steps_; }
  int com_acc_index() const { return 0; }                                    // + axis (0 x, 1 y)
  int cop_index(int k) const { return 2 + 2 * k; }                           // ẑ_k x; y = +1
  int step_index(int j) const { return 2 + 2 * config_.intervals + 2 * j; }  // Δp̂_j x; y = +1
  // Row of com_states(): state at the end of interval k (k = 0..N-1), axis 0/1, order 0 c, 1 ċ, 2
  // c̈.
  static int state_row(int k, int axis, int order) { return 6 * k + 3 * axis + order; }

  // Call every control tick. t >= 0 (s); com, com_velocity: measured CoM x, y (world); feet: the
  // footholds on the ground; swing: the swing foot (required in single support, ignored
  // otherwise). Throws std::invalid_argument on t < 0, a missing swing state or NaN input.
  void update(double t, const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity,
              const Footholds& feet, const SwingState* swing = nullptr);

  // --- valid after update() ---
  double time() const { return t_; }
  const Phase& phase() const { return phase_; }  // timeline phase now
  double interval_duration(int k) const { return k == 0 ? first_duration_ : config_.interval; }
  double interval_end_time(int k) const;  // absolute time of z_{k+1}
  const CopSupport& cop_support(int k) const { return layout_.supports[k]; }
  int steps_in_horizon() const { return layout_.steps_in_horizon; }  // K in 0..max_steps()
  int first_variable_step() const { return layout_.first_step; }     // timeline step of Δp̂_0
  bool swing_active() const { return phase_.kind == Phase::Kind::kSingle; }
  // The swing foot is coming down within PreviewConfig::touchdown_clearance of the ground, or
  // was since it passed mid-swing (latched until it lands).
  bool touching_down() const { return touchdown_; }
  const Footstep& reference_foot() const { return layout_.reference_foot; }  // p_{-1}
  double planned_yaw(int j) const { return layout_.step_yaw[j]; }            // of footstep j, world
  // The swing apex height of a single support lasting `duration` (step_height_duration).
  double step_height(double duration) const;
  const Footholds& footholds() const { return feet_; }  // as given to update()

  const AffineRows& com_states() const { return states_; }        // 6N rows, see state_row()
  const AffineRows& cop_positions() const { return cop_world_; }  // 2N rows, world, row 2k+axis
  const AffineRows& cop_velocities() const { return cop_rate_; }  // 2N rows, ż over interval k
  const AffineRows& current_cop() const { return cop_now_; }      // 2 rows: c - c̈₀/ω² (world)
  const AffineRows& capturability() const { return capture_; }  // 2 rows: ċ_N + c̈_N/ω (eq. 14)
  // Eq. 21, ||Z - V P||: with ẑ in support frames the residual is R_k ẑ_k, whose norm is |ẑ_k|,
  // so the rows are ẑ itself (the origin of a DS box is the midpoint of the feet).
  const AffineRows& cop_centering() const { return centering_; }  // 2N rows
  // Eq. 22: CoP increments over the nominal T, (z_{k+1} - z_k)/T. For k >= 1 this is ż_k; for the
  // shortened first interval it is ż_0 T0/T, so the penalty does not blow up as T0 -> 0.
  const AffineRows& cop_velocity_rows() const { return cop_rate_objective_; }  // 2N rows
  const Eigen::VectorXd& lower() const { return lower_; }  // simple bounds on every entry of w
  const Eigen::VectorXd& upper() const { return upper_; }  // (c̈₀: ±inf)
  // Swing foot tracked point now (world x, y, z), from the cubic towards Δp̂₀'s landing point
  // (x, y) and towards the apex / the ground (z). Zero rows when !swing_active().
  const AffineRows& swing_acceleration() const { return swing_acc_; }  // 3 rows
  const AffineRows& swing_jerk() const { return swing_jerk_; }         // 3 rows (eq. 20)

  // Planned footsteps in the horizon (steps_in_horizon() of them), world. Allocates.
  std::vector<Footstep> footsteps(const Eigen::VectorXd& w) const;
  Footstep footstep(int j, const Eigen::VectorXd& w) const;  // j < steps_in_horizon()
  // Footstep j's position as affine rows in w (2 rows, world x, y); j < steps_in_horizon().
  void footstep_rows(int j, Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::Vector2d> b) const;

  // The capturability range of `candidate` (a plan that agrees with plan() on the past) at this
  // update's time and state, with c̈₀ in [acc_lower, acc_upper] (world, per axis), along and
  // across `heading` (rad, world yaw; 0: the world axes). O(N); no allocation. A plan whose
  // events in the horizon are not on the grid throws.
  CaptureRange capture_range(const GaitTimeline& candidate, const Eigen::Vector2d& acc_lower,
                             const Eigen::Vector2d& acc_upper, double heading = 0.0) {
    return capture_range(candidate, acc_lower, acc_upper, heading, reach_);
  }
  // The same with the footstep bounds of `reach`.
  CaptureRange capture_range(const GaitTimeline& candidate, const Eigen::Vector2d& acc_lower,
                             const Eigen::Vector2d& acc_upper, double heading,
                             const StepReach& reach);

  // Footstep bounds from the next update() on, per axis: recovery_step_*_range or the nominal
  // step_x_range / step_lateral_range (the default).
  void set_reach(const StepReach& reach) { reach_ = reach; }
  const StepReach& reach() const { return reach_; }

  // What the footstep yaws turn towards, from the next update() on (and in capture_range()).
  // Throws std::invalid_argument for a non-finite yaw or yaw rate.
  void set_heading(const HeadingTarget& heading);
  const HeadingTarget& heading() const { return heading_; }

  // Warm start: how the layout moved since the previous update() (0 on the first one).
  int cop_shift() const { return cop_shift_; }    // intervals the grid advanced
  int step_shift() const { return step_shift_; }  // footsteps that landed
  // Whether interval k's CoP support is the one of the interval it is shifted from (k +
  // cop_shift()): the same phase over the same foot. False on the first update, for the
  // intervals new to the horizon, where a landing changed the support and everywhere after a
  // re-timing (retimed()): there the previous bound states of ẑ_k say nothing.
  bool cop_support_kept(int k) const { return support_kept_[k] != 0; }
  // This update re-timed the plan at the instant of the one before (the step timer's choice).
  bool retimed() const { return retimed_; }
  // Maps a solution of the previous update() onto the current layout: ẑ and Δp̂ shifted by
  // cop_shift() / step_shift() (new tail entries: copies of the last ẑ / the centre of the step
  // bounds), then clamped to [lower(), upper()]. w must have num_variables() entries.
  void shift_guess(Eigen::VectorXd& w) const;

 private:
  // What a plan decides for the variables: supports, footstep chain, bounds.
  struct SupportLayout {
    int first_step = 0;
    int steps_in_horizon = 0;
    Footstep reference_foot;
    std::vector<CopSupport> supports;            // N
    std::vector<double> step_yaw;                // max_steps
    std::vector<Eigen::Matrix2d> step_rotation;  // max_steps: yaw_rotation(step_yaw)
    std::vector<double> step_turn;  // max_steps: yaw relative to the step's stance foot
    std::vector<Foot> step_foot;    // max_steps, the landing foot
    // Variable footstep positions: p_j = reference + steps_A[j] Δp̂ (2 x 2 max_steps).
    std::vector<Eigen::MatrixXd> steps_A;
    Eigen::VectorXd lower, upper;  // nw
    void resize(int intervals, int max_steps, int nw);
  };
  // What `plan` decides for the variables (the layout), in four stages: which landings are
  // variable footsteps, their chain of frames and yaws, the support of every previewed CoP, and
  // the simple bounds.
  void compute_supports(const GaitTimeline& plan, const Footholds& feet, const StepReach& reach,
                        SupportLayout& out) const;
  void count_variable_steps(const GaitTimeline& plan, SupportLayout& out) const;
  void chain_footsteps(const GaitTimeline& plan, const Footholds& feet, SupportLayout& out) const;
  void assign_cop_supports(const GaitTimeline& plan, const Footholds& feet,
                           SupportLayout& out) const;
  void set_bounds(const StepReach& reach, SupportLayout& out) const;
  void compute_cop_maps();
  void compute_condensed(const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity);
  void compare_supports();
  void compute_swing(const SwingState& swing);

  PreviewConfig config_;
  GaitTimeline timeline_;
  double omega_ = 0.0;
  int max_steps_ = 2;

  double t_ = 0.0;
  Phase phase_;
  long grid_index_ = -1;  // index of the grid point that starts interval 0 (the one before t)
  int cop_shift_ = 0, step_shift_ = 0;
  int previous_steps_in_horizon_ = 0;
  bool previous_had_layout_ = false;
  bool retimed_ = false;
  std::vector<CopSupport> previous_supports_;  // the layout the warm start was solved on
  std::vector<char> support_kept_;             // cop_support_kept(), per interval
  bool updated_ = false;
  StepReach reach_;
  HeadingTarget heading_;
  double first_duration_ = 0.0;
  Footholds feet_;
  // Touching down (PreviewConfig::touchdown_clearance): the swing foot's ground point now.
  bool touchdown_ = false;
  Eigen::Vector2d touchdown_point_ = Eigen::Vector2d::Zero();
  int touchdown_step_ = -1;  // step_index of the swing that touched down (latched until it lands)
  SupportLayout layout_;     // of plan()
  SupportLayout candidate_;  // scratch of capture_range()
  // Capturability row per interval: r = capture_free_ · (c, ċ, c̈₀) + Σ_k capture_gain_[k] z_{k+1}.
  Eigen::Vector3d capture_free_ = Eigen::Vector3d::Zero();
  Eigen::VectorXd capture_gain_;
  Eigen::VectorXd step_coefficient_;  // scratch of capture_range()
  Eigen::Vector2d com_, com_velocity_;

  // Exact per-interval maps x_{k+1} = Abar x_k + bbar z_{k+1} (same for both axes).
  IntervalModel first_model_, model_;
  AffineRows cop_axis_[2];  // N rows each: world CoP of one axis
  // compute_condensed()'s scratch: one state's rows transposed (nw x 3), now and before; a CoP row.
  Eigen::Matrix<double, Eigen::Dynamic, 3> state_now_, state_before_;
  Eigen::VectorXd cop_row_;

  AffineRows states_, cop_world_, cop_rate_, cop_now_, capture_, centering_, cop_rate_objective_;
  AffineRows swing_acc_, swing_jerk_;
  Eigen::VectorXd lower_, upper_;
};

// The swing cubic of one axis (docs/walk.md): from (s0, ṡ0) to P with zero velocity in time l,
// s(τ) = a τ³ + b τ² + ṡ0 τ + s0. Exposed for tests and plots.
struct SwingCubic {
  double a, b, v0, s0;
  static SwingCubic through(double s0, double v0, double target, double l);
  double position(double tau) const { return ((a * tau + b) * tau + v0) * tau + s0; }
  double velocity(double tau) const { return (3 * a * tau + 2 * b) * tau + v0; }
  double acceleration(double tau) const { return 6 * a * tau + 2 * b; }
  double jerk() const { return 6 * a; }
};

}  // namespace poise::walk
