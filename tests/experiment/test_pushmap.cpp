// Push maps as data: the grid, its jobs and their `poise run` command lines, the `--push`
// option, outcomes read from summaries, collecting a folder and the terminal tables. No robot
// and no simulator: the summaries are written by hand.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "poise/experiment/pushmap.hpp"

namespace poise::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(PushGrid, DefaultIsTheIssueTable) {
  const PushGrid grid = default_push_grid();
  EXPECT_EQ(grid.magnitudes, (std::vector<double>{10, 15, 20, 25, 30}));
  EXPECT_EQ(grid.directions, 8);
  ASSERT_EQ(grid.instants.size(), 8u);
  for (int i = 0; i < 8; ++i)
    EXPECT_NEAR(grid.instants[i], 1.9 + 0.2 * i, 1e-12);
  EXPECT_EQ(grid.site, scenario::SiteName::kTorso);
  EXPECT_EQ(grid.observe, 5.0);
  EXPECT_EQ(make_jobs(grid).size(), 5u * 64u);
}

TEST(PushGrid, JobsCoverTheGridWithUnitDirections) {
  PushGrid grid;
  grid.magnitudes = {15.0, 20.0};
  grid.directions = 4;
  grid.instants = {2.5, 3.0, 3.5};
  grid.site = scenario::SiteName::kHead;
  const std::vector<PushJob> jobs = make_jobs(grid);
  ASSERT_EQ(jobs.size(), 2u * 4u * 3u);
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const PushJob& job = jobs[i];
    EXPECT_EQ(job.index, static_cast<int>(i));
    // Magnitude-major, then direction, then instant.
    EXPECT_EQ(job.magnitude, grid.magnitudes[i / 12]);
    EXPECT_NEAR(job.direction_deg, 90.0 * ((i / 3) % 4), 1e-12);
    EXPECT_EQ(job.instant, grid.instants[i % 3]);
    EXPECT_EQ(job.push.t, job.instant);
    EXPECT_EQ(job.push.site, scenario::SiteName::kHead);
    EXPECT_NEAR(job.push.impulse_world.norm(), job.magnitude, 1e-12);
    EXPECT_EQ(job.push.impulse_world.z(), 0.0);
    const double angle = std::atan2(job.push.impulse_world.y(), job.push.impulse_world.x());
    EXPECT_NEAR(
        std::remainder(angle - job.direction_deg * std::numbers::pi / 180.0, 2 * std::numbers::pi),
        0.0, 1e-12);
  }
  EXPECT_EQ(jobs[3].push.impulse_world, Eigen::Vector3d(0.0, 15.0, 0.0));  // exact zeros
  EXPECT_EQ(jobs[5].dir, "jobs/0005");
}

TEST(PushGrid, BadGridsAreNamed) {
  PushGrid grid = default_push_grid();
  grid.magnitudes = {15.0, -1.0};
  EXPECT_THROW(
      {
        try {
          grid.validate();
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("magnitudes"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  grid = default_push_grid();
  grid.directions = 0;
  EXPECT_THROW(grid.validate(), std::invalid_argument);
  grid = default_push_grid();
  grid.instants.clear();
  EXPECT_THROW(grid.validate(), std::invalid_argument);
  grid = default_push_grid();
  grid.observe = 0.0;
  EXPECT_THROW(grid.validate(), std::invalid_argument);
  EXPECT_THROW(cycle_instants(1.0, 1.6, 0), std::invalid_argument);
  EXPECT_THROW(cycle_instants(1.0, -1.0, 3), std::invalid_argument);
}

TEST(PushOption, RoundTripsAndRejectsBadText) {
  scenario::Push push;
  push.t = 2.35;
  push.impulse_world = Eigen::Vector3d(-10.606601717798213, 10.606601717798213, 0.5);
  push.site = scenario::SiteName::kLeftHand;
  const scenario::Push back = parse_push_option(format_push_option(push));
  EXPECT_DOUBLE_EQ(back.t, push.t);
  EXPECT_NEAR((back.impulse_world - push.impulse_world).norm(), 0.0, 1e-9);
  EXPECT_EQ(back.site, push.site);

  const scenario::Push torso = parse_push_option("2.5:0,15,0");
  EXPECT_EQ(torso.site, scenario::SiteName::kTorso);
  EXPECT_EQ(torso.impulse_world, Eigen::Vector3d(0, 15, 0));
  for (const char* bad : {"", "2.5", "2.5:0,15", "2.5:0,15,0,1", "x:0,15,0", "2.5:0,15,0:knee",
                          "-1:0,15,0", "2.5:0,a,0", "2.5:0,15,0:torso:extra", "2.5:0,15,0,"}) {
    EXPECT_THROW(
        {
          try {
            parse_push_option(bad);
          } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("--push"), std::string::npos) << e.what();
            throw;
          }
        },
        std::invalid_argument)
        << bad;
  }
}

TEST(PushJobs, RunArgumentsAndScenarioAgree) {
  PushGrid grid;
  grid.magnitudes = {20.0};
  grid.directions = 8;
  grid.instants = {2.1};
  grid.observe = 4.0;
  const PushJob job = make_jobs(grid)[3];  // 135 deg
  const auto args =
      run_arguments(job, grid.observe, "/s/walk.yaml", "/maps/m", scenario::SimulationMode::kIdeal);
  const std::vector<std::string> expected = {
      "run",        "/s/walk.yaml", "--out",  "/maps/m/jobs/0003",          "--summary-only",
      "--duration", "6.1",          "--push", format_push_option(job.push), "--simulation",
      "ideal"};
  EXPECT_EQ(args, expected);
  EXPECT_EQ(shell_command("/bin/poise", {"run", "a b", "it's"}), "/bin/poise run 'a b' 'it'\\''s'");

  scenario::Scenario s;
  s.duration = 15.0;
  s.pushes = {{1.0, Eigen::Vector3d(1, 0, 0), scenario::SiteName::kTorso},
              {5.0, Eigen::Vector3d(0, 1, 0), scenario::SiteName::kTorso}};
  apply_job(job, grid.observe, s);
  EXPECT_NEAR(s.duration, 6.1, 1e-12);
  ASSERT_EQ(s.pushes.size(), 3u);
  EXPECT_EQ(s.pushes[1].t, 2.1);  // sorted by time
  EXPECT_EQ(s.pushes[1].impulse_world, job.push.impulse_world);
}

json summary_json(bool fell, double fall_time, double push_t, const Eigen::Vector3d& impulse) {
  return {{"fell", fell},
          {"fall_time", fell ? json(fall_time) : json(nullptr)},
          {"fall_reason", fell ? "pelvis low" : ""},
          {"steps", 7},
          {"pushes",
           {{{"t", push_t},
             {"applied_t", push_t + 0.002},
             {"impulse", {impulse.x(), impulse.y(), impulse.z()}},
             {"site", "torso"},
             {"hand_error_at_push", 0.01},
             {"hand_back_time", push_t + 1.502},
             {"recovered_time", fell ? json(nullptr) : json(push_t + 0.902)},
             {"recovery_steps", fell ? json(nullptr) : json(2)}}}}};
}

TEST(PushOutcome, FromSummary) {
  PushGrid grid;
  grid.magnitudes = {15.0};
  grid.directions = 2;
  grid.instants = {2.5};
  const auto jobs = make_jobs(grid);
  const PushOutcome fell =
      outcome_from_summary(jobs[0], 5.0, summary_json(true, 3.7, 2.5, jobs[0].push.impulse_world));
  EXPECT_TRUE(fell.finished);
  EXPECT_FALSE(fell.survived);
  ASSERT_TRUE(fell.fall_after);
  EXPECT_NEAR(*fell.fall_after, 1.2, 1e-12);
  EXPECT_EQ(fell.fall_reason, "pelvis low");
  EXPECT_EQ(fell.steps, 7);
  ASSERT_TRUE(fell.hand_back_after);
  EXPECT_NEAR(*fell.hand_back_after, 1.5, 1e-12);
  EXPECT_NEAR(*fell.hand_error_at_push, 0.01, 1e-12);

  const PushOutcome stood =
      outcome_from_summary(jobs[1], 5.0, summary_json(false, 0, 2.5, jobs[1].push.impulse_world));
  EXPECT_TRUE(stood.survived);
  EXPECT_FALSE(stood.fall_after);
  // Its recovery from the summary's push record: two steps, 0.9 s after the push was applied.
  ASSERT_TRUE(stood.recovery_steps.has_value());
  EXPECT_EQ(*stood.recovery_steps, 2);
  EXPECT_NEAR(*stood.recovered_after, 0.9, 1e-12);
  EXPECT_TRUE(stood.multi_step());
  EXPECT_FALSE(fell.recovery_steps.has_value());
  EXPECT_FALSE(fell.multi_step());
  // A summary whose push is another one says nothing about the hand after ours.
  const PushOutcome other =
      outcome_from_summary(jobs[1], 5.0, summary_json(false, 0, 2.5, jobs[0].push.impulse_world));
  EXPECT_FALSE(other.hand_back_after);
}

TEST(PushMapFolder, CollectReadsTheManifestAndTheSummaries) {
  const fs::path dir = fs::temp_directory_path() / ("poise_pushmap_" + std::to_string(getpid()));
  fs::remove_all(dir);
  PushMap map;
  map.scenario = "walk";
  map.scenario_file = "/s/walk.yaml";
  map.simulation = scenario::SimulationMode::kPhysics;
  map.grid.magnitudes = {15.0, 30.0};
  map.grid.directions = 2;
  map.grid.instants = {2.5, 2.9};
  map.grid.observe = 5.0;
  for (const PushJob& job : make_jobs(map.grid)) {
    PushOutcome o;
    o.job = job;
    map.outcomes.push_back(o);
  }
  write_manifest(dir, map);
  // 15 N*s all stand; 30 N*s: two fall, one stands, one never finished.
  for (const PushJob& job : make_jobs(map.grid)) {
    if (job.index == 7)
      continue;
    const bool fell = job.magnitude > 20.0 && job.index != 4;
    fs::create_directories(dir / job.dir);
    std::ofstream(dir / job.dir / "summary.json")
        << summary_json(fell, job.instant + 0.8, job.instant, job.push.impulse_world).dump();
  }
  const PushMap collected = collect(dir);
  EXPECT_EQ(collected.scenario, "walk");
  EXPECT_EQ(collected.simulation, scenario::SimulationMode::kPhysics);
  ASSERT_EQ(collected.outcomes.size(), 8u);
  EXPECT_EQ(collected.survived(15.0), 4);
  EXPECT_EQ(collected.finished(15.0), 4);
  EXPECT_EQ(collected.survived(30.0), 1);
  EXPECT_EQ(collected.finished(30.0), 3);
  EXPECT_FALSE(collected.outcomes[7].finished);

  const std::string tables = format_tables(collected);
  // Every survivor recovered in two steps (summary_json): counted, and marked "ok2".
  EXPECT_EQ(collected.multi_step(15.0), 4);
  EXPECT_NE(tables.find("| 15 N*s | 4/4 | 4 |"), std::string::npos) << tables;
  EXPECT_NE(tables.find("| 30 N*s | 1/4 (1 not finished) | 1 |"), std::string::npos) << tables;
  EXPECT_NE(tables.find("   ok2"), std::string::npos) << tables;
  EXPECT_NE(tables.find("  0.80"), std::string::npos) << tables;  // fall times after the push
  // Each direction's row ends with its survivals: at 30 N*s the job that stood is one
  // direction's, the unfinished one the other's.
  int direction_sum = 0;
  for (int d = 0; d < map.grid.directions; ++d) {
    const double degrees = 360.0 * d / map.grid.directions;
    EXPECT_EQ(collected.survived(15.0, degrees), 2);
    direction_sum += collected.survived(30.0, degrees);
  }
  EXPECT_EQ(direction_sum, 1);
  EXPECT_EQ(collected.finished(30.0, 0.0) + collected.finished(30.0, 180.0), 3);
  EXPECT_NE(tables.find("| 2/2\n"), std::string::npos) << tables;
  EXPECT_NE(tables.find("(1 not finished)\n"), std::string::npos) << tables;

  const json j = to_json(collected);
  EXPECT_EQ(j["cells"].size(), 8u);
  EXPECT_EQ(j["totals"][1]["survived"], 1);
  ASSERT_EQ(j["by_direction"].size(), 4u);  // 2 magnitudes x 2 directions
  EXPECT_EQ(j["by_direction"][0]["survived"], 2);
  EXPECT_EQ(
      j["by_direction"][2]["survived"].get<int>() + j["by_direction"][3]["survived"].get<int>(), 1);
  EXPECT_EQ(j["cells"][5]["survived"], false);
  EXPECT_NEAR(j["cells"][5]["fall_after"].get<double>(), 0.8, 1e-12);
  write_map(dir, collected);
  EXPECT_TRUE(fs::exists(dir / "map.json"));

  fs::remove(dir / "jobs.json");
  EXPECT_THROW(collect(dir), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace poise::experiment
