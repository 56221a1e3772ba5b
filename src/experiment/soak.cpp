#include "poise/experiment/soak.hpp"

#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>

#include "poise/sim/random.hpp"

namespace poise::experiment {

namespace {

void check_range(double low, double high, const char* low_name, const char* high_name) {
  if (!std::isfinite(low) || !std::isfinite(high) || low > high) {
    throw std::invalid_argument(std::string("soak config: expected finite ") + low_name +
                                " <= " + high_name + ", got " + std::to_string(low) + " and " +
                                std::to_string(high));
  }
}

}  // namespace

void SoakConfig::validate() const {
  if (!(duration > 0.0) || !std::isfinite(duration))
    throw std::invalid_argument("soak config: duration: expected a positive number of s");
  if (!(target_radius >= 0.0))
    throw std::invalid_argument("soak config: target_radius: expected a number >= 0 m");
  check_range(target_height_min, target_height_max, "target_height_min", "target_height_max");
  check_range(target_period_min, target_period_max, "target_period_min", "target_period_max");
  check_range(impulse_min, impulse_max, "impulse_min", "impulse_max");
  check_range(push_gap_min, push_gap_max, "push_gap_min", "push_gap_max");
  if (!(target_period_min > 0.0))
    throw std::invalid_argument("soak config: target_period_min: expected > 0 s");
  if (!(impulse_min >= 0.0))
    throw std::invalid_argument("soak config: impulse_min: expected >= 0 N*s");
  if (!(push_gap_min >= 3.0))
    throw std::invalid_argument("soak config: push_gap_min: expected >= 3 s between pushes");
  if (!(first_push >= 0.0))
    throw std::invalid_argument("soak config: first_push: expected >= 0 s");
}

scenario::Scenario soak_scenario(const SoakConfig& c, std::uint64_t seed) {
  c.validate();
  // Targets and pushes from their own streams: the first seconds of a soak do not depend on
  // its duration (the shortened soak of `make test` is the start of the full one).
  std::mt19937_64 target_rng = sim::make_generator(seed, sim::RandomStream::kScenario);
  std::mt19937_64 push_rng = sim::make_generator(seed, sim::RandomStream::kScenarioPushes);
  std::mt19937_64* rng = &target_rng;
  const auto uniform = [&](double low, double high) {
    return std::uniform_real_distribution<double>(low, high)(*rng);
  };
  scenario::Scenario s;
  s.name = "soak_" + std::to_string(seed);
  s.description = "soak run: random hand targets within " + std::to_string(c.target_radius) +
                  " m and torso pushes up to " + std::to_string(c.impulse_max) + " N*s, seed " +
                  std::to_string(seed);
  s.duration = c.duration;
  s.simulation = scenario::SimulationMode::kPhysics;
  s.imperfections.seed = seed;
  // The default controller, or the paper's.
  if (!c.adaptive_gait)
    s.controller.gait = scenario::GaitMode::kFixed;
  scenario::HandTarget target;
  target.site = scenario::SiteName::kRightHand;
  for (double t = 0.0; t < c.duration; t += uniform(c.target_period_min, c.target_period_max)) {
    // Uniform over the disc: radius ~ R sqrt(U).
    const double r = c.target_radius * std::sqrt(uniform(0.0, 1.0));
    const double angle = uniform(-std::numbers::pi, std::numbers::pi);
    const double z = uniform(c.target_height_min, c.target_height_max);
    target.waypoints.push_back({t, Eigen::Vector3d(r * std::cos(angle), r * std::sin(angle), z)});
  }
  s.hand_target = target;
  rng = &push_rng;
  for (double t = c.first_push; t < c.duration; t += uniform(c.push_gap_min, c.push_gap_max)) {
    const double magnitude = uniform(c.impulse_min, c.impulse_max);
    const double angle = uniform(-std::numbers::pi, std::numbers::pi);
    s.pushes.push_back(
        {t, Eigen::Vector3d(magnitude * std::cos(angle), magnitude * std::sin(angle), 0.0),
         scenario::SiteName::kTorso});
  }
  return s;
}

scenario::Scenario soak_on_base(const scenario::Scenario& base, scenario::Scenario soak) {
  const std::uint64_t seed = soak.imperfections.seed;
  soak.imperfections = base.imperfections;
  soak.imperfections.seed = seed;
  const std::optional<scenario::GaitMode> gait = soak.controller.gait;
  soak.controller = base.controller;
  if (gait)
    soak.controller.gait = gait;
  if (soak.robot.empty())
    soak.robot = base.robot;
  return soak;
}

std::string soak_failures(const Summary& s) {
  std::string failures;
  if (s.fell) {
    failures +=
        "fell at " + std::to_string(s.fall_time.value_or(0.0)) + " s (" + s.fall_reason + ")\n";
  }
  if (s.fallback_ticks > 0)
    failures += std::to_string(s.fallback_ticks) + " controller fallback ticks\n";
  if (s.nonfinite_torque_ticks > 0)
    failures += std::to_string(s.nonfinite_torque_ticks) + " ticks with non-finite torques\n";
  return failures;
}

}  // namespace poise::experiment
