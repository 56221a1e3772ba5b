// What stands between the controller and the simulated robot: noisy sensors, a delayed and
// noisy actuation. The closed loop measures through measure() and commands through command();
// without any disturbance both pass the values through unchanged. docs/sim.md.
//
// No heap allocation after construction (the delay line is a preallocated ring buffer).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <random>

#include "poise/robot/model.hpp"

namespace poise::sim {

// Standard deviations of zero-mean Gaussian noise added independently at every control tick to
// every component of the measured state.
struct SensorNoise {
  double joint_position = 0.0;  // rad, each joint angle q[7:]
  double joint_velocity = 0.0;  // rad/s, each joint velocity v[6:]
  double base_position = 0.0;   // m, each axis of q[0:3] (world)
  // rad, each component of a rotation vector δ (body frame): the measured base orientation is
  // quat ⊗ exp(δ), a unit quaternion again (the noise lives on the rotation manifold).
  double base_orientation = 0.0;
  double base_linear_velocity = 0.0;   // m/s, each component of v[0:3] (world)
  double base_angular_velocity = 0.0;  // rad/s, each component of v[3:6] (body frame)

  bool any() const;
};

// The applied torque of each actuator is τ (1 + relative·n₁) + absolute·n₂, with n₁, n₂ ~ N(0, 1)
// drawn per actuator and per tick. Acts on the torques only (physics mode).
struct TorqueNoise {
  double absolute = 0.0;  // N·m
  double relative = 0.0;  // dimensionless
  bool any() const { return absolute > 0.0 || relative > 0.0; }
};

struct DisturbanceConfig {
  SensorNoise sensor;
  // The command (τ, and q̈ for the ideal simulation) computed at tick k acts at tick k + delay.
  // Until the first command has gone through the line, the first command acts.
  int delay_ticks = 0;
  TorqueNoise torque;

  bool any() const { return sensor.any() || delay_ticks > 0 || torque.any(); }
  // Throws std::invalid_argument naming the field: negative or non-finite deviations, a delay
  // outside 0..kMaxDelayTicks.
  void validate() const;
};

inline constexpr int kMaxDelayTicks = 1000;

class Disturbances {
 public:
  // Sizes everything for `model`; the random streams start from `seed` (random.hpp).
  Disturbances(const robot::Model& model, const DisturbanceConfig& config, std::uint64_t seed);

  // Empties the delay line and restarts the random streams from the seed.
  void reset();

  // The state the controller sees: (q, v) plus the sensor noise, into q(), v().
  void measure(const Eigen::VectorXd& q, const Eigen::VectorXd& v);
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& v() const { return v_; }

  // Queues this tick's command and sets tau(), qdd() to the one acting now (delay_ticks ticks
  // old), with the torque noise on tau(). qdd may be empty (physics mode): qdd() is then zero.
  void command(const Eigen::VectorXd& tau, const Eigen::VectorXd& qdd);
  const Eigen::VectorXd& tau() const { return tau_; }
  const Eigen::VectorXd& qdd() const { return qdd_; }

  const DisturbanceConfig& config() const { return config_; }
  std::uint64_t seed() const { return seed_; }

 private:
  // One random stream: its generator and its own normal distribution (which caches a deviate,
  // so sharing one between streams would couple them).
  struct Stream {
    std::mt19937_64 rng;
    std::normal_distribution<double> normal;
    double draw(double sigma) { return sigma > 0.0 ? sigma * normal(rng) : 0.0; }
  };

  DisturbanceConfig config_;
  std::uint64_t seed_;
  int nq_, nv_, nu_;
  Stream sensor_, torque_;
  Eigen::VectorXd q_, v_, tau_, qdd_;
  // Delay line: column i is one queued command; `head_` the oldest (acts next).
  Eigen::MatrixXd tau_line_, qdd_line_;
  int head_ = 0;
  bool primed_ = false;
};

}  // namespace poise::sim
