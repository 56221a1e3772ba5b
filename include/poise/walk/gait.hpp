// Gait timeline: which foot supports the robot at any time, and when each step lifts off and lands.
//
// Sequence: initial double support (DS), then per step a single support (SS, the swing foot in the
// air) followed by a transitional double support (TDS, both feet on the ground, the CoP moving onto
// the foot that just landed). Feet alternate, starting with GaitConfig::first_swing. With
// num_steps >= 0 the last TDS is followed by a final DS that lasts forever (the robot stands);
// final_double_support only moves end_time(), the time the plan is considered finished.
//
// Step i (0-based) lifts off at lift_off_time(i) = initial_double_support + i * step_period() and
// lands at landing_time(i) = lift_off_time(i) + single_support. Phase boundaries are half-open
// [t_start, t_end); a time within kTimeEpsilon below a boundary counts as past it, so a simulation
// clock that accumulates rounding errors never produces a phase of a few nanoseconds.
#pragma once

namespace poise::walk {

inline constexpr double kTimeEpsilon = 1e-9;  // s

enum class Foot { kLeft, kRight };

inline Foot other(Foot foot) {
  return foot == Foot::kLeft ? Foot::kRight : Foot::kLeft;
}
const char* to_string(Foot foot);

// Defaults from the authors' HRP-2 walking MPC (docs/walk.md): one step = 0.7 s SS + 0.1 s TDS.
struct GaitConfig {
  double initial_double_support = 0.3;       // s, the robot starts standing on both feet
  double single_support = 0.7;               // s, > 0
  double transitional_double_support = 0.1;  // s, >= 0
  Foot first_swing = Foot::kLeft;            // right support first
  int num_steps = -1;                        // -1: walk forever
  double final_double_support = 0.0;         // s, after the last step (num_steps >= 0)
};

// What the timeline says at one time.
struct Phase {
  enum class Kind { kInitialDouble, kSingle, kTransitionalDouble, kFinalDouble };
  Kind kind = Kind::kInitialDouble;
  bool double_support = true;  // initial DS, TDS or final DS
  // SS: the stance foot. TDS and final DS: the foot that landed last (the new support).
  // Initial DS: the stance foot of the first step, other(first_swing).
  Foot support = Foot::kRight;
  Foot swing = Foot::kLeft;           // SS: the swinging foot; otherwise the next step's swing foot
  int step_index = 0;                 // number of steps started (lifted off) so far
  double t_start = 0.0, t_end = 0.0;  // of this phase; t_end = +inf for the final DS
  double time_to_landing = 0.0;       // SS: remaining swing time; otherwise 0
};

class GaitTimeline {
 public:
  // Throws std::invalid_argument naming the GaitConfig field for negative or non-finite
  // durations, single_support <= 0 or num_steps < -1.
  explicit GaitTimeline(const GaitConfig& config);

  // Throws std::invalid_argument for t < 0 or non-finite t.
  Phase at(double t) const;

  const GaitConfig& config() const { return config_; }
  double step_period() const {
    return config_.single_support + config_.transitional_double_support;
  }
  bool walks_forever() const { return config_.num_steps < 0; }
  bool has_step(int step) const;  // 0 <= step < num_steps (or any step >= 0 when forever)
  double lift_off_time(int step) const;
  double landing_time(int step) const;
  Foot swing_foot(int step) const;  // first_swing for even steps, the other foot for odd ones
  Foot stance_foot(int step) const { return other(swing_foot(step)); }
  // Number of steps whose landing time is <= t (up to kTimeEpsilon).
  int steps_landed(double t) const;
  // End of the last TDS plus final_double_support; +inf when walking forever.
  double end_time() const;

 private:
  GaitConfig config_;
};

}  // namespace poise::walk
