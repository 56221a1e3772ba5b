// The soak run: a long physics run with a seeded random sequence of hand targets and torso
// pushes, generated as a scenario (so it can be written out and replayed with `poise run`) and
// judged on no fall, no controller fallback and finite torques (docs/experiment.md).
#pragma once

#include <cstdint>
#include <string>

#include "poise/experiment/metrics.hpp"
#include "poise/scenario/scenario.hpp"

namespace poise::experiment {

struct SoakConfig {
  double duration = 120.0;  // s
  // Hand targets: uniform in the disc of this radius around the start (horizontally), at a
  // height uniform in [height_min, height_max]; each lasts U(period_min, period_max) s.
  double target_radius = 3.0;                                // m
  double target_height_min = 0.6, target_height_max = 1.0;   // m
  double target_period_min = 6.0, target_period_max = 12.0;  // s
  // Torso pushes: horizontal, random direction, magnitude U(impulse_min, impulse_max); the first
  // after first_push, then each U(push_gap_min, push_gap_max) after the previous one.
  double impulse_min = 5.0, impulse_max = 15.0;   // N·s
  double first_push = 2.0;                        // s
  double push_gap_min = 3.0, push_gap_max = 8.0;  // s
  // The controller: the default one (true) or the paper's (false, `gait: fixed`).
  bool adaptive_gait = true;
  // Throws std::invalid_argument naming the field (non-positive duration, inverted ranges,
  // push gaps under 3 s ...).
  void validate() const;
};

// The random scenario of `seed` (physics, the default robot, right hand, the controller of
// `adaptive_gait`). Same seed, same scenario; the run's own simulation.seed is the same seed.
scenario::Scenario soak_scenario(const SoakConfig& config, std::uint64_t seed);

// The soak scenario `soak` on top of a scenario `base` (`poise soak --base`): the base's
// controller section and simulation imperfections (model errors, noise, delay) with the soak's
// own seed, name, duration, physics mode, targets and pushes; the robot is the soak's unless it
// has none (the default robot), then the base's.
scenario::Scenario soak_on_base(const scenario::Scenario& base, scenario::Scenario soak);

// What a soak run must show; empty when it passed, otherwise the failures, one per line.
std::string soak_failures(const Summary& summary);

}  // namespace poise::experiment
