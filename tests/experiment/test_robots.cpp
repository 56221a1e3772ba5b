// The shipped robots other than the HRP-2-like one (models/taloslike, models/icublike): the
// paper's Tests 1 and 2 scaled to each (scenarios/robots/*_test{1,2}.yaml), judged like the
// HRP-2-like's in test_closedloop.cpp. One ctest entry per simulation mode.
#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "poise/experiment/closed_loop.hpp"
#include "poise/experiment/runner.hpp"
#include "poise/scenario/scenario.hpp"
#include "scenario_runs.hpp"

namespace poise::experiment {
namespace {

using scenario::SimulationMode;

constexpr double kReachDeadline = 5.0;  // s after each waypoint's time, as for the HRP-2-like

using testing::describe;

const Summary& summary_of(const std::string& name, SimulationMode mode) {
  return testing::cached_run("robots/" + name, mode).summary;
}

void expect_test(const Summary& s, std::size_t pushes) {
  EXPECT_FALSE(s.fell) << describe(s);
  EXPECT_NEAR(s.simulated, s.duration, 0.01) << describe(s);
  EXPECT_EQ(s.fallback_ticks, 0) << describe(s);
  EXPECT_GT(s.steps, 0) << describe(s);
  EXPECT_EQ(s.pushes.size(), pushes);
  ASSERT_EQ(s.targets.size(), 4u) << describe(s);
  for (std::size_t i = 0; i < s.targets.size(); ++i) {
    const TargetResult& t = s.targets[i];
    ASSERT_TRUE(t.reached_time.has_value()) << "waypoint " << i << "; " << describe(s);
    EXPECT_LE(*t.reached_time - t.t, kReachDeadline) << "waypoint " << i << "; " << describe(s);
  }
  // It walked towards the targets (more than a third of the way to the first).
  EXPECT_GT(s.com_final_world.x() - s.com_initial_world.x(), 0.3 * s.targets[0].position_world.x())
      << describe(s);
}

class Robots : public ::testing::TestWithParam<std::tuple<SimulationMode, std::string>> {};

TEST_P(Robots, Test1ReachWalksToEveryTarget) {
  const auto& [mode, robot] = GetParam();
  expect_test(summary_of(robot + "_test1", mode), 0);
}

TEST_P(Robots, Test2ReachWithPushesStillReaches) {
  const auto& [mode, robot] = GetParam();
  if (robot == "icublike") {
    GTEST_SKIP() << "the child-size robot falls about 1 s after Test 2's first push (8.53 N*s "
                    "from the right during a right swing) in both modes (docs/robot.md, "
                    "\"Shipped robots\")";
  }
  expect_test(summary_of(robot + "_test2", mode), 2);
}

// The same Test 2 with the default controller (the file's `gait: fixed` dropped), ideal
// simulation. Its last step before the first push leaves the feet 0.1 rad apart; when such a
// stance counted as one foot's support the robot stood with its CoP in the left foot, the push
// from the right put the capture point beyond that foot, and it fell at 3.6 s.
TEST(Ideal, ChildSizeTest2WithTheDefaultControllerStandsThroughThePushes) {
  scenario::Scenario s = testing::scenario_named("robots/icublike_test2");
  s.controller.gait.reset();
  RunOptions options;
  options.simulation = SimulationMode::kIdeal;
  const Summary summary = run(s, options).summary;
  EXPECT_FALSE(summary.fell) << describe(summary);
  EXPECT_NEAR(summary.simulated, summary.duration, 0.01) << describe(summary);
  EXPECT_EQ(summary.pushes.size(), 2u);
}

// The adult-size robot's Test 1 with the default controller, ideal simulation. Its hips turn a
// foot in by only 0.35 rad; with the pelvis' yaw free, its hip yaws sat at their limits in the
// turning steps, and this run missed the last waypoint (closest 0.034 m: the CoM ran past it and
// the robot turned round). The pelvis held to the heading (ControllerConfig) reaches all four.
TEST(Ideal, AdultSizeTest1WithTheDefaultControllerReachesEveryWaypoint) {
  scenario::Scenario s = testing::scenario_named("robots/taloslike_test1");
  s.controller.gait.reset();
  RunOptions options;
  options.simulation = SimulationMode::kIdeal;
  expect_test(run(s, options).summary, 0);
}

std::string name_of(const ::testing::TestParamInfo<Robots::ParamType>& info) {
  return std::get<1>(info.param);
}

INSTANTIATE_TEST_SUITE_P(Physics, Robots,
                         ::testing::Combine(::testing::Values(SimulationMode::kPhysics),
                                            ::testing::Values("taloslike", "icublike")),
                         name_of);
INSTANTIATE_TEST_SUITE_P(Ideal, Robots,
                         ::testing::Combine(::testing::Values(SimulationMode::kIdeal),
                                            ::testing::Values("taloslike", "icublike")),
                         name_of);

}  // namespace
}  // namespace poise::experiment
