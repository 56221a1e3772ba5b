// A closed walking loop on the point-mass model alone: the preview, the hls solver and an exact
// integration of the model with the first interval's CoP. Shared by the walking test and the
// `poise_walk_demo` program behind `make walk-plot`.
//
// This is the walk module's own test harness, not a second copy of the simulator's ideal
// integration (sim::Simulator, which the whole-body tests use): the plant here is the very
// point-mass model the preview plans with, and there is no whole body and no wbc::Controller, so
// a failure in it is the preview's or the step timer's and nothing else's.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <vector>

#include "poise/walk/preview.hpp"
#include "poise/walk/step_timing.hpp"

namespace poise::walk::testing {

struct WalkingOptions {
  GaitConfig gait;
  PreviewConfig preview;
  double dt = 0.01;       // control period, s; must divide PreviewConfig::interval
  double duration = 8.3;  // s
  // CoM velocity reference (Herdt et al. 2010), world frame, as a function of time.
  std::function<Eigen::Vector2d(double)> velocity_reference = [](double) {
    return Eigen::Vector2d(0.2, 0.0);
  };
  double push_time = -1.0;  // s; < 0: no push. At this time the CoM velocity jumps by push.
  Eigen::Vector2d push = Eigen::Vector2d::Zero();
  // Objective gains (rows multiplied by the gain) of the authors' walking MPC for HRP-2
  // (docs/walk.md), except the CoM velocity gain:
  // with 0.707 the CoP centring and velocity terms win and the model walks at about half the
  // reference (0.11 m/s for 0.2 m/s); 3.0 gives 0.18 m/s.
  double centering_gain = 12.25;
  double cop_velocity_gain = 0.224;
  double com_velocity_gain = 3.0;
  double swing_jerk_gain = 1e-3;
  double swing_ground_height = 0.0;
  // Step timing adaptation (gait.adaptive is set when true): StepTimer re-times the plan every
  // tick; walking is asked for while the velocity reference is not zero.
  bool adaptive = false;
  StepTimingConfig timing;
  std::function<void(double, const StepTimer&)> on_timing;  // after each choice (diagnostics)
};

struct WalkingSample {
  double t = 0.0;
  Eigen::Vector2d com, com_velocity, cop;
  Phase phase;
  Eigen::Vector3d swing = Eigen::Vector3d::Zero();  // swing foot position (single support)
  double cop_outside = 0.0;        // distance of the CoP outside its support region (0 inside)
  double capture_violation = 0.0;  // |capturability rows| after the solve
  bool solved = true;              // solver status optimal
  int iterations = 0;
  double timing_margin = 0.0;  // adaptive: the chosen plan's DCM margin (m)
};

struct WalkingResult {
  std::vector<WalkingSample> samples;
  std::vector<Footstep> footholds;     // the initial two, then every landing in order
  std::vector<double> landing_errors;  // |swing foot position - planned footstep| at touchdown
  double max_cop_outside = 0.0;
  int failed_solves = 0;
  std::vector<double> lift_offs, landings;  // s, in order
};

WalkingResult run_walking(const WalkingOptions& options);

// Distance of p outside the convex hull of the CoP boxes of the given feet (0 inside).
double distance_outside(const Eigen::Vector2d& p, const std::vector<Footstep>& feet,
                        const Eigen::Vector2d& half_size);

}  // namespace poise::walk::testing
