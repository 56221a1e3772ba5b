// Closed-loop acceptance tests: the project's scenarios (scenarios/*.yaml) run through the real
// controller and simulator, judged on their summaries with tolerances. One process per
// simulation mode (ctest entries closedloop_physics / closedloop_ideal); within a process each
// scenario runs once and every assertion reads the shared result.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <utility>

#include "poise/experiment/runner.hpp"
#include "poise/scenario/scenario.hpp"

namespace poise::experiment {
namespace {

using scenario::SimulationMode;

// How late the hand may reach a waypoint, after the waypoint's time.
constexpr double kReachDeadline = 5.0;  // s
// A footstep "moved" when it lands this far from where that foot was before.
constexpr double kStepMoved = 0.02;  // m
// Two runs' footsteps "differ" when corresponding landings are this far apart.
constexpr double kStepsDiffer = 0.02;    // m
constexpr double kWalkInPlaceCom = 0.1;  // m, CoM travel allowed without a hand target

const Summary& summary_of(const std::string& name, SimulationMode mode) {
  static std::map<std::pair<std::string, SimulationMode>, Summary> cache;
  const auto key = std::make_pair(name, mode);
  auto found = cache.find(key);
  if (found == cache.end()) {
    const scenario::Scenario s =
        scenario::load(std::filesystem::path(POISE_SCENARIOS_DIR) / (name + ".yaml"));
    RunOptions options;
    options.simulation = mode;
    found = cache.emplace(key, run(s, options).summary).first;
  }
  return found->second;
}

std::string describe(const Summary& s) {
  std::ostringstream out;
  out << s.scenario << " (" << s.simulation << "): fell " << s.fell;
  if (s.fall_time)
    out << " at " << *s.fall_time << " s (" << s.fall_reason << ")";
  out << ", " << s.steps << " steps, CoM moved " << s.com_displacement << " m (max "
      << s.com_max_displacement << " m), fallback ticks " << s.fallback_ticks << "; targets:";
  for (const auto& t : s.targets) {
    out << " [t " << t.t << ": reached "
        << (t.reached_time ? std::to_string(*t.reached_time) : std::string("never"))
        << ", min error " << t.min_error << "]";
  }
  return out.str();
}

// The landing of `foot` before `index` in the run's footstep list; the initial foothold if none.
Eigen::Vector3d previous_position(const Summary& s, std::size_t index) {
  const Foot foot = s.footsteps[index].foot;
  for (std::size_t j = index; j-- > 0;) {
    if (s.footsteps[j].foot == foot)
      return s.footsteps[j].position_world;
  }
  return Eigen::Vector3d(0.0, foot == Foot::kLeft ? 0.095 : -0.095, 0.0);
}

// The footstep of `s` landing closest in time to t_land, or nullptr if none within 0.1 s.
const Footstep* step_at(const Summary& s, double t_land) {
  const Footstep* best = nullptr;
  for (const auto& f : s.footsteps) {
    if (std::abs(f.t - t_land) < 0.1 &&
        (!best || std::abs(f.t - t_land) < std::abs(best->t - t_land))) {
      best = &f;
    }
  }
  return best;
}

void expect_no_fall(const Summary& s) {
  EXPECT_FALSE(s.fell) << describe(s);
  EXPECT_NEAR(s.simulated, s.duration, 0.01) << describe(s);
}

void expect_every_waypoint_reached(const Summary& s) {
  ASSERT_FALSE(s.targets.empty()) << describe(s);
  for (std::size_t i = 0; i < s.targets.size(); ++i) {
    const TargetResult& t = s.targets[i];
    ASSERT_TRUE(t.reached_time.has_value())
        << "waypoint " << i << " never reached; " << describe(s);
    EXPECT_LE(*t.reached_time - t.t, kReachDeadline) << "waypoint " << i << "; " << describe(s);
  }
}

// After each target change the robot takes a step that really moves a foot (not in place).
void expect_steps_react_to_target_changes(const Summary& s) {
  for (std::size_t i = 1; i < s.targets.size(); ++i) {
    const double t_change = s.targets[i].t;
    bool moved = false;
    for (std::size_t j = 0; j < s.footsteps.size(); ++j) {
      const Footstep& f = s.footsteps[j];
      if (f.t <= t_change || f.t > t_change + kReachDeadline)
        continue;
      moved = moved || (f.position_world - previous_position(s, j)).head<2>().norm() > kStepMoved;
    }
    EXPECT_TRUE(moved) << "no footstep moved after the target change at " << t_change << " s; "
                       << describe(s);
  }
}

class ClosedLoop : public ::testing::TestWithParam<SimulationMode> {};

TEST_P(ClosedLoop, Test1ReachWalksToEveryTarget) {
  const Summary& s = summary_of("reach", GetParam());
  expect_no_fall(s);
  expect_every_waypoint_reached(s);
  EXPECT_GT(s.steps, 0) << describe(s);
  EXPECT_GT(s.com_final_world.x() - s.com_initial_world.x(), 0.3) << describe(s);
  expect_steps_react_to_target_changes(s);
  EXPECT_FALSE(s.com_outside_feet_time.has_value()) << describe(s);
}

TEST_P(ClosedLoop, Test2ReachWithPushesStepsAwayAndStillReaches) {
  const Summary& s = summary_of("reach_push", GetParam());
  const Summary& calm = summary_of("reach", GetParam());
  expect_no_fall(s);
  expect_every_waypoint_reached(s);
  expect_steps_react_to_target_changes(s);
  ASSERT_EQ(s.pushes.size(), 2u);
  for (const auto& push : s.pushes) {
    EXPECT_GE(push.applied_t, push.t - 1e-9);
    EXPECT_LT(push.applied_t, push.t + 0.0051);
  }
  // Steps landing within two step periods after each push differ from Test 1's at the same
  // instants, in the direction of the push (+y after the push from the right, -x after the push
  // from the front). Each push is judged by the change it makes: the displacement relative to
  // Test 1 minus the displacement already there at the last landing before the push (the first
  // push's lateral offset persists and would otherwise be credited to the second).
  struct Expectation {
    double t_push;
    int axis;
    double sign;
  };
  for (const Expectation e : {Expectation{2.5, 1, +1.0}, Expectation{7.0, 0, -1.0}}) {
    Eigen::Vector3d offset_before = Eigen::Vector3d::Zero();
    for (const Footstep& f : s.footsteps) {
      const Footstep* reference = step_at(calm, f.t);
      if (f.t <= e.t_push && reference)
        offset_before = f.position_world - reference->position_world;
    }
    double largest_shift = 0.0;  // along the push direction
    int compared = 0;
    for (const Footstep& f : s.footsteps) {
      if (f.t <= e.t_push || f.t > e.t_push + 1.6)
        continue;
      const Footstep* reference = step_at(calm, f.t);
      if (!reference)
        continue;
      ++compared;
      const Eigen::Vector3d shift = f.position_world - reference->position_world - offset_before;
      largest_shift = std::max(largest_shift, e.sign * shift[e.axis]);
    }
    EXPECT_GT(compared, 0) << "no footsteps to compare after the push at " << e.t_push << " s; "
                           << describe(s);
    EXPECT_GT(largest_shift, kStepsDiffer)
        << "footsteps after the push at " << e.t_push << " s do not move with it; " << describe(s)
        << " vs " << describe(calm);
  }
}

TEST_P(ClosedLoop, AblationNoHandWalksInPlace) {
  const Summary& s = summary_of("ablation_no_hand", GetParam());
  expect_no_fall(s);
  EXPECT_GT(s.steps, 0) << describe(s);
  EXPECT_LT(s.com_max_displacement, kWalkInPlaceCom) << describe(s);
}

TEST_P(ClosedLoop, AblationNoCapturabilityLosesBalance) {
  const Summary& s = summary_of("ablation_no_capturability", GetParam());
  EXPECT_TRUE(s.fell || s.com_outside_feet_time.has_value()) << describe(s);
}

INSTANTIATE_TEST_SUITE_P(Physics, ClosedLoop, ::testing::Values(SimulationMode::kPhysics));
INSTANTIATE_TEST_SUITE_P(Ideal, ClosedLoop, ::testing::Values(SimulationMode::kIdeal));

}  // namespace
}  // namespace poise::experiment
