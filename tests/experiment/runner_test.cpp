// The runner's plumbing: the scenario's `controller:` keys land on the intended
// wbc::ControllerConfig fields; a short run writes its folder and its problems, which read back.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>

#include "poise/hls/io.hpp"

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
      {"gait", {"fixed", [](const C& c) { return !c.gait.adaptive; }}},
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

class ShortRun : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("poise_runner_test_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(ShortRun, WritesSummaryLogAndReplayableProblems) {
  const scenario::Scenario s = scenario::parse(R"(
duration: 0.1
simulation: ideal
hand_target: {waypoints: [{t: 0.0, position: [0.8, -0.3, 0.8]}, {t: 0.05, position: [0.8, -0.2, 0.8]}]}
pushes: [{t: 0.052, impulse: [0, 5, 0]}]
)",
                                               "short.yaml");
  RunOptions options;
  options.out_dir = dir_ / "run";
  options.record_problems_dir = dir_ / "problems";
  const RunResult result = run(s, options);

  const int ticks = 20;  // 0.1 s at the 5 ms control period
  ASSERT_EQ(static_cast<int>(result.ticks.size()), ticks);
  EXPECT_EQ(result.summary.ticks, ticks);
  EXPECT_FALSE(result.summary.fell);
  EXPECT_EQ(result.ticks[9].waypoint, 0);
  EXPECT_EQ(result.ticks[10].waypoint, 1);  // t = 0.05: the waypoint's own tick
  ASSERT_EQ(result.summary.pushes.size(), 1u);
  EXPECT_NEAR(result.summary.pushes[0].applied_t, 0.055, 1e-9);  // first tick >= 0.052
  for (const auto& tick : result.ticks) {
    EXPECT_GT(tick.solve_ms, 0.0);
    EXPECT_GE(tick.tick_ms, tick.solve_ms);
    EXPECT_GT(tick.variables, 0);
  }

  // summary.json is the summary.
  std::ifstream summary_file(result.summary_path);
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  EXPECT_EQ(summary["ticks"], ticks);
  EXPECT_EQ(summary["simulation"], "ideal");
  EXPECT_EQ(summary["targets"].size(), 2u);

  // log.csv: a header and one row per tick, the documented columns among them.
  std::ifstream log_file(result.log_path);
  std::string header, line;
  std::getline(log_file, header);
  int rows = 0;
  while (std::getline(log_file, line))
    ++rows;
  EXPECT_EQ(rows, ticks);
  std::string wrapped_header = ",";  // so that every column name is found between commas
  wrapped_header += header;
  wrapped_header += ",";
  for (const char* column : {"t", "q_0", "v_0", "com_x", "right_hand_x", "target_x", "waypoint",
                             "left_held", "support_x", "cop_x", "capture_x", "step0_x", "solve_ms",
                             "iterations", "tick_ms", "variables", "controller_ok"}) {
    std::string wanted = ",";
    wanted += column;
    wanted += ",";
    EXPECT_NE(wrapped_header.find(wanted), std::string::npos) << column;
  }

  // One problem file per tick; each reads back with the controller's solution as reference.
  for (int k = 0; k < ticks; ++k) {
    char name[32];
    std::snprintf(name, sizeof(name), "tick_%06d.json", k);
    const auto file = hls::io::read_problem_file((options.record_problems_dir / name).string());
    ASSERT_TRUE(file.solution.has_value()) << name;
    EXPECT_EQ(file.solution->size(), file.problem.num_variables) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(options.record_problems_dir / "tick_000020.json"));
}

// The step API: one tick per step(), a reset replays the same run, interventions act.
TEST(ClosedLoopSteps, StepResetAndInterventions) {
  const scenario::Scenario s = scenario::parse(R"(
duration: 0.05
simulation: ideal
hand_target: {waypoints: [{t: 0.02, position: [0.8, -0.3, 0.8]}]}
)",
                                               "steps.yaml");
  ClosedLoop loop(s);
  ASSERT_EQ(loop.num_ticks(), 10);
  EXPECT_FALSE(loop.hand_target().has_value()) << "before the first waypoint";
  for (int k = 0; k < 4; ++k) {
    EXPECT_FALSE(loop.done());
    loop.step();
  }
  EXPECT_EQ(loop.ticks_done(), 4);
  EXPECT_NEAR(loop.time(), 4 * loop.control_period(), 1e-12);
  ASSERT_TRUE(loop.hand_target().has_value());
  EXPECT_EQ(loop.samples().back().waypoint, -1);  // t = 0.015: not yet
  while (!loop.done())
    loop.step();
  EXPECT_EQ(loop.ticks_done(), 10);
  const std::vector<TickSample> first = loop.samples();
  EXPECT_EQ(first.back().waypoint, 0);

  // Same run again after reset(): the same states, tick by tick.
  loop.reset();
  EXPECT_EQ(loop.ticks_done(), 0);
  EXPECT_EQ(loop.time(), 0.0);
  while (!loop.done())
    loop.step();
  ASSERT_EQ(loop.samples().size(), first.size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    EXPECT_EQ(loop.samples()[k].com_world, first[k].com_world) << k;
    EXPECT_EQ(loop.samples()[k].hand_world, first[k].hand_world) << k;
  }

  // A dragged target replaces the waypoints; a push changes the CoM velocity at once.
  loop.reset();
  loop.set_hand_target(Eigen::Vector3d(0.5, 0.2, 1.0));
  ASSERT_TRUE(loop.hand_target().has_value());
  EXPECT_EQ(*loop.hand_target(), Eigen::Vector3d(0.5, 0.2, 1.0));
  const double vy_before = loop.simulator().total_linear_momentum().y();
  loop.push(Eigen::Vector3d(0.0, 10.0, 0.0));
  EXPECT_NEAR(loop.simulator().total_linear_momentum().y() - vy_before, 10.0, 1.0);
  loop.step();
  const RunResult result = loop.finish();
  EXPECT_EQ(result.ticks.size(), 1u);
  EXPECT_EQ(result.summary.ticks, 1);
}

TEST(Runner, MissingModelIsNamed) {
  scenario::Scenario s = scenario::parse("duration: 0.01\n", "m.yaml");
  s.robot = "/nonexistent/robot.xml";
  try {
    run(s);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.xml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace poise::experiment
