#include "poise/sim/disturbances.hpp"

#include <mujoco/mujoco.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "poise/sim/random.hpp"

namespace poise::sim {

namespace {

void check_sigma(double sigma, const char* field) {
  if (!std::isfinite(sigma) || sigma < 0.0) {
    throw std::invalid_argument(std::string("disturbances: ") + field +
                                ": expected a finite standard deviation >= 0, got " +
                                std::to_string(sigma));
  }
}

}  // namespace

bool SensorNoise::any() const {
  return joint_position > 0.0 || joint_velocity > 0.0 || base_position > 0.0 ||
         base_orientation > 0.0 || base_linear_velocity > 0.0 || base_angular_velocity > 0.0;
}

void DisturbanceConfig::validate() const {
  check_sigma(sensor.joint_position, "sensor.joint_position");
  check_sigma(sensor.joint_velocity, "sensor.joint_velocity");
  check_sigma(sensor.base_position, "sensor.base_position");
  check_sigma(sensor.base_orientation, "sensor.base_orientation");
  check_sigma(sensor.base_linear_velocity, "sensor.base_linear_velocity");
  check_sigma(sensor.base_angular_velocity, "sensor.base_angular_velocity");
  check_sigma(torque.absolute, "torque.absolute");
  check_sigma(torque.relative, "torque.relative");
  if (delay_ticks < 0 || delay_ticks > kMaxDelayTicks) {
    throw std::invalid_argument("disturbances: delay_ticks: expected 0.." +
                                std::to_string(kMaxDelayTicks) + " control ticks, got " +
                                std::to_string(delay_ticks));
  }
}

Disturbances::Disturbances(const robot::Model& model, const DisturbanceConfig& config,
                           std::uint64_t seed)
    : config_(config), seed_(seed), nq_(model.nq()), nv_(model.nv()), nu_(model.num_actuated()) {
  config_.validate();
  q_ = Eigen::VectorXd::Zero(nq_);
  v_ = Eigen::VectorXd::Zero(nv_);
  tau_ = Eigen::VectorXd::Zero(nu_);
  qdd_ = Eigen::VectorXd::Zero(nv_);
  tau_line_ = Eigen::MatrixXd::Zero(nu_, config_.delay_ticks);
  qdd_line_ = Eigen::MatrixXd::Zero(nv_, config_.delay_ticks);
  reset();
}

void Disturbances::reset() {
  sensor_ = Stream{make_generator(seed_, RandomStream::kSensorNoise), {}};
  torque_ = Stream{make_generator(seed_, RandomStream::kTorqueNoise), {}};
  head_ = 0;
  primed_ = false;
}

void Disturbances::measure(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  if (q.size() != nq_ || v.size() != nv_) {
    throw std::invalid_argument("disturbances: expected q of size " + std::to_string(nq_) +
                                " and v of size " + std::to_string(nv_));
  }
  q_ = q;
  v_ = v;
  const SensorNoise& s = config_.sensor;
  if (!s.any())
    return;
  for (int k = 0; k < 3; ++k)
    q_[k] += sensor_.draw(s.base_position);
  if (s.base_orientation > 0.0) {
    mjtNum delta[3];
    for (mjtNum& d : delta)
      d = sensor_.draw(s.base_orientation);
    mju_quatIntegrate(q_.data() + 3, delta, 1.0);  // quat ⊗ exp(δ), normalised
  }
  for (int i = 7; i < nq_; ++i)
    q_[i] += sensor_.draw(s.joint_position);
  for (int k = 0; k < 3; ++k)
    v_[k] += sensor_.draw(s.base_linear_velocity);
  for (int k = 3; k < 6; ++k)
    v_[k] += sensor_.draw(s.base_angular_velocity);
  for (int i = 6; i < nv_; ++i)
    v_[i] += sensor_.draw(s.joint_velocity);
}

void Disturbances::command(const Eigen::VectorXd& tau, const Eigen::VectorXd& qdd) {
  if (tau.size() != nu_ || (qdd.size() != 0 && qdd.size() != nv_)) {
    throw std::invalid_argument("disturbances: expected tau of size " + std::to_string(nu_) +
                                " and qdd of size " + std::to_string(nv_) + " (or empty)");
  }
  const bool with_qdd = qdd.size() == nv_;
  if (config_.delay_ticks == 0) {
    tau_ = tau;
    if (with_qdd) {
      qdd_ = qdd;
    } else {
      qdd_.setZero();
    }
  } else {
    if (!primed_) {
      tau_line_.colwise() = tau;
      if (with_qdd) {
        qdd_line_.colwise() = qdd;
      } else {
        qdd_line_.setZero();
      }
      primed_ = true;
    }
    tau_ = tau_line_.col(head_);
    qdd_ = qdd_line_.col(head_);
    tau_line_.col(head_) = tau;
    if (with_qdd) {
      qdd_line_.col(head_) = qdd;
    } else {
      qdd_line_.col(head_).setZero();
    }
    head_ = (head_ + 1) % config_.delay_ticks;
  }
  const TorqueNoise& n = config_.torque;
  if (!n.any())
    return;
  for (int i = 0; i < nu_; ++i) {
    const double factor = 1.0 + torque_.draw(n.relative);
    tau_[i] = tau_[i] * factor + torque_.draw(n.absolute);
  }
}

}  // namespace poise::sim
