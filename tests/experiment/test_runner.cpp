// The runner's plumbing: the scenario's `controller:` keys land on the intended
// wbc::ControllerConfig fields; every scenario site is the robot site of the same name; a short
// run writes its folder and its problems, which read back.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>

#include "poise/hls/io.hpp"

#include "poise/experiment/runner.hpp"
#include "poise/robot/model.hpp"
#include "poise/scenario/scenario.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::experiment {
namespace {

// scenario::SiteName mirrors robot::Site (scenario.hpp says why): the two lists and their spellings
// stay the same.
TEST(SiteNames, EachRobotSiteIsTheScenarioSiteOfItsName) {
  for (const robot::Site site : robot::kAllSites) {
    const scenario::SiteName name = scenario::parse_site_name(robot::site_role_name(site));
    EXPECT_EQ(to_robot_site(name), site) << robot::site_role_name(site);
    EXPECT_STREQ(scenario::to_string(name), robot::site_role_name(site));
  }
}

using Check = std::function<bool(const wbc::ControllerConfig&)>;

struct Expected {
  std::string yaml_value;
  Check holds;
};

// An independent table: for each key, a value different from the default and where it must go.
std::map<std::string, Expected> expected_fields() {
  using C = wbc::ControllerConfig;
  return {
      {"gait", {"adaptive", [](const C& c) { return c.gait.adaptive; }}},
      {"turning", {"true", [](const C& c) { return c.turning.enabled; }}},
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
      {"step_length",
       {"0.5",
        [](const C& c) {
          return c.preview.step_x_range[1] == 0.5 && c.preview.recovery_step_x_range[1] == 0.5;
        }}},
      {"max_step_turn", {"0.3", [](const C& c) { return c.preview.max_step_turn == 0.3; }}},
      {"com_height",
       {"0.75",
        [](const C& c) { return c.preview.com_height == 0.75 && !c.com_height_from_state; }}},
      {"max_iterations", {"17", [](const C& c) { return c.solver.max_iterations == 17; }}},
      {"solve_budget",
       {"{time_ms: 0.75, iterations: 33, clock: wall}",
        [](const C& c) {
          return c.solve_budget.time_ms == 0.75 && c.solve_budget.iterations == 33 &&
                 c.solve_budget.wall_clock;
        }}},
      {"com_disturbance_gain", {"0.75", [](const C& c) { return c.com_disturbance.gain == 0.75; }}},
      {"com_disturbance_max_offset",
       {"0.125", [](const C& c) { return c.com_disturbance.max_offset == 0.125; }}},
      {"joint_disturbance_gain",
       {"0.75", [](const C& c) { return c.joint_disturbance.gain == 0.75; }}},
      {"joint_disturbance_max_acceleration",
       {"2.5", [](const C& c) { return c.joint_disturbance.max_acceleration == 2.5; }}},
      {"joint_disturbance_hold_in_contact",
       {"true", [](const C& c) { return c.joint_disturbance.hold_in_contact; }}},
      {"velocity_filter", {"0.75", [](const C& c) { return c.velocity_filter.gain == 0.75; }}},
  };
}

TEST(ControllerOverrides, EveryKeyReachesItsField) {
  const auto expected = expected_fields();
  ASSERT_EQ(expected.size(), scenario::controller_keys().size())
      << "a controller key without an expectation here (or the reverse)";
  const wbc::ControllerConfig defaults = wbc::ControllerConfig::paper();
  for (const auto& key : scenario::controller_keys()) {
    const auto found = expected.find(key.name);
    ASSERT_NE(found, expected.end()) << key.name;
    EXPECT_FALSE(found->second.holds(defaults)) << key.name << ": the test value is the default";
    const scenario::Scenario s = scenario::parse(
        std::string("controller: {") + key.name + ": " + found->second.yaml_value + "}\n",
        "test.yaml");
    wbc::ControllerConfig config = wbc::ControllerConfig::paper();
    apply_overrides(s.controller, config);
    EXPECT_TRUE(found->second.holds(config)) << key.name;
  }
}

TEST(ControllerOverrides, HandObjectiveFollowsTheHandTarget) {
  const auto with =
      scenario::parse("hand_target: {waypoints: [{t: 0, position: [1, 0, 1]}]}\n", "with.yaml");
  const wbc::ControllerConfig config = controller_config(with);
  EXPECT_TRUE(config.hierarchy.at("hand").enabled);
  EXPECT_EQ(config.hierarchy.at("hand").params["target"]["waypoints"][0]["position"][0], 1.0);
  EXPECT_FALSE(
      controller_config(scenario::parse("{}", "without.yaml")).hierarchy.at("hand").enabled);
}

TEST(ControllerOverrides, HandTargetDrivesTheTaskItNames) {
  const auto s = scenario::parse(R"(
hand_target:
  task: left
  site: left_hand
  waypoints: [{t: 0, position: [1, 0.3, 1]}]
controller:
  tasks:
    left: {type: site_position, kp: 10}
)",
                                 "left.yaml");
  ASSERT_EQ(s.hand_target->task, "left");
  const wbc::ControllerConfig config = controller_config(s);
  const wbc::TaskSpec& left = config.hierarchy.at("left");
  EXPECT_TRUE(left.enabled);
  EXPECT_EQ(left.params["site"], "left_hand");
  EXPECT_EQ(left.params["target"]["waypoints"][0]["position"][1], 0.3);
  EXPECT_FALSE(config.hierarchy.at("hand").enabled) << "no hand target drives the default's hand";
  // The loop's own target changes go to that task as well.
  ClosedLoop loop(s);
  loop.set_hand_target(Eigen::Vector3d(0.9, 0.3, 0.9));
  loop.step();
  const int i = loop.controller().find_task("left");
  ASSERT_GE(i, 0);
  EXPECT_EQ(loop.hand_target(), std::optional<Eigen::Vector3d>(Eigen::Vector3d(0.9, 0.3, 0.9)));
  EXPECT_TRUE(loop.controller().task_status(i).active);
}

// `gait` names the profile a scenario starts from: the default controller (absent or
// `adaptive`) or the paper's (`fixed`); a value the scenario sets stays in either.
TEST(ControllerOverrides, GaitNamesTheProfile) {
  const auto config = [](const std::string& controller) {
    const auto s = scenario::parse(
        "hand_target: {waypoints: [{t: 0, position: [1, 0, 1]}]}\n" + controller, "g.yaml");
    return controller_config(s);
  };
  const auto max_error = [](const wbc::ControllerConfig& c) {
    return c.hierarchy.at("hand").params["max_error"].get<double>();
  };
  const wbc::ControllerConfig paper = wbc::ControllerConfig::paper();
  const wbc::ControllerConfig standard;
  EXPECT_LT(max_error(paper), max_error(standard));
  for (const std::string& c : {std::string(""), std::string("controller: {gait: adaptive}\n")}) {
    const wbc::ControllerConfig got = config(c);
    EXPECT_TRUE(got.gait.adaptive) << c;
    EXPECT_TRUE(got.turning.enabled) << c;
    EXPECT_EQ(max_error(got), max_error(standard)) << c;
    EXPECT_EQ(got.hierarchy.at("torso_orientation").level,
              standard.hierarchy.at("torso_orientation").level)
        << c;
    EXPECT_TRUE(got.hierarchy.at("angular_momentum").enabled) << c;
  }
  const wbc::ControllerConfig fixed = config("controller: {gait: fixed}\n");
  EXPECT_FALSE(fixed.gait.adaptive);
  EXPECT_FALSE(fixed.turning.enabled);
  EXPECT_EQ(max_error(fixed), max_error(paper));
  EXPECT_EQ(fixed.hierarchy.at("torso_orientation").level, 3.0);
  EXPECT_FALSE(fixed.hierarchy.at("angular_momentum").enabled);
  EXPECT_TRUE(config("controller: {gait: fixed, turning: true}\n").turning.enabled);
  EXPECT_EQ(max_error(config("controller: {tasks: {hand: {max_error: 0.2}}}\n")), 0.2);
  EXPECT_EQ(max_error(config("controller: {gait: fixed, tasks: {hand: {max_error: 0.2}}}\n")), 0.2);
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

TEST(ControllerTasks, TasksChangeAndAddByName) {
  const auto s = scenario::parse(R"(controller:
  tasks:
    torso_orientation: {level: 4, weight: 10}
    swing_jerk: {enabled: false}
    current_cop: {}
    head_level: {type: site_orientation, level: 3.5, site: head, axes: [roll, pitch]}
    left_hand: {type: site_position, site: left_hand, target: [0.5, 0.3, 0.9]}
)",
                                 "t.yaml");
  const wbc::ControllerConfig c = controller_config(s);
  const wbc::Hierarchy& h = c.hierarchy;
  EXPECT_EQ(h.at("torso_orientation").level, 4.0);
  EXPECT_EQ(h.at("torso_orientation").weight, 10.0);
  EXPECT_EQ(h.at("torso_orientation").params["site"], "torso") << "the default's parameters stay";
  EXPECT_FALSE(h.at("swing_jerk").enabled);
  EXPECT_TRUE(h.at("current_cop").enabled) << "naming a task switches it on";
  EXPECT_EQ(h.at("head_level").type, "site_orientation");
  EXPECT_EQ(h.at("head_level").level, 3.5);
  EXPECT_EQ(h.at("left_hand").level, 4.0) << "the type's default placement";
  EXPECT_EQ(h.tasks().back().name, "left_hand") << "new tasks come after the table, in file order";
  EXPECT_FALSE(h.at("hand").enabled) << "no hand target";
}

TEST(ControllerTasks, HierarchyReplacesTheTable) {
  const auto s = scenario::parse(R"(
hand_target: {waypoints: [{t: 0, position: [1, -0.3, 0.8]}]}
controller:
  hierarchy:
    - [joint_limits, contact_bounds, cop_bounds, step_bounds]
    - [dynamics, torque_limits, contacts_held, cop_in_sole, torsional_friction, com_height,
       com_coupling, swing_coupling]
    - [capturability]
    - [torso_orientation, {name: gaze, type: site_orientation, site: head, look_at: [2, 0, 1]}]
    - [hand, {name: posture, weight: 0.5}, cop_centering]
)",
                                 "h.yaml");
  const wbc::ControllerConfig c = controller_config(s);
  const auto& tasks = c.hierarchy.tasks();
  ASSERT_EQ(tasks.size(), 18u);
  EXPECT_EQ(tasks[14].name, "gaze");
  EXPECT_EQ(tasks[14].level, 3.0);
  EXPECT_EQ(c.hierarchy.at("posture").weight, 0.5);
  EXPECT_EQ(c.hierarchy.at("cop_centering").weight, 100.0) << "the default entry's weight";
  EXPECT_EQ(c.hierarchy.at("hand").params["target"]["waypoints"][0]["position"][0], 1.0);
  EXPECT_EQ(c.hierarchy.find("swing_orientation"), nullptr);
  const robot::Model model = robot::Model::load(default_robot_model().string());
  const wbc::Controller controller(model, c);
  EXPECT_EQ(controller.problem().num_levels(), 5);
}

// Every error about a task names the file, the line, the task and the field.
TEST(ControllerTasks, ErrorsNameFileLineTaskAndField) {
  struct Case {
    const char* text;
    const char* where;
    const char* detail;
  };
  const Case cases[] = {
      {"controller:\n  tasks:\n    hand:\n      kp: -1\n", "e.yaml:4: controller.tasks.hand.kp",
       ">= 0"},
      {"controller:\n  tasks:\n    hand:\n      gain: 1\n", "e.yaml:4: controller.tasks.hand.gain",
       "valid parameters"},
      {"controller:\n  tasks:\n    x:\n      site: head\n", "e.yaml:4: controller.tasks.x.type",
       "needs a type"},
      {"controller:\n  tasks:\n    x: {type: site_pos}\n", "e.yaml:3: controller.tasks.x.type",
       "unknown task type 'site_pos'"},
      {"controller:\n  tasks:\n    hand: {type: posture}\n", "controller.tasks.hand.type",
       "is a site_position"},
      {"controller:\n  tasks:\n    contact_bounds: {enabled: false}\n",
       "e.yaml:3: controller.tasks.contact_bounds.enabled", "expected true"},
      {"controller:\n  hand_weight: 2\n", "e.yaml:2: controller.hand_weight",
       "unknown key 'hand_weight'"},
      {"hand_target: {task: grip, waypoints: [{t: 0, position: [1, 0, 1]}]}\n", "hand_target.task",
       "no task named 'grip'"},
      {"hand_target: {waypoints: [{t: 0, position: [1, 0, 1]}]}\ncontroller:\n  tasks:\n    hand:\n"
       "      target: [1, 1, 1]\n",
       "e.yaml:5: controller.tasks.hand.target", "set twice"},
      {"controller:\n  tasks:\n    g:\n      type: site_orientation\n      look_at:\n        "
       "circle: "
       "{center: [1, 0, 1], radius: 1, period: -2}\n",
       "e.yaml:6: controller.tasks.g.look_at.circle.period", "> 0"},
      {"controller:\n  hierarchy:\n    - [joint_limits]\n    - [{name: h, type: site_position, "
       "kd: x}]\n",
       "e.yaml:4: controller.hierarchy[1].h.kd", "number"},
      {"controller:\n  hierarchy:\n    - [joint_limits, dynamics]\n", "controller",
       "contact_bounds"},
  };
  for (const auto& c : cases) {
    try {
      controller_config(scenario::parse(c.text, "/x/e.yaml"));
      ADD_FAILURE() << "no error for " << c.text;
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(c.where), std::string::npos) << c.where << " not in: " << message;
      EXPECT_NE(message.find(c.detail), std::string::npos) << c.detail << " not in: " << message;
      EXPECT_EQ(message.rfind("/x/e.yaml", 0), 0u) << message;
    }
  }
  // What needs the model is found when the loop builds the controller, named the same way.
  try {
    ClosedLoop loop(
        scenario::parse("controller:\n  tasks:\n    g:\n      type: site_position\n"
                        "      site: elbow\n",
                        "/x/e.yaml"));
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/x/e.yaml:5: controller.tasks.g.site: unknown site "
                                         "'elbow'"),
              std::string::npos)
        << e.what();
  }
}

// The worked example of docs/extending.md, as its YAML entry: the joint gets to its angle.
TEST(ControllerTasks, TheWorkedExampleRunsFromItsYamlEntry) {
  const auto s = scenario::parse(R"(duration: 2.0
simulation: ideal
controller:
  tasks:
    nod:
      type: joint_target
      joint: head_pitch
      angle: 0.4
      level: 3
)",
                                 "nod.yaml");
  const RunResult r = run(s);
  EXPECT_FALSE(r.summary.fell);
  bool found = false;
  for (const TaskResult& t : r.summary.tasks) {
    if (t.name != "nod")
      continue;
    found = true;
    ASSERT_TRUE(t.final_error.has_value());
    EXPECT_LT(*t.final_error, 0.01);
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(r.summary.hierarchy["levels"][3]["tasks"].back()["name"], "nod");  // after the table's
}

// The values of log.csv's column `name`, one per tick; none, with a test failure, if the header
// has no such column.
std::vector<double> log_column(const std::filesystem::path& log, const std::string& name) {
  std::ifstream in(log);
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> names;
  for (std::stringstream cells(header); std::getline(cells, line, ',');)
    names.push_back(line);
  const auto column = std::find(names.begin(), names.end(), name) - names.begin();
  if (column == static_cast<std::ptrdiff_t>(names.size())) {
    ADD_FAILURE() << "log.csv has no column '" << name << "'";
    return {};
  }
  std::vector<double> values;
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    std::string cell;
    for (std::ptrdiff_t i = 0; i <= column; ++i)
      std::getline(cells, cell, ',');
    values.push_back(std::stod(cell));
  }
  return values;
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
  EXPECT_EQ(summary["solver"]["budget_ticks"], 0);
  EXPECT_GE(summary["tick"]["max_ms"].get<double>(), summary["tick"]["p999_ms"].get<double>());
  EXPECT_TRUE(summary["tick"].contains("overruns"));
  EXPECT_GT(summary["tick"]["cpu"]["max_ms"].get<double>(), 0.0);
  EXPECT_GT(summary["solver"]["cpu"]["max_ms"].get<double>(), 0.0);
  EXPECT_EQ(summary["targets"].size(), 2u);
  // The hierarchy as solved and the tasks' results.
  EXPECT_EQ(summary["hierarchy"]["levels"].size(), 5u);
  // The default controller's level 4: the torso's orientation first (Hierarchy::standard()),
  // then the hand.
  EXPECT_EQ(summary["hierarchy"]["levels"][4]["tasks"][0]["name"], "torso_orientation");
  EXPECT_EQ(summary["hierarchy"]["levels"][4]["tasks"][2]["name"], "hand");
  EXPECT_EQ(summary["hierarchy"]["levels"][4]["tasks"][2]["rows"], 3);
  EXPECT_EQ(summary["hierarchy"]["disabled"][0]["name"], "current_cop");
  bool hand_task = false;
  for (const auto& t : summary["tasks"]) {
    if (t["name"] == "hand") {
      hand_task = true;
      EXPECT_EQ(t["targets"].size(), 2u);
      EXPECT_EQ(t["active_ticks"], ticks);
    }
  }
  EXPECT_TRUE(hand_task);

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
                             "iterations", "budget", "tick_ms", "variables", "controller_ok"}) {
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

// A solve budget far below what the ticks need (a handful of active-set changes, no time limit,
// so the run is deterministic): many solves stop at it, the controller goes on with the levels
// they certified, the robot stands through the push, and summary.json and log.csv count them.
TEST_F(ShortRun, ATinySolveBudgetStopsSolvesAndTheControllerGoesOn) {
  const scenario::Scenario s = scenario::parse(R"(
duration: 1.0
simulation: physics
hand_target: {waypoints: [{t: 0.0, position: [0.8, -0.3, 0.8]}]}
pushes: [{t: 0.5, impulse: [0, 10, 0]}]
controller: {solve_budget: {time_ms: 0, iterations: 6}}
)",
                                               "budget.yaml");
  RunOptions options;
  options.out_dir = dir_ / "run";
  const RunResult result = run(s, options);
  EXPECT_FALSE(result.summary.fell);
  EXPECT_EQ(result.summary.nonfinite_torque_ticks, 0);
  int budget = 0, over = 0;
  for (const auto& tick : result.ticks) {
    budget += tick.budget;
    over += tick.iterations > 6;
  }
  EXPECT_GT(budget, 10);
  EXPECT_EQ(over, 0) << "no solve goes past its iteration budget";
  EXPECT_EQ(result.summary.budget_ticks, budget);
  std::ifstream summary_file(result.summary_path);
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  EXPECT_EQ(summary["solver"]["budget_ticks"], budget);
  // log.csv's budget column marks the same ticks.
  const std::vector<double> logged = log_column(result.log_path, "budget");
  ASSERT_FALSE(logged.empty());
  EXPECT_EQ(std::count(logged.begin(), logged.end(), 1.0), budget);

  // One change per solve is too few to certify the dynamics level: those ticks keep the previous
  // torques (a fallback tick, still finite), the others go on. The paper's controller, whose
  // timeline steps in place (the default one stands, and its solves need no change).
  const scenario::Scenario starved = scenario::parse(
      "duration: 0.5\nsimulation: physics\ncontroller: {gait: fixed, solve_budget: {time_ms: 0, "
      "iterations: 1}}\n",
      "starved.yaml");
  RunOptions quiet;
  quiet.out_dir = dir_ / "starved";
  const RunResult kept = run(starved, quiet);
  EXPECT_GT(kept.summary.fallback_ticks, 0);
  EXPECT_GT(kept.summary.budget_ticks, kept.summary.fallback_ticks);
  EXPECT_EQ(kept.summary.nonfinite_torque_ticks, 0);
}

// log.csv's `reach`: the footstep bounds each tick's plan was made with. A hard push sideways
// while standing needs the recovery reach (the step timer's TickSample::recovery_reach); before
// it every plan is within the nominal bounds.
TEST_F(ShortRun, LogsTheRecoveryReachAHardPushNeeds) {
  const scenario::Scenario s = scenario::parse(R"(
duration: 1.2
simulation: physics
hand_target: {waypoints: [{t: 0.0, position: [0.8, -0.3, 0.8]}]}
pushes: [{t: 0.5, impulse: [0, 25, 0]}]
)",
                                               "reach.yaml");
  RunOptions options;
  options.out_dir = dir_ / "run";
  const RunResult result = run(s, options);
  ASSERT_FALSE(result.summary.fell);
  const std::vector<double> logged = log_column(result.log_path, "reach");
  ASSERT_EQ(logged.size(), result.ticks.size());
  int extended = 0;
  for (std::size_t k = 0; k < logged.size(); ++k) {
    const double reach = logged[k];
    EXPECT_TRUE(reach == 0.0 || reach == 1.0 || reach == 2.0 || reach == 3.0) << reach;
    EXPECT_EQ(reach > 0.0, result.ticks[k].recovery_reach) << "tick " << k;
    if (result.ticks[k].t < 0.5) {
      EXPECT_EQ(reach, 0.0) << "before the push, t = " << result.ticks[k].t;
    }
    extended += reach > 0.0;
  }
  EXPECT_GT(extended, 0) << "the 25 N*s push needs no recovery reach now: push harder";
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

// Imperfections: the scenario's seed (or --seed) decides every random draw; same seed, same run.
// The solve's time budget is off: a solve that reaches it (on a loaded machine, under a
// sanitizer) stops wherever the clock says, and the run is then not reproducible by design.
const char* kNoisyScenario = R"(
duration: 0.6
controller: {solve_budget: {time_ms: 0}}
hand_target: {waypoints: [{t: 0.0, position: [0.8, -0.3, 0.8]}]}
pushes: [{t: 0.3, impulse: [0, 10, 0]}]
simulation:
  seed: 5
  model_errors: {mass: [{random: [0.9, 1.1]}]}
  sensor_noise: {q: 1.0e-3, v: 1.0e-2, base_position: 1.0e-3, base_velocity: 1.0e-2}
  delay: 1
  torque_noise: {absolute: 0.2}
)";

// Everything of a run but its timings.
std::vector<Eigen::Vector3d> trajectory(const RunResult& result) {
  std::vector<Eigen::Vector3d> points;
  for (const auto& tick : result.ticks) {
    points.push_back(tick.com_world);
    points.push_back(tick.hand_world);
  }
  return points;
}

TEST(Imperfections, SameSeedSameRunOtherSeedOtherRun) {
  const scenario::Scenario s = scenario::parse(kNoisyScenario, "noisy.yaml");
  const RunResult a = run(s);
  const RunResult b = run(s);
  EXPECT_EQ(a.summary.seed, 5u);
  EXPECT_EQ(trajectory(a), trajectory(b));  // bit for bit
  EXPECT_EQ(a.summary.simulated_mass, b.summary.simulated_mass);
  RunOptions other;
  other.seed = 6;  // poise run --seed 6
  const RunResult c = run(s, other);
  EXPECT_EQ(c.summary.seed, 6u);
  EXPECT_NE(trajectory(a), trajectory(c));
  EXPECT_NE(a.summary.simulated_mass, c.summary.simulated_mass);  // other random link masses
  // Without imperfections the seed changes nothing.
  const scenario::Scenario plain =
      scenario::parse("duration: 0.2\ncontroller: {solve_budget: {time_ms: 0}}\n", "plain.yaml");
  EXPECT_EQ(trajectory(run(plain)), trajectory(run(plain, other)));
}

TEST(Imperfections, EveryKeyReachesTheSimulator) {
  const scenario::Scenario s = scenario::parse(R"(
simulation:
  model_errors:
    mass: [{body: chest, scale: 1.1}, {random: [0.9, 1.0]}]
    com_shift: [{body: head, offset: [0.01, 0.02, 0.03]}]
    friction: 0.7
    torque_limits: 0.8
  sensor_noise: {q: 1.0e-3, v: 2.0e-3, base_position: 3.0e-3, base_velocity: 4.0e-3}
  delay: 3
  torque_noise: {absolute: 0.5, relative: 0.25}
)",
                                               "keys.yaml");
  const sim::ModelErrors e = model_errors(s.imperfections.model_errors);
  ASSERT_EQ(e.mass.size(), 2u);
  EXPECT_EQ(e.mass[0].body, "chest");
  EXPECT_EQ(e.mass[0].scale, 1.1);
  EXPECT_FALSE(e.mass[0].random);
  EXPECT_EQ(e.mass[1].body, "all");
  EXPECT_TRUE(e.mass[1].random);
  EXPECT_EQ(e.mass[1].random_min, 0.9);
  EXPECT_EQ(e.mass[1].random_max, 1.0);
  EXPECT_EQ(e.mass[1].origin, "keys.yaml:4: simulation.model_errors.mass[1].body");
  ASSERT_EQ(e.com_shift.size(), 1u);
  EXPECT_EQ(e.com_shift[0].body, "head");
  EXPECT_EQ(e.com_shift[0].offset_body, Eigen::Vector3d(0.01, 0.02, 0.03));
  EXPECT_EQ(e.friction_scale, 0.7);
  EXPECT_EQ(e.torque_limit_scale, 0.8);
  EXPECT_EQ(e.torque_limit_origin, "keys.yaml:7: simulation.model_errors.torque_limits");
  const sim::DisturbanceConfig d = disturbance_config(s.imperfections);
  // q's deviation covers joint angles and base orientation, v's joint and base angular rates.
  EXPECT_EQ(d.sensor.joint_position, 1e-3);
  EXPECT_EQ(d.sensor.base_orientation, 1e-3);
  EXPECT_EQ(d.sensor.joint_velocity, 2e-3);
  EXPECT_EQ(d.sensor.base_angular_velocity, 2e-3);
  EXPECT_EQ(d.sensor.base_position, 3e-3);
  EXPECT_EQ(d.sensor.base_linear_velocity, 4e-3);
  EXPECT_EQ(d.delay_ticks, 3);
  EXPECT_EQ(d.torque.absolute, 0.5);
  EXPECT_EQ(d.torque.relative, 0.25);
}

TEST(Imperfections, UnknownBodyIsNamedWithFileLineAndField) {
  const scenario::Scenario s = scenario::parse(R"(
duration: 0.1
simulation:
  model_errors:
    mass:
      - {body: torso, scale: 1.1}
)",
                                               "/data/bad_body.yaml");
  try {
    run(s);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(
        message.find("/data/bad_body.yaml:6: simulation.model_errors.mass[0].body: unknown body "
                     "'torso'"),
        std::string::npos)
        << message;
    EXPECT_NE(message.find("chest"), std::string::npos) << message;  // the valid names
  }
}

TEST(Imperfections, ModelErrorsAndTorqueNoiseNeedPhysics) {
  for (const char* text : {"simulation: {mode: ideal, model_errors: {friction: 0.5}}\n",
                           "simulation: {mode: ideal, torque_noise: {absolute: 1}}\n"}) {
    const scenario::Scenario s = scenario::parse(text, "/data/ideal.yaml");
    try {
      run(s);
      ADD_FAILURE() << "no error for " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("need the physics simulation"), std::string::npos)
          << e.what();
    }
  }
  // Sensor noise and delay do apply to the ideal simulation.
  const scenario::Scenario ok = scenario::parse(
      "duration: 0.1\nsimulation: {mode: ideal, delay: 2, sensor_noise: {q: 1.0e-3}}\n", "ok.yaml");
  EXPECT_FALSE(run(ok).summary.fell);
}

}  // namespace
}  // namespace poise::experiment

namespace poise::experiment {
namespace {

// walk_velocity's command parameters: a bad entry names its field and what was expected.
TEST(ControllerTasks, WalkVelocityErrorsNameTheField) {
  const std::pair<const char*, const char*> cases[] = {
      {"{type: walk_velocity, timeline: [{t: 1, velocity: [0.2, 0]}, {t: 0.5}]}", "timeline[1].t"},
      {"{type: walk_velocity, velocity: [0.2, 0, 0]}", "velocity"},
      {"{type: walk_velocity, timeline: [{t: 0, speed: 1}]}", "timeline[0].speed"},
      {"{type: walk_velocity, approach_speed: -1}", "approach_speed"},
  };
  for (const auto& [task, field] : cases) {
    const auto s =
        scenario::parse(std::string("controller:\n  tasks:\n    walk: ") + task + "\n", "w.yaml");
    try {
      const wbc::ControllerConfig c = controller_config(s);
      c.validate();
      ADD_FAILURE() << task << ": no error";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("walk"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace poise::experiment
