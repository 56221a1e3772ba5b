// The scenario's `controller:` keys land on the intended wbc::ControllerConfig fields.
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <string>

#include "poise/experiment/runner.hpp"
#include "poise/scenario/scenario.hpp"

namespace poise::experiment {
namespace {

using Check = std::function<bool(const wbc::ControllerConfig&)>;

struct Expected {
  std::string yaml_value;
  Check holds;
};

// An independent table: for each key, a value different from the default and where it must go.
std::map<std::string, Expected> expected_fields() {
  using C = wbc::ControllerConfig;
  return {
      {"capturability", {"false", [](const C& c) { return !c.capturability; }}},
      {"preview_intervals", {"12", [](const C& c) { return c.preview.intervals == 12; }}},
      {"preview_interval", {"0.05", [](const C& c) { return c.preview.interval == 0.05; }}},
      {"step_duration",
       {"1.0",
        [](const C& c) {
          return std::abs(c.gait.single_support + c.gait.transitional_double_support - 1.0) < 1e-12;
        }}},
      {"tds_duration",
       {"0.2", [](const C& c) { return c.gait.transitional_double_support == 0.2; }}},
      {"initial_double_support",
       {"0.5", [](const C& c) { return c.gait.initial_double_support == 0.5; }}},
      {"step_height", {"0.05", [](const C& c) { return c.preview.step_height == 0.05; }}},
      {"com_height",
       {"0.75",
        [](const C& c) { return c.preview.com_height == 0.75 && !c.com_height_from_state; }}},
      {"hand_kp", {"3.5", [](const C& c) { return c.gains.hand_kp == 3.5; }}},
      {"posture_kp", {"3.5", [](const C& c) { return c.gains.posture_kp == 3.5; }}},
      {"torso_kp", {"3.5", [](const C& c) { return c.gains.torso_kp == 3.5; }}},
      {"swing_kp", {"3.5", [](const C& c) { return c.gains.swing_kp == 3.5; }}},
      {"com_height_kp", {"3.5", [](const C& c) { return c.gains.com_height_kp == 3.5; }}},
      {"hand_weight", {"0.125", [](const C& c) { return c.levels.hand.weight == 0.125; }}},
      {"posture_weight", {"0.125", [](const C& c) { return c.levels.posture.weight == 0.125; }}},
      {"swing_jerk_weight",
       {"0.125", [](const C& c) { return c.levels.swing_jerk.weight == 0.125; }}},
      {"cop_centering_weight",
       {"0.125", [](const C& c) { return c.levels.cop_centering.weight == 0.125; }}},
      {"cop_velocity_weight",
       {"0.125", [](const C& c) { return c.levels.cop_velocity.weight == 0.125; }}},
      {"max_iterations", {"17", [](const C& c) { return c.solver.max_iterations == 17; }}},
  };
}

TEST(ControllerOverrides, EveryKeyReachesItsField) {
  const auto expected = expected_fields();
  ASSERT_EQ(expected.size(), scenario::controller_keys().size())
      << "a controller key without an expectation here (or the reverse)";
  const wbc::ControllerConfig defaults;
  for (const auto& key : scenario::controller_keys()) {
    const auto found = expected.find(key.name);
    ASSERT_NE(found, expected.end()) << key.name;
    EXPECT_FALSE(found->second.holds(defaults)) << key.name << ": the test value is the default";
    const scenario::Scenario s = scenario::parse(
        std::string("controller: {") + key.name + ": " + found->second.yaml_value + "}\n",
        "test.yaml");
    wbc::ControllerConfig config;
    apply_overrides(s.controller, config);
    EXPECT_TRUE(found->second.holds(config)) << key.name;
  }
}

TEST(ControllerOverrides, HandObjectiveFollowsTheHandTarget) {
  const auto with =
      scenario::parse("hand_target: {waypoints: [{t: 0, position: [1, 0, 1]}]}\n", "with.yaml");
  EXPECT_TRUE(controller_config(with).hand_objective);
  EXPECT_FALSE(controller_config(scenario::parse("{}", "without.yaml")).hand_objective);
}

TEST(ControllerOverrides, StepNotLongerThanItsDoubleSupportIsRejected) {
  const auto s = scenario::parse("controller: {step_duration: 0.1, tds_duration: 0.1}\n", "s.yaml");
  wbc::ControllerConfig config;
  try {
    apply_overrides(s.controller, config);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("controller.step_duration"), std::string::npos);
  }
}

}  // namespace
}  // namespace poise::experiment
