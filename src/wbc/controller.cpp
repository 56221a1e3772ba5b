#include "poise/wbc/controller.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "poise/wbc/units.hpp"

#include "poise/wbc/feet.hpp"

namespace poise::wbc {

namespace {

constexpr double kInf = hls::kInfinity;

double yaw_of(const Eigen::Matrix3d& R) {
  return std::atan2(R(1, 0), R(0, 0));
}

Eigen::Matrix3d yaw_rotation(double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// True if `ancestor` is `body` or one of its parents.
bool is_ancestor_or_self(const mjModel* m, int ancestor, int body) {
  for (int b = body; b > 0; b = m->body_parentid[b]) {
    if (b == ancestor)
      return true;
  }
  return ancestor == 0;
}

void check_placement(const Placement& p, const char* name) {
  if (p.level < 0) {
    throw std::invalid_argument(std::string("ControllerConfig.levels.") + name +
                                ".level: expected >= 0, got " + std::to_string(p.level));
  }
  if (!(p.weight >= 0.0) || !std::isfinite(p.weight)) {
    throw std::invalid_argument(std::string("ControllerConfig.levels.") + name +
                                ".weight: expected a finite value >= 0, got " +
                                std::to_string(p.weight));
  }
}

void check_gain(double value, const char* name, bool allow_negative = false) {
  if (!std::isfinite(value) || (!allow_negative && value < 0.0)) {
    throw std::invalid_argument(std::string("ControllerConfig.") + name +
                                ": expected a finite value" +
                                (allow_negative ? " (< 0: critically damped)" : " >= 0") +
                                ", got " + std::to_string(value));
  }
}

bool all_finite(const Eigen::VectorXd& v) {
  return v.allFinite();
}

constexpr std::string_view kStatusOk = "ok";
constexpr std::string_view kStatusIterationLimit = "iteration limit";
constexpr std::string_view kStatusNonFinite = "fallback: non-finite state, previous torques kept";
constexpr std::string_view kStatusSolverError =
    "fallback: solver numerical error, previous torques kept";
constexpr std::string_view kStatusNonFiniteSolution =
    "fallback: non-finite solution, previous torques kept";
constexpr std::string_view kStatusBadInput = "fallback: bad input, previous torques kept";

}  // namespace

// ---- configuration ------------------------------------------------------------------------

ControllerConfig::ControllerConfig() {
  gait.adaptive = true;
  // Weighted level: the CoP centring dominates the preview's shape, the hand drives the walk,
  // the posture and the jerk only regularise (docs/wbc.md explains the choice).
  levels.hand.weight = 1.0;
  levels.posture.weight = 0.05;
  levels.swing_jerk.weight = 1e-5;
  levels.cop_centering.weight = 100.0;
  levels.cop_velocity.weight = 0.01;
  levels.contact_forces.weight = 1e-7;
  levels.angular_momentum.weight = 0.1;
  solver.max_iterations = 200;
}

void ControllerConfig::validate() const {
  const LevelMap& m = levels;
  check_placement(m.joint_limits, "joint_limits");
  check_placement(m.contact_bounds, "contact_bounds");
  check_placement(m.cop_bounds, "cop_bounds");
  check_placement(m.step_bounds, "step_bounds");
  check_placement(m.dynamics, "dynamics");
  check_placement(m.torque_limits, "torque_limits");
  check_placement(m.contacts_held, "contacts_held");
  check_placement(m.cop_in_sole, "cop_in_sole");
  check_placement(m.torsional_friction, "torsional_friction");
  check_placement(m.com_height, "com_height");
  check_placement(m.com_coupling, "com_coupling");
  check_placement(m.swing_coupling, "swing_coupling");
  check_placement(m.current_cop, "current_cop");
  check_placement(m.capturability, "capturability");
  check_placement(m.torso_orientation, "torso_orientation");
  check_placement(m.swing_orientation, "swing_orientation");
  check_placement(m.angular_momentum, "angular_momentum");
  check_placement(m.hand, "hand");
  check_placement(m.posture, "posture");
  check_placement(m.swing_jerk, "swing_jerk");
  check_placement(m.cop_centering, "cop_centering");
  check_placement(m.cop_velocity, "cop_velocity");
  check_placement(m.contact_forces, "contact_forces");
  if (!m.contact_bounds.enabled) {
    throw std::invalid_argument(
        "ControllerConfig.levels.contact_bounds.enabled: expected true (it fixes the contact "
        "variables of a foot in the air)");
  }
  const Gains& g = gains;
  check_gain(g.hand_kp, "gains.hand_kp");
  check_gain(g.hand_kd, "gains.hand_kd", true);
  if (!(g.hand_max_error > 0.0)) {
    throw std::invalid_argument("ControllerConfig.gains.hand_max_error: expected > 0, got " +
                                std::to_string(g.hand_max_error));
  }
  check_gain(g.posture_kp, "gains.posture_kp");
  check_gain(g.posture_kd, "gains.posture_kd", true);
  check_gain(g.joint_damping_kd, "gains.joint_damping_kd");
  check_gain(g.torso_kp, "gains.torso_kp");
  check_gain(g.torso_kd, "gains.torso_kd", true);
  check_gain(g.swing_kp, "gains.swing_kp");
  check_gain(g.swing_kd, "gains.swing_kd", true);
  check_gain(g.com_height_kp, "gains.com_height_kp");
  check_gain(g.com_height_kd, "gains.com_height_kd", true);
  check_gain(g.angular_momentum_kd, "gains.angular_momentum_kd");
  if (!(limits.joint_limit_horizon > 0.0) || !std::isfinite(limits.joint_limit_horizon)) {
    throw std::invalid_argument(
        "ControllerConfig.limits.joint_limit_horizon: expected a finite value > 0, got " +
        std::to_string(limits.joint_limit_horizon));
  }
  if (!(limits.sole_margin >= 0.0)) {
    throw std::invalid_argument("ControllerConfig.limits.sole_margin: expected >= 0, got " +
                                std::to_string(limits.sole_margin));
  }
  if (!(limits.torque_scale > 0.0)) {
    throw std::invalid_argument("ControllerConfig.limits.torque_scale: expected > 0, got " +
                                std::to_string(limits.torque_scale));
  }
  if (solver.max_iterations < 1) {
    throw std::invalid_argument("ControllerConfig.solver.max_iterations: expected >= 1, got " +
                                std::to_string(solver.max_iterations));
  }
  if (!(last_level_damping >= 0.0)) {
    throw std::invalid_argument("ControllerConfig.last_level_damping: expected >= 0, got " +
                                std::to_string(last_level_damping));
  }
}

// ---- the controller -----------------------------------------------------------------------

struct Controller::Impl {
  std::vector<PlacedUnit> units;
  std::vector<int> level_of_unit;  // compacted level index, -1 if disabled
  TickInputs in;
  hls::Solver solver;
  bool solver_reserved = false;
  // Warm start: our own copy of the last good solution, shifted to the current layout.
  Eigen::VectorXd x_guess;
  hls::ActiveSet active_guess;
  bool have_guess = false;
  Eigen::VectorXd w_scratch;
  Eigen::VectorXd cop_scratch;
  // Posture gains per target arm: [no target, right hand target, left hand target].
  std::array<Eigen::VectorXd, 3> posture_kp;
  std::array<Eigen::VectorXd, 3> posture_kd;
  double t0 = 0.0;
  int steps_landed = 0;
  double ground_height = 0.0;
  int cop_bound_unit = -1, step_bound_unit = -1;
  // The reaching arms, [right hand, left hand]: the shoulder's body and the arm's length.
  std::array<int, 2> shoulder_body{-1, -1};
  std::array<double, 2> arm_length{0.0, 0.0};
  bool walking = false;  // stepping on demand: the hand needs the robot to walk
  double stalled_since = -1.0, last_hand_error = -1.0, last_t = -1.0;
  bool has_tau = false;
  const HandTarget* reported_target = nullptr;  // this tick's target, even if the objective is off
};

Controller::Controller(const robot::Model& model, const ControllerConfig& config)
    : model_(model), config_(config), impl_(std::make_unique<Impl>()) {
  config_.validate();
  data_ = std::make_unique<robot::Data>(model_);
  preview_ = std::make_unique<walk::Preview>(config_.preview, walk::GaitTimeline(config_.gait));
  if (config_.gait.adaptive)
    timer_ = std::make_unique<walk::StepTimer>(config_.timing);
  layout_ = VariableLayout::make(model_.nv(), preview_->num_variables());

  const Eigen::Vector2d cop_half =
      model_.sole_half_size() - Eigen::Vector2d::Constant(config_.limits.sole_margin);
  impl_->in.contact =
      ContactGeometry::make(config_.limits.friction, config_.limits.torsional_friction, cop_half);
  impl_->in.resize(model_.nv());
  impl_->in.layout = &layout_;
  impl_->in.config = &config_;
  impl_->in.robot = data_.get();
  impl_->in.preview = preview_.get();
  impl_->in.footholds = &footholds_;

  // Reference posture and per-joint PD gains: kp = 0 for the legs and the hand's arm.
  const int na = model_.num_actuated();
  const Eigen::VectorXd key = model_.keyframe(config_.posture_keyframe);
  impl_->in.q_ref = key.segment(7, na);
  const mjModel* m = model_.mj();
  const int left_sole_body = m->site_bodyid[model_.site_id(robot::Site::kLeftSole)];
  const int right_sole_body = m->site_bodyid[model_.site_id(robot::Site::kRightSole)];
  const int head_body = m->site_bodyid[model_.site_id(robot::Site::kHead)];
  const int hand_body[2] = {m->site_bodyid[model_.site_id(robot::Site::kRightHand)],
                            m->site_bodyid[model_.site_id(robot::Site::kLeftHand)]};
  const Gains& g = config_.gains;
  const double posture_kd = derivative_gain(g.posture_kp, g.posture_kd);
  for (int c = 0; c < 3; ++c) {
    impl_->posture_kp[c] = Eigen::VectorXd::Constant(na, g.posture_kp);
    impl_->posture_kd[c] = Eigen::VectorXd::Constant(na, posture_kd);
  }
  for (int i = 0; i < na; ++i) {
    const int body = m->jnt_bodyid[m->dof_jntid[6 + i]];
    const bool leg = is_ancestor_or_self(m, body, left_sole_body) ||
                     is_ancestor_or_self(m, body, right_sole_body);
    for (int c = 0; c < 3; ++c) {
      bool free = leg;
      if (c > 0) {
        free = free || (is_ancestor_or_self(m, body, hand_body[c - 1]) &&
                        !is_ancestor_or_self(m, body, head_body));
      }
      if (free) {
        impl_->posture_kp[c][i] = 0.0;
        impl_->posture_kd[c][i] = g.joint_damping_kd;
      }
    }
  }
  impl_->in.posture_kp = impl_->posture_kp[0];
  impl_->in.posture_kd = impl_->posture_kd[0];
  // Each hand's arm: from the hand's body up to the first body below the torso (an ancestor of
  // the head), the shoulder; its length is the sum of the link offsets down to the hand site.
  for (int h = 0; h < 2; ++h) {
    const robot::Site site = h == 0 ? robot::Site::kRightHand : robot::Site::kLeftHand;
    const int site_id = model_.site_id(site);
    double length = Eigen::Map<const Eigen::Vector3d>(m->site_pos + 3 * site_id).norm();
    int body = m->site_bodyid[site_id];
    while (body > 0 && !is_ancestor_or_self(m, m->body_parentid[body], head_body)) {
      length += Eigen::Map<const Eigen::Vector3d>(m->body_pos + 3 * body).norm();
      body = m->body_parentid[body];
    }
    impl_->shoulder_body[h] = body;
    impl_->arm_length[h] = length;
  }

  build_units();

  tau_ = Eigen::VectorXd::Zero(na);
  qdd_ = Eigen::VectorXd::Zero(model_.nv());
  impl_->x_guess = Eigen::VectorXd::Zero(layout_.num_variables);
  impl_->w_scratch = Eigen::VectorXd::Zero(layout_.preview.size);
  impl_->cop_scratch = Eigen::VectorXd::Zero(2 * preview_->intervals());
  report_.planned_footsteps.reserve(preview_->max_steps());
  report_.previewed_cop.assign(preview_->intervals(), Eigen::Vector2d::Zero());
  report_.level_violation = Eigen::VectorXd::Zero(problem_.num_levels());
  footstep_record_.reserve(4096);
  hls::Options options = config_.solver;
  impl_->solver.set_options(options);
}

Controller::~Controller() = default;

const hls::Solution& Controller::solution() const {
  return impl_->solver.solution();
}

void Controller::build_units() {
  impl_->units = make_units(config_);
  auto& units = impl_->units;
  // Compact the configured levels: empty levels are dropped, the order is kept.
  int max_level = -1;
  for (const auto& u : units) {
    if (u.placement.enabled)
      max_level = std::max(max_level, u.placement.level);
  }
  std::vector<int> general(max_level + 1, 0), bounds(max_level + 1, 0);
  for (auto& u : units) {
    u.num_rows = u.unit->rows(layout_, *preview_);
    if (!u.placement.enabled)
      continue;
    auto& count = u.unit->is_bounds() ? bounds : general;
    u.first_row = count[u.placement.level];
    count[u.placement.level] += u.num_rows;
  }
  std::vector<int> compact(max_level + 1, -1);
  int levels = 0;
  for (int k = 0; k <= max_level; ++k) {
    if (general[k] + bounds[k] > 0)
      compact[k] = levels++;
  }
  problem_.num_variables = layout_.num_variables;
  problem_.levels.assign(levels, hls::Level{});
  for (int k = 0; k <= max_level; ++k) {
    if (compact[k] < 0)
      continue;
    problem_.levels[compact[k]].resize(general[k], layout_.num_variables, bounds[k]);
  }
  if (levels > 0)
    problem_.levels.back().damping = config_.last_level_damping;
  impl_->level_of_unit.assign(units.size(), -1);
  for (std::size_t i = 0; i < units.size(); ++i) {
    if (units[i].placement.enabled)
      impl_->level_of_unit[i] = compact[units[i].placement.level];
    const std::string_view name = units[i].unit->name();
    if (name == "cop_bounds")
      impl_->cop_bound_unit = static_cast<int>(i);
    if (name == "step_bounds")
      impl_->step_bound_unit = static_cast<int>(i);
  }
}

std::string_view Controller::row_owner(int level, int row) const {
  const auto& units = impl_->units;
  for (std::size_t i = 0; i < units.size(); ++i) {
    if (impl_->level_of_unit[i] != level || units[i].unit->is_bounds())
      continue;
    if (row >= units[i].first_row && row < units[i].first_row + units[i].num_rows) {
      return units[i].unit->name();
    }
  }
  return "";
}

void Controller::reset(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  if (q.size() != model_.nq() || v.size() != model_.nv() || !all_finite(q) || !all_finite(v) ||
      !std::isfinite(t)) {
    throw std::invalid_argument("wbc::Controller::reset: q (size " + std::to_string(model_.nq()) +
                                ") and v (size " + std::to_string(model_.nv()) +
                                ") must be finite and of the model's sizes");
  }
  data_->update(q, v);
  impl_->t0 = t;
  impl_->steps_landed = 0;
  footstep_record_.clear();
  double ground = 0.0;
  for (walk::Foot foot : kFeet) {
    const robot::Frame& sole = data_->frame(sole_site(foot));
    walk::Footstep& f = footholds_.of(foot);
    f.p_world = sole.p_world.head<2>();
    f.yaw = yaw_of(sole.R_world);
    f.foot = foot;
    footstep_record_.push_back(f);
    ground += 0.5 * sole.p_world.z();
  }
  impl_->ground_height = ground;
  const double com_height = data_->com().z() - ground;
  impl_->in.com_height_ref =
      config_.com_height_from_state ? data_->com().z() : ground + config_.preview.com_height;
  // A new preview: the gait plan starts again from the configuration.
  walk::PreviewConfig pc = config_.preview;
  if (config_.com_height_from_state)
    pc.com_height = com_height;
  preview_ = std::make_unique<walk::Preview>(pc, walk::GaitTimeline(config_.gait));
  impl_->in.preview = preview_.get();
  impl_->walking = false;
  impl_->stalled_since = impl_->last_hand_error = impl_->last_t = -1.0;
  impl_->in.R_torso_ref = yaw_rotation(yaw_of(data_->frame(robot::Site::kTorso).R_world));
  impl_->have_guess = false;
  impl_->has_tau = false;
  tau_.setZero();
  qdd_.setZero();
  contacts_ = ContactState{};
}

void Controller::update_contacts_and_footholds(double t_rel) {
  const walk::GaitTimeline& plan = preview_->timeline();
  const int landed = plan.steps_landed(t_rel);
  while (impl_->steps_landed < landed) {
    // A step just landed: its actual sole pose becomes the foothold (and the next reference).
    const walk::Foot foot = plan.swing_foot(impl_->steps_landed);
    const robot::Frame& sole = data_->frame(sole_site(foot));
    walk::Footstep& f = footholds_.of(foot);
    f.p_world = sole.p_world.head<2>();
    f.yaw = yaw_of(sole.R_world);
    f.foot = foot;
    if (footstep_record_.size() < footstep_record_.capacity())
      footstep_record_.push_back(f);
    ++impl_->steps_landed;
  }
}

void Controller::fill_problem(const HandTarget* target) {
  TickInputs& in = impl_->in;
  in.contacts = contacts_;
  in.target = config_.hand_objective ? target : nullptr;
  impl_->reported_target = target;
  const int arm = in.target == nullptr ? 0 : in.target->site == robot::Site::kLeftHand ? 2 : 1;
  in.posture_kp = impl_->posture_kp[arm];
  in.posture_kd = impl_->posture_kd[arm];
  in.compute_contact_maps();
  if (preview_->swing_active() && preview_->steps_in_horizon() > 0) {
    in.R_swing_ref = yaw_rotation(preview_->planned_yaw(0));
  }

  for (hls::Level& level : problem_.levels) {
    level.A.setZero();
    level.lower.setConstant(-kInf);
    level.upper.setConstant(kInf);
    level.bounds.index.setZero();
    level.bounds.lower.setConstant(-kInf);
    level.bounds.upper.setConstant(kInf);
  }
  auto& units = impl_->units;
  for (std::size_t i = 0; i < units.size(); ++i) {
    const int k = impl_->level_of_unit[i];
    if (k < 0)
      continue;
    hls::Level& level = problem_.levels[k];
    const PlacedUnit& u = units[i];
    if (u.unit->is_bounds()) {
      u.unit->fill_bounds(in, BoundRows{level.bounds.index.segment(u.first_row, u.num_rows),
                                        level.bounds.lower.segment(u.first_row, u.num_rows),
                                        level.bounds.upper.segment(u.first_row, u.num_rows)});
      continue;
    }
    u.unit->fill(in, Rows{level.A.middleRows(u.first_row, u.num_rows),
                          level.lower.segment(u.first_row, u.num_rows),
                          level.upper.segment(u.first_row, u.num_rows)});
    if (u.placement.weight != 1.0) {
      const double s = std::sqrt(u.placement.weight);
      level.A.middleRows(u.first_row, u.num_rows) *= s;
      for (int r = u.first_row; r < u.first_row + u.num_rows; ++r) {
        if (std::isfinite(level.lower[r]))
          level.lower[r] *= s;
        if (std::isfinite(level.upper[r]))
          level.upper[r] *= s;
      }
    }
  }
}

namespace {

// Shifts the active states of a block of bound rows by `shift` pairs (x, y), the tail inactive.
void shift_states(std::vector<hls::ActiveState>& states, int first, int rows, int shift) {
  if (shift <= 0)
    return;
  for (int r = 0; r < rows; ++r) {
    const int from = r + 2 * shift;
    states[first + r] = from < rows ? states[first + from] : hls::ActiveState::kInactive;
  }
}

}  // namespace

void Controller::choose_step_timing(double t_rel, const walk::SwingState* swing,
                                    const HandTarget* target) {
  TickReport& rep = report_;
  // Walking is asked for while the hand target is out of reach or the hand stalls short of it.
  bool walk = false;
  if (config_.hand_objective && target != nullptr) {
    const Stepping& st = config_.stepping;
    const int h = target->site == robot::Site::kLeftHand ? 1 : 0;
    const Eigen::Vector3d shoulder =
        Eigen::Map<const Eigen::Vector3d>(data_->mj()->xpos + 3 * impl_->shoulder_body[h]);
    const Eigen::Vector3d d = target->p_world - shoulder;
    const double reach = st.reach_fraction * impl_->arm_length[h];
    const double horizontal_reach = std::max(
        st.min_horizontal_reach, std::sqrt(std::max(0.0, reach * reach - d.z() * d.z())));
    const double hysteresis = impl_->walking ? -st.hysteresis : st.hysteresis;
    const bool out_of_reach = d.head<2>().norm() > horizontal_reach + hysteresis;
    const double error = (target->p_world - data_->frame(target->site).p_world).norm();
    // Stall: the hand error shrinks slower than stall_speed.
    if (impl_->last_hand_error >= 0.0 && t_rel > impl_->last_t) {
      const double closing = (impl_->last_hand_error - error) / (t_rel - impl_->last_t);
      if (closing < st.stall_speed && error > st.reached) {
        if (impl_->stalled_since < 0.0)
          impl_->stalled_since = t_rel;
      } else {
        impl_->stalled_since = -1.0;
      }
    }
    impl_->last_hand_error = error;
    impl_->last_t = t_rel;
    const bool stalled = impl_->stalled_since >= 0.0 && t_rel - impl_->stalled_since >= st.stall_time;
    // Stops once the hand is within `reached`; starts again only twice as far.
    const bool far = error > (impl_->walking ? st.reached : 2.0 * st.reached);
    impl_->walking = far && (out_of_reach || stalled);
    walk = impl_->walking;
  } else {
    impl_->walking = false;
    impl_->stalled_since = impl_->last_hand_error = impl_->last_t = -1.0;
  }
  rep.walk_demand = walk;

  walk::StepTimingInputs in;
  in.walk = walk;
  in.heading = footholds_.of(preview_->phase().support).yaw;
  // c̈₀ such that the point-mass CoP now, c − c̈₀/ω², is in the current support: the sole boxes
  // of the whole-body CoP constraint (eq. 7), their bounding box in the world.
  const walk::Phase& phase = preview_->phase();
  const Eigen::Vector2d half = impl_->in.contact.cop_half_size;
  Eigen::Vector2d z_lo = Eigen::Vector2d::Constant(kInf), z_hi = Eigen::Vector2d::Constant(-kInf);
  for (const walk::Foot foot : kFeet) {
    if (!phase.double_support && foot != phase.support)
      continue;
    const walk::Footstep& f = footholds_.of(foot);
    for (const double sx : {-1.0, 1.0}) {
      for (const double sy : {-1.0, 1.0}) {
        const Eigen::Vector2d corner =
            f.p_world + f.R_world_foot() * Eigen::Vector2d(sx * half.x(), sy * half.y());
        z_lo = z_lo.cwiseMin(corner);
        z_hi = z_hi.cwiseMax(corner);
      }
    }
  }
  const double w2 = preview_->omega() * preview_->omega();
  const Eigen::Vector2d c = data_->com().head<2>();
  in.acc_lower = w2 * (c - z_hi);
  in.acc_upper = w2 * (c - z_lo);
  // The swing foot and where the last solve planned it to land.
  if (swing != nullptr && !rep.planned_footsteps.empty() &&
      rep.planned_footsteps.front().foot == phase.swing) {
    in.swing = swing;
    in.swing_target = rep.planned_footsteps.front().p_world;
  }
  rep.timing = timer_->choose(t_rel, *preview_, in);
}

const TickReport& Controller::tick(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                   const HandTarget* target) {
  TickReport& rep = report_;
  rep.iteration_limit = false;
  rep.iterations = 0;
  rep.solve_ms = 0.0;
  if (q.size() != model_.nq() || v.size() != model_.nv()) {
    fallback(kStatusBadInput);
    return rep;
  }
  if (!all_finite(q) || !all_finite(v) || !std::isfinite(t) ||
      (target != nullptr && !target->p_world.allFinite())) {
    fallback(kStatusNonFinite);
    return rep;
  }
  const double t_rel = std::max(0.0, t - impl_->t0);
  data_->update(q, v);
  update_contacts_and_footholds(t_rel);
  const walk::Phase phase = preview_->timeline().at(t_rel);
  contacts_.left = phase.double_support || phase.support == walk::Foot::kLeft;
  contacts_.right = phase.double_support || phase.support == walk::Foot::kRight;

  walk::SwingState swing;
  const bool single = phase.kind == walk::Phase::Kind::kSingle;
  if (single) {
    const robot::Frame& sole = data_->frame(sole_site(phase.swing));
    swing.position_world = sole.p_world;
    swing.velocity_world = sole.velocity.head<3>();
    swing.ground_height = impl_->ground_height;
  }
  preview_->update(t_rel, data_->com().head<2>(), data_->com_velocity().head<2>(), footholds_,
                   single ? &swing : nullptr);
  rep.timing = walk::StepTimingDecision{};
  if (timer_) {
    choose_step_timing(t_rel, single ? &swing : nullptr, target);
    if (rep.timing.changed) {
      preview_->update(t_rel, data_->com().head<2>(), data_->com_velocity().head<2>(), footholds_,
                       single ? &swing : nullptr);
    }
  }
  fill_problem(target);

  hls::Solver& solver = impl_->solver;
  if (!impl_->solver_reserved) {
    solver.reserve(problem_);
    impl_->solver_reserved = true;
  }
  // Warm start: last solution, its preview block and bound states shifted with the horizon.
  if (impl_->have_guess) {
    impl_->w_scratch = impl_->x_guess.segment(layout_.preview.offset, layout_.preview.size);
    preview_->shift_guess(impl_->w_scratch);
    impl_->x_guess.segment(layout_.preview.offset, layout_.preview.size) = impl_->w_scratch;
    for (const int ui : {impl_->cop_bound_unit, impl_->step_bound_unit}) {
      const int k = impl_->level_of_unit[ui];
      if (k < 0 || k >= static_cast<int>(impl_->active_guess.size()))
        continue;
      const PlacedUnit& u = impl_->units[ui];
      const int shift =
          ui == impl_->cop_bound_unit ? preview_->cop_shift() : preview_->step_shift();
      shift_states(impl_->active_guess[k].bounds, u.first_row, u.num_rows, shift);
    }
  }
  const auto start = std::chrono::steady_clock::now();
  hls::Status status;
  try {
    if (impl_->have_guess) {
      hls::WarmStart guess;
      guess.x = &impl_->x_guess;
      guess.active = &impl_->active_guess;
      status = solver.solve(problem_, guess);
    } else {
      status = solver.solve(problem_);
    }
  } catch (const std::invalid_argument&) {
    fallback(kStatusBadInput);
    return rep;
  }
  rep.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const hls::Solution& sol = solver.solution();
  rep.iterations = sol.iterations;
  rep.iteration_limit = status == hls::Status::kIterationLimit;
  rep.phase = phase;
  if (status == hls::Status::kNumericalError) {
    fallback(kStatusSolverError);
    return rep;
  }
  if (!sol.x.allFinite()) {
    fallback(kStatusNonFiniteSolution);
    return rep;
  }
  impl_->x_guess = sol.x;
  impl_->active_guess = sol.active;
  impl_->have_guess = true;
  extract_solution();
  rep.ok = true;
  rep.status = rep.iteration_limit ? kStatusIterationLimit : kStatusOk;
  return rep;
}

void Controller::extract_solution() {
  const hls::Solution& sol = impl_->solver.solution();
  const Eigen::VectorXd& x = sol.x;
  TickReport& rep = report_;
  const int nv = model_.nv(), na = model_.num_actuated();
  qdd_ = x.segment(layout_.qdd.offset, nv);

  // τ = M₁q̈ + h₁ − Σ S₁ [λ μ] (first rows of eq. 1).
  tau_.noalias() = data_->M().bottomRows(na) * qdd_;
  tau_ += data_->h().tail(na);
  const ContactGeometry& geo = impl_->in.contact;
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), M_origin = Eigen::Vector3d::Zero();
  for (int f = 0; f < 2; ++f) {
    const walk::Foot foot = kFeet[f];
    const Eigen::Matrix<double, 7, 1> c =
        x.segment<kGeneratorsPerFoot + kMomentsPerFoot>(layout_.lambda(foot).offset);
    tau_.noalias() -= impl_->in.map(foot).bottomRows(na) * c;
    const robot::Frame& sole = data_->frame(sole_site(foot));
    ContactWrench& w = rep.wrenches[f];
    w.in_contact = contacts_.of(foot);
    w.force_world = sole.R_world * (geo.G * c.head<kGeneratorsPerFoot>());
    w.moment_world = sole.R_world * c.tail<kMomentsPerFoot>();
    const Eigen::Vector3d f_sole = geo.G * c.head<kGeneratorsPerFoot>();
    if (f_sole.z() > 1e-9) {
      const Eigen::Vector3d cop_sole(-c[kGeneratorsPerFoot + 1] / f_sole.z(),
                                     c[kGeneratorsPerFoot + 0] / f_sole.z(), 0.0);
      w.cop_world = (sole.p_world + sole.R_world * cop_sole).head<2>();
    } else {
      w.cop_world = sole.p_world.head<2>();
    }
    F += w.force_world;
    M_origin += sole.p_world.cross(w.force_world) + w.moment_world;
  }
  if (F.z() > 1e-9) {
    const double h = impl_->ground_height;
    rep.cop_world =
        Eigen::Vector2d((h * F.x() - M_origin.y()) / F.z(), (M_origin.x() + h * F.y()) / F.z());
  }
  const double omega = preview_->omega();
  rep.capture_point = data_->com().head<2>() + data_->com_velocity().head<2>() / omega;

  const auto w = x.segment(layout_.preview.offset, layout_.preview.size);
  impl_->w_scratch = w;
  const walk::AffineRows& cop = preview_->cop_positions();
  impl_->cop_scratch.noalias() = cop.A * impl_->w_scratch;
  impl_->cop_scratch += cop.b;
  for (int k = 0; k < preview_->intervals(); ++k) {
    rep.previewed_cop[k] = impl_->cop_scratch.segment<2>(2 * k);
  }
  rep.planned_footsteps.clear();
  for (int j = 0; j < preview_->steps_in_horizon(); ++j) {
    rep.planned_footsteps.push_back(preview_->footstep(j, impl_->w_scratch));
  }
  if (rep.level_violation.size() != sol.level_violation.size()) {
    rep.level_violation.resize(sol.level_violation.size());
  }
  rep.level_violation = sol.level_violation;
  rep.hand_error_world.setZero();
  if (impl_->in.target != nullptr) {
    rep.hand_error_world = impl_->in.target->p_world - data_->frame(impl_->in.target->site).p_world;
  }

  // Problem size, as documented in the header.
  int fixed = 0, equalities = 0, inequalities = 0;
  for (const hls::Level& level : problem_.levels) {
    for (int r = 0; r < level.rows(); ++r) {
      const double l = level.lower[r], u = level.upper[r];
      if (l == u) {
        ++equalities;
      } else if (std::isfinite(l) || std::isfinite(u)) {
        ++inequalities;
      }
    }
    for (int r = 0; r < level.bounds.size(); ++r) {
      const double l = level.bounds.lower[r], u = level.bounds.upper[r];
      if (l == u) {
        ++fixed;
      } else if (std::isfinite(l) || std::isfinite(u)) {
        ++inequalities;
      }
    }
  }
  rep.variables = layout_.num_variables - fixed;
  rep.equalities = equalities;
  rep.inequalities = inequalities;
  impl_->has_tau = true;
}

void Controller::fallback(std::string_view status) {
  TickReport& rep = report_;
  rep.ok = false;
  rep.status = status;
  if (!impl_->has_tau) {
    // No previous command: a pure damping acceleration, gravity compensation unknown.
    tau_.setZero();
    qdd_.setZero();
  }
  // Otherwise tau_ and qdd_ keep the previous tick's (finite) values. The next solve starts cold.
  impl_->have_guess = false;
}

}  // namespace poise::wbc
