// Gait timeline: which foot supports the robot at any time, and when each step lifts off and lands.
//
// Sequence: initial double support (DS), then per step a single support (SS, the swing foot in the
// air) followed by a transitional double support (TDS, both feet on the ground, the CoP moving onto
// the foot that just landed). With num_steps >= 0 the last TDS is followed by a final DS that lasts
// forever (the robot stands); final_double_support only moves end_time().
//
// Fixed (the paper's): step i lifts off at initial_double_support + i * step_period() and lands
// single_support later; feet alternate from first_swing. Phase boundaries are half-open
// [t_start, t_end); a time within kTimeEpsilon below a boundary counts as past it, so a simulation
// clock that accumulates rounding errors never produces a phase of a few nanoseconds.
//
// Re-timable (GaitConfig::adaptive): the future of the plan is a StepPlan that replan() replaces
// at any tick, within GaitLimits: in single support the current step's landing time, in double
// support the next lift-off (or none: the robot stands) and which foot swings, and for the steps
// after that their single and double support durations (docs/walk.md, "Re-timable gait"). The
// plan keeps the times of the last kHistory steps; at() and the step times are valid from the
// oldest of them on (any time for a plan that was never re-timed).
#pragma once

#include <array>
#include <limits>

namespace poise::walk {

inline constexpr double kTimeEpsilon = 1e-9;  // s

enum class Foot { kLeft, kRight };

inline Foot other(Foot foot) {
  return foot == Foot::kLeft ? Foot::kRight : Foot::kLeft;
}
const char* to_string(Foot foot);

// Bounds of a re-timed plan (used only with GaitConfig::adaptive).
struct GaitLimits {
  double min_single_support = 0.3;  // s
  double max_single_support = 0.9;  // s
  double min_double_support = 0.1;  // s, between a landing and the next lift-off
};

// Defaults from the authors' HRP-2 walking MPC (docs/walk.md): one step = 0.7 s SS + 0.1 s TDS.
struct GaitConfig {
  double initial_double_support = 0.3;       // s, the robot starts standing on both feet
  double single_support = 0.7;               // s, > 0
  double transitional_double_support = 0.1;  // s, >= 0
  Foot first_swing = Foot::kLeft;            // right support first
  int num_steps = -1;                        // -1: walk forever
  double final_double_support = 0.0;         // s, after the last step (num_steps >= 0)
  bool adaptive = false;                     // replan() allowed, within `limits`
  GaitLimits limits;
};

// What the timeline says at one time.
struct Phase {
  enum class Kind { kInitialDouble, kSingle, kTransitionalDouble, kFinalDouble };
  Kind kind = Kind::kInitialDouble;
  bool double_support = true;  // initial DS, TDS or final DS
  // SS: the stance foot. TDS and final DS: the foot that landed last (the new support).
  // Initial DS: the stance foot of the first step, other(swing_foot(0)).
  Foot support = Foot::kRight;
  Foot swing = Foot::kLeft;           // SS: the swinging foot; otherwise the next step's swing foot
  int step_index = 0;                 // number of steps started (lifted off) so far
  double t_start = 0.0, t_end = 0.0;  // of this phase; t_end = +inf when no lift-off is planned
  double time_to_landing = 0.0;       // SS: remaining swing time; otherwise 0
};

// The future of a re-timable plan, decided at one time `now`.
struct StepPlan {
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  // In single support: the landing time of the current step. In double support: the lift-off
  // time of the next step, kNever to stand.
  double next_event = 0.0;
  Foot next_swing = Foot::kLeft;  // double support only: the foot that lifts off next
  // Single support of every later step; double support after every later landing (after the
  // current step's landing too, when in single support), kNever: stand after the next landing.
  double single_support = 0.7;
  double double_support = 0.1;
};

class GaitTimeline {
 public:
  static constexpr int kHistory = 4;  // steps before the current one whose times are kept

  // Throws std::invalid_argument naming the GaitConfig field for negative or non-finite
  // durations, single_support <= 0, num_steps < -1 or (adaptive) limits that are inverted or
  // exclude the nominal durations.
  explicit GaitTimeline(const GaitConfig& config);

  // Throws std::invalid_argument for t < 0 or non-finite t, std::out_of_range for a time older
  // than the kept history.
  Phase at(double t) const;

  const GaitConfig& config() const { return config_; }
  double step_period() const {
    return config_.single_support + config_.transitional_double_support;
  }
  bool walks_forever() const { return config_.num_steps < 0; }
  bool has_step(int step) const;  // 0 <= step < num_steps (or any step >= 0 when forever)
  // Times of a step (+inf when the plan stands before it); std::out_of_range before the history.
  double lift_off_time(int step) const;
  double landing_time(int step) const;
  Foot swing_foot(int step) const;
  Foot stance_foot(int step) const { return other(swing_foot(step)); }
  // Number of steps whose landing time is <= t (up to kTimeEpsilon).
  int steps_landed(double t) const;
  // End of the last TDS plus final_double_support; +inf when walking forever.
  double end_time() const;

  // --- re-timing (GaitConfig::adaptive) ---
  // The plan's future as seen at `now` (what replan() would have to be given to keep it).
  StepPlan plan_at(double now) const;
  // Replaces the future from `now` on. Throws std::logic_error when not adaptive, and
  // std::invalid_argument naming the StepPlan field when the plan leaves GaitLimits, moves an
  // event into the past (next_event < now - kTimeEpsilon) or changes a step that has landed.
  void replan(double now, const StepPlan& plan);
  // Number of replan() calls that changed the plan (diagnostics).
  long replans() const { return replans_; }

 private:
  struct StepTimes {
    double lift_off = 0.0, landing = 0.0;
    Foot swing = Foot::kLeft;
  };
  // Steps >= anchor_ follow: anchor_ lifts off at anchor_lift_off_ (+inf: never), lands
  // anchor_single_ later; step i > anchor_ lifts off at cadence_origin_ + (i - anchor_) *
  // cadence period and lands cadence_single_ later. Feet alternate from anchor_swing_.
  StepTimes times(int step) const;
  int last_started(double t) const;  // the latest step with lift_off <= t, -1 if none

  GaitConfig config_;
  int anchor_ = 0;
  double anchor_lift_off_ = 0.0, anchor_single_ = 0.0;
  double cadence_origin_ = 0.0, cadence_single_ = 0.0, cadence_double_ = 0.0;
  bool stand_after_anchor_ = false;  // no step after the anchor
  Foot anchor_swing_ = Foot::kLeft;
  std::array<StepTimes, kHistory> history_{};  // steps anchor_ - kHistory .. anchor_ - 1
  long replans_ = 0;
};

}  // namespace poise::walk
