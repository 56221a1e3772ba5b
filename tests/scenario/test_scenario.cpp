#include "poise/scenario/scenario.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace poise::scenario {
namespace {

// The shape given in docs/scenarios.md.
constexpr const char* kExample = R"(
duration: 15.0
simulation: physics
robot: ../models/hrp2like/hrp2like.xml
hand_target:
  site: right_hand
  waypoints:
    - {t: 0.0, position: [1.0, -0.3, 0.8]}
    - {t: 4.6, position: [1.4, -0.3, 0.8]}
pushes:
  - {t: 2.5, impulse: [0.0, 15.0, 0.0], site: torso}
controller:
  tasks:
    capturability: {enabled: true}
)";

const std::filesystem::path kOrigin = "/data/runs/scenarios/example.yaml";

// Parses `text` and returns the exception message; fails the test if nothing is thrown.
std::string error_of(const std::string& text) {
  try {
    parse(text, kOrigin);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return "";
}

TEST(Scenario, ExampleShapeParses) {
  const Scenario s = parse(kExample, kOrigin);
  EXPECT_EQ(s.name, "example");
  EXPECT_DOUBLE_EQ(s.duration, 15.0);
  EXPECT_EQ(s.simulation, SimulationMode::kPhysics);
  EXPECT_EQ(s.robot, std::filesystem::path("/data/runs/models/hrp2like/hrp2like.xml"));
  ASSERT_TRUE(s.hand_target.has_value());
  EXPECT_EQ(s.hand_target->site, SiteName::kRightHand);
  ASSERT_EQ(s.hand_target->waypoints.size(), 2u);
  EXPECT_DOUBLE_EQ(s.hand_target->waypoints[1].t, 4.6);
  EXPECT_TRUE(s.hand_target->waypoints[1].position_world.isApprox(Eigen::Vector3d(1.4, -0.3, 0.8)));
  ASSERT_EQ(s.pushes.size(), 1u);
  EXPECT_DOUBLE_EQ(s.pushes[0].t, 2.5);
  EXPECT_TRUE(s.pushes[0].impulse_world.isApprox(Eigen::Vector3d(0.0, 15.0, 0.0)));
  EXPECT_EQ(s.pushes[0].site, SiteName::kTorso);
  EXPECT_EQ(s.hand_target->task, "hand") << "the default";
  ASSERT_EQ(s.controller.tasks.size(), 1u);
  EXPECT_EQ(s.controller.tasks[0].name, "capturability");
  EXPECT_EQ(s.controller.tasks[0].enabled, std::optional(true));
  EXPECT_FALSE(s.controller.empty());
}

TEST(Scenario, DefaultsWhenKeysAreOmitted) {
  const Scenario s = parse("duration: 3\n", kOrigin);
  EXPECT_DOUBLE_EQ(s.duration, 3.0);
  EXPECT_EQ(s.simulation, SimulationMode::kPhysics);
  EXPECT_TRUE(s.robot.empty());
  EXPECT_FALSE(s.hand_target.has_value());
  EXPECT_TRUE(s.pushes.empty());
  EXPECT_TRUE(s.controller.empty());
  const Scenario defaults = parse("{}", kOrigin);
  EXPECT_DOUBLE_EQ(defaults.duration, 15.0);
}

TEST(Scenario, PushSiteDefaultsToTorsoAndPushesAreSortedByTime) {
  const Scenario s = parse(R"(
pushes:
  - {t: 7.0, impulse: [-15, 0, 0]}
  - {t: 2.5, impulse: [0, 15, 0], site: head}
)",
                           kOrigin);
  ASSERT_EQ(s.pushes.size(), 2u);
  EXPECT_DOUBLE_EQ(s.pushes[0].t, 2.5);
  EXPECT_EQ(s.pushes[0].site, SiteName::kHead);
  EXPECT_EQ(s.pushes[1].site, SiteName::kTorso);
}

TEST(Scenario, UnknownTopLevelKeyListsValidKeys) {
  const std::string message = error_of("duraton: 15\n");
  EXPECT_NE(message.find("duraton"), std::string::npos) << message;
  for (const auto& key : top_level_keys()) {
    EXPECT_NE(message.find(key), std::string::npos) << key << " missing from: " << message;
  }
  EXPECT_NE(message.find("example.yaml:1"), std::string::npos) << message;
}

// yaml-cpp keeps the first of two equal keys and drops the second without a word: a second
// `controller:` line was ignored. Every map of the document is checked, in lists too.
TEST(Scenario, AKeyGivenTwiceIsAnError) {
  const std::string top = error_of("duration: 15\ncontroller: {gait: fixed}\ncontroller: {}\n");
  EXPECT_NE(top.find("example.yaml:3: controller: key 'controller' given twice (first at line 2)"),
            std::string::npos)
      << top;
  const std::string nested = error_of("controller: {gait: fixed, gait: adaptive}\n");
  EXPECT_NE(nested.find("controller.gait"), std::string::npos) << nested;
  const std::string listed =
      error_of("hand_target:\n  waypoints:\n    - {t: 0, t: 1, position: [1, 0, 1]}\n");
  EXPECT_NE(listed.find("example.yaml:3: hand_target.waypoints[0].t"), std::string::npos) << listed;
  // Equal values under different parents are fine.
  EXPECT_NO_THROW(
      parse("hand_target:\n  waypoints:\n    - {t: 0, position: [1, 0, 1]}\n"
            "    - {t: 1, position: [1, 0, 1]}\n",
            kOrigin));
}

TEST(Scenario, UnknownControllerKeyListsEveryControllerKey) {
  const std::string message = error_of("controller: {preview_interval: 0.1, gaitt: fixed}\n");
  EXPECT_NE(message.find("controller.gaitt"), std::string::npos) << message;
  for (const auto& key : controller_keys()) {
    EXPECT_NE(message.find(key.name), std::string::npos) << key.name << " in: " << message;
  }
  // A task's settings are not controller keys: the message says where they go.
  const std::string task = error_of("controller: {hand_kp: 20}\n");
  EXPECT_NE(task.find("unknown key 'hand_kp'"), std::string::npos) << task;
  EXPECT_NE(task.find("controller.tasks"), std::string::npos) << task;
}

TEST(Scenario, EveryControllerKeyParsesWithItsType) {
  for (const auto& key : controller_keys()) {
    const std::string type = key.type;
    const std::string value = type == "int"      ? "3"
                              : type == "gait"   ? "fixed"
                              : type == "bool"   ? "true"
                              : type == "budget" ? "{time_ms: 0.5, iterations: 50}"
                                                 : "0.25";
    const Scenario s =
        parse("controller: {" + std::string(key.name) + ": " + value + "}\n", kOrigin);
    EXPECT_FALSE(s.controller.empty()) << key.name;
    EXPECT_NE(error_of("controller: {" + std::string(key.name) + ": [1]}\n").find(key.name),
              std::string::npos);
  }
  const Scenario s = parse("controller: {gait: adaptive, preview_intervals: 8}\n", kOrigin);
  EXPECT_EQ(s.controller.gait, GaitMode::kAdaptive);
  EXPECT_EQ(s.controller.preview_intervals, 8);
  EXPECT_FALSE(s.controller.step_duration.has_value());
}

TEST(Scenario, WrongTypesAndValuesNameTheField) {
  struct Case {
    const char* text;
    const char* field;
    const char* expected;
  };
  const Case cases[] = {
      {"duration: -1\n", "duration", "positive"},
      {"duration: fast\n", "duration", "'fast'"},
      {"simulation: rigid\n", "simulation", "physics or ideal"},
      {"controller: {gait: free}\n", "controller.gait", "fixed or adaptive"},
      {"robot: [a]\n", "robot", "text"},
      {"pushes:\n  - {t: 1, impulse: [0, 1, 0]}\n  - {t: 2, impulse: [0, 1]}\n",
       "pushes[1].impulse", "3 numbers"},
      {"pushes:\n  - {t: 1, impulse: [0, x, 0]}\n", "pushes[0].impulse[1]", "number"},
      {"pushes:\n  - {t: 1, impulse: [0, 1, 0], site: elbow}\n", "pushes[0].site", "torso"},
      {"pushes:\n  - {impulse: [0, 1, 0]}\n", "pushes[0].t", "missing"},
      {"pushes: {t: 1}\n", "pushes", "list"},
      {"pushes:\n  - {t: 1, impulse: [0, 1, 0], when: 2}\n", "pushes[0].when", "valid keys: t"},
      {"hand_target: {waypoints: []}\n", "hand_target.waypoints", "non-empty"},
      {"hand_target: {site: torso, waypoints: [{t: 0, position: [1, 0, 1]}]}\n", "hand_target.site",
       "right_hand or left_hand"},
      {"hand_target:\n  waypoints:\n    - {t: 1, position: [1, 0, 1]}\n    - {t: 1, position: [1, "
       "0, 1]}\n",
       "hand_target.waypoints[1].t", "later than"},
      {"hand_target: {site: left_hand}\n", "hand_target.waypoints", "missing"},
      {"hand_target: {task: '', waypoints: [{t: 0, position: [1, 0, 1]}]}\n", "hand_target.task",
       "task name"},
      {"controller: {preview_intervals: 1.5}\n", "controller.preview_intervals", "integer"},
      {"controller: {step_duration: 0}\n", "controller.step_duration", "positive"},
      {"controller: 3\n", "controller", "map"},
      {"controller: {solve_budget: {time_ms: -1}}\n", "controller.solve_budget.time_ms",
       "non-negative number"},
      {"controller: {solve_budget: {iterations: -5}}\n", "controller.solve_budget.iterations",
       "non-negative integer"},
      {"controller: {solve_budget: {iterations: 2.5}}\n", "controller.solve_budget.iterations",
       "integer"},
      {"controller: {solve_budget: {time: 1}}\n", "controller.solve_budget.time", "time_ms"},
      {"controller: {solve_budget: 1.5}\n", "controller.solve_budget", "a map {time_ms"},
      {"controller: {solve_budget: {clock: monotonic}}\n", "controller.solve_budget.clock",
       "cpu (the thread's CPU time) or wall"},
      {"[1, 2]\n", "(top level)", "map"},
      // simulation in its map form
      {"simulation: [physics]\n", "simulation", "physics, ideal or a map"},
      {"simulation: {mode: rigid}\n", "simulation.mode", "physics or ideal"},
      {"simulation: {noise: 1}\n", "simulation.noise", "valid keys: mode, seed, model_errors"},
      {"simulation: {seed: -1}\n", "simulation.seed", "non-negative integer"},
      {"simulation: {seed: 1.5}\n", "simulation.seed", "non-negative integer"},
      {"simulation: {seed: 18446744073709551616}\n", "simulation.seed", "at most"},
      {"simulation: {delay: -1}\n", "simulation.delay", "non-negative integer"},
      {"simulation: {delay: 1001}\n", "simulation.delay", "0..1000"},
      {"simulation: {delay: 0.5}\n", "simulation.delay", "integer"},
      {"simulation: {sensor_noise: {q: -1e-3}}\n", "simulation.sensor_noise.q", "non-negative"},
      {"simulation: {sensor_noise: {w: 1}}\n", "simulation.sensor_noise.w",
       "valid keys: q, v, base_position, base_velocity"},
      {"simulation: {torque_noise: {absolute: x}}\n", "simulation.torque_noise.absolute", "number"},
      {"simulation: {torque_noise: 0.5}\n", "simulation.torque_noise", "map"},
      {"simulation: {model_errors: {gravity: 2}}\n", "simulation.model_errors.gravity",
       "valid keys: mass, com_shift, friction, torque_limits"},
      {"simulation: {model_errors: {mass: [{body: chest, scale: 0}]}}\n",
       "simulation.model_errors.mass[0].scale", "positive"},
      {"simulation: {model_errors: {mass: [{body: chest, scale: -1.1}]}}\n",
       "simulation.model_errors.mass[0].scale", "positive"},
      {"simulation: {model_errors: {mass: [{body: chest}]}}\n", "simulation.model_errors.mass[0]",
       "exactly one of scale"},
      {"simulation: {model_errors: {mass: [{body: chest, scale: 1, random: [1, 2]}]}}\n",
       "simulation.model_errors.mass[0]", "exactly one of scale"},
      {"simulation: {model_errors: {mass: [{random: [1.05, 0.95]}]}}\n",
       "simulation.model_errors.mass[0].random", "min <= max"},
      {"simulation: {model_errors: {mass: [{random: [0, 1]}]}}\n",
       "simulation.model_errors.mass[0].random[0]", "positive"},
      {"simulation: {model_errors: {mass: [{random: [1]}]}}\n",
       "simulation.model_errors.mass[0].random", "2 positive numbers"},
      {"simulation: {model_errors: {mass: {body: chest}}}\n", "simulation.model_errors.mass",
       "list"},
      {"simulation: {model_errors: {com_shift: [{offset: [0, 0, 0]}]}}\n",
       "simulation.model_errors.com_shift[0].body", "missing"},
      {"simulation: {model_errors: {com_shift: [{body: chest, offset: [0, 0]}]}}\n",
       "simulation.model_errors.com_shift[0].offset", "3 numbers"},
      {"simulation: {model_errors: {friction: 0}}\n", "simulation.model_errors.friction",
       "positive"},
      {"simulation: {model_errors: {torque_limits: -2}}\n", "simulation.model_errors.torque_limits",
       "positive"},
      {"base: [a]\n", "base", "text"},
  };
  for (const auto& c : cases) {
    const std::string message = error_of(c.text);
    EXPECT_NE(message.find(std::string(c.field) + ":"), std::string::npos)
        << "field " << c.field << " not in: " << message;
    EXPECT_NE(message.find(c.expected), std::string::npos)
        << "'" << c.expected << "' not in: " << message;
    EXPECT_NE(message.find(kOrigin.string()), std::string::npos) << message;
  }
}

TEST(Scenario, SimulationScalarAndMapForms) {
  EXPECT_EQ(parse("simulation: ideal\n", kOrigin).simulation, SimulationMode::kIdeal);
  const Scenario plain = parse("simulation: physics\n", kOrigin);
  EXPECT_FALSE(plain.imperfections.any());
  EXPECT_EQ(plain.imperfections.seed, 0u);
  EXPECT_EQ(parse("simulation: {mode: ideal}\n", kOrigin).simulation, SimulationMode::kIdeal);
  const Scenario s = parse(R"(
simulation:
  seed: 18446744073709551615
  model_errors:
    mass:
      - {body: chest, scale: 1.1}
      - {random: [0.95, 1.05]}
    com_shift:
      - {body: chest, offset: [0.02, 0, 0]}
    friction: 0.8
    torque_limits: 0.9
  sensor_noise: {q: 1.0e-3, v: 1.0e-2, base_position: 2.0e-3, base_velocity: 3.0e-2}
  delay: 2
  torque_noise: {absolute: 0.5, relative: 0.02}
)",
                           kOrigin);
  EXPECT_EQ(s.simulation, SimulationMode::kPhysics);
  const Imperfections& im = s.imperfections;
  EXPECT_TRUE(im.any());
  EXPECT_EQ(im.seed, 18446744073709551615ull);
  ASSERT_EQ(im.model_errors.mass.size(), 2u);
  EXPECT_EQ(im.model_errors.mass[0].body, "chest");
  EXPECT_DOUBLE_EQ(im.model_errors.mass[0].scale, 1.1);
  EXPECT_FALSE(im.model_errors.mass[0].random);
  // Where each entry came from, for the checks against the model (unknown body, ...).
  EXPECT_EQ(im.model_errors.mass[0].origin,
            kOrigin.string() + ":6: simulation.model_errors.mass[0].body");
  EXPECT_EQ(im.model_errors.mass[1].body, "all");  // no body: every body
  EXPECT_TRUE(im.model_errors.mass[1].random);
  EXPECT_DOUBLE_EQ(im.model_errors.mass[1].random_min, 0.95);
  EXPECT_DOUBLE_EQ(im.model_errors.mass[1].random_max, 1.05);
  EXPECT_EQ(im.model_errors.mass[1].origin,
            kOrigin.string() + ":7: simulation.model_errors.mass[1].body");
  ASSERT_EQ(im.model_errors.com_shift.size(), 1u);
  EXPECT_TRUE(im.model_errors.com_shift[0].offset_body.isApprox(Eigen::Vector3d(0.02, 0, 0)));
  EXPECT_EQ(im.model_errors.com_shift[0].origin,
            kOrigin.string() + ":9: simulation.model_errors.com_shift[0].body");
  EXPECT_DOUBLE_EQ(im.model_errors.friction, 0.8);
  EXPECT_DOUBLE_EQ(im.model_errors.torque_limits, 0.9);
  EXPECT_EQ(im.model_errors.torque_limits_origin,
            kOrigin.string() + ":11: simulation.model_errors.torque_limits");
  EXPECT_DOUBLE_EQ(im.sensor_noise.q, 1e-3);
  EXPECT_DOUBLE_EQ(im.sensor_noise.v, 1e-2);
  EXPECT_DOUBLE_EQ(im.sensor_noise.base_position, 2e-3);
  EXPECT_DOUBLE_EQ(im.sensor_noise.base_velocity, 3e-2);
  EXPECT_EQ(im.delay, 2);
  EXPECT_DOUBLE_EQ(im.torque_noise.absolute, 0.5);
  EXPECT_DOUBLE_EQ(im.torque_noise.relative, 0.02);
  // Only the seed is not an imperfection.
  EXPECT_FALSE(parse("simulation: {seed: 4}\n", kOrigin).imperfections.any());
  EXPECT_TRUE(parse("simulation: {delay: 1}\n", kOrigin).imperfections.any());
}

// yaml-cpp decodes the escapes \N and \_ to lone bytes (0x85, 0xa0), not UTF-8: such a text is an
// error with its line (a make fuzz finding: to_yaml's output of it did not parse).
TEST(Scenario, EscapesThatAreNotUtf8AreAnError) {
  for (const char* text : {"name: x\ndescription: \"a\\Nb\"\n", "description: \"a\\_b\"\n"}) {
    try {
      parse(text, "/x/e.yaml");
      FAIL() << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("not UTF-8 after its escapes"), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("/x/e.yaml:"), std::string::npos) << e.what();
    }
  }
}

// to_yaml writes what parse reads back unchanged (origins aside: they name the text read).
Scenario without_origins(Scenario s) {
  s.source.clear();
  for (auto& m : s.imperfections.model_errors.mass)
    m.origin.clear();
  for (auto& c : s.imperfections.model_errors.com_shift)
    c.origin.clear();
  s.imperfections.model_errors.friction_origin.clear();
  s.imperfections.model_errors.torque_limits_origin.clear();
  const auto forget_lines = [](TaskEntry& entry) {
    entry.line = 0;
    entry.lines.clear();
  };
  for (TaskEntry& entry : s.controller.tasks)
    forget_lines(entry);
  if (s.controller.hierarchy) {
    for (auto& level : *s.controller.hierarchy) {
      for (TaskEntry& entry : level)
        forget_lines(entry);
    }
  }
  return s;
}

TEST(Scenario, ToYamlReadsBackUnchanged) {
  for (const char* text : {kExample, "{}", R"(
name: "odd \"name\"\t"
description: "line 1\nline 2 \\ done"
duration: 0.1234567890123
simulation:
  mode: ideal
  seed: 99
  model_errors:
    mass: [{body: chest, scale: 1.1}, {random: [0.95, 1.05]}]
    com_shift: [{body: chest, offset: [0.02, -1e-7, 3]}]
    torque_limits: 0.5
  sensor_noise: {q: 1.0e-3}
  delay: 7
  torque_noise: {relative: 0.125}
hand_target:
  site: left_hand
  task: "grip 2"
  waypoints: [{t: 0, position: [1, 2, 3]}, {t: 0.1, position: [-0.1, 0.30000000000000004, 1e-300]}]
pushes: [{t: 2, impulse: [1, 2, 3], site: head}, {t: 1, impulse: [0, 0, 0]}]
controller: {gait: adaptive, preview_intervals: 9, max_iterations: 3, solve_budget: {time_ms: 0.25, iterations: 7, clock: wall}, tasks: {hand: {kp: 0.1}}}
)",
                           R"(
controller: {solve_budget: {iterations: 0, clock: cpu}}
)",
                           R"(
controller:
  hierarchy:
    - [joint_limits, {name: "odd name", weight: 0.5}]
    - [{name: gaze, type: site_orientation, look_at: [2, 0, 1.25], on: on, label: "1"}]
  tasks:
    hand: {level: 4.5, weight: 2, enabled: true, target: {waypoints: [{t: 0, position: [1, 0, 1]}]}}
    extra: {type: site_position, none: ~, flag: false, big: 12345678901234567890, neg: -7,
            text: "true", nested: {a: [[], {}], b: 1e-300}}
    empty:
)"}) {
    const Scenario s = parse(text, kOrigin);
    const std::string yaml = to_yaml(s);
    const Scenario back = parse(yaml, kOrigin);
    EXPECT_EQ(without_origins(back), without_origins(s)) << yaml;
    EXPECT_EQ(to_yaml(back), yaml);
  }
  // Texts with control characters, C1 ones included (U+0080 by its escape, U+0085 written
  // itself), and DEL come back unchanged.
  {
    const Scenario s = parse("description: \"a\\x80b\u0085c\\x7fd\\te\"\n", kOrigin);
    EXPECT_EQ(s.description,
              "a\xc2\x80"
              "b\xc2\x85"
              "c\x7f"
              "d\te");
    const Scenario back = parse(to_yaml(s), kOrigin);
    EXPECT_EQ(back.description, s.description) << to_yaml(s);
  }
  // And the comparison sees a difference.
  Scenario a = parse(kExample, kOrigin), b = a;
  b.pushes[0].impulse_world.x() += 1e-12;
  EXPECT_FALSE(a == b);
}

TEST(Scenario, ErrorsCarryTheLineNumber) {
  const std::string message =
      error_of("duration: 15\npushes:\n  - {t: 1, impulse: [0, 1, 0]}\n  - {t: 2, impulse: 4}\n");
  EXPECT_NE(message.find("example.yaml:4: pushes[1].impulse"), std::string::npos) << message;
}

TEST(Scenario, InvalidYamlIsReportedWithTheFile) {
  const std::string message = error_of("duration: [1, 2\n");
  EXPECT_NE(message.find("example.yaml"), std::string::npos) << message;
  EXPECT_NE(message.find("not valid YAML"), std::string::npos) << message;
}

// YAML is Unicode text. A byte that is not UTF-8 (the scenario fuzz target found one in a task
// parameter's key: read, but to_yaml's output of it did not parse) is an error with its line.
TEST(Scenario, TextThatIsNotPrintableUtf8IsRejectedWithItsLine) {
  const std::string message = error_of("duration: 15\nname: \"a\xfe\xff-b\"\n");
  EXPECT_NE(message.find("example.yaml:2: not valid UTF-8 (byte 0xfe)"), std::string::npos)
      << message;
  EXPECT_NE(error_of("name: \"\xc0\xaf\"\n").find("not valid UTF-8"), std::string::npos)
      << "an overlong form";
  EXPECT_NE(error_of("name: \"\xed\xa0\x80\"\n").find("not valid UTF-8"), std::string::npos)
      << "a surrogate";
  EXPECT_NE(error_of("name: \"\xe2\x82\"\n").find("not valid UTF-8"), std::string::npos)
      << "a truncated sequence";
  // Control characters YAML does not allow (yaml-cpp read "site\0_orientation" as "site", 0xa0,
  // "orientation"): a NUL, DEL, a C1 control.
  const std::string nul = error_of(std::string("duration: 15\nname: a\0b\n", 23));
  EXPECT_NE(nul.find("example.yaml:2: control character (byte 0x00)"), std::string::npos) << nul;
  EXPECT_NE(error_of("name: a\x7f\n").find("control character"), std::string::npos) << "DEL";
  EXPECT_NE(error_of("name: \"\xc2\x81\"\n").find("control character"), std::string::npos)
      << "U+0081";
  // Well-formed UTF-8 stays accepted, tabs included.
  EXPECT_EQ(
      parse("duration: 15\nname: \"\xc3\xa9t\xc3\xa9 \xe2\x86\x92 \xf0\x9f\xa4\x96\"\n", kOrigin)
          .name,
      "\xc3\xa9t\xc3\xa9 \xe2\x86\x92 \xf0\x9f\xa4\x96");
}

TEST(Scenario, ActiveWaypointIndex) {
  const Scenario s = parse(kExample, kOrigin);
  const HandTarget& target = *s.hand_target;
  EXPECT_EQ(target.active_index(-0.1), -1);
  EXPECT_EQ(target.active_index(0.0), 0);
  EXPECT_EQ(target.active_index(4.599), 0);
  EXPECT_EQ(target.active_index(4.6), 1);
  EXPECT_EQ(target.active_index(100.0), 1);
}

class ScenarioFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("poise_scenario_test_" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_ / "sub");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& relative, const std::string& text) {
    const auto path = dir_ / relative;
    std::ofstream(path) << text;
    return path;
  }
  std::filesystem::path dir_;
};

TEST_F(ScenarioFile, RelativePathsResolveAgainstTheFile) {
  const auto file = write("sub/walk.yaml", "robot: ../models/robot.xml\n");
  const Scenario s = load(file);
  EXPECT_EQ(s.robot, (dir_ / "models/robot.xml").lexically_normal());
  EXPECT_EQ(s.name, "walk");
  EXPECT_EQ(s.source, file.lexically_normal());
  const auto absolute = write("abs.yaml", "robot: /opt/model.xml\n");
  EXPECT_EQ(load(absolute).robot, std::filesystem::path("/opt/model.xml"));
}

TEST_F(ScenarioFile, MissingFileIsNamed) {
  const auto missing = dir_ / "nope.yaml";
  try {
    load(missing);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
}

TEST_F(ScenarioFile, BadContentNamesTheFile) {
  const auto file = write("bad.yaml", "duration: 1\nsimulation: 3\n");
  try {
    load(file);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() + ":2: simulation"), std::string::npos)
        << e.what();
  }
}

TEST_F(ScenarioFile, BaseFileIsReadFirstAndKeysReplaceItsValues) {
  write("base.yaml", R"(
duration: 9
robot: models/robot.xml
hand_target: {waypoints: [{t: 0, position: [1, 0, 1]}]}
pushes: [{t: 1, impulse: [0, 5, 0]}]
simulation: {mode: ideal, delay: 3}
)");
  const auto child = write("sub/child.yaml", R"(
base: ../base.yaml
duration: 4
simulation: {model_errors: {friction: 0.5}}
)");
  const Scenario s = load(child);
  EXPECT_EQ(s.name, "child");
  EXPECT_EQ(s.source, child.lexically_normal());
  EXPECT_DOUBLE_EQ(s.duration, 4.0);                                   // replaced
  EXPECT_EQ(s.robot, (dir_ / "models/robot.xml").lexically_normal());  // the base's, its folder
  ASSERT_TRUE(s.hand_target.has_value());                              // inherited
  EXPECT_EQ(s.pushes.size(), 1u);
  // `simulation:` is replaced as a whole: the base's mode and delay are gone.
  EXPECT_EQ(s.simulation, SimulationMode::kPhysics);
  EXPECT_EQ(s.imperfections.delay, 0);
  EXPECT_DOUBLE_EQ(s.imperfections.model_errors.friction, 0.5);
  const auto grandchild = write("g.yaml", "base: sub/child.yaml\npushes: []\n");
  EXPECT_TRUE(load(grandchild).pushes.empty());
  EXPECT_DOUBLE_EQ(load(grandchild).duration, 4.0);
}

TEST_F(ScenarioFile, BaseErrorsNameTheirFiles) {
  const auto missing = write("a.yaml", "duration: 2\nbase: nope.yaml\n");
  try {
    load(missing);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(missing.string() + ":2: base: cannot read"), std::string::npos)
        << message;
    EXPECT_NE(message.find("nope.yaml"), std::string::npos) << message;
  }
  const auto bad_base = write("bad.yaml", "duration: -3\n");
  const auto child = write("b.yaml", "base: bad.yaml\n");
  try {
    load(child);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(bad_base.string() + ":1: duration"), std::string::npos)
        << e.what();
  }
  const auto one = write("one.yaml", "base: two.yaml\n");
  write("two.yaml", "base: one.yaml\n");
  try {
    load(one);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("already in this chain"), std::string::npos) << e.what();
  }
  const auto device = write("dev.yaml", "base: /dev/zero\n");
  EXPECT_THROW(load(device), std::invalid_argument);  // not a regular file: never read
}

// controller.tasks: task keys apart, the type's parameters as JSON (YAML 1.2 core scalars), the
// line of every value.
TEST(Scenario, TasksAreReadWithTheirParametersAndLines) {
  const Scenario s = parse(R"(controller:
  tasks:
    torso_orientation: {level: 4, weight: 10}
    swing_jerk: {enabled: false}
    head_level:
      type: site_orientation
      level: 3.5
      site: head
      axes: [roll, pitch, y]
      label: "1"
      on: on
      gain: 2
      scale: 0.5e1
      none: ~
      target:
        waypoints:
          - {t: 1, position: [1, 0, 1]}
)",
                           kOrigin);
  const auto& tasks = s.controller.tasks;
  ASSERT_EQ(tasks.size(), 3u);
  EXPECT_FALSE(s.controller.empty());
  EXPECT_EQ(tasks[0].name, "torso_orientation");
  EXPECT_EQ(tasks[0].field, "controller.tasks.torso_orientation");
  EXPECT_EQ(tasks[0].level, 4.0);
  EXPECT_EQ(tasks[0].weight, 10.0);
  EXPECT_TRUE(tasks[0].params.empty());
  EXPECT_EQ(tasks[1].enabled, false);
  const TaskEntry& h = tasks[2];
  EXPECT_EQ(h.type, "site_orientation");
  EXPECT_EQ(h.level, 3.5);
  EXPECT_EQ(h.line, 6);
  EXPECT_EQ(h.params["site"], "head");
  EXPECT_EQ(h.params["axes"], nlohmann::json({"roll", "pitch", "y"})) << "y is a text, not true";
  EXPECT_EQ(h.params["label"], "1") << "quoted: a text";
  EXPECT_EQ(h.params["on"], "on");
  EXPECT_TRUE(h.params["gain"].is_number_integer());
  EXPECT_EQ(h.params["scale"], 5.0);
  EXPECT_TRUE(h.params["none"].is_null());
  EXPECT_EQ(h.params["target"]["waypoints"][0]["position"][2], 1);
  EXPECT_FALSE(h.params.contains("type")) << "task keys are not parameters";
  EXPECT_EQ(h.line_of("site"), 8);
  EXPECT_EQ(h.line_of("type"), 6);
  EXPECT_EQ(h.line_of("target.waypoints[0].position[1]"), 17);
  EXPECT_EQ(h.line_of("target.waypoints[3].t"), 17) << "the longest known prefix";
  EXPECT_EQ(h.line_of("nothing_here"), 6) << "the entry's own line";
}

TEST(Scenario, HierarchyIsAListOfLevels) {
  const Scenario s = parse(R"(controller:
  hierarchy:
    - [joint_limits, contact_bounds]
    - - dynamics
      - {name: gaze, type: site_orientation, look_at: [2, 0, 1]}
    - [{name: posture, weight: 0.1}]
)",
                           kOrigin);
  ASSERT_TRUE(s.controller.hierarchy.has_value());
  const auto& levels = *s.controller.hierarchy;
  ASSERT_EQ(levels.size(), 3u);
  EXPECT_EQ(levels[0][1].name, "contact_bounds");
  EXPECT_EQ(levels[0][1].level, 0.0);
  EXPECT_EQ(levels[1][1].name, "gaze");
  EXPECT_EQ(levels[1][1].field, "controller.hierarchy[1].gaze");
  EXPECT_EQ(levels[1][1].level, 1.0);
  EXPECT_EQ(levels[1][1].type, "site_orientation");
  EXPECT_EQ(levels[1][1].params["look_at"], nlohmann::json({2, 0, 1}));
  EXPECT_FALSE(levels[1][1].params.contains("name"));
  EXPECT_EQ(levels[2][0].weight, 0.1);
  EXPECT_EQ(levels[2][0].line, 6);
}

TEST(Scenario, BadTaskEntriesNameTheField) {
  struct Case {
    const char* text;
    const char* where;
    const char* expected;
  };
  const Case cases[] = {
      {"controller:\n  tasks: [a]\n", "example.yaml:2: controller.tasks", "map"},
      {"controller:\n  tasks:\n    a: 3\n", "example.yaml:3: controller.tasks.a", "map"},
      {"controller:\n  tasks:\n    a: {weight: -1}\n", "example.yaml:3: controller.tasks.a.weight",
       "non-negative"},
      {"controller:\n  tasks:\n    a:\n      enabled: 2\n",
       "example.yaml:4: controller.tasks.a.enabled", "true or false"},
      {"controller:\n  tasks:\n    a: {type: [1]}\n", "controller.tasks.a.type", "text"},
      {"controller:\n  hierarchy: []\n", "controller.hierarchy", "list of levels"},
      {"controller:\n  hierarchy:\n    - []\n", "example.yaml:3: controller.hierarchy[0]",
       "non-empty"},
      {"controller:\n  hierarchy:\n    - [a, {weight: 1}]\n", "controller.hierarchy[0][1].name",
       "missing"},
      {"controller:\n  hierarchy:\n    - [a]\n    - [b, a]\n",
       "example.yaml:4: controller.hierarchy[1].a", "already"},
      {"controller:\n  hierarchy:\n    - [{name: a, level: 2}]\n",
       "controller.hierarchy[0].a.level", "place of its list"},
      {"controller:\n  tasks:\n    a: {p: {x: 1, x: 2}}\n", "controller.tasks.a.p.x", "twice"},
      // Task names are identifiers (a make fuzz finding: a 1.3 kB key that to_yaml could not
      // write back as a flow key, tests/fuzz/regressions/scenario/long_task_name.yaml).
      {"controller:\n  tasks:\n    \"a\\x1b\": {}\n", "example.yaml:3: controller.tasks",
       "1 to 64 printable"},
      {"controller:\n  tasks:\n    "
       "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa: {}\n",
       "example.yaml:3: controller.tasks", "1 to 64 printable"},
      {"controller:\n  hierarchy:\n    - [\"a\\x1b\"]\n",
       "example.yaml:3: controller.hierarchy[0][0]", "task name"},
  };
  for (const auto& c : cases) {
    const std::string message = error_of(c.text);
    EXPECT_NE(message.find(c.where), std::string::npos) << c.where << " not in: " << message;
    EXPECT_NE(message.find(c.expected), std::string::npos)
        << "'" << c.expected << "' not in: " << message;
  }
}

// The project's own scenarios all load and say what the acceptance tests expect of them (each
// also runs in tests/experiment/test_closedloop.cpp).
TEST(ProjectScenarios, AllLoad) {
  const std::filesystem::path dir = POISE_SCENARIOS_DIR;
  const Scenario reach = load(dir / "reach.yaml");
  ASSERT_TRUE(reach.hand_target.has_value());
  EXPECT_GE(reach.hand_target->waypoints.size(), 4u);
  EXPECT_TRUE(reach.pushes.empty());
  EXPECT_FALSE(reach.robot.empty());
  EXPECT_TRUE(std::filesystem::path(reach.robot).is_absolute());

  const Scenario push = load(dir / "reach_push.yaml");
  ASSERT_EQ(push.pushes.size(), 2u);
  EXPECT_GT(push.pushes[0].impulse_world.y(), 0.0);  // from the right: towards +y
  EXPECT_LT(push.pushes[1].impulse_world.x(), 0.0);  // from the front: towards -x
  EXPECT_NEAR(push.pushes[0].impulse_world.norm(), 15.0, 1e-12);
  EXPECT_NEAR(push.pushes[1].impulse_world.norm(), 15.0, 1e-12);

  EXPECT_FALSE(load(dir / "paper" / "ablation_no_hand.yaml").hand_target.has_value());
  const Scenario no_capture = load(dir / "paper" / "ablation_no_capturability.yaml");
  EXPECT_EQ(no_capture.controller.gait, std::optional(GaitMode::kFixed));
  ASSERT_EQ(no_capture.controller.tasks.size(), 1u);
  EXPECT_EQ(no_capture.controller.tasks[0].name, "capturability");
  EXPECT_EQ(no_capture.controller.tasks[0].enabled, std::optional(false));
  const Scenario two = load(dir / "two_hands.yaml");
  ASSERT_EQ(two.controller.tasks.size(), 1u);
  EXPECT_EQ(two.controller.tasks[0].name, "left_hand");
  EXPECT_EQ(two.controller.tasks[0].params["site"], "left_hand");
  const Scenario gaze = load(dir / "gaze.yaml");
  ASSERT_EQ(gaze.controller.tasks.size(), 1u);
  EXPECT_TRUE(gaze.controller.tasks[0].params.contains("look_at"));
  const Scenario table = load(dir / "table.yaml");
  ASSERT_EQ(table.controller.tasks.size(), 1u);
  EXPECT_EQ(table.controller.tasks[0].type, "site_in_halfspace");

  // The robustness scenarios are Test 2 with imperfections.
  int robust = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "robust")) {
    if (entry.path().extension() != ".yaml")
      continue;
    const Scenario s = load(entry.path());
    EXPECT_TRUE(s.imperfections.any()) << entry.path();
    EXPECT_EQ(s.pushes.size(), push.pushes.size()) << entry.path();
    ASSERT_TRUE(s.hand_target.has_value()) << entry.path();
    EXPECT_EQ(s.hand_target->waypoints.size(), push.hand_target->waypoints.size());
    ++robust;
  }
  EXPECT_GE(robust, 6);

  // Every scenario loads; those of paper/ and robust/ (Test 2 of paper/ with imperfections) are
  // the paper's controller (gait: fixed) and the rest, robots/ too, run the default one.
  int paper = 0, others = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml")
      continue;
    const Scenario s = load(entry.path());
    const auto folder = entry.path().parent_path().filename();
    if (folder == "paper" || folder == "robust") {
      EXPECT_EQ(s.controller.gait, std::optional(GaitMode::kFixed)) << entry.path();
      ++paper;
    } else {
      EXPECT_FALSE(s.controller.gait.has_value()) << entry.path();
      ++others;
    }
  }
  EXPECT_GE(paper, 10);
  EXPECT_GE(others, 12);
}

}  // namespace
}  // namespace poise::scenario
