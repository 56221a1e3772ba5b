// Margins off the nominal model: Test 2 (scenarios/reach_push.yaml) with each imperfection of
// scenarios/robust/*.yaml, in physics. Each case runs once per process; the tests read the
// shared summary. The criteria are Test 2's (no fall, every waypoint reached within
// kReachTolerance while it is the target) plus: no controller fallback, finite torques.
//
// With the paper's controller (no disturbance estimate, no velocity filter, hand PD only) six of
// the ten cases miss a waypoint (docs/wbc.md, "Off the nominal model, measured"). With the joint
// disturbance estimate, the velocity filter and the hand's integral action (docs/wbc.md, "Off
// the nominal model"), measured with `poise run scenarios/robust/<case>.yaml [--seed N]`:
//
//   case                 fell  min hand error per waypoint (m)         reached
//   nominal Test 2       no    0.011  0.009  0.022  0.002              all
//   torso mass +10 %     no    0.009  0.005  0.025  0.001              all
//   link masses, seed 1  no    0.013  0.009  0.022  0.001              all
//   link masses, seed 2  no    0.006  0.008  0.023  0.002              all
//   link masses, seed 3  no    0.008  0.007  0.022  0.002              all
//   torso CoM +2 cm      no    0.015  0.012  0.029  0.004              all
//   delay 1 tick         no    0.010  0.011  0.022  0.002              all
//   sensor noise seed 1  no    0.013  0.008  0.020  0.004              all
//   sensor noise seed 2  no    0.010  0.008  0.020  0.002              all
//   sensor noise seed 3  no    0.012  0.008  0.021  0.001              all
//   all together         no    0.014  0.009  0.025  0.002              all
//
// No case falls or falls back. Waypoint 2 (0.95, -0.15, 0.8), in force for 1.75 s with the 7 s
// push, is the tight one (0.020-0.029 against the 0.03 tolerance).
#include <gtest/gtest.h>

#include <map>
#include <sstream>
#include <string>
#include <utility>

#include "poise/experiment/runner.hpp"
#include "poise/scenario/scenario.hpp"
#include "scenario_runs.hpp"

namespace poise::experiment {
namespace {

struct Case {
  const char* name;  // for the test name
  const char* file;  // under scenarios/, without .yaml
  std::uint64_t seed;
};

std::ostream& operator<<(std::ostream& out, const Case& c) {
  return out << c.file << " seed " << c.seed;
}

const Summary& summary_of(const Case& c) {
  static std::map<std::pair<std::string, std::uint64_t>, Summary> cache;
  const auto key = std::make_pair(std::string(c.file), c.seed);
  auto found = cache.find(key);
  if (found == cache.end()) {
    const scenario::Scenario s = testing::scenario_named(c.file);
    RunOptions options;
    options.seed = c.seed;
    found = cache.emplace(key, run(s, options).summary).first;
  }
  return found->second;
}

std::string describe(const Summary& s) {
  std::ostringstream out;
  out << s.scenario << " seed " << s.seed << ": fell " << s.fell;
  if (s.fall_time)
    out << " at " << *s.fall_time << " s (" << s.fall_reason << ")";
  out << ", fallback ticks " << s.fallback_ticks << "; min hand error per waypoint:";
  for (const auto& t : s.targets)
    out << " " << t.min_error << (t.reached_time ? "" : " (missed)");
  return out.str();
}

std::string test_name(const ::testing::TestParamInfo<Case>& info) {
  return info.param.name;
}

const Case kTorsoMass{"torso_mass", "robust/torso_mass", 0};
const Case kLinkMasses1{"link_masses_seed1", "robust/link_masses", 1};
const Case kLinkMasses2{"link_masses_seed2", "robust/link_masses", 2};
const Case kLinkMasses3{"link_masses_seed3", "robust/link_masses", 3};
const Case kTorsoCom{"torso_com", "robust/torso_com", 0};
const Case kDelay{"delay", "robust/delay", 0};
const Case kNoise1{"sensor_noise_seed1", "robust/sensor_noise", 1};
const Case kNoise2{"sensor_noise_seed2", "robust/sensor_noise", 2};
const Case kNoise3{"sensor_noise_seed3", "robust/sensor_noise", 3};
const Case kAll{"all", "robust/all", 1};

class RobustBalance : public ::testing::TestWithParam<Case> {};

TEST_P(RobustBalance, NoFallNoFallbackFiniteTorques) {
  const Summary& s = summary_of(GetParam());
  EXPECT_FALSE(s.fell) << describe(s);
  EXPECT_NEAR(s.simulated, s.duration, 0.01) << describe(s);
  EXPECT_EQ(s.fallback_ticks, 0) << describe(s);
  EXPECT_EQ(s.nonfinite_torque_ticks, 0) << describe(s);
  EXPECT_EQ(s.seed, GetParam().seed);
  ASSERT_EQ(s.pushes.size(), 2u);
  for (const auto& push : s.pushes)
    EXPECT_GE(push.applied_t, push.t - 1e-9) << describe(s);
}

INSTANTIATE_TEST_SUITE_P(Test2, RobustBalance,
                         ::testing::Values(kTorsoMass, kLinkMasses1, kLinkMasses2, kLinkMasses3,
                                           kTorsoCom, kDelay, kNoise1, kNoise2, kNoise3, kAll),
                         test_name);

class RobustReach : public ::testing::TestWithParam<Case> {};

TEST_P(RobustReach, EveryWaypointReached) {
  const Summary& s = summary_of(GetParam());
  ASSERT_EQ(s.targets.size(), 4u) << describe(s);
  for (std::size_t i = 0; i < s.targets.size(); ++i)
    EXPECT_TRUE(s.targets[i].reached_time.has_value()) << "waypoint " << i << "; " << describe(s);
}

INSTANTIATE_TEST_SUITE_P(Test2, RobustReach,
                         ::testing::Values(kTorsoMass, kLinkMasses1, kLinkMasses2, kLinkMasses3,
                                           kTorsoCom, kDelay, kNoise1, kNoise2, kNoise3, kAll),
                         test_name);

// The imperfections really reach the simulated robot: the masses differ, the noise and delay
// change the run (same seed, same run is checked in test_runner.cpp).
TEST(RobustScenarios, ImperfectionsAreApplied) {
  const Summary& mass = summary_of(kTorsoMass);
  EXPECT_NEAR(mass.simulated_mass - mass.nominal_mass, 0.1 * 17.0, 1e-9);
  const Summary& links = summary_of(kLinkMasses1);
  EXPECT_NE(links.simulated_mass, links.nominal_mass);
  EXPECT_NE(summary_of(kLinkMasses1).simulated_mass, summary_of(kLinkMasses2).simulated_mass);
  EXPECT_EQ(summary_of(kDelay).simulated_mass, summary_of(kDelay).nominal_mass);
  EXPECT_NE(summary_of(kNoise1).com_final_world, summary_of(kNoise2).com_final_world);
}

}  // namespace
}  // namespace poise::experiment
