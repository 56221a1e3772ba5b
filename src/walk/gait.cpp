#include "poise/walk/gait.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace poise::walk {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void require_duration(double value, const char* field, bool allow_zero) {
  if (!std::isfinite(value) || value < 0.0 || (!allow_zero && value == 0.0)) {
    throw std::invalid_argument(std::string("GaitConfig.") + field + " = " + std::to_string(value) +
                                ": expected a finite duration " + (allow_zero ? ">= 0" : "> 0") +
                                " in seconds");
  }
}

[[noreturn]] void bad_plan(const char* field, double value, const std::string& expected) {
  throw std::invalid_argument(std::string("StepPlan.") + field + " = " + std::to_string(value) +
                              ": expected " + expected);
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
  if (config.adaptive) {
    const GaitLimits& l = config.limits;
    require_duration(l.min_single_support, "limits.min_single_support", false);
    require_duration(l.max_single_support, "limits.max_single_support", false);
    require_duration(l.min_double_support, "limits.min_double_support", true);
    if (l.min_single_support > config.single_support + kTimeEpsilon ||
        l.max_single_support < config.single_support - kTimeEpsilon) {
      throw std::invalid_argument(
          "GaitConfig.limits: single support range [" + std::to_string(l.min_single_support) +
          ", " + std::to_string(l.max_single_support) +
          "] s: expected it to contain single_support = " + std::to_string(config.single_support));
    }
    if (l.min_double_support > config.transitional_double_support + kTimeEpsilon) {
      throw std::invalid_argument(
          "GaitConfig.limits.min_double_support = " + std::to_string(l.min_double_support) +
          " s: expected <= transitional_double_support = " +
          std::to_string(config.transitional_double_support));
    }
  }
  anchor_ = 0;
  anchor_lift_off_ = config.initial_double_support;
  anchor_single_ = config.single_support;
  anchor_swing_ = config.first_swing;
  cadence_origin_ = config.initial_double_support;
  cadence_single_ = config.single_support;
  cadence_double_ = config.transitional_double_support;
}

bool GaitTimeline::has_step(int step) const {
  return step >= 0 && (walks_forever() || step < config_.num_steps);
}

GaitTimeline::StepTimes GaitTimeline::times(int step) const {
  if (step < anchor_) {
    if (step < 0 || step < anchor_ - kHistory) {
      throw std::out_of_range("GaitTimeline: step " + std::to_string(step) +
                              " is older than the kept history (steps from " +
                              std::to_string(std::max(0, anchor_ - kHistory)) + " on)");
    }
    return history_[static_cast<std::size_t>(step % kHistory)];
  }
  StepTimes t;
  t.swing = (step - anchor_) % 2 == 0 ? anchor_swing_ : other(anchor_swing_);
  if (step == anchor_) {
    t.lift_off = anchor_lift_off_;
    t.landing = anchor_lift_off_ + anchor_single_;
    return t;
  }
  if (stand_after_anchor_ || !std::isfinite(anchor_lift_off_)) {
    t.lift_off = t.landing = kInf;
    return t;
  }
  t.lift_off = cadence_origin_ + (step - anchor_) * (cadence_single_ + cadence_double_);
  t.landing = t.lift_off + cadence_single_;
  return t;
}

double GaitTimeline::lift_off_time(int step) const {
  return times(step).lift_off;
}

double GaitTimeline::landing_time(int step) const {
  return times(step).landing;
}

Foot GaitTimeline::swing_foot(int step) const {
  return times(step).swing;
}

int GaitTimeline::last_started(double t) const {
  const double ts = t + kTimeEpsilon;
  if (anchor_lift_off_ <= ts) {
    if (stand_after_anchor_)
      return anchor_;
    const double period = cadence_single_ + cadence_double_;
    int step = anchor_ + std::max(0, static_cast<int>(std::floor((ts - cadence_origin_) / period)));
    // Guard the floor against rounding on either side of a lift-off.
    while (step > anchor_ && lift_off_time(step) > ts)
      --step;
    while (lift_off_time(step + 1) <= ts)
      ++step;
    return step;
  }
  for (int step = anchor_ - 1; step >= std::max(0, anchor_ - kHistory); --step) {
    if (history_[static_cast<std::size_t>(step % kHistory)].lift_off <= ts)
      return step;
  }
  if (anchor_ > kHistory) {
    throw std::out_of_range("GaitTimeline: time " + std::to_string(t) +
                            " s is older than the kept history");
  }
  return -1;
}

int GaitTimeline::steps_landed(double t) const {
  const int step = last_started(t);
  if (step < 0)
    return 0;
  const int landed = landing_time(step) <= t + kTimeEpsilon ? step + 1 : step;
  return walks_forever() ? landed : std::min(landed, config_.num_steps);
}

double GaitTimeline::end_time() const {
  if (walks_forever()) {
    return kInf;
  }
  return lift_off_time(config_.num_steps) + config_.final_double_support;
}

Phase GaitTimeline::at(double t) const {
  if (!std::isfinite(t) || t < 0.0) {
    throw std::invalid_argument("GaitTimeline::at: time " + std::to_string(t) +
                                " s: expected a finite time >= 0");
  }
  const double ts = t + kTimeEpsilon;  // a time just below a boundary counts as past it
  const int step = last_started(t);
  Phase phase;
  if (!walks_forever() && step >= config_.num_steps) {
    const int last = config_.num_steps - 1;
    phase.kind = Phase::Kind::kFinalDouble;
    phase.double_support = true;
    phase.support = last >= 0 ? swing_foot(last) : stance_foot(0);
    phase.swing = other(phase.support);
    phase.step_index = config_.num_steps;
    phase.t_start = lift_off_time(config_.num_steps);
    phase.t_end = kInf;
    return phase;
  }
  if (step < 0) {
    phase.kind = Phase::Kind::kInitialDouble;
    phase.double_support = true;
    phase.support = stance_foot(0);
    phase.swing = swing_foot(0);
    phase.step_index = 0;
    phase.t_start = 0.0;
    phase.t_end = lift_off_time(0);
    return phase;
  }
  const StepTimes current = times(step);
  phase.step_index = step + 1;
  if (ts < current.landing) {
    phase.kind = Phase::Kind::kSingle;
    phase.double_support = false;
    phase.support = other(current.swing);
    phase.swing = current.swing;
    phase.t_start = current.lift_off;
    phase.t_end = current.landing;
    phase.time_to_landing = std::max(0.0, phase.t_end - t);
  } else {
    phase.kind = Phase::Kind::kTransitionalDouble;
    phase.double_support = true;
    phase.support = current.swing;
    phase.swing = swing_foot(step + 1);
    phase.t_start = current.landing;
    phase.t_end = lift_off_time(step + 1);
  }
  return phase;
}

StepPlan GaitTimeline::plan_at(double now) const {
  const Phase phase = at(now);
  StepPlan plan;
  plan.single_support = cadence_single_;
  plan.double_support = stand_after_anchor_ ? StepPlan::kNever : cadence_double_;
  if (phase.kind == Phase::Kind::kSingle) {
    plan.next_event = phase.t_end;
    plan.next_swing = phase.swing;
  } else {
    plan.next_event = phase.t_end;  // +inf: standing (or the walk has ended)
    plan.next_swing = phase.swing;
  }
  return plan;
}

void GaitTimeline::replan(double now, const StepPlan& plan) {
  if (!config_.adaptive) {
    throw std::logic_error("GaitTimeline::replan: the gait is fixed (GaitConfig.adaptive = false)");
  }
  const GaitLimits& limits = config_.limits;
  if (!(plan.single_support >= limits.min_single_support - kTimeEpsilon &&
        plan.single_support <= limits.max_single_support + kTimeEpsilon)) {
    bad_plan("single_support", plan.single_support,
             "a duration within GaitConfig.limits [" + std::to_string(limits.min_single_support) +
                 ", " + std::to_string(limits.max_single_support) + "] s");
  }
  if (!(plan.double_support >= limits.min_double_support - kTimeEpsilon)) {
    bad_plan("double_support", plan.double_support,
             ">= GaitConfig.limits.min_double_support = " +
                 std::to_string(limits.min_double_support) + " s, or kNever");
  }
  if (!(plan.next_event >= now - kTimeEpsilon)) {
    bad_plan("next_event", plan.next_event, "a time >= now = " + std::to_string(now) + " s");
  }
  const Phase phase = at(now);
  const StepPlan before = plan_at(now);
  const bool single = phase.kind == Phase::Kind::kSingle;
  // The step whose event the plan moves: the swinging one, or the next to lift off.
  const int step = single ? phase.step_index - 1 : phase.step_index;
  double lift_off = plan.next_event;
  if (single) {
    lift_off = lift_off_time(step);
    const double swing = plan.next_event - lift_off;
    if (!std::isfinite(plan.next_event) || swing < limits.min_single_support - kTimeEpsilon ||
        swing > limits.max_single_support + kTimeEpsilon) {
      bad_plan("next_event", plan.next_event,
               "a landing " + std::to_string(limits.min_single_support) + " to " +
                   std::to_string(limits.max_single_support) + " s after the lift-off at " +
                   std::to_string(lift_off) + " s");
    }
  } else {
    if (phase.kind == Phase::Kind::kFinalDouble && std::isfinite(plan.next_event)) {
      bad_plan("next_event", plan.next_event, "kNever: the walk has ended (GaitConfig.num_steps)");
    }
    if (step > 0 && std::isfinite(plan.next_event) &&
        plan.next_event < landing_time(step - 1) + limits.min_double_support - kTimeEpsilon) {
      bad_plan("next_event", plan.next_event,
               "a lift-off >= the last landing + GaitConfig.limits.min_double_support = " +
                   std::to_string(landing_time(step - 1) + limits.min_double_support) + " s");
    }
  }
  // Keep the times of the steps before the new anchor.
  for (int i = anchor_; i < step; ++i)
    history_[static_cast<std::size_t>(i % kHistory)] = times(i);
  const Foot swing = single ? swing_foot(step) : plan.next_swing;
  anchor_ = step;
  anchor_lift_off_ = lift_off;
  anchor_swing_ = swing;
  cadence_single_ = plan.single_support;
  stand_after_anchor_ = !std::isfinite(plan.double_support);
  cadence_double_ = stand_after_anchor_ ? config_.transitional_double_support : plan.double_support;
  if (single) {
    anchor_single_ = plan.next_event - lift_off;
    cadence_origin_ = plan.next_event - cadence_single_;  // the next lift-off: landing + double
  } else {
    anchor_single_ = plan.single_support;
    cadence_origin_ = lift_off;
  }
  const StepPlan after = plan_at(now);
  if (after.next_event != before.next_event || after.next_swing != before.next_swing ||
      after.single_support != before.single_support ||
      after.double_support != before.double_support) {
    ++replans_;
  }
}

}  // namespace poise::walk
