// Shared helpers of the walk tests: an independent simulation of the continuous point-mass model.
#pragma once

#include <Eigen/Core>

#include <random>

#include "poise/walk/preview.hpp"

namespace poise::walk::testing {

// Continuous model of one axis (eq. 10): ẋ = A x + B ż, x = (c, ċ, c̈).
inline Eigen::Vector3d derivative(const Eigen::Vector3d& x, double cop_rate, double omega) {
  return Eigen::Vector3d(x[1], x[2], omega * omega * x[1] - omega * omega * cop_rate);
}

// Fine RK4 over `duration` with ż held constant: independent of the closed-form discretisation.
inline Eigen::Vector3d simulate(Eigen::Vector3d x, double cop_rate, double duration, double omega,
                                int substeps = 1000) {
  const double h = duration / substeps;
  for (int i = 0; i < substeps; ++i) {
    const Eigen::Vector3d k1 = derivative(x, cop_rate, omega);
    const Eigen::Vector3d k2 = derivative(x + 0.5 * h * k1, cop_rate, omega);
    const Eigen::Vector3d k3 = derivative(x + 0.5 * h * k2, cop_rate, omega);
    const Eigen::Vector3d k4 = derivative(x + h * k3, cop_rate, omega);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

inline double cop_of(const Eigen::Vector3d& x, double omega) {
  return x[0] - x[2] / (omega * omega);
}

// A swing state consistent with single support (the values only need to be finite).
inline SwingState some_swing(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  SwingState swing;
  swing.position_world = Eigen::Vector3d(u(rng), 0.1 + u(rng), 0.05 + 0.1 * u(rng));
  swing.velocity_world = Eigen::Vector3d(u(rng), u(rng), u(rng));
  swing.ground_height = 0.0;
  return swing;
}

inline Eigen::VectorXd random_w(const Preview& preview, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd w(preview.num_variables());
  for (int i = 0; i < w.size(); ++i) {
    w[i] = 0.1 * u(rng);
  }
  w.head<2>() *= 20.0;  // c̈₀ of a few m/s²
  return w;
}

}  // namespace poise::walk::testing
