// Summary metrics on synthetic logs, checked against closed-form expectations.
#include "poise/experiment/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace poise::experiment {
namespace {

constexpr double kDt = 0.005;  // s, the control period of the synthetic logs

scenario::Scenario two_waypoint_scenario() {
  scenario::Scenario s;
  s.name = "synthetic";
  s.duration = 6.0;
  scenario::HandTarget target;
  target.waypoints = {{0.0, Eigen::Vector3d(1.0, 0.0, 0.8)}, {3.0, Eigen::Vector3d(1.2, 0.0, 0.8)}};
  s.hand_target = target;
  return s;
}

// The hand moves along x at `speed` from x = 0 and stops at x = 1 (the first target).
std::vector<TickSample> hand_ramp_log(double speed, double duration) {
  std::vector<TickSample> ticks;
  for (int i = 0; i * kDt <= duration + 1e-12; ++i) {
    TickSample tick;
    tick.t = i * kDt;
    tick.hand_world = Eigen::Vector3d(std::min(1.0, speed * tick.t), 0.0, 0.8);
    tick.waypoint = tick.t >= 3.0 ? 1 : 0;
    tick.left_sole_world = Eigen::Vector3d(0.0, 0.095, 0.0);
    tick.right_sole_world = Eigen::Vector3d(0.0, -0.095, 0.0);
    ticks.push_back(tick);
  }
  return ticks;
}

TEST(Percentile, MatchesLinearInterpolationBetweenRanks) {
  EXPECT_DOUBLE_EQ(percentile({4.0, 1.0, 3.0, 2.0}, 50.0), 2.5);
  // rank = 0.99 * 3 = 2.97 -> 3 + 0.97 * (4 - 3)
  EXPECT_NEAR(percentile({4.0, 1.0, 3.0, 2.0}, 99.0), 3.97, 1e-12);
  EXPECT_DOUBLE_EQ(percentile({4.0, 1.0, 3.0, 2.0}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile({4.0, 1.0, 3.0, 2.0}, 100.0), 4.0);
  EXPECT_DOUBLE_EQ(percentile({7.0}, 99.0), 7.0);
  std::vector<double> one_to_101;
  for (int i = 1; i <= 101; ++i)
    one_to_101.push_back(i);
  EXPECT_DOUBLE_EQ(percentile(one_to_101, 99.0), 100.0);  // rank 99 exactly
  EXPECT_DOUBLE_EQ(percentile(one_to_101, 50.0), 51.0);
  EXPECT_THROW(percentile({}, 50.0), std::invalid_argument);
  EXPECT_THROW(percentile({1.0}, 101.0), std::invalid_argument);
  EXPECT_THROW(percentile({1.0}, std::nan("")), std::invalid_argument);
}

TEST(TargetResults, ReachedTimeIsTheFirstTickWithinTolerance) {
  const double speed = 0.37;  // m/s
  const auto ticks = hand_ramp_log(speed, 6.0);
  const auto results = target_results(ticks, *two_waypoint_scenario().hand_target);
  ASSERT_EQ(results.size(), 2u);
  // |1 - speed t| <= 0.03  <=>  t >= (1 - 0.03) / speed
  const double t_reach = (1.0 - kReachTolerance) / speed;
  ASSERT_TRUE(results[0].reached_time.has_value());
  EXPECT_GE(*results[0].reached_time, t_reach - 1e-12);
  EXPECT_LT(*results[0].reached_time, t_reach + kDt);
  EXPECT_NEAR(results[0].min_error, 0.0, 1e-12);  // stops exactly on it
  // The hand stays at x = 1 while the target is at x = 1.2: never reached, 0.2 m away.
  EXPECT_FALSE(results[1].reached_time.has_value());
  EXPECT_NEAR(results[1].min_error, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(results[1].t, 3.0);
}

TEST(TargetResults, ErrorsAreOnlyCountedWhileTheWaypointIsActive) {
  // The hand passes through the second target's position before that target is active.
  scenario::HandTarget target;
  target.waypoints = {{0.0, Eigen::Vector3d(2.0, 0.0, 0.8)}, {5.0, Eigen::Vector3d(0.5, 0.0, 0.8)}};
  const auto ticks = hand_ramp_log(0.5, 6.0);  // reaches x = 0.5 at 1 s, stops at x = 1 at 2 s
  const auto results = target_results(ticks, target);
  EXPECT_FALSE(results[0].reached_time.has_value());
  EXPECT_NEAR(results[0].min_error, 1.0, 1e-12);
  EXPECT_FALSE(results[1].reached_time.has_value());
  EXPECT_NEAR(results[1].min_error, 0.5, 1e-12);
}

TEST(TargetResults, AWaypointAfterTheEndHasNoError) {
  scenario::HandTarget target;
  target.waypoints = {{0.0, Eigen::Vector3d(1.0, 0.0, 0.8)}, {9.0, Eigen::Vector3d(1.0, 0.0, 0.8)}};
  const auto results = target_results(hand_ramp_log(1.0, 2.0), target);
  EXPECT_TRUE(std::isinf(results[1].min_error));
  scenario::Scenario s = two_waypoint_scenario();
  s.hand_target = target;
  const Summary summary = summarize(hand_ramp_log(1.0, 2.0), s, scenario::SimulationMode::kIdeal,
                                    {}, {}, Eigen::Vector2d(0.1, 0.05));
  EXPECT_TRUE(to_json(summary)["targets"][1]["min_error"].is_null());
}

// Alternating steps: double support 0.3 s, then per step 0.7 s single support + 0.1 s double
// support, the swing foot landing 0.1 m further ahead each time.
std::vector<TickSample> walking_log(int num_steps) {
  const double first_ds = 0.3, single = 0.7, step = 0.8;
  std::vector<TickSample> ticks;
  const double duration = first_ds + num_steps * step + 0.5;
  Eigen::Vector3d left(0.0, 0.095, 0.0), right(0.0, -0.095, 0.0);
  for (int i = 0; i * kDt <= duration; ++i) {
    TickSample tick;
    tick.t = i * kDt;
    const double walking = tick.t - first_ds;
    const int step_index = walking < 0.0 ? -1 : static_cast<int>(std::floor(walking / step));
    const bool in_swing =
        step_index >= 0 && step_index < num_steps && walking - step_index * step < single;
    const bool left_swings = step_index % 2 == 0;  // the first step is taken with the left foot
    tick.left_held = !(in_swing && left_swings);
    tick.right_held = !(in_swing && !left_swings);
    // The swing foot is already at its landing point (only touchdown matters here).
    if (in_swing && left_swings)
      left.x() = 0.1 * (step_index + 1);
    if (in_swing && !left_swings)
      right.x() = 0.1 * (step_index + 1);
    tick.left_sole_world = left;
    tick.right_sole_world = right;
    tick.com_world = Eigen::Vector3d(0.5 * (left.x() + right.x()), 0.0, 0.8);
    ticks.push_back(tick);
  }
  return ticks;
}

TEST(Footsteps, EveryTouchdownIsOneStep) {
  const auto ticks = walking_log(5);
  const auto steps = detect_footsteps(ticks);
  ASSERT_EQ(steps.size(), 5u);
  for (std::size_t j = 0; j < steps.size(); ++j) {
    EXPECT_EQ(steps[j].foot, j % 2 == 0 ? walk::Foot::kLeft : walk::Foot::kRight) << j;
    EXPECT_NEAR(steps[j].position_world.x(), 0.1 * (j + 1), 1e-12) << j;
    const double touchdown = 0.3 + j * 0.8 + 0.7;
    EXPECT_NEAR(steps[j].t, touchdown, kDt + 1e-9) << j;
  }
  EXPECT_TRUE(detect_footsteps(walking_log(0)).empty());
}

TEST(Support, ConvexHullOfTheHeldSoles) {
  const Eigen::Vector2d half(0.1086, 0.069);
  TickSample tick;
  tick.left_sole_world = Eigen::Vector3d(0.0, 0.095, 0.0);
  tick.right_sole_world = Eigen::Vector3d(0.0, -0.095, 0.0);
  EXPECT_TRUE(inside_support({0.0, 0.0}, tick, half));       // between the feet
  EXPECT_TRUE(inside_support({0.1086, 0.164}, tick, half));  // a corner
  EXPECT_FALSE(inside_support({0.0, 0.165}, tick, half));    // beyond the left foot
  EXPECT_FALSE(inside_support({0.11, 0.0}, tick, half));     // ahead of both
  // Left foot 0.2 m ahead: the hull's diagonal edge passes through the middle.
  tick.left_sole_world.x() = 0.2;
  // The hull edge from the right foot's front-right corner (0.1086, -0.164) to the left foot's
  // front-right corner (0.3086, 0.026) crosses y = 0 at x = 0.1086 + 0.2 * 0.164 / 0.19.
  const double x_edge = 0.1086 + 0.2 * 0.164 / 0.19;
  EXPECT_TRUE(inside_support({x_edge - 1e-6, 0.0}, tick, half));
  EXPECT_FALSE(inside_support({x_edge + 1e-6, 0.0}, tick, half));
  // Single support on the left foot only.
  tick.left_sole_world.x() = 0.0;
  tick.right_held = false;
  EXPECT_FALSE(inside_support({0.0, 0.0}, tick, half));
  EXPECT_TRUE(inside_support({0.1, 0.095}, tick, half));
  // Turned by 90 degrees, the long side lies along y.
  tick.left_sole_yaw = M_PI / 2.0;
  EXPECT_FALSE(inside_support({0.1, 0.095}, tick, half));
  EXPECT_TRUE(inside_support({0.06, 0.095 + 0.1}, tick, half));
  tick.left_held = false;
  EXPECT_FALSE(inside_support({0.0, 0.095}, tick, half));
  // Both feet count for inside_feet whether held or not.
  tick.left_sole_yaw = 0.0;
  EXPECT_TRUE(inside_feet({0.0, 0.0}, tick, half));
  EXPECT_FALSE(inside_feet({0.0, 0.17}, tick, half));
}

TEST(HandRecovery, TimeBackWithinToleranceAfterEachPush) {
  // The hand holds the first target (x = 1) from 2 s on; pushes at 2.5 s and 2.6 s throw it
  // 0.1 m off, it comes back linearly over 1 s. A third push at 3.5 s, after the target moved.
  const auto scenario = two_waypoint_scenario();
  auto ticks = hand_ramp_log(0.5, 6.0);
  for (auto& tick : ticks) {
    if (tick.t >= 2.5 - 1e-9 && tick.t < 3.5)
      tick.hand_world.y() = 0.1 * std::max(0.0, 1.0 - (tick.t - 2.5));
  }
  std::vector<PushRecord> pushes = {
      {2.5, 2.5, Eigen::Vector3d(0, 15, 0), "torso", std::nullopt, std::nullopt},
      {3.5, 3.5, Eigen::Vector3d(0, 15, 0), "torso", std::nullopt, std::nullopt},
      {9.0, -1.0, Eigen::Vector3d(0, 15, 0), "torso", std::nullopt, std::nullopt}};
  hand_recovery(ticks, *scenario.hand_target, pushes);
  // Error 0.1 (1 - (t - 2.5)) <= 0.03 from t = 3.2 s: but the target moves at 3 s first.
  EXPECT_NEAR(*pushes[0].hand_error_at_push, 0.1, 1e-9);
  EXPECT_FALSE(pushes[0].hand_back_time.has_value());
  // Target 2 (x = 1.2) is 0.2 m away and never reached.
  EXPECT_NEAR(*pushes[1].hand_error_at_push, 0.2, 1e-9);
  EXPECT_FALSE(pushes[1].hand_back_time.has_value());
  EXPECT_FALSE(pushes[2].hand_error_at_push.has_value());  // never applied

  // Without the target change the hand is back at 3.2 s; a push that does not move it: at once.
  scenario::HandTarget still;
  still.waypoints = {{0.0, Eigen::Vector3d(1.0, 0.0, 0.8)}};
  for (auto& tick : ticks)
    tick.waypoint = 0;
  pushes = {{2.5, 2.5, Eigen::Vector3d(0, 15, 0), "torso", std::nullopt, std::nullopt},
            {4.0, 4.0, Eigen::Vector3d(0, 15, 0), "torso", std::nullopt, std::nullopt}};
  hand_recovery(ticks, still, pushes);
  ASSERT_TRUE(pushes[0].hand_back_time.has_value());
  EXPECT_NEAR(*pushes[0].hand_back_time, 3.2, kDt + 1e-9);
  EXPECT_GE(*pushes[0].hand_back_time, 3.2 - 1e-9);
  ASSERT_TRUE(pushes[1].hand_back_time.has_value());
  EXPECT_DOUBLE_EQ(*pushes[1].hand_back_time, 4.0);
}

// The step timer's recovery after a push: from the push, the first tick of a stretch of
// kRecoveredHold with a nominal, capturable plan (margin >= 0, no recovery reach), and the
// touchdowns after the push up to it. A shorter stretch (a lift-off's brief margin) is not the
// end; with no timer (NaN margins, the fixed gait) nothing is said.
TEST(StepRecovery, TouchdownsUntilTheTimerIsNominalAgain) {
  std::vector<TickSample> ticks;
  for (int k = 0; k <= 1000; ++k) {
    TickSample tick;
    tick.t = k * kDt;
    const double t = tick.t;
    // Push at 1 s: no capturable plan until 1.4 s, a nominal one for 0.1 s, the recovery
    // reach until 1.9 s, then nominal for good. A second push at 3 s costs nothing.
    tick.timing_margin = (t >= 1.0 - 1e-9 && t < 1.4 - 1e-9) ? -0.05 : 0.01;
    tick.recovery_reach = t >= 1.5 - 1e-9 && t < 1.9 - 1e-9;
    ticks.push_back(tick);
  }
  const auto step = [](double t) {
    Footstep f;
    f.t = t;
    return f;
  };
  const std::vector<Footstep> footsteps = {step(0.8), step(1.2), step(1.7),
                                           step(1.9), step(2.6), step(3.4)};
  std::vector<PushRecord> pushes(3);
  pushes[0].t = pushes[0].applied_t = 1.0;
  pushes[1].t = pushes[1].applied_t = 3.0;
  pushes[2].t = 9.0;
  pushes[2].applied_t = -1.0;  // never applied
  step_recovery(ticks, footsteps, pushes);
  ASSERT_TRUE(pushes[0].recovered_time.has_value());
  EXPECT_NEAR(*pushes[0].recovered_time, 1.9, 1e-9);
  EXPECT_EQ(pushes[0].recovery_steps, 3);  // 1.2, 1.7 and 1.9 s; not the one before the push
  ASSERT_TRUE(pushes[1].recovered_time.has_value());
  EXPECT_NEAR(*pushes[1].recovered_time, 3.0, 1e-9);
  EXPECT_EQ(pushes[1].recovery_steps, 0);
  EXPECT_FALSE(pushes[2].recovered_time.has_value());

  // Never nominal for kRecoveredHold after the push (a fall): no recovery.
  std::vector<TickSample> falling(ticks.begin(), ticks.begin() + 290);
  step_recovery(falling, footsteps, pushes);
  EXPECT_FALSE(pushes[0].recovered_time.has_value());
  EXPECT_EQ(pushes[0].recovery_steps, 0);

  // The fixed gait: no margin at any tick.
  for (TickSample& tick : ticks)
    tick.timing_margin = std::numeric_limits<double>::quiet_NaN();
  step_recovery(ticks, footsteps, pushes);
  EXPECT_FALSE(pushes[0].recovered_time.has_value());
  EXPECT_FALSE(pushes[1].recovered_time.has_value());
}

TEST(Summary, CombinesTimingProblemSizeAndCom) {
  auto ticks = walking_log(3);
  const int n = static_cast<int>(ticks.size());
  for (int i = 0; i < n; ++i) {
    ticks[i].solve_ms = 1.0 + (i == 10 ? 19.0 : 0.0);  // one 20 ms peak
    ticks[i].tick_ms = ticks[i].solve_ms + 0.5;
    ticks[i].iterations = i == 10 ? 7 : 1;
    ticks[i].iteration_limit = i == 10;
    ticks[i].variables = 80 + i % 11;
    ticks[i].equalities = 120;
    ticks[i].inequalities = 100 + i % 3;
  }
  scenario::Scenario s;
  s.name = "walk";
  const RunEnd end{true, 2.0, "pelvis below 0.4 m"};
  const std::vector<PushRecord> pushes = {
      {2.5, 2.5, Eigen::Vector3d(0, 15, 0), "torso", std::nullopt, std::nullopt}};
  const Summary summary =
      summarize(ticks, s, scenario::SimulationMode::kPhysics, end, pushes, {0.1086, 0.069});
  EXPECT_EQ(summary.ticks, n);
  EXPECT_EQ(summary.steps, 3);
  EXPECT_NEAR(summary.solver.mean_ms, 1.0 + 19.0 / n, 1e-12);
  EXPECT_DOUBLE_EQ(summary.solver.median_ms, 1.0);
  EXPECT_DOUBLE_EQ(summary.solver.max_ms, 20.0);
  EXPECT_DOUBLE_EQ(summary.tick.max_ms, 20.5);
  EXPECT_NEAR(summary.mean_iterations, 1.0 + 6.0 / n, 1e-12);
  EXPECT_EQ(summary.max_iterations, 7);
  EXPECT_EQ(summary.iteration_limit_ticks, 1);
  EXPECT_EQ(summary.problem.variables_min, 80);
  EXPECT_EQ(summary.problem.variables_max, 90);
  EXPECT_EQ(summary.problem.inequalities_max, 102);
  EXPECT_TRUE(summary.fell);
  EXPECT_EQ(summary.fall_time, 2.0);
  // The CoM ends midway between the last footholds: feet at x = 0.3 and 0.2.
  EXPECT_NEAR(summary.com_displacement, 0.25, 1e-12);
  EXPECT_NEAR(summary.com_max_displacement, 0.25, 1e-12);
  // The synthetic CoM sits between the feet: it never leaves the double support, but in single
  // support (one foot lifted) it is outside.
  ASSERT_TRUE(summary.com_outside_support_time.has_value());
  EXPECT_NEAR(*summary.com_outside_support_time, 0.3, kDt + 1e-9);
  EXPECT_FALSE(summary.com_outside_feet_time.has_value());
  EXPECT_FALSE(summary.final_hand_error.has_value());

  const nlohmann::json json = to_json(summary);
  for (const char* key : {"fell", "fall_time", "steps", "final_hand_error", "targets", "solver",
                          "tick", "problem", "footsteps", "com", "simulation", "scenario", "pushes",
                          "seed", "robot_mass", "nonfinite_torque_ticks", "torque_clamped_ticks"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  for (const char* key :
       {"mean_ms", "median_ms", "p99_ms", "max_ms", "mean_iterations", "max_iterations"}) {
    EXPECT_TRUE(json["solver"].contains(key)) << key;
  }
  for (const char* key : {"variables_min", "variables_max", "equalities", "inequalities"}) {
    EXPECT_TRUE(json["problem"].contains(key)) << key;
  }
  EXPECT_EQ(json["steps"], 3);
  EXPECT_EQ(json["footsteps"].size(), 3u);
  EXPECT_EQ(json["footsteps"][0]["foot"], "left");
  EXPECT_EQ(json["simulation"], "physics");
  EXPECT_TRUE(json["final_hand_error"].is_null());
  EXPECT_DOUBLE_EQ(json["pushes"][0]["impulse"][1].get<double>(), 15.0);
}

TEST(Summary, FinalHandErrorIsAgainstTheLastActiveWaypoint) {
  const auto ticks = hand_ramp_log(0.5, 4.0);  // ends at x = 1, target 2 at x = 1.2
  const Summary summary = summarize(ticks, two_waypoint_scenario(),
                                    scenario::SimulationMode::kIdeal, {}, {}, {0.1, 0.05});
  ASSERT_TRUE(summary.final_hand_error.has_value());
  EXPECT_NEAR(*summary.final_hand_error, 0.2, 1e-12);
  EXPECT_FALSE(summary.fell);
  EXPECT_FALSE(summary.fall_time.has_value());
  EXPECT_TRUE(to_json(summary)["fall_time"].is_null());
  EXPECT_EQ(to_json(summary)["simulation"], "ideal");
}

}  // namespace
}  // namespace poise::experiment

namespace poise::experiment {
namespace {

TEST(Summary, ComLeavingTheFeetIsTimed) {
  auto ticks = walking_log(2);
  for (auto& tick : ticks) {
    if (tick.t >= 1.2)
      tick.com_world.y() = 0.5 * (tick.t - 1.2);  // drifts to the left
  }
  // y = 0.5 (t - 1.2) leaves the left foot's outer edge y = 0.164 at t = 1.2 + 0.328.
  const Summary summary = summarize(ticks, scenario::Scenario{}, scenario::SimulationMode::kIdeal,
                                    {}, {}, {0.1086, 0.069});
  ASSERT_TRUE(summary.com_outside_feet_time.has_value());
  EXPECT_NEAR(*summary.com_outside_feet_time, 1.2 + 0.164 / 0.5, kDt + 1e-9);
}

// A task's results from its own per-tick measurements: waypoints reached (first tick within the
// tolerance while in force), violations, errors.
TEST(TaskResults, FromATrack) {
  std::vector<TickSample> ticks(6);
  TaskTrack track;
  track.name = "left_hand";
  track.type = "site_position";
  track.waypoint_times = {0.0, 0.3};
  track.waypoint_positions = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(2, 0, 0)};
  track.tolerance = 0.05;
  const double errors[6] = {0.5, 0.2, 0.04, 0.3, 0.2, 0.1};
  const double violations[6] = {0.0, 0.002, 0.0, 0.0005, 0.0, 0.0};
  for (int k = 0; k < 6; ++k) {
    ticks[k].t = 0.1 * k;
    TaskSample sample;
    sample.active = true;
    sample.error = errors[k];
    sample.violation = violations[k];
    sample.waypoint = k < 3 ? 0 : 1;
    track.samples.push_back(sample);
  }
  const TaskResult r = task_result(ticks, track);
  EXPECT_EQ(r.active_ticks, 6);
  ASSERT_EQ(r.targets.size(), 2u);
  ASSERT_TRUE(r.targets[0].reached_time.has_value());
  EXPECT_NEAR(*r.targets[0].reached_time, 0.2, 1e-12);
  EXPECT_NEAR(r.targets[0].min_error, 0.04, 1e-12);
  EXPECT_FALSE(r.targets[1].reached_time.has_value());
  EXPECT_NEAR(r.targets[1].min_error, 0.1, 1e-12);
  EXPECT_EQ(r.targets[1].position_world, Eigen::Vector3d(2, 0, 0));
  EXPECT_NEAR(r.max_violation, 0.002, 1e-15);
  ASSERT_TRUE(r.max_violation_time.has_value());
  EXPECT_NEAR(*r.max_violation_time, 0.1, 1e-12);
  ASSERT_TRUE(r.final_error.has_value());
  EXPECT_NEAR(*r.final_error, 0.1, 1e-12);
  EXPECT_NEAR(*r.mean_error, (0.5 + 0.2 + 0.04 + 0.3 + 0.2 + 0.1) / 6, 1e-12);
  // In the summary and its JSON.
  scenario::Scenario sc;
  sc.name = "t";
  const Summary summary =
      summarize(ticks, sc, scenario::SimulationMode::kIdeal, {}, {}, {0.1, 0.05}, {track});
  ASSERT_EQ(summary.tasks.size(), 1u);
  const nlohmann::json json = to_json(summary);
  EXPECT_EQ(json["tasks"][0]["name"], "left_hand");
  EXPECT_EQ(json["tasks"][0]["targets"][1]["reached_time"], nullptr);
  EXPECT_NEAR(json["tasks"][0]["max_violation"].get<double>(), 0.002, 1e-15);
}

}  // namespace
}  // namespace poise::experiment
