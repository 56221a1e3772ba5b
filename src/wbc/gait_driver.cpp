#include "poise/wbc/gait_driver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "checks.hpp"
#include "poise/wbc/feet.hpp"

namespace poise::wbc {

namespace {

// The heading ψ at which `origin` (a point carried with the body, relative to the CoM; given at
// the current heading) lies on the line through the target `d` (relative to the CoM) along ψ:
// the target's lateral coordinate in the heading frame equals the origin's,
// |d| sin(atan2(d) − ψ) = s_y. Origins off the body's middle (a shoulder) turn less than the
// direction to the target, by at most `max_offset` (the body still faces the target); with
// |s_y| ≥ |d| (the target beside the origin) the direction itself.
double aimed_heading(const Eigen::Vector2d& d, const Eigen::Vector2d& origin, double heading,
                     double max_offset) {
  const double theta = std::atan2(d.y(), d.x());
  const double lateral = -std::sin(heading) * origin.x() + std::cos(heading) * origin.y();
  const double distance = d.norm();
  if (!(distance > std::abs(lateral)))
    return theta;
  return theta - std::clamp(std::asin(lateral / distance), -max_offset, max_offset);
}

double yaw_of(const Eigen::Matrix3d& R) {
  return std::atan2(R(1, 0), R(0, 0));
}

// The sole's pose on the ground as a foothold of `foot`.
walk::Footstep foothold_of(const robot::Data& robot, walk::Foot foot) {
  const robot::Frame& sole = robot.frame(sole_site(foot));
  walk::Footstep f;
  f.p_world = sole.p_world.head<2>();
  f.yaw = yaw_of(sole.R_world);
  f.foot = foot;
  return f;
}

// The way the feet face: the mean of the two soles' yaws (the bisector, continuous while the
// swing foot turns).
double feet_heading(const robot::Data& robot) {
  const double left = yaw_of(robot.frame(sole_site(walk::Foot::kLeft)).R_world);
  const double right = yaw_of(robot.frame(sole_site(walk::Foot::kRight)).R_world);
  return std::atan2(std::sin(left) + std::sin(right), std::cos(left) + std::cos(right));
}

}  // namespace

void Turning::validate(const std::string& where) const {
  detail::require_finite_non_negative(where, {{distance, "distance"},
                                              {hysteresis, "hysteresis"},
                                              {behind, "behind"},
                                              {aim_offset, "aim_offset"}});
  if (hysteresis > distance) {
    throw std::invalid_argument(where + ".hysteresis = " + std::to_string(hysteresis) +
                                " m: expected at most " + where +
                                ".distance = " + std::to_string(distance) + " m");
  }
  if (aim_offset >= 0.5 * std::numbers::pi) {
    throw std::invalid_argument(where + ".aim_offset = " + std::to_string(aim_offset) +
                                " rad: expected an angle in [0, pi/2) rad");
  }
  if (behind >= 1.0) {
    throw std::invalid_argument(where + ".behind = " + std::to_string(behind) +
                                " rad: expected an angle in [0, 1) rad");
  }
}

void Stepping::validate(const std::string& where) const {
  detail::require_finite_non_negative(where, {{reach_fraction, "reach_fraction"},
                                              {min_horizontal_reach, "min_horizontal_reach"},
                                              {hysteresis, "hysteresis"},
                                              {reached, "reached"},
                                              {stall_speed, "stall_speed"},
                                              {stall_time, "stall_time"},
                                              {release, "release"}});
}

// ---- SteppingOnDemand ---------------------------------------------------------------------

void SteppingOnDemand::resize(std::size_t n) {
  slots_.assign(n, Slot{});
}

void SteppingOnDemand::reset() {
  std::fill(slots_.begin(), slots_.end(), Slot{});
  walking_ = false;
}

bool SteppingOnDemand::update(double t, std::span<const WalkRequest> requests, bool stepping) {
  if (slots_.size() != requests.size())
    resize(requests.size());
  const Stepping& st = config_;
  bool any = false;
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const WalkRequest& q = requests[i];
    Slot& r = slots_[i];
    if (!q.active || !q.target.allFinite()) {
      r.last_error = r.last_t = r.stalled_since = -1.0;
      r.latched = r.arrived = false;
      continue;
    }
    if (q.waypoint != r.waypoint) {
      r.waypoint = q.waypoint;
      r.latched = r.arrived = false;
    }
    const Eigen::Vector3d d = q.target - q.reach_origin;
    const double reach = st.reach_fraction * q.reach_length;
    const double horizontal_reach =
        std::max(st.min_horizontal_reach, std::sqrt(std::max(0.0, reach * reach - d.z() * d.z())));
    const double hysteresis = walking_ ? -st.hysteresis : st.hysteresis;
    const bool out_of_reach = d.head<2>().norm() > horizontal_reach + hysteresis;
    const double error = (q.target - q.point).norm();
    const double release = stepping ? std::max(st.release, 2.0 * st.reached) : 2.0 * st.reached;
    r.arrived = error <= st.reached || (r.arrived && error <= release);
    // Stall: the error shrinks slower than stall_speed.
    if (r.last_error >= 0.0 && t > r.last_t) {
      const double closing = (r.last_error - error) / (t - r.last_t);
      if (closing < st.stall_speed && error > st.reached) {
        if (r.stalled_since < 0.0)
          r.stalled_since = t;
      } else {
        r.stalled_since = -1.0;
      }
    }
    r.last_error = error;
    r.last_t = t;
    // A stall starts the walk; once walking, getting closer does not stop it, only reaching.
    const bool stalled = r.stalled_since >= 0.0 && t - r.stalled_since >= st.stall_time;
    // Stops once the point is within `reached`; starts again only twice as far, and not while
    // it has arrived.
    const bool far = !r.arrived && error > (walking_ ? st.reached : 2.0 * st.reached);
    r.latched = far && (r.latched || stalled);
    any = any || (far && (out_of_reach || r.latched));
  }
  walking_ = any;
  return any;
}

// ---- GaitDriver ---------------------------------------------------------------------------

GaitDriver::GaitDriver(const GaitDriverConfig& config)
    : config_(config),
      preview_(std::make_unique<walk::Preview>(config_.preview, walk::GaitTimeline(config_.gait))),
      demand_(config_.stepping) {
  if (config_.gait.adaptive)
    timer_ = std::make_unique<walk::StepTimer>(config_.timing);
  record_.reserve(kFootstepRecordCapacity);
}

GaitDriver::~GaitDriver() = default;

void GaitDriver::record(const walk::Footstep& f) {
  if (record_.size() >= kFootstepRecordCapacity) {
    record_.erase(record_.begin());  // moves the rest down: no allocation
    ++dropped_;
  }
  record_.push_back(f);
}

void GaitDriver::reset(const robot::Data& robot, TickInputs& in) {
  steps_landed_ = 0;
  record_.clear();
  dropped_ = 0;
  double ground = 0.0;
  for (walk::Foot foot : kFeet) {
    walk::Footstep& f = footholds_.of(foot);
    f = foothold_of(robot, foot);
    record(f);
    ground += 0.5 * robot.frame(sole_site(foot)).p_world.z();
  }
  ground_height_ = ground;
  const double com_height = robot.com().z() - ground;
  in.com_height_ref =
      config_.com_height_from_state ? robot.com().z() : ground + config_.preview.com_height;
  // A new preview: the gait plan starts again from the configuration.
  walk::PreviewConfig pc = config_.preview;
  if (config_.com_height_from_state)
    pc.com_height = com_height;
  preview_ = std::make_unique<walk::Preview>(pc, walk::GaitTimeline(config_.gait));
  in.preview = preview_.get();
  in.footholds = &footholds_;
  in.heading = feet_heading(robot);
  demand_.reset();
  contacts_ = robot::SoleContacts{};
  heading_target_ = faced_heading_ = walk::HeadingTarget{};
  facing_target_ = false;
  turn_sign_ = 0;
  recovering_ = false;
}

void GaitDriver::record_landings(double t_rel, const robot::Data& robot) {
  const walk::GaitTimeline& plan = preview_->timeline();
  const int landed = plan.steps_landed(t_rel);
  while (steps_landed_ < landed) {
    // A step just landed: its actual sole pose becomes the foothold (and the next reference).
    const walk::Foot foot = plan.swing_foot(steps_landed_);
    walk::Footstep& f = footholds_.of(foot);
    f = foothold_of(robot, foot);
    record(f);
    ++steps_landed_;
  }
}

void GaitDriver::update(double t_rel, std::span<const WalkRequest> requests,
                        const VelocityCommand* command, std::span<const walk::Footstep> last_plan,
                        TickInputs& in) {
  const robot::Data& robot = *in.robot;
  record_landings(t_rel, robot);
  phase_ = preview_->timeline().at(t_rel);
  contacts_.left = phase_.double_support || phase_.support == walk::Foot::kLeft;
  contacts_.right = phase_.double_support || phase_.support == walk::Foot::kRight;
  in.contacts = contacts_;

  const bool single = phase_.kind == walk::Phase::Kind::kSingle;
  if (single) {
    const robot::Frame& sole = robot.frame(sole_site(phase_.swing));
    swing_.position_world = sole.p_world;
    swing_.velocity_world = sole.velocity.head<3>();
    swing_.ground_height = ground_height_;
  }
  timing_ = walk::StepTimingDecision{};
  const bool commanded = command != nullptr && command->moving();
  const bool stepping = single || phase_.kind == walk::Phase::Kind::kTransitionalDouble;
  walk_demand_ = timer_ && (demand_.update(t_rel, requests, stepping) || commanded);
  in.heading = feet_heading(robot);
  decide_heading(t_rel, requests, command, in);

  // The preview runs on the CoM shifted by the estimated offset d̂/ω² (zero when off).
  const Eigen::Vector2d com = robot.com().head<2>() + in.com_offset;
  preview_->update(t_rel, com, robot.com_velocity().head<2>(), footholds_,
                   single ? &swing_ : nullptr);
  if (timer_) {
    choose_step_timing(t_rel, in, single, last_plan);
    if (timing_.changed) {
      preview_->update(t_rel, com, robot.com_velocity().head<2>(), footholds_,
                       single ? &swing_ : nullptr);
    }
  }
  in.capture_margin =
      timer_ ? timing_.axis_margin.minCoeff() : std::numeric_limits<double>::infinity();
  recovering_ = in.capture_margin < 0.0;
}

void GaitDriver::decide_heading(double t_rel, std::span<const WalkRequest> requests,
                                const VelocityCommand* command, TickInputs& in) {
  heading_target_ = walk::HeadingTarget{};
  in.walk_target.setConstant(std::numeric_limits<double>::quiet_NaN());
  in.walk_arrived = false;
  const Turning& turning = config_.turning;
  if (!turning.enabled) {
    preview_->set_heading(heading_target_);
    return;
  }
  // The request farthest beyond `distance` from its reach origin. The body turns so that the
  // reach origin (a hand's shoulder), carried round the CoM with the body, looks straight at the
  // target: a right hand's target slightly to the right is reached without turning, one behind
  // is walked to facing it.
  // A request whose point is at its target neither turns nor walks the robot: its shoulder may
  // still be beyond `distance` (an arm stretched down to a low target), and walking on moved the
  // hand off a target it held.
  double farthest = 0.0, aim = 0.0;
  bool arrived = false;
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const WalkRequest& q = requests[i];
    if (!q.active || !q.target.allFinite())
      continue;
    const double d = (q.target - q.reach_origin).head<2>().norm();
    if (demand_.arrived(i)) {
      arrived = arrived || d > turning.distance - turning.hysteresis;
      continue;
    }
    const double threshold =
        facing_target_ ? turning.distance - turning.hysteresis : turning.distance;
    if (d > threshold && d > farthest) {
      farthest = d;
      const Eigen::Vector2d to_target = (q.target - in.robot->com()).head<2>();
      const Eigen::Vector2d origin = (q.reach_origin - in.robot->com()).head<2>();
      aim = aimed_heading(to_target, origin, in.heading, turning.aim_offset);
      // What is left to walk, towards the target: the reach origin's way to one hysteresis
      // inside where the target stops turning the robot, not the CoM's way to the target. A
      // target nearer the CoM than the reach origin (beside the body, on the other hand's side)
      // is then turned towards, not walked round: walking the CoM onto it kept the shoulder as
      // far, and the robot circled it. One hysteresis inside, so that the walk crosses the
      // turning's end at a walking speed: aimed at the end itself, the approach (slower the less
      // is left) crept towards it for ever and the robot kept stepping beside a reached target.
      const double still = std::max(0.0, d - (turning.distance - 2.0 * turning.hysteresis));
      const double to_target_norm = to_target.norm();
      in.walk_target = to_target_norm > 0.0 ? Eigen::Vector2d((still / to_target_norm) * to_target)
                                            : Eigen::Vector2d::Zero();
    }
  }
  facing_target_ = farthest > 0.0;
  in.walk_arrived = arrived && !facing_target_;
  if (facing_target_) {
    double relative = walk::wrap_angle(aim - in.heading);
    const double limit = std::numbers::pi - turning.behind;
    if (std::abs(relative) > limit) {
      // Behind: keep turning the way chosen first, never more than `limit` at once.
      if (turn_sign_ == 0)
        turn_sign_ = relative >= 0.0 ? 1 : -1;
      relative = turn_sign_ * limit;
    } else {
      turn_sign_ = 0;
    }
    heading_target_ = {true, in.heading + relative, 0.0};
    faced_heading_ = heading_target_;
  } else if (in.walk_arrived) {
    // The heading faced last, held: dropped at once, the swing foot's planned yaw jumped by up to
    // a step's turn and its orientation task spun the body about the stance foot.
    turn_sign_ = 0;
    heading_target_ = faced_heading_;
  } else if (command != nullptr) {
    // The latest landed foot's yaw carried on at the commanded rate (for at most one nominal
    // step, so that a command given after standing starts from the feet).
    turn_sign_ = 0;
    const walk::GaitTimeline& plan = preview_->timeline();
    const int landed = plan.steps_landed(t_rel);
    double base = in.heading, since = 0.0;
    if (landed > 0) {
      base = footholds_.of(plan.swing_foot(landed - 1)).yaw;
      since = std::clamp(t_rel - plan.landing_time(landed - 1), 0.0, plan.step_period());
    }
    heading_target_ = {true, base + command->yaw_rate * since, command->yaw_rate};
  } else {
    turn_sign_ = 0;
  }
  // While the step timer found no capturable plan (the last tick), the steps land where balance
  // needs them, parallel to their stance foot: a turn would spend step reach on the heading.
  if (recovering_)
    heading_target_ = walk::HeadingTarget{};
  preview_->set_heading(heading_target_);
}

void GaitDriver::choose_step_timing(double t_rel, const TickInputs& in, bool single,
                                    std::span<const walk::Footstep> last_plan) {
  walk::StepTimingInputs timer_in;
  timer_in.walk = walk_demand_;
  const walk::Phase& phase = preview_->phase();
  timer_in.heading = footholds_.of(phase.support).yaw;
  // c̈₀ such that the point-mass CoP now, c − c̈₀/ω², is in the current support: the sole boxes
  // of the whole-body CoP constraint (eq. 7), their bounding box in the world.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d half = in.contact.cop_half_size;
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
  const Eigen::Vector2d c = in.robot->com().head<2>() + in.com_offset;  // as the preview's
  timer_in.acc_lower = w2 * (c - z_hi);
  timer_in.acc_upper = w2 * (c - z_lo);
  // The swing foot and where the last solve planned it to land.
  if (single && !last_plan.empty() && last_plan.front().foot == phase.swing) {
    timer_in.swing = &swing_;
    timer_in.swing_target = last_plan.front().p_world;
  }
  timing_ = timer_->choose(t_rel, *preview_, timer_in);
}

}  // namespace poise::wbc
