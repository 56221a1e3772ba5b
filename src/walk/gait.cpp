#include "poise/walk/gait.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace poise::walk {
namespace {

void require_duration(double value, const char* field, bool allow_zero) {
  if (!std::isfinite(value) || value < 0.0 || (!allow_zero && value == 0.0)) {
    throw std::invalid_argument(std::string("GaitConfig.") + field + " = " + std::to_string(value) +
                                ": expected a finite duration " + (allow_zero ? ">= 0" : "> 0") +
                                " in seconds");
  }
}

}  // namespace

const char* to_string(Foot foot) {
  return foot == Foot::kLeft ? "left" : "right";
}

GaitTimeline::GaitTimeline(const GaitConfig& config) : config_(config) {
  require_duration(config.initial_double_support, "initial_double_support", true);
  require_duration(config.single_support, "single_support", false);
  require_duration(config.transitional_double_support, "transitional_double_support", true);
  require_duration(config.final_double_support, "final_double_support", true);
  if (config.num_steps < -1) {
    throw std::invalid_argument("GaitConfig.num_steps = " + std::to_string(config.num_steps) +
                                ": expected -1 (walk forever) or a count >= 0");
  }
}

bool GaitTimeline::has_step(int step) const {
  return step >= 0 && (walks_forever() || step < config_.num_steps);
}

double GaitTimeline::lift_off_time(int step) const {
  return config_.initial_double_support + step * step_period();
}

double GaitTimeline::landing_time(int step) const {
  return lift_off_time(step) + config_.single_support;
}

Foot GaitTimeline::swing_foot(int step) const {
  return step % 2 == 0 ? config_.first_swing : other(config_.first_swing);
}

int GaitTimeline::steps_landed(double t) const {
  const double first_landing = landing_time(0);
  if (t + kTimeEpsilon < first_landing) {
    return 0;
  }
  int landed = static_cast<int>(std::floor((t + kTimeEpsilon - first_landing) / step_period())) + 1;
  // Guard the floor against rounding on either side of a landing.
  while (landed > 0 && landing_time(landed - 1) > t + kTimeEpsilon) {
    --landed;
  }
  while (landing_time(landed) <= t + kTimeEpsilon) {
    ++landed;
  }
  return walks_forever() ? landed : std::min(landed, config_.num_steps);
}

double GaitTimeline::end_time() const {
  if (walks_forever()) {
    return std::numeric_limits<double>::infinity();
  }
  return lift_off_time(config_.num_steps) + config_.final_double_support;
}

Phase GaitTimeline::at(double t) const {
  if (!std::isfinite(t) || t < 0.0) {
    throw std::invalid_argument("GaitTimeline::at: time " + std::to_string(t) +
                                " s: expected a finite time >= 0");
  }
  const double ts = t + kTimeEpsilon;  // a time just below a boundary counts as past it
  Phase phase;
  if (ts < config_.initial_double_support) {
    phase.kind = Phase::Kind::kInitialDouble;
    phase.double_support = true;
    phase.support = stance_foot(0);
    phase.swing = swing_foot(0);
    phase.step_index = 0;
    phase.t_start = 0.0;
    phase.t_end = config_.initial_double_support;
    return phase;
  }
  int step = static_cast<int>(std::floor((ts - config_.initial_double_support) / step_period()));
  while (step > 0 && lift_off_time(step) > ts) {
    --step;
  }
  while (lift_off_time(step + 1) <= ts) {
    ++step;
  }
  if (!walks_forever() && step >= config_.num_steps) {
    const int last = config_.num_steps - 1;
    phase.kind = Phase::Kind::kFinalDouble;
    phase.double_support = true;
    phase.support = last >= 0 ? swing_foot(last) : stance_foot(0);
    phase.swing = other(phase.support);
    phase.step_index = config_.num_steps;
    phase.t_start = lift_off_time(config_.num_steps);
    phase.t_end = std::numeric_limits<double>::infinity();
    return phase;
  }
  phase.step_index = step + 1;
  if (ts < landing_time(step)) {
    phase.kind = Phase::Kind::kSingle;
    phase.double_support = false;
    phase.support = stance_foot(step);
    phase.swing = swing_foot(step);
    phase.t_start = lift_off_time(step);
    phase.t_end = landing_time(step);
    phase.time_to_landing = std::max(0.0, phase.t_end - t);
  } else {
    phase.kind = Phase::Kind::kTransitionalDouble;
    phase.double_support = true;
    phase.support = swing_foot(step);
    phase.swing = swing_foot(step + 1);
    phase.t_start = landing_time(step);
    phase.t_end = lift_off_time(step + 1);
  }
  return phase;
}

}  // namespace poise::walk
