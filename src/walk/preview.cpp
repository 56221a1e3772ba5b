#include "poise/walk/preview.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace poise::walk {

Eigen::Matrix2d yaw_rotation(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  return R;
}

double wrap_angle(double angle) {
  return std::atan2(std::sin(angle), std::cos(angle));
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void bad_config(const std::string& field, double value, const std::string& expected) {
  throw std::invalid_argument("PreviewConfig." + field + " = " + std::to_string(value) +
                              ": expected " + expected);
}

void require_positive(double value, const char* field) {
  if (!std::isfinite(value) || value <= 0.0) {
    bad_config(field, value, "a finite value > 0");
  }
}

void require_range(const Eigen::Vector2d& range, const char* field) {
  if (!range.allFinite() || range[0] > range[1]) {
    bad_config(std::string(field) + "[0]", range[0],
               "a finite range with [0] <= [1] (got [1] = " + std::to_string(range[1]) + ")");
  }
}

// A recovery range (PreviewConfig::recovery_step_*_range) must contain its nominal range; the
// error names the end that does not.
void require_contains(const Eigen::Vector2d& outer, const Eigen::Vector2d& inner, const char* field,
                      const char* inner_field) {
  const std::string expected = std::string("a range containing ") + inner_field;
  if (outer[0] > inner[0])
    bad_config(std::string(field) + "[0]", outer[0], expected);
  if (outer[1] < inner[1])
    bad_config(std::string(field) + "[1]", outer[1], expected);
}

void require_multiple(double duration, double interval, const char* field) {
  const double ratio = duration / interval;
  if (std::abs(ratio - std::round(ratio)) > 1e-6) {
    throw std::invalid_argument(
        std::string("GaitConfig.") + field + " = " + std::to_string(duration) +
        " s: expected a multiple of PreviewConfig.interval = " + std::to_string(interval) + " s");
  }
}

// The support spanning the sole boxes (half sizes `half`) at `a` (yaw a_yaw) and `b` (yaw b_yaw),
// relative to their midpoint: a point is mid + R(a_yaw) S ẑ, S = [1 s; 0 1], ẑ in
// [lower, upper]; false if the feet are not aligned (yaws further apart than `tolerance`) or not
// side by side (staggered by more than the boxes' length). With d = R^T(a−b)/2, `allow_shear`
// and the feet apart across (|d.y| > half.y), the shear s = d.x/d.y puts both centres on the
// ẑ_x = 0 line and the box is ẑ_y in ±(|d.y| + half.y), ẑ_x in ±(half.x − |d.x| half.y/|d.y|):
// the widest parallelogram of that height inside the hull of the soles (its corners touch their
// outer edges). Otherwise the box without shear, ẑ_x in ±(half.x − |d.x|), the two boxes'
// overlap along x. A stance 6.6 cm staggered keeps 85 % of the box's length sheared; the overlap
// alone keeps ±3 mm. A yaw difference ε moves b's boundary by at most ε·|half| from the aligned
// hull's: every side moves in by that (the slanted sides along ẑ_x by that times √(1 + s²)),
// inside the true hull.
bool spanning_box(const Eigen::Vector2d& a, double a_yaw, const Eigen::Vector2d& b, double b_yaw,
                  const Eigen::Vector2d& half, double tolerance, Eigen::Vector2d& lower,
                  Eigen::Vector2d& upper, double& shear, bool allow_shear) {
  const double eps = std::abs(wrap_angle(a_yaw - b_yaw));
  const double shrink = eps * half.norm();
  const Eigen::Vector2d d = yaw_rotation(a_yaw).transpose() * (0.5 * (a - b));
  if (eps > tolerance || std::abs(d.x()) > half.x() - shrink)
    return false;
  const double across = std::abs(d.y()) + half.y();
  double width = 0.0;
  if (allow_shear && std::abs(d.y()) > half.y()) {
    shear = d.x() / d.y();
    width = half.x() - std::abs(d.x()) * half.y() / std::abs(d.y()) -
            shrink * std::sqrt(1.0 + shear * shear);
  } else {
    shear = 0.0;
    width = half.x() - std::abs(d.x()) - shrink;
  }
  if (width <= 0.0)
    return false;
  lower = Eigen::Vector2d(-width, -across + shrink);
  upper = Eigen::Vector2d(width, across - shrink);
  return true;
}

// R(yaw) S with S = [1 shear; 0 1]: the support frame of spanning_box.
Eigen::Matrix2d sheared_frame(double yaw, double shear) {
  Eigen::Matrix2d S;
  S << 1.0, shear, 0.0, 1.0;
  return yaw_rotation(yaw) * S;
}

}  // namespace

double min_lateral_step(double turn, const Eigen::Vector2d& sole_half_size, double clearance) {
  const double across =
      sole_half_size.x() * std::abs(std::sin(turn)) + sole_half_size.y() * std::cos(turn);
  return sole_half_size.y() + clearance + across;
}

void Preview::set_heading(const HeadingTarget& heading) {
  if (!std::isfinite(heading.yaw) || !std::isfinite(heading.yaw_rate)) {
    throw std::invalid_argument("Preview::set_heading: yaw = " + std::to_string(heading.yaw) +
                                " rad, yaw_rate = " + std::to_string(heading.yaw_rate) +
                                " rad/s: expected finite values");
  }
  heading_ = heading;
}

Eigen::Matrix2d Footstep::R_world_foot() const {
  return yaw_rotation(yaw);
}

void AffineRows::resize(int rows, int cols) {
  A.setZero(rows, cols);
  b.setZero(rows);
}

SwingCubic SwingCubic::through(double s0, double v0, double target, double l) {
  if (!(l > 0.0)) {
    throw std::invalid_argument("SwingCubic::through: remaining time l = " + std::to_string(l) +
                                " s: expected l > 0");
  }
  const double d = target - s0;
  SwingCubic cubic;
  cubic.b = 3.0 * d / (l * l) - 2.0 * v0 / l;
  cubic.a = -2.0 * d / (l * l * l) + v0 / (l * l);
  cubic.v0 = v0;
  cubic.s0 = s0;
  return cubic;
}

IntervalModel discretize(double omega, double duration) {
  if (!(omega > 0.0) || !(duration > 0.0) || !std::isfinite(omega) || !std::isfinite(duration)) {
    throw std::invalid_argument("walk::discretize: omega = " + std::to_string(omega) +
                                ", duration = " + std::to_string(duration) +
                                ": expected both finite and > 0");
  }
  const double w = omega, T = duration, sh = std::sinh(w * T), ch = std::cosh(w * T);
  IntervalModel model;
  model.A_zoh << 1.0, sh / w, (ch - 1.0) / (w * w), 0.0, ch, sh / w, 0.0, w * sh, ch;
  model.B_zoh << T - sh / w, 1.0 - ch, -w * sh;
  // With D = [1, 0, -1/ω²] (z = D x): D A_zoh = D and D B_zoh = T, so ż = (z_end - D x)/T exactly.
  const Eigen::RowVector3d D(1.0, 0.0, -1.0 / (w * w));
  model.A = model.A_zoh - model.B_zoh * D / T;
  model.B = model.B_zoh / T;
  return model;
}

Preview::Preview(const PreviewConfig& config, const GaitTimeline& timeline)
    : config_(config), timeline_(timeline) {
  if (config.intervals < 1) {
    bad_config("intervals", config.intervals, "an integer >= 1");
  }
  require_positive(config.interval, "interval");
  require_positive(config.com_height, "com_height");
  require_positive(config.gravity, "gravity");
  require_positive(config.cop_half_size.x(), "cop_half_size[0]");
  require_positive(config.cop_half_size.y(), "cop_half_size[1]");
  require_range(config.step_x_range, "step_x_range");
  require_range(config.step_lateral_range, "step_lateral_range");
  require_range(config.recovery_step_x_range, "recovery_step_x_range");
  require_range(config.recovery_step_lateral_range, "recovery_step_lateral_range");
  require_contains(config.recovery_step_x_range, config.step_x_range, "recovery_step_x_range",
                   "step_x_range");
  require_contains(config.recovery_step_lateral_range, config.step_lateral_range,
                   "recovery_step_lateral_range", "step_lateral_range");
  if (config.step_lateral_range[0] < 0.0) {
    bad_config("step_lateral_range[0]", config.step_lateral_range[0],
               "a lateral distance >= 0 (the sign comes from the landing foot)");
  }
  if (!std::isfinite(config.step_height) || config.step_height < 0.0) {
    bad_config("step_height", config.step_height, "a finite height >= 0");
  }
  if (!std::isfinite(config.turn_per_step)) {
    bad_config("turn_per_step", config.turn_per_step, "a finite angle in rad");
  }
  if (!std::isfinite(config.max_step_turn) || config.max_step_turn < 0.0 ||
      config.max_step_turn >= 0.5 * std::numbers::pi) {
    bad_config("max_step_turn", config.max_step_turn, "an angle in [0, pi/2) rad");
  }
  require_positive(config.sole_half_size.x(), "sole_half_size[0]");
  require_positive(config.sole_half_size.y(), "sole_half_size[1]");
  if (!std::isfinite(config.foot_clearance) || config.foot_clearance < 0.0) {
    bad_config("foot_clearance", config.foot_clearance, "a finite distance >= 0");
  }
  for (const auto& [range, field] :
       {std::pair{config.step_lateral_range, "step_lateral_range[1]"},
        std::pair{config.recovery_step_lateral_range, "recovery_step_lateral_range[1]"}}) {
    const double needed =
        min_lateral_step(config.max_step_turn, config.sole_half_size, config.foot_clearance);
    if (range[1] < needed) {
      bad_config(field, range[1],
                 "at least " + std::to_string(needed) +
                     " m, the width a step turned by max_step_turn needs to clear the stance "
                     "sole (lower max_step_turn or foot_clearance)");
    }
  }
  require_positive(config.swing_min_time, "swing_min_time");
  require_positive(config.step_height_duration, "step_height_duration");

  const GaitConfig& gait = timeline.config();
  require_multiple(gait.initial_double_support, config.interval, "initial_double_support");
  require_multiple(gait.single_support, config.interval, "single_support");
  require_multiple(gait.transitional_double_support, config.interval,
                   "transitional_double_support");
  double longest_single = gait.single_support;
  double shortest_period = timeline.step_period();
  if (gait.adaptive) {
    require_multiple(gait.limits.min_single_support, config.interval, "limits.min_single_support");
    require_multiple(gait.limits.max_single_support, config.interval, "limits.max_single_support");
    require_multiple(gait.limits.min_double_support, config.interval, "limits.min_double_support");
    longest_single = gait.limits.max_single_support;
    shortest_period = gait.limits.min_single_support + gait.limits.min_double_support;
  }
  const double horizon = config.intervals * config.interval;
  if (longest_single > (config.intervals - 1) * config.interval + kTimeEpsilon) {
    throw std::invalid_argument(
        std::string("GaitConfig.") +
        (gait.adaptive ? "limits.max_single_support = " : "single_support = ") +
        std::to_string(longest_single) +
        " s: expected <= (PreviewConfig.intervals - 1) * interval = " +
        std::to_string((config.intervals - 1) * config.interval) +
        " s, so that the current landing stays in the preview");
  }
  // Landings in the horizon: at most one per shortest step period (the first may come at once).
  max_steps_ = std::max(1, static_cast<int>(std::ceil(horizon / shortest_period - 1e-9)));

  omega_ = std::sqrt(config.gravity / config.com_height);
  const int n = config.intervals;
  const int nw = num_variables();
  layout_.resize(n, max_steps_, nw);
  previous_supports_.assign(n, CopSupport{});
  candidate_.resize(n, max_steps_, nw);
  capture_gain_.setZero(n);
  support_kept_.assign(n, 0);
  step_coefficient_.setZero(2 * max_steps_);
  for (auto& rows : cop_axis_) {
    rows.resize(n, nw);
  }
  states_.resize(6 * n, nw);
  state_now_.setZero(nw, 3);
  state_before_.setZero(nw, 3);
  cop_row_.setZero(nw);
  cop_world_.resize(2 * n, nw);
  cop_rate_.resize(2 * n, nw);
  cop_now_.resize(2, nw);
  capture_.resize(2, nw);
  centering_.resize(2 * n, nw);
  cop_rate_objective_.resize(2 * n, nw);
  swing_acc_.resize(3, nw);
  swing_jerk_.resize(3, nw);
  lower_.setZero(nw);
  upper_.setZero(nw);
  for (int k = 0; k < n; ++k) {
    centering_.A(2 * k, cop_index(k)) = 1.0;
    centering_.A(2 * k + 1, cop_index(k) + 1) = 1.0;
  }
  model_ = discretize(omega_, config.interval);  // the regular intervals never change
}

void Preview::SupportLayout::resize(int intervals, int max_steps, int nw) {
  supports.assign(intervals, CopSupport{});
  step_yaw.assign(max_steps, 0.0);
  step_rotation.assign(max_steps, Eigen::Matrix2d::Identity());
  step_turn.assign(max_steps, 0.0);
  step_foot.assign(max_steps, Foot::kLeft);
  steps_A.assign(max_steps, Eigen::MatrixXd::Zero(2, 2 * max_steps));
  lower.setZero(nw);
  upper.setZero(nw);
}

Eigen::Vector2d CaptureRange::dcm_margin() const {
  Eigen::Vector2d margin;
  for (int a = 0; a < 2; ++a) {
    // r = 0 must lie in [lower, upper]; the distance to the nearer end, signed.
    const double inside = std::min(upper[a], -lower[a]);
    margin[a] = inside / std::abs(sensitivity[a]);
  }
  return margin;
}

double Preview::interval_end_time(int k) const {
  return static_cast<double>(grid_index_ + 1 + k) * config_.interval;
}

void Preview::update(double t, const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity,
                     const Footholds& feet, const SwingState* swing) {
  if (!std::isfinite(t) || t < 0.0) {
    throw std::invalid_argument("Preview::update: time " + std::to_string(t) +
                                " s: expected a finite time >= 0");
  }
  if (!com.allFinite() || !com_velocity.allFinite() || !feet.left.p_world.allFinite() ||
      !feet.right.p_world.allFinite() || !std::isfinite(feet.left.yaw) ||
      !std::isfinite(feet.right.yaw)) {
    throw std::invalid_argument(
        "Preview::update: CoM position/velocity and footholds (p_world, yaw) must be finite");
  }
  phase_ = timeline_.at(t);
  if (phase_.kind == Phase::Kind::kSingle) {
    if (swing == nullptr) {
      throw std::invalid_argument(
          "Preview::update: swing state missing at t = " + std::to_string(t) +
          " s: expected a SwingState in single support");
    }
    if (!swing->position_world.allFinite() || !swing->velocity_world.allFinite() ||
        !std::isfinite(swing->ground_height)) {
      throw std::invalid_argument("Preview::update: SwingState fields must be finite");
    }
  }

  const long grid = static_cast<long>(std::floor((t + kTimeEpsilon) / config_.interval));
  const int landed = timeline_.steps_landed(t);
  // The warm start maps the solution of the layout before this instant. An update at the same
  // instant again (the step timer re-timed the plan) keeps that mapping: measured from the
  // layout it replaces, the grid would not have moved and no step landed.
  const bool again = updated_ && t == t_;
  if (!again) {
    cop_shift_ = updated_ ? static_cast<int>(std::max(0L, grid - grid_index_)) : 0;
    step_shift_ = updated_ ? std::max(0, landed - layout_.first_step) : 0;
    previous_steps_in_horizon_ = updated_ ? layout_.steps_in_horizon : 0;
    previous_supports_ = layout_.supports;  // same size: no allocation
    previous_had_layout_ = updated_;
  }
  retimed_ = again;
  updated_ = true;
  t_ = t;
  grid_index_ = grid;
  first_duration_ = static_cast<double>(grid + 1) * config_.interval - t;
  feet_ = feet;
  com_ = com;
  com_velocity_ = com_velocity;

  touchdown_ = false;
  if (phase_.kind == Phase::Kind::kSingle) {
    const double mid = 0.5 * (phase_.t_start + phase_.t_end);
    touchdown_ = t + kTimeEpsilon >= mid && swing->velocity_world.z() <= 0.0 &&
                 swing->position_world.z() - swing->ground_height < config_.touchdown_clearance;
    // Once touched down, a swing stays touching down until it lands: a foot that hit the ground
    // early and bounced off it (a stance foot tilting over its edge, a hard recovery) is not
    // given a later landing in the air.
    touchdown_ = touchdown_ || touchdown_step_ == phase_.step_index;
    touchdown_step_ = touchdown_ ? phase_.step_index : -1;
    touchdown_point_ = swing->position_world.head<2>();
  }
  first_model_ = discretize(omega_, first_duration_);
  compute_supports(timeline_, feet, reach_, layout_);
  lower_ = layout_.lower;
  upper_ = layout_.upper;
  compare_supports();
  compute_cop_maps();
  compute_condensed(com, com_velocity);
  swing_acc_.A.setZero();
  swing_acc_.b.setZero();
  swing_jerk_.A.setZero();
  swing_jerk_.b.setZero();
  if (swing_active()) {
    compute_swing(*swing);
  }
}

// Interval k's CoP bounds hold the same support as the interval they are shifted from when the
// phase and the foot under it are the same (a fixed foothold at the same place, the same variable
// footstep: step j now was step j + step_shift before, or the foothold a variable step has become
// by landing) and its box and frame moved by little (a turning step's yaw is decided every tick;
// a touchdown's box spans both feet). Otherwise the old bound states say nothing about ẑ_k.
// After a re-timing none is kept: the whole CoP plan moves with the new times, and the old
// states cost more changes than none (docs/hls.md, "Where a warm solve's changes are").
void Preview::compare_supports() {
  const int n = config_.intervals;
  constexpr double kSamePlace = 1e-3;  // m
  constexpr double kSameBox = 5e-3;    // m, each side of the box
  constexpr double kSameFrame = 0.05;  // of the support's 2 x 2 map (about rad for a rotation)
  for (int k = 0; k < n; ++k) {
    const int from = k + cop_shift_;
    bool kept = previous_had_layout_ && !retimed_ && from < n;
    if (kept) {
      const CopSupport& now = layout_.supports[k];
      const CopSupport& before = previous_supports_[from];
      kept = now.phase == before.phase;
      if (kept && now.footstep >= 0) {
        kept = before.footstep == now.footstep + step_shift_;
      } else if (kept && before.footstep >= 0) {
        kept = before.footstep < step_shift_;  // the variable step that has landed there since
      } else if (kept) {
        kept = (now.origin_world - before.origin_world).norm() <= kSamePlace;
      }
      // The same foot, another box (a touchdown's box spanning both feet, a turned step).
      kept =
          kept && (now.lower - before.lower).cwiseAbs().maxCoeff() <= kSameBox &&
          (now.upper - before.upper).cwiseAbs().maxCoeff() <= kSameBox &&
          (now.world_from_support - before.world_from_support).cwiseAbs().maxCoeff() <= kSameFrame;
    }
    support_kept_[k] = kept ? 1 : 0;
  }
}

void Preview::compute_supports(const GaitTimeline& plan, const Footholds& feet,
                               const StepReach& reach, SupportLayout& out) const {
  out.first_step = plan.steps_landed(t_);
  count_variable_steps(plan, out);
  chain_footsteps(plan, feet, out);
  assign_cop_supports(plan, feet, out);
  set_bounds(reach, out);
}

void Preview::count_variable_steps(const GaitTimeline& plan, SupportLayout& out) const {
  const double horizon_end = interval_end_time(config_.intervals - 1);
  const int first = out.first_step;
  // The plan's events must fall on grid points: no interval straddles two phases.
  auto require_on_grid = [&](double time, const char* what) {
    if (!std::isfinite(time) || time > horizon_end + kTimeEpsilon)
      return;
    const double ratio = time / config_.interval;
    if (std::abs(ratio - std::round(ratio)) > 1e-6) {
      throw std::invalid_argument(
          std::string("Preview: the gait plan's ") + what + " at " + std::to_string(time) +
          " s is not a multiple of PreviewConfig.interval = " + std::to_string(config_.interval) +
          " s");
    }
  };

  // Variable footsteps: the next landings that still have an interval after them in the horizon.
  out.steps_in_horizon = 0;
  for (int j = 0; j < max_steps_; ++j) {
    const int step = first + j;
    if (!plan.has_step(step))
      break;
    const double landing = plan.landing_time(step);
    if (!(landing < horizon_end - kTimeEpsilon))
      break;
    require_on_grid(plan.lift_off_time(step), "lift-off");
    require_on_grid(landing, "landing");
    out.steps_in_horizon = j + 1;
  }
  if (plan.has_step(first + out.steps_in_horizon))
    require_on_grid(plan.lift_off_time(first + out.steps_in_horizon), "lift-off");
}

void Preview::chain_footsteps(const GaitTimeline& plan, const Footholds& feet,
                              SupportLayout& out) const {
  const Phase now = plan.at(t_);
  const int first = out.first_step;
  // The footstep chain: step j is placed in the frame of its stance foot, which is the latest
  // variable footstep of that foot or, if none, its foothold. With alternating feet every chain
  // starts at the same fixed foot, the reference (the stance foot of the first variable step).
  const Foot reference =
      now.kind == Phase::Kind::kFinalDouble ? now.support : plan.stance_foot(first);
  out.reference_foot = feet.of(reference);
  for (int j = 0; j < max_steps_; ++j) {
    out.steps_A[j].setZero();
    if (j >= out.steps_in_horizon)
      continue;
    const Foot landing_foot = plan.swing_foot(first + j);
    const Foot stance = other(landing_foot);
    int chained = -1;  // the latest earlier variable footstep of the stance foot
    for (int i = j - 1; i >= 0; --i) {
      if (out.step_foot[i] == stance) {
        chained = i;
        break;
      }
    }
    double stance_yaw = feet.of(stance).yaw;
    if (chained >= 0) {
      out.steps_A[j] = out.steps_A[chained];
      stance_yaw = out.step_yaw[chained];
      out.steps_A[j].block<2, 2>(0, 2 * j) = out.step_rotation[chained];
    } else if (stance != reference) {
      // Only the reference foot can start a chain (see above); anything else is a bug.
      throw std::logic_error("Preview: footstep chain does not start at the reference foot");
    } else {
      out.steps_A[j].block<2, 2>(0, 2 * j) = yaw_rotation(stance_yaw);
    }
    double turn = config_.turn_per_step;
    if (heading_.active) {
      const double wanted = heading_.yaw + heading_.yaw_rate * (plan.landing_time(first + j) - t_);
      turn = std::clamp(wrap_angle(wanted - stance_yaw), -config_.max_step_turn,
                        config_.max_step_turn);
    }
    out.step_turn[j] = turn;
    out.step_yaw[j] = stance_yaw + turn;
    out.step_rotation[j] = yaw_rotation(out.step_yaw[j]);
    out.step_foot[j] = landing_foot;
  }
}

void Preview::assign_cop_supports(const GaitTimeline& plan, const Footholds& feet,
                                  SupportLayout& out) const {
  const int n = config_.intervals;
  const Eigen::Vector2d& half = config_.cop_half_size;
  const double tolerance = config_.aligned_yaw_tolerance;
  const Phase now = plan.at(t_);
  const int first = out.first_step;
  // The feet's rotations once per call (the steps' are chain_footsteps'): the step timer calls
  // this for every candidate plan, and a sine and cosine per interval were a twentieth of the
  // tick.
  const Eigen::Matrix2d left_rotation = feet.left.R_world_foot();
  const Eigen::Matrix2d right_rotation = feet.right.R_world_foot();
  auto single_box = [&](CopSupport& support) {
    support.lower = -half;
    support.upper = half;
  };
  // Fixed foothold of `foot`, single-foot box.
  auto fixed_foot = [&](CopSupport& support, Foot foot) {
    const Footstep& step = feet.of(foot);
    support.footstep = -1;
    support.origin_world = step.p_world;
    support.world_from_support = foot == Foot::kLeft ? left_rotation : right_rotation;
    single_box(support);
  };
  // Both feet on the ground and known: the box spanning both when they are aligned (same yaw,
  // overlapping along their x axis), centred at their midpoint; otherwise `fallback`'s own box.
  // The same for every such interval of the call: computed at the first.
  bool spanned_known = false, spanned = false;
  Eigen::Vector2d spanned_lower, spanned_upper;
  Eigen::Matrix2d spanned_frame;
  auto both_feet = [&](CopSupport& support, Foot fallback) {
    const Footstep& l = feet.left;
    const Footstep& r = feet.right;
    if (!spanned_known) {
      double shear = 0.0;
      // Sheared only while standing (no step in the horizon): between steps the CoP goes to the
      // feet of the plan, and the room along the line let it stay back on the foot about to
      // lift.
      spanned = spanning_box(l.p_world, l.yaw, r.p_world, r.yaw, half, tolerance, spanned_lower,
                             spanned_upper, shear, out.steps_in_horizon == 0);
      if (spanned)
        spanned_frame = sheared_frame(l.yaw, shear);
      spanned_known = true;
    }
    if (!spanned) {
      fixed_foot(support, fallback);
      return;
    }
    support.footstep = -1;
    support.origin_world = 0.5 * (l.p_world + r.p_world);
    support.world_from_support = spanned_frame;
    support.lower = spanned_lower;
    support.upper = spanned_upper;
  };
  auto variable_foot = [&](CopSupport& support, int j) {
    support.footstep = j;
    support.origin_world = out.reference_foot.p_world;  // plus steps_A[j] Δp̂
    support.world_from_support = out.step_rotation[j];
    single_box(support);
  };
  // Where `foot` stands before step `step` lifts off: its latest landing before that step if
  // that is a variable footstep, else its foothold.
  auto foot_before = [&](CopSupport& support, int step, Foot foot) {
    for (int i = std::min(step, first + out.steps_in_horizon) - 1; i >= first; --i) {
      if (out.step_foot[i - first] == foot) {
        variable_foot(support, i - first);
        return;
      }
    }
    fixed_foot(support, foot);
  };

  for (int k = 0; k < n; ++k) {
    // Intervals never straddle a phase boundary: classify by the nominal interval's midpoint.
    const double mid_time = interval_end_time(k) - 0.5 * config_.interval;
    const Phase phase = plan.at(std::max(t_, mid_time));
    CopSupport& support = out.supports[k];
    support.phase = phase.kind;
    if (phase.kind == Phase::Kind::kSingle) {
      foot_before(support, phase.step_index - 1, phase.support);
      continue;
    }
    // Double support. The CoP at the end of one that ends with a lift-off must already be in
    // the stance foot: it stays in that foot during the whole following single support.
    const Phase next = plan.at(mid_time + config_.interval);
    if (next.kind == Phase::Kind::kSingle && std::max(t_, mid_time) < next.t_start) {
      foot_before(support, next.step_index - 1, next.support);
      continue;
    }
    // Otherwise anywhere between both feet once both are down; while the last landing is still
    // a variable footstep, within that foot (the spanning box would not be a simple bound).
    const int last = phase.step_index - 1;
    if (last >= first && last < first + out.steps_in_horizon) {
      variable_foot(support, last - first);
      // The current swing touching down lands where it is now: the box spanning both feet
      // around that point, relative to the (still variable) footstep. Exact if it lands there;
      // the footstep can only move by what the swing cubic moves it in its last centimetres.
      const Foot landing = out.step_foot[last - first];
      const Footstep& other_foot = feet.of(other(landing));
      Eigen::Vector2d lower, upper;
      double shear = 0.0;
      if (last == first && touchdown_ && now.kind == Phase::Kind::kSingle && now.swing == landing &&
          spanning_box(touchdown_point_, out.step_yaw[0], other_foot.p_world, other_foot.yaw, half,
                       tolerance, lower, upper, shear, out.steps_in_horizon == 1)) {
        // Relative to the landing point: the midpoint is at (other − p) / 2 from it, in the
        // sheared frame's coordinates.
        support.world_from_support = sheared_frame(out.step_yaw[0], shear);
        const Eigen::Vector2d rotated =
            out.step_rotation[0].transpose() * (0.5 * (other_foot.p_world - touchdown_point_));
        const Eigen::Vector2d to_mid(rotated.x() - shear * rotated.y(), rotated.y());  // S⁻¹
        support.lower = lower + to_mid;
        support.upper = upper + to_mid;
      }
    } else {
      both_feet(support, phase.support);
    }
  }
}

void Preview::set_bounds(const StepReach& reach, SupportLayout& out) const {
  const int n = config_.intervals;
  const int nw = num_variables();
  out.lower.setZero(nw);
  out.upper.setZero(nw);
  out.lower.head<2>().setConstant(-kInf);
  out.upper.head<2>().setConstant(kInf);
  for (int k = 0; k < n; ++k) {
    out.lower.segment<2>(cop_index(k)) = out.supports[k].lower;
    out.upper.segment<2>(cop_index(k)) = out.supports[k].upper;
  }
  for (int j = 0; j < out.steps_in_horizon; ++j) {
    const bool lands_left = out.step_foot[j] == Foot::kLeft;
    const Eigen::Vector2d& lateral =
        reach.across ? config_.recovery_step_lateral_range : config_.step_lateral_range;
    const Eigen::Vector2d& along =
        reach.along ? config_.recovery_step_x_range : config_.step_x_range;
    // A turned step needs more width to clear the stance sole; never more than the range allows
    // (checked at construction for max_step_turn).
    const double width = std::min(
        lateral[1], std::max(lateral[0], min_lateral_step(out.step_turn[j], config_.sole_half_size,
                                                          config_.foot_clearance)));
    out.lower[step_index(j)] = along[0];
    out.upper[step_index(j)] = along[1];
    out.lower[step_index(j) + 1] = lands_left ? width : -lateral[1];
    out.upper[step_index(j) + 1] = lands_left ? lateral[1] : -width;
  }
}

void Preview::compute_cop_maps() {
  const int n = config_.intervals;
  for (int axis = 0; axis < 2; ++axis) {
    AffineRows& rows = cop_axis_[axis];
    rows.A.setZero();
    for (int k = 0; k < n; ++k) {
      const CopSupport& support = layout_.supports[k];
      rows.A.block<1, 2>(k, cop_index(k)) = support.world_from_support.row(axis);
      rows.b[k] = support.origin_world[axis];
      if (support.footstep >= 0) {
        rows.A.block(k, step_index(0), 1, 2 * max_steps_) =
            layout_.steps_A[support.footstep].row(axis);
      }
    }
  }
}

void Preview::compute_condensed(const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity) {
  const int n = config_.intervals;
  // States by recursion, x_{k+1} = A_k x_k + B_k z_{k+1} on the affine rows (the first interval
  // is the shortened one): linear in N, where multiplying the condensed Gamma (3N x N) into the
  // CoP rows would be quadratic.
  const double w2 = omega_ * omega_;
  const double T = config_.interval;
  for (int axis = 0; axis < 2; ++axis) {
    const AffineRows& cop = cop_axis_[axis];
    // The recursion runs on contiguous columns (a state's three rows, transposed): the rows of
    // the column-major matrices are strided, so each is read or written once per interval.
    Eigen::Vector3d b_state;
    for (int k = 0; k < n; ++k) {
      const IntervalModel& m = k == 0 ? first_model_ : model_;
      cop_row_ = cop.A.row(k).transpose();
      if (k == 0) {  // x_0 = (c, ċ, c̈₀): c̈₀ is a variable
        state_now_.noalias() = cop_row_ * m.B.transpose();
        state_now_.row(com_acc_index() + axis) += m.A.col(2).transpose();
        b_state = m.A.col(0) * com[axis] + m.A.col(1) * com_velocity[axis];
      } else {
        state_now_.noalias() = state_before_.lazyProduct(m.A.transpose());
        state_now_.noalias() += cop_row_ * m.B.transpose();
        b_state = m.A * b_state;
      }
      b_state += m.B * cop.b[k];
      for (int order = 0; order < 3; ++order) {
        const int row = state_row(k, axis, order);
        states_.A.row(row) = state_now_.col(order).transpose();
        states_.b[row] = b_state[order];
      }
      state_before_.swap(state_now_);
      cop_world_.A.row(2 * k + axis) = cop_row_.transpose();
      cop_world_.b[2 * k + axis] = cop.b[k];
    }
    cop_now_.A.row(axis).setZero();
    cop_now_.A(axis, com_acc_index() + axis) = -1.0 / w2;
    cop_now_.b[axis] = com[axis];

    // CoP rates: over interval 0 from the CoP now; then z_{k+1} - z_k (exact: D x_k = z_k).
    for (int k = 0; k < n; ++k) {
      const int row = 2 * k + axis;
      auto A_rate = cop_rate_objective_.A.row(row);
      A_rate = cop.A.row(k);
      double b_rate = cop.b[k];
      if (k == 0) {
        A_rate -= cop_now_.A.row(axis);
        b_rate -= cop_now_.b[axis];
      } else {
        A_rate -= cop.A.row(k - 1);
        b_rate -= cop.b[k - 1];
      }
      cop_rate_objective_.b[row] = b_rate / T;
      A_rate /= T;
      const double scale = T / interval_duration(k);
      cop_rate_.A.row(row) = cop_rate_objective_.A.row(row) * scale;
      cop_rate_.b[row] = cop_rate_objective_.b[row] * scale;
    }

    // Capturability (eq. 14): the unstable mode ċ + c̈/ω of the last state vanishes.
    const int vel = state_row(n - 1, axis, 1), acc = state_row(n - 1, axis, 2);
    capture_.A.row(axis) = states_.A.row(vel) + states_.A.row(acc) / omega_;
    capture_.b[axis] = states_.b[vel] + states_.b[acc] / omega_;
  }
  // The same row per interval CoP, for capture_range(): it does not depend on the plan. Backward:
  // the last state's unstable mode u = (0, 1, 1/ω) · x_N takes u A^{N-1-k} B from z_{k+1}.
  Eigen::RowVector3d mode(0.0, 1.0, 1.0 / omega_);
  for (int k = n - 1; k >= 1; --k) {
    capture_gain_[k] = mode.dot(model_.B);
    mode = mode * model_.A;
  }
  capture_gain_[0] = mode.dot(first_model_.B);
  capture_free_ = (mode * first_model_.A).transpose();
}

CaptureRange Preview::capture_range(const GaitTimeline& candidate, const Eigen::Vector2d& acc_lower,
                                    const Eigen::Vector2d& acc_upper, double heading,
                                    const StepReach& reach) {
  if (!updated_) {
    throw std::logic_error("Preview::capture_range: call update() first");
  }
  compute_supports(candidate, feet_, reach, candidate_);
  const int n = config_.intervals;
  CaptureRange range;
  range.steps_in_horizon = candidate_.steps_in_horizon;
  // Along u (a unit vector of the ground): u·r = u·free + Σ_k g_k u·(o_k + R_k ẑ_k +
  // steps_A[j_k] Δp̂), each variable in its box.
  auto add_range = [](double coefficient, double lower, double upper, double& lo, double& hi) {
    const double a = coefficient * lower, b = coefficient * upper;
    lo += std::min(a, b);
    hi += std::max(a, b);
  };
  const Eigen::Matrix2d axes = yaw_rotation(heading);  // columns: along, across the heading
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Vector2d u = axes.col(axis);
    double lo = capture_free_[0] * u.dot(com_) + capture_free_[1] * u.dot(com_velocity_);
    double hi = lo;
    for (int a = 0; a < 2; ++a)
      add_range(capture_free_[2] * u[a], acc_lower[a], acc_upper[a], lo, hi);
    Eigen::VectorXd& step_coefficient = step_coefficient_;  // Δp̂ coefficients
    step_coefficient.setZero();
    for (int k = 0; k < n; ++k) {
      const CopSupport& support = candidate_.supports[k];
      const double g = capture_gain_[k];
      lo += g * u.dot(support.origin_world);
      hi += g * u.dot(support.origin_world);
      const Eigen::RowVector2d along = u.transpose() * support.world_from_support;
      for (int c = 0; c < 2; ++c)
        add_range(g * along[c], support.lower[c], support.upper[c], lo, hi);
      if (support.footstep >= 0) {
        // Aᵀu straight into the sum (u·A as a row would be a heap temporary).
        step_coefficient.noalias() += g * candidate_.steps_A[support.footstep].transpose() * u;
      }
    }
    for (int v = 0; v < 2 * max_steps_; ++v) {
      add_range(step_coefficient[v], candidate_.lower[step_index(0) + v],
                candidate_.upper[step_index(0) + v], lo, hi);
    }
    range.lower[axis] = lo;
    range.upper[axis] = hi;
    range.sensitivity[axis] = omega_ * capture_free_[1];
  }
  return range;
}

void Preview::compute_swing(const SwingState& swing) {
  // Horizontal: the cubic lands on Δp̂₀'s footstep with zero velocity at the landing time. Its
  // current acceleration and jerk are affine in the target, hence in Δp̂₀.
  const double landing = phase_.t_end;
  const double l = std::max(landing - t_, config_.swing_min_time);
  const double l2 = l * l, l3 = l2 * l;
  for (int axis = 0; axis < 2; ++axis) {
    const double s0 = swing.position_world[axis], v0 = swing.velocity_world[axis];
    const double p0 = layout_.reference_foot.p_world[axis];
    const auto target_row = layout_.steps_A[0].row(axis);
    swing_acc_.A.block(axis, step_index(0), 1, 2 * max_steps_) = 6.0 / l2 * target_row;
    swing_acc_.b[axis] = 6.0 * (p0 - s0) / l2 - 4.0 * v0 / l;
    swing_jerk_.A.block(axis, step_index(0), 1, 2 * max_steps_) = -12.0 / l3 * target_row;
    swing_jerk_.b[axis] = -12.0 * (p0 - s0) / l3 + 6.0 * v0 / l2;
  }
  // Vertical: up to the apex (zero velocity) at mid-swing, then down to the ground.
  const double mid = 0.5 * (phase_.t_start + landing);
  const bool rising = t_ + kTimeEpsilon < mid;
  const double target =
      swing.ground_height + (rising ? step_height(landing - phase_.t_start) : 0.0);
  const double lz = std::max((rising ? mid : landing) - t_, config_.swing_min_time);
  const SwingCubic vertical =
      SwingCubic::through(swing.position_world.z(), swing.velocity_world.z(), target, lz);
  swing_acc_.b[2] = vertical.acceleration(0.0);
  swing_jerk_.b[2] = vertical.jerk();
}

double Preview::step_height(double duration) const {
  return config_.step_height * std::clamp(duration / config_.step_height_duration, 0.0, 1.0);
}

Footstep Preview::footstep(int j, const Eigen::VectorXd& w) const {
  if (j < 0 || j >= layout_.steps_in_horizon || w.size() != num_variables()) {
    throw std::invalid_argument(
        "Preview::footstep: index " + std::to_string(j) + " with w of size " +
        std::to_string(w.size()) + ": expected 0 <= index < steps_in_horizon() = " +
        std::to_string(layout_.steps_in_horizon) + " and size " + std::to_string(num_variables()));
  }
  Footstep step;
  step.p_world = layout_.reference_foot.p_world +
                 layout_.steps_A[j] * w.segment(step_index(0), 2 * max_steps_);
  step.yaw = layout_.step_yaw[j];
  step.foot = layout_.step_foot[j];
  return step;
}

void Preview::footstep_rows(int j, Eigen::Ref<Eigen::MatrixXd> A,
                            Eigen::Ref<Eigen::Vector2d> b) const {
  if (j < 0 || j >= layout_.steps_in_horizon || A.rows() != 2 || A.cols() != num_variables()) {
    throw std::invalid_argument(
        "Preview::footstep_rows: index " + std::to_string(j) +
        ": expected 0 <= index < steps_in_horizon() = " + std::to_string(layout_.steps_in_horizon) +
        " and A of size 2 x num_variables()");
  }
  A.setZero();
  A.middleCols(step_index(0), 2 * max_steps_) = layout_.steps_A[j];
  b = layout_.reference_foot.p_world;
}

std::vector<Footstep> Preview::footsteps(const Eigen::VectorXd& w) const {
  std::vector<Footstep> steps;
  for (int j = 0; j < layout_.steps_in_horizon; ++j) {
    steps.push_back(footstep(j, w));
  }
  return steps;
}

void Preview::shift_guess(Eigen::VectorXd& w) const {
  if (w.size() != num_variables()) {
    throw std::invalid_argument(
        "Preview::shift_guess: w has " + std::to_string(w.size()) +
        " entries: expected num_variables() = " + std::to_string(num_variables()));
  }
  const int n = config_.intervals;
  for (int k = 0; k < n; ++k) {
    const int from = std::min(k + cop_shift_, n - 1);
    w.segment<2>(cop_index(k)) = w.segment<2>(cop_index(from));
  }
  for (int j = 0; j < max_steps_; ++j) {
    const int from = j + step_shift_;
    if (from < max_steps_) {
      w.segment<2>(step_index(j)) = w.segment<2>(step_index(from));
    } else {
      w.segment<2>(step_index(j)).setZero();
    }
  }
  // A slot that just entered the horizon had no meaning before: start it at its bounds' centre.
  for (int j = 0; j < layout_.steps_in_horizon; ++j) {
    if (j + step_shift_ >= previous_steps_in_horizon_) {
      w.segment<2>(step_index(j)) =
          0.5 * (lower_.segment<2>(step_index(j)) + upper_.segment<2>(step_index(j)));
    }
  }
  for (int i = 0; i < w.size(); ++i) {  // a plain loop: Eigen's AVX-512 min/max trip GCC 12
    w[i] = std::clamp(w[i], lower_[i], upper_[i]);
  }
}

}  // namespace poise::walk
