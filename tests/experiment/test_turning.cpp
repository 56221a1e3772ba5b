// Walking anywhere with the default controller (turning, the walk task): the turning scenarios
// run through the real controller and simulator in both modes, judged on their ticks and
// summaries against the bounds of the scenarios' headers; docs/wbc.md "Turning" gives the
// measured times.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "poise/experiment/closed_loop.hpp"
#include "poise/experiment/runner.hpp"
#include "poise/scenario/scenario.hpp"
#include "scenario_runs.hpp"

namespace poise::experiment {
namespace {

using scenario::SimulationMode;

using testing::describe;

const RunResult& run_named(const std::string& name, SimulationMode mode) {
  return testing::cached_run(name, mode);
}

double wrap(double a) {
  return std::atan2(std::sin(a), std::cos(a));
}

// The way the feet face: the bisector of the two soles' yaws (the torso follows it).
double feet_heading(const TickSample& t) {
  return std::atan2(std::sin(t.left_sole_yaw) + std::sin(t.right_sole_yaw),
                    std::cos(t.left_sole_yaw) + std::cos(t.right_sole_yaw));
}

class Turning : public ::testing::TestWithParam<SimulationMode> {};

// A target 2 m straight behind: the robot turns round and walks there, facing it on arrival.
TEST_P(Turning, ATargetBehindIsReachedFacingIt) {
  const RunResult r = run_named("turn_around", GetParam());
  const Summary& s = r.summary;
  ASSERT_FALSE(s.fell) << describe(s);
  ASSERT_EQ(s.targets.size(), 1u);
  ASSERT_TRUE(s.targets[0].reached_time.has_value()) << describe(s);
  EXPECT_LE(*s.targets[0].reached_time, 10.0) << describe(s);
  // On arrival the torso faces the way to the target: its bearing from where the robot started,
  // within 0.3 rad (the figure; 0.15 rad measured in both modes). The heading aims
  // the right shoulder at the target, up to turning.aim_offset = 0.5 rad off the direction from
  // the CoM, and the torso turns ahead of the feet's bisector, which lags by about 0.1 rad more.
  // Not the direction from the CoM on arrival: a right hand's target at arm's length lies to
  // the right of that whichever way the body turned.
  const double arrival = *s.targets[0].reached_time;
  const Eigen::Vector2d d = s.targets[0].position_world.head<2>() - s.com_initial_world.head<2>();
  const double bearing = std::atan2(d.y(), d.x());
  for (const TickSample& t : r.ticks) {
    if (t.t + 1e-9 < arrival)
      continue;
    EXPECT_LT(std::abs(wrap(t.torso_yaw - bearing)), 0.3) << "at " << t.t << " s; " << describe(s);
    EXPECT_LT(std::abs(wrap(feet_heading(t) - bearing)), 0.45)
        << "at " << t.t << " s; " << describe(s);
    break;
  }
  // Then it stops and stands with the hand on the target: a hand at its target neither turns
  // nor walks the robot on (before, the shoulder was still beyond turning.distance of the low
  // target and it stepped on for 2.5 s, the hand 7 cm off the target it had reached). Stopping
  // takes the step in the air and at most one more, which the CoM's sway may need; the hand,
  // reached at arm's length, is carried up to 5 cm off in them and comes back (walking on from
  // there circled the target for 8 s in the ideal simulation).
  int after = 0;
  for (const Footstep& f : s.footsteps)
    after += f.t > arrival ? 1 : 0;
  EXPECT_LE(after, 2) << describe(s);
  ASSERT_TRUE(s.final_hand_error.has_value());
  EXPECT_LT(*s.final_hand_error, 0.02) << describe(s);
  // It turned: the feet's heading changed by more than pi/2 from the start.
  EXPECT_GT(std::abs(wrap(feet_heading(r.ticks.back()) - feet_heading(r.ticks.front()))),
            0.5 * std::numbers::pi);
}

// A high target ahead and to the right after a walk (two of a soak's targets, seed 4): the
// turning ends 0.4 m from the shoulder with the shoulder looking at the target. With the turn
// held to 0.2 rad off the direction from the CoM the target stayed in front of the CoM, across
// the body from the right shoulder; the arm stopped at its limits (shoulder roll 0.17 rad,
// elbow straight, wrist pitch 1.05 rad) and the hand stayed 6-10 cm short for 7 s.
TEST_P(Turning, AHighTargetAfterAWalkIsReachedByTheShoulderFacingIt) {
  scenario::Scenario sc = testing::scenario_named("turn_around");
  sc.name = "high_after_walk";
  sc.duration = 16.7;
  sc.hand_target->waypoints = {{0.0, Eigen::Vector3d(-1.319, -1.202, 0.709)},
                               {9.0, Eigen::Vector3d(0.220, -2.253, 0.993)}};
  RunOptions options;
  options.simulation = GetParam();
  const Summary s = run(sc, options).summary;
  ASSERT_FALSE(s.fell) << describe(s);
  ASSERT_EQ(s.targets.size(), 2u);
  EXPECT_TRUE(s.targets[0].reached_time.has_value()) << describe(s);
  ASSERT_TRUE(s.targets[1].reached_time.has_value()) << describe(s);
  EXPECT_LE(*s.targets[1].reached_time, 9.0 + 7.0) << describe(s);
}

// A target 3 m to the left: the robot turns to face it and walks there.
TEST_P(Turning, ATargetToTheSideIsReached) {
  const RunResult r = run_named("sideways", GetParam());
  const Summary& s = r.summary;
  ASSERT_FALSE(s.fell) << describe(s);
  ASSERT_TRUE(s.targets.at(0).reached_time.has_value()) << describe(s);
  EXPECT_LE(*s.targets[0].reached_time, 10.0) << describe(s);
  EXPECT_GT(feet_heading(r.ticks.back()), 1.0) << "the robot should face +y, roughly";
}

// A target 3 m ahead, walked to with walk_velocity's approach_speed.
TEST_P(Turning, AFarTargetAheadIsReached) {
  const Summary s = run_named("far", GetParam()).summary;
  ASSERT_FALSE(s.fell) << describe(s);
  ASSERT_TRUE(s.targets.at(0).reached_time.has_value()) << describe(s);
  EXPECT_LE(*s.targets[0].reached_time, 8.0) << describe(s);
}

// The corners of a 2 m square around the start, one every 10 s. In physics the robot stops at
// the third corner; without StepTimingConfig::commit_time the lift-off towards the fourth was
// then postponed by 0.1 s every 0.1 s for ever (its margin along dips below required_margin in
// the last tick before each planned lift-off).
TEST_P(Turning, TheCornersOfASquareAreEachReached) {
  const Summary s = run_named("square", GetParam()).summary;
  ASSERT_FALSE(s.fell) << describe(s);
  ASSERT_EQ(s.targets.size(), 4u);
  for (const TargetResult& t : s.targets) {
    ASSERT_TRUE(t.reached_time.has_value()) << describe(s);
    EXPECT_LE(*t.reached_time - t.t, 8.0) << describe(s);
  }
}

// 0.3 m/s forward at 0.3 rad/s for 20 s, then a stop: the CoM velocity in the feet's frame and
// their yaw rate follow the command in steady state (5-20 s), and the robot comes to stand.
TEST_P(Turning, AVelocityCommandIsFollowedAndAStopStands) {
  const RunResult r = run_named("velocity", GetParam());
  const Summary& s = r.summary;
  ASSERT_FALSE(s.fell) << describe(s);
  double forward = 0.0, lateral = 0.0, turned = 0.0, previous = 0.0, t0 = -1.0, t1 = 0.0;
  int n = 0;
  for (const TickSample& t : r.ticks) {
    const double h = feet_heading(t);
    if (t.t >= 5.0 && t.t <= 20.0) {
      if (t0 < 0.0) {
        t0 = t.t;
      } else {
        turned += wrap(h - previous);
      }
      t1 = t.t;
      const Eigen::Vector2d v = t.com_velocity_world.head<2>();
      forward += std::cos(h) * v.x() + std::sin(h) * v.y();
      lateral += -std::sin(h) * v.x() + std::cos(h) * v.y();
      ++n;
    }
    previous = h;
  }
  ASSERT_GT(n, 1000);
  EXPECT_NEAR(forward / n, 0.3, 0.05) << "m/s, mean forward CoM velocity";
  EXPECT_NEAR(lateral / n, 0.0, 0.06) << "m/s, mean lateral CoM velocity";
  EXPECT_NEAR(turned / (t1 - t0), 0.3, 0.05) << "rad/s, mean yaw rate of the feet";
  // After the stop at 20 s: standing still (no step lands) from 22 s on, and the CoM at rest.
  double last_landing = 0.0;
  for (const Footstep& f : s.footsteps)
    last_landing = std::max(last_landing, f.t);
  EXPECT_LE(last_landing, 22.0) << describe(s);
  EXPECT_LT(r.ticks.back().com_velocity_world.head<2>().norm(), 0.05);
}

// The joint disturbance estimate learns torque errors, not what a held sole's contact does to the
// joints of its leg: over the 26 s of walking and standing it stays small. Integrated in stance
// too (hold_in_contact off), the ankles' estimates grew to 2.3 rad/s² here, and reached the
// 10 rad/s² clip after 48 s of a soak, so that each swing began with a wrong ankle torque
// (docs/wbc.md, "Joint disturbance estimate").
TEST_P(Turning, TheJointDisturbanceEstimateDoesNotWindUpOverAWalk) {
  if (GetParam() != SimulationMode::kPhysics) {
    GTEST_SKIP() << "physics only: in the ideal simulation the held soles' velocity corrections "
                    "feed the estimate too, held or not (docs/wbc.md)";
  }
  const RunResult r = run_named("velocity", GetParam());
  double largest = 0.0;
  for (const TickSample& t : r.ticks)
    largest = std::max(largest, t.joint_disturbance_max);
  EXPECT_GT(largest, 0.0) << "the estimate is on";
  EXPECT_LT(largest, 1.0) << "rad/s², largest |d̂_j| of the run";
}

INSTANTIATE_TEST_SUITE_P(Physics, Turning, ::testing::Values(SimulationMode::kPhysics));
INSTANTIATE_TEST_SUITE_P(Ideal, Turning, ::testing::Values(SimulationMode::kIdeal));

}  // namespace
}  // namespace poise::experiment
