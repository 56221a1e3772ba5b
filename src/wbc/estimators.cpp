#include "poise/wbc/estimators.hpp"

#include <cmath>
#include <stdexcept>

#include "checks.hpp"
#include "poise/wbc/feet.hpp"

namespace poise::wbc {

// ---- configuration ------------------------------------------------------------------------

void VelocityFilterConfig::validate(const std::string& where) const {
  if (!(gain > 0.0 && gain <= 1.0)) {
    throw std::invalid_argument(where + ".gain: expected a value in (0, 1], got " +
                                std::to_string(gain));
  }
}

void JointDisturbanceConfig::validate(const std::string& where) const {
  detail::require_finite_non_negative(
      where, {{gain, "gain"}, {max_acceleration, "max_acceleration"}, {impulse, "impulse"}});
}

void ComDisturbanceConfig::validate(const std::string& where) const {
  detail::require_finite_non_negative(
      where, {{gain, "gain"}, {max_offset, "max_offset"}, {impulse, "impulse"}});
}

// ---- VelocityFilter -----------------------------------------------------------------------

VelocityFilter::VelocityFilter(const Config& config, int nv)
    : config_(config), v_hat_(Eigen::VectorXd::Zero(nv)) {}

const Eigen::VectorXd& VelocityFilter::update(double t, const Eigen::VectorXd& v,
                                              const Eigen::VectorXd& qdd) {
  const double gain = config_.gain;
  if (gain >= 1.0)
    return v;
  if (!ready_ || !continues(t_, t)) {
    v_hat_ = v;  // first tick or a gap in the clock: start from the measurement
    ready_ = true;
  } else {
    v_hat_ += (t - t_) * qdd;  // predicted with the commanded q̈
    v_hat_ += gain * (v - v_hat_);
  }
  t_ = t;
  return v_hat_;
}

// ---- JointDisturbanceObserver -------------------------------------------------------------

JointDisturbanceObserver::JointDisturbanceObserver(const Config& config, int num_actuated)
    : config_(config),
      v_hat_(Eigen::VectorXd::Zero(num_actuated)),
      v_last_(Eigen::VectorXd::Zero(num_actuated)),
      d_hat_(Eigen::VectorXd::Zero(num_actuated)) {}

void JointDisturbanceObserver::reset() {
  ready_ = false;
  d_hat_.setZero();
}

const Eigen::VectorXd& JointDisturbanceObserver::update(
    double t, const Eigen::Ref<const Eigen::VectorXd>& v,
    const Eigen::Ref<const Eigen::VectorXd>& qdd, const JointMask* held) {
  const Config& cfg = config_;
  if (!(cfg.gain > 0.0))
    return d_hat_;
  if (!ready_ || !continues(t_, t)) {
    v_hat_ = v - d_hat_ / cfg.gain;  // start from the measurement, keep the estimate
    ready_ = true;
  } else {
    const double dt = t - t_;
    for (int j = 0; j < d_hat_.size(); ++j) {
      if (held != nullptr && (*held)[j]) {
        v_hat_[j] = v[j] - d_hat_[j] / cfg.gain;  // the estimate is kept, nothing integrates
        continue;
      }
      // v̂' = q̈: the torques were those of q̈ − d̂, so q̈ is what the model predicts.
      v_hat_[j] += dt * qdd[j];
      const double jump = v[j] - (v_last_[j] + dt * (qdd[j] + d_hat_[j]));
      if (std::abs(jump) > cfg.impulse)
        v_hat_[j] += jump;  // a velocity jump (push, impact), not a torque
      double d = cfg.gain * (v[j] - v_hat_[j]);
      if (std::abs(d) > cfg.max_acceleration) {  // anti-windup
        d = std::copysign(cfg.max_acceleration, d);
        v_hat_[j] = v[j] - d / cfg.gain;
      }
      d_hat_[j] = d;
    }
  }
  v_last_ = v;
  t_ = t;
  return d_hat_;
}

// ---- ComDisturbanceObserver ---------------------------------------------------------------

ComDisturbanceObserver::ComDisturbanceObserver(const Config& config) : config_(config) {}

void ComDisturbanceObserver::reset() {
  ready_ = false;
  d_hat_.setZero();
}

const Eigen::Vector2d& ComDisturbanceObserver::update(double t, const Eigen::Vector2d& v,
                                                      const Eigen::Vector2d& model_acceleration,
                                                      double omega) {
  const Config& cfg = config_;
  if (!(cfg.gain > 0.0)) {
    d_hat_.setZero();
    return d_hat_;
  }
  if (!ready_ || !continues(t_, t)) {
    // First tick, or a gap in the clock: start from the measurement, keep the estimate.
    v_hat_ = v - d_hat_ / cfg.gain;
    ready_ = true;
  } else {
    const double dt = t - t_;
    // v̂' = a_m + d̂; a velocity change the model does not explain by more than `impulse` in one
    // tick (a push, an impact) is not a constant force: v̂ moves with it.
    const Eigen::Vector2d predicted = v_last_ + dt * (model_acceleration + d_hat_);
    v_hat_ += dt * (model_acceleration + d_hat_);
    const Eigen::Vector2d jump = v - predicted;
    if (jump.norm() > cfg.impulse)
      v_hat_ += jump;
    d_hat_ = cfg.gain * (v - v_hat_);
    const double max_d = omega * omega * cfg.max_offset;
    const double norm = d_hat_.norm();
    if (norm > max_d) {  // anti-windup: the observer's state follows the clipped estimate
      d_hat_ *= max_d / norm;
      v_hat_ = v - d_hat_ / cfg.gain;
    }
  }
  v_last_ = v;
  t_ = t;
  return d_hat_;
}

// ---- Estimators ---------------------------------------------------------------------------

Estimators::Estimators(const VelocityFilterConfig& velocity, const JointDisturbanceConfig& joint,
                       const ComDisturbanceConfig& com, int nv)
    : velocity_(velocity, nv), joint_(joint, nv - robot::kBaseDofs), com_(com) {}

void Estimators::reset() {
  velocity_.reset();
  joint_.reset();
  com_.reset();
}

const Eigen::VectorXd& Estimators::velocity(const EstimatorInputs& in) {
  return velocity_.update(in.t, *in.v, *in.qdd);
}

void Estimators::estimate(const EstimatorInputs& in, const robot::Data& robot, TickInputs& out) {
  const int na = static_cast<int>(out.joint_disturbance.size());
  const JointMask* held = nullptr;
  if (joint_.config().hold_in_contact && joint_.enabled()) {
    if (sole_chains_[0].size() != na) {  // the first tick: the chains of the model's soles
      const mjModel* m = robot.model().mj();
      for (int f = 0; f < 2; ++f) {
        const int sole_body = m->site_bodyid[robot.model().site_id(sole_site(kFeet[f]))];
        sole_chains_[f] = JointMask::Constant(na, false);
        for (int i = 0; i < na; ++i) {
          const int body = m->jnt_bodyid[m->dof_jntid[robot::kBaseDofs + i]];
          sole_chains_[f][i] = robot::is_ancestor_or_self(m, body, sole_body);
        }
      }
      held_ = JointMask::Constant(na, false);
    }
    // The soles held while the last command acted: this tick's contacts are decided later.
    for (int i = 0; i < na; ++i)
      held_[i] =
          (out.contacts.left && sole_chains_[0][i]) || (out.contacts.right && sole_chains_[1][i]);
    held = &held_;
  }
  out.joint_disturbance = joint_.update(in.t, robot.v().tail(na), in.qdd->tail(na), held);
  out.com_disturbance =
      com_.update(in.t, robot.com_velocity().head<2>(), in.com_acceleration, in.omega);
  out.com_offset = out.com_disturbance / (in.omega * in.omega);
}

}  // namespace poise::wbc
