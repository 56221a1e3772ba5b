// The soak scenario generator: what the issue asks of its targets and pushes, seeded, and a
// shorter soak is the start of a longer one.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "poise/experiment/soak.hpp"
#include "poise/scenario/scenario.hpp"

namespace poise::experiment {
namespace {

TEST(Soak, TargetsAndPushesAreWithinTheirBounds) {
  const SoakConfig config;
  for (std::uint64_t seed : {1u, 2u, 3u, 99u}) {
    const scenario::Scenario s = soak_scenario(config, seed);
    EXPECT_EQ(s.duration, 120.0);
    EXPECT_EQ(s.simulation, scenario::SimulationMode::kPhysics);
    ASSERT_TRUE(s.hand_target.has_value());
    ASSERT_GE(s.hand_target->waypoints.size(), 10u);  // one every 6-12 s
    EXPECT_EQ(s.hand_target->waypoints.front().t, 0.0);
    for (const auto& w : s.hand_target->waypoints) {
      EXPECT_LE(w.position_world.head<2>().norm(), 3.0);
      EXPECT_GE(w.position_world.z(), 0.6);
      EXPECT_LE(w.position_world.z(), 1.0);
      EXPECT_LT(w.t, 120.0);
    }
    ASSERT_GE(s.pushes.size(), 14u);  // one every 3-8 s after 2 s
    double angle_spread = 0.0;
    for (std::size_t i = 0; i < s.pushes.size(); ++i) {
      const auto& p = s.pushes[i];
      EXPECT_EQ(p.site, scenario::SiteName::kTorso);
      EXPECT_EQ(p.impulse_world.z(), 0.0);
      EXPECT_LE(p.impulse_world.norm(), 15.0 + 1e-12);
      EXPECT_GE(p.impulse_world.norm(), 5.0 - 1e-12);
      if (i > 0) {
        EXPECT_GE(p.t - s.pushes[i - 1].t, 3.0);
        angle_spread = std::max(
            angle_spread,
            std::abs(std::atan2(p.impulse_world.y(), p.impulse_world.x()) -
                     std::atan2(s.pushes[0].impulse_world.y(), s.pushes[0].impulse_world.x())));
      }
    }
    EXPECT_GT(angle_spread, 1.0);  // random directions, not one
    // It is a valid scenario: it survives the YAML writer and reader.
    EXPECT_EQ(scenario::parse(scenario::to_yaml(s), "soak.yaml").pushes, s.pushes);
  }
}

// The soak runs the default controller (nothing overridden), or the paper's on request; the
// written scenario replays with the same controller.
TEST(Soak, RunsTheDefaultControllerOrThePapersOnRequest) {
  SoakConfig config;
  const scenario::Scenario standard = soak_scenario(config, 1);
  EXPECT_TRUE(standard.controller.empty());
  config.adaptive_gait = false;
  const scenario::Scenario fixed = soak_scenario(config, 1);
  EXPECT_EQ(fixed.controller.gait, std::optional(scenario::GaitMode::kFixed));
  const scenario::Scenario back = scenario::parse(scenario::to_yaml(fixed), "soak.yaml");
  EXPECT_EQ(back.controller.gait, fixed.controller.gait);
  EXPECT_TRUE(scenario::parse(scenario::to_yaml(standard), "soak.yaml").controller.empty());
  // Same targets and pushes either way.
  EXPECT_EQ(fixed.pushes, standard.pushes);
  EXPECT_EQ(fixed.hand_target, standard.hand_target);
}

// `poise soak --base`: the base's controller section and imperfections, the soak's seed,
// duration, mode, targets and pushes; the base's robot when the soak has none, its gait unless
// the soak asks for one.
TEST(Soak, OnABaseKeepsItsControllerAndImperfections) {
  const scenario::Scenario base = scenario::parse(R"(
duration: 5
simulation: {mode: ideal, seed: 7, delay: 2, model_errors: {friction: 0.8}}
robot: other.xml
hand_target: {waypoints: [{t: 0, position: [1, 0, 1]}]}
pushes: [{t: 1, impulse: [0, 30, 0]}]
controller: {gait: fixed, tasks: {pelvis_orientation: {weight: 3}}}
)",
                                                  "/data/base.yaml");
  const scenario::Scenario soak = soak_scenario(SoakConfig{}, 4);
  const scenario::Scenario s = soak_on_base(base, soak);
  EXPECT_EQ(s.name, soak.name);
  EXPECT_EQ(s.duration, 120.0);
  EXPECT_EQ(s.simulation, scenario::SimulationMode::kPhysics);
  EXPECT_EQ(s.hand_target, soak.hand_target);
  EXPECT_EQ(s.pushes, soak.pushes);
  EXPECT_EQ(s.imperfections.seed, 4u);
  EXPECT_EQ(s.imperfections.delay, 2);
  EXPECT_EQ(s.imperfections.model_errors.friction, 0.8);
  EXPECT_EQ(s.controller, base.controller);
  EXPECT_EQ(s.robot, base.robot);
  // The soak's own gait and robot win.
  scenario::Scenario adaptive = soak;
  adaptive.controller.gait = scenario::GaitMode::kAdaptive;
  adaptive.robot = "/data/mine.xml";
  const scenario::Scenario mine = soak_on_base(base, adaptive);
  EXPECT_EQ(mine.controller.gait, std::optional(scenario::GaitMode::kAdaptive));
  EXPECT_EQ(mine.controller.tasks, base.controller.tasks);
  EXPECT_EQ(mine.robot, std::filesystem::path("/data/mine.xml"));
  // It replays: the written scenario reads back to the same one (as written; the tasks' origins
  // name the file they were read from).
  const std::string written = scenario::to_yaml(s);
  EXPECT_NE(written.find("pelvis_orientation"), std::string::npos) << written;
  EXPECT_EQ(scenario::to_yaml(scenario::parse(written, "soak.yaml")), written);
}

TEST(Soak, SeededAndAShortSoakIsThePrefixOfALongOne) {
  SoakConfig full, shorter;
  shorter.duration = 40.0;
  const scenario::Scenario a = soak_scenario(full, 7), b = soak_scenario(full, 7);
  EXPECT_EQ(a.pushes, b.pushes);
  EXPECT_EQ(a.hand_target, b.hand_target);
  EXPECT_NE(soak_scenario(full, 8).pushes, a.pushes);
  const scenario::Scenario s = soak_scenario(shorter, 7);
  ASSERT_FALSE(s.pushes.empty());
  for (std::size_t i = 0; i < s.pushes.size(); ++i)
    EXPECT_EQ(s.pushes[i], a.pushes[i]);
  for (std::size_t i = 0; i < s.hand_target->waypoints.size(); ++i)
    EXPECT_EQ(s.hand_target->waypoints[i], a.hand_target->waypoints[i]);
  EXPECT_LT(s.pushes.back().t, 40.0);
}

TEST(Soak, BadConfigurationsAreNamed) {
  SoakConfig c;
  c.push_gap_min = 2.0;
  EXPECT_THROW(soak_scenario(c, 1), std::invalid_argument);
  c = {};
  c.impulse_min = 20.0;
  EXPECT_THROW(soak_scenario(c, 1), std::invalid_argument);
  c = {};
  c.duration = 0.0;
  EXPECT_THROW(soak_scenario(c, 1), std::invalid_argument);
}

TEST(Soak, FailuresAreListed) {
  Summary s;
  EXPECT_EQ(soak_failures(s), "");
  s.fell = true;
  s.fall_time = 3.0;
  s.fall_reason = "pelvis below 0.4 m";
  s.fallback_ticks = 2;
  s.nonfinite_torque_ticks = 1;
  const std::string failures = soak_failures(s);
  EXPECT_NE(failures.find("fell at 3"), std::string::npos) << failures;
  EXPECT_NE(failures.find("2 controller fallback ticks"), std::string::npos) << failures;
  EXPECT_NE(failures.find("1 ticks with non-finite torques"), std::string::npos) << failures;
}

}  // namespace
}  // namespace poise::experiment
