// Step timing adaptation and stepping on demand (docs/walk.md, "Step timing").
//
// Every tick, before the whole-body problem is built, StepTimer re-decides the future of the
// preview's re-timable gait plan (GaitConfig::adaptive): in single support the current step's
// landing time, in double support when the next step lifts off (or that it does not: the robot
// stands) and with which foot, and the single/double support durations of the steps after. Each
// candidate is a plan whose events lie on the preview's grid; it is scored with
// Preview::capture_range (O(N), no solve) and the lexicographically best is kept:
//   1. the capturability margin (the DCM offset the plan could still absorb, m, along and across
//      the heading), saturated at required_margin: every plan that keeps that margin is equally
//      good on this level;
//   2. a cost: steps nobody asks for (or standing while something asks to walk), a cadence
//      faster than nominal, moving an event away from the current plan.
// The current plan needs only required_margin to be kept; any other `switch_margin` more, so the
// choice does not chatter. A landing moved earlier must leave the swing cubic's acceleration
// within max_swing_acceleration.
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

#include "poise/walk/gait.hpp"
#include "poise/walk/preview.hpp"

namespace poise::walk {

struct StepTimingConfig {
  // m of DCM offset the chosen plan must still absorb, along and across the heading. Across,
  // every plan's margin dips to a few mm at each lift-off (the DCM must be on its way to the
  // stance foot), so only infeasibility counts there.
  Eigen::Vector2d required_margin{0.02, 0.0};
  double switch_margin = 0.005;  // m more needed to switch to another plan
  // s: a planned lift-off that was already postponed in this double support and is at most this
  // far ahead is kept while its plan is capturable at all (margin >= 0 on both axes), without
  // required_margin. The margin along shrinks in the last instants before a lift-off; holding
  // the full requirement there could postpone the lift-off by one grid interval at every
  // interval, for ever (scenarios/square.yaml in physics: the fourth corner never reached).
  // 0: off.
  double commit_time = 0.1;
  // s: in double support this long while walking is asked for, a plan that walks needs
  // only to be capturable (margin >= 0 on both axes), not required_margin and switch_margin.
  // Standing can keep the required margin where no walking plan does (a wide stance after a
  // push, the weight on one foot); without this the robot stood there for ever. 0: off.
  double stall_time = 0.5;
  double max_swing_acceleration = 30.0;  // m/s², per axis, of the swing cubic after re-timing
  double start_delay = 0.2;      // s from the decision to walk to the lift-off of the first step
  double lift_off_window = 0.6;  // s: lift-off candidates up to this far ahead (double support)
  // Cost weights (level 2 of the choice).
  double unwanted_cost = 1.0;  // standing while walking is asked for, or stepping when it is not
  double fast_cadence_cost = 0.2;  // the shortest steps instead of the nominal ones
  double deviation_cost = 0.5;     // per s an event moves away from the current plan
  // Recovery reach (PreviewConfig::recovery_step_*_range): when no plan within the nominal step
  // bounds meets the margin, the same candidates are scored with the recovery bounds of one
  // axis (along or across the stance foot) or both; this is the cost of each extended axis
  // (level 2). In a swing the reach only grows; it can shrink again in double support.
  bool recovery_reach = true;
  double recovery_cost = 0.3;
};

// What the rest of the controller says this tick.
struct StepTimingInputs {
  bool walk = false;  // something asks for steps (a hand target out of reach, a speed reference)
  // Bounds of c̈₀ (world, per axis) for the evaluation: the CoP now within the current support.
  Eigen::Vector2d acc_lower = Eigen::Vector2d::Constant(-1e9);
  Eigen::Vector2d acc_upper = Eigen::Vector2d::Constant(1e9);
  // Single support: the swing foot now and where it is planned to land (world x, y).
  const SwingState* swing = nullptr;
  Eigen::Vector2d swing_target = Eigen::Vector2d::Zero();
  double heading = 0.0;  // rad, world yaw of the robot's forward direction
  // Nominal cadence of the steps to come (s); <= 0: the gait configuration's.
  double nominal_single = 0.0, nominal_double = 0.0;
};

struct StepTimingDecision {
  StepPlan plan;
  double margin = 0.0;                                    // of the chosen plan, m
  Eigen::Vector2d axis_margin = Eigen::Vector2d::Zero();  // along, across the heading
  double current_margin = 0.0;                            // of the plan before this tick, m
  double cost = 0.0;
  int candidates = 0;  // evaluated
  StepReach reach;     // the step bounds of the chosen plan
  bool changed = false;
};

class StepTimer {
 public:
  // Throws std::invalid_argument naming the StepTimingConfig field for negative values.
  explicit StepTimer(const StepTimingConfig& config = {});

  const StepTimingConfig& config() const { return config_; }

  // Chooses the plan for this tick after `preview.update(t, ...)` with the current plan, and
  // applies it to preview.plan(). When it changed (decision.changed) the caller updates the
  // preview again. No allocation after the first call.
  const StepTimingDecision& choose(double t, Preview& preview, const StepTimingInputs& in);
  const StepTimingDecision& last() const { return decision_; }

  struct Candidate {
    StepPlan plan;
    double margin = 0.0;
    Eigen::Vector2d axis_margin = Eigen::Vector2d::Zero();
    double cost = 0.0;
    bool current = false;
    StepReach reach;  // the step bounds it was scored with
  };
  // The candidates of the last choose(), the current plan first (diagnostics and tests).
  const std::vector<Candidate>& candidates() const { return candidates_; }

 private:
  void evaluate(double t, Preview& preview, const StepTimingInputs& in, const StepPlan& plan,
                const StepPlan& current, bool walking_plan, double extra_cost,
                const StepReach& reach);
  bool swing_feasible(double t, const Phase& phase, double landing, const StepTimingInputs& in,
                      const Preview& preview) const;
  // One choose(): the plan now and what every candidate is built from.
  struct Cadence {
    double single, dbl;
    bool walking;
    double cost;
  };
  struct Round {
    double t;
    Preview& preview;
    const StepTimingInputs& in;
    const Phase& phase;
    const StepPlan& current;
    const GaitLimits& limits;
    double T;  // the preview's interval
    bool current_walks;
    double current_cost;
    double nominal_single;
    std::array<Cadence, 3> cadences;  // nominal, fastest, stand after the next landing
  };
  void generate(const Round& round, const StepReach& reach);
  void generate_landings(const Round& round, const StepReach& reach);
  void generate_lift_offs(const Round& round, const StepReach& reach);
  const Candidate* best_candidate() const;

  StepTimingConfig config_;
  // Lift-offs moved later in the current double support (commit_time); 0 in single support.
  int postponements_ = 0;
  double stalled_since_ = -1.0;  // s: since when in double support with walk asked; < 0: not
  bool stalled_ = false;         // this choose(): for stall_time already
  GaitTimeline scratch_{GaitConfig{}};
  std::vector<Candidate> candidates_;
  StepTimingDecision decision_;
};

}  // namespace poise::walk
