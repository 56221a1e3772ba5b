// The shipped robots other than the HRP-2-like one (models/taloslike, models/icublike): the
// paper's Tests 1 and 2 scaled to each (scenarios/robots/*_test{1,2}.yaml), with the default
// controller and the paper's, judged like the HRP-2-like's in test_closedloop.cpp. One ctest entry
// per simulation mode.
#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <tuple>
#include <utility>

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

// The child-size robot's Test 2 in the ideal simulation fell at 3.6 s while a stance whose feet
// were 0.1 rad apart (its last step before the push turned) counted as one foot's support: it
// stood with its CoP in the left foot and the push from the right put the capture point beyond
// that foot.
TEST_P(Robots, Test2ReachWithPushesStillReaches) {
  const auto& [mode, robot] = GetParam();
  expect_test(summary_of(robot + "_test2", mode), 2);
}

// The paper's controller on the same files (`gait: fixed`): it walks them too, except the
// child-size robot's Test 2, which it falls in about 1 s after the first push (8.53 N*s from the
// right during a right swing) in both modes: the right foot cannot land under the pushed CoM
// without crossing the legs (docs/robot.md, "Shipped robots").
TEST_P(Robots, ThePapersControllerWalksTheTestsItCan) {
  const auto& [mode, robot] = GetParam();
  for (const auto& [test, pushes] : {std::pair<std::string, std::size_t>{"_test1", 0},
                                     std::pair<std::string, std::size_t>{"_test2", 2}}) {
    if (robot == "icublike" && test == "_test2")
      continue;
    scenario::Scenario s = testing::scenario_named("robots/" + robot + test);
    s.controller.gait = scenario::GaitMode::kFixed;
    RunOptions options;
    options.simulation = mode;
    SCOPED_TRACE(robot + test);
    expect_test(run(s, options).summary, pushes);
  }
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
