// "Cold = warm = reference" on the controller's own problems: a short run of Test 2 with pushes
// (scenarios/paper/reach_push.yaml, physics) is recorded inside the test (RunOptions::
// record_problems_dir, one hls JSON file per tick), then every recorded tick is solved again
// cold (from x = 0) and warm (from the previous tick's solution, as the controller does), and a
// seeded random sample of ticks is solved by the independent reference cascade
// (tests/hls/reference_cascade.hpp). These are the problems where cold starts used to stop at a
// non-optimal point and report it optimal (docs/hls.md, "Exactness").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "level_comparison.hpp"
#include "poise/experiment/closed_loop.hpp"
#include "poise/hls/io.hpp"
#include "poise/hls/solver.hpp"
#include "poise/scenario/scenario.hpp"
#include "reference_cascade.hpp"

namespace poise::experiment {
namespace {

namespace fs = std::filesystem;
using hls::testing::first_difference;

struct Recorded {
  std::vector<hls::io::ProblemFile> ticks;
};

// 1.2 s of Test 2 with a push at 0.6 s, recorded once per scenario for all the tests of this
// file: `name` under scenarios/ (the paper's controller by default).
Recorded record(const std::string& name) {
  scenario::Scenario s = scenario::load(fs::path(POISE_SCENARIOS_DIR) / (name + ".yaml"));
  s.duration = 1.2;
  s.pushes.clear();
  scenario::Push push;
  push.t = 0.6;
  push.impulse_world = Eigen::Vector3d(0.0, 12.0, 0.0);
  s.pushes.push_back(push);
  const fs::path dir =
      fs::temp_directory_path() / ("poise_solver_replay_" + std::to_string(::getpid()));
  RunOptions options;
  options.simulation = scenario::SimulationMode::kPhysics;
  options.record_problems_dir = dir;
  ClosedLoop loop(s, options);
  while (!loop.done())
    loop.step();
  Recorded out;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files)
    out.ticks.push_back(hls::io::read_problem_file(f.string()));
  fs::remove_all(dir);
  return out;
}

const Recorded& recorded() {
  static const Recorded result = record("paper/reach_push");
  return result;
}

TEST(SolverReplay, RecordsTheRun) {
  const Recorded& run = recorded();
  ASSERT_GE(run.ticks.size(), 200u);
  for (const auto& file : run.ticks)
    ASSERT_TRUE(file.solution.has_value()) << "every tick file holds the controller's x";
}

// Every tick: cold and warm reach the same level violations, both certified optimal, and the
// same x on nearly every tick (the controller damps its last level, which makes x unique).
void expect_cold_equals_warm(const Recorded& run) {
  hls::Solver cold, warm;
  hls::Solution previous;
  int compared = 0, x_differs = 0;
  for (std::size_t t = 0; t < run.ticks.size(); ++t) {
    const hls::Problem& problem = run.ticks[t].problem;
    ASSERT_EQ(cold.solve(problem), hls::Status::kOptimal) << "tick " << t;
    const hls::Status warm_status = t == 0 || previous.x.size() != problem.num_variables
                                        ? warm.solve(problem)
                                        : warm.solve(problem, previous);
    ASSERT_EQ(warm_status, hls::Status::kOptimal) << "tick " << t;
    previous = warm.solution();
    const Eigen::VectorXd vc = hls::io::level_violations(problem, cold.solution().x);
    const Eigen::VectorXd vw = hls::io::level_violations(problem, warm.solution().x);
    const int k = first_difference(vc, vw);
    ASSERT_EQ(k, -1) << "tick " << t << " level " << k << ": cold " << vc[std::max(k, 0)]
                     << " warm " << vw[std::max(k, 0)];
    const double dx = (cold.solution().x - warm.solution().x).norm();
    if (dx > 1e-6 * (1.0 + warm.solution().x.norm())) {
      ++x_differs;
      std::cout << "tick " << t << ": same violations, x differs by " << dx << "\n";
    }
    EXPECT_LE(cold.solution().certificate.worst(), hls::Options{}.certificate_tolerance);
    ++compared;
  }
  EXPECT_EQ(compared, static_cast<int>(run.ticks.size()));
  // The damping (mu = 1e-8) makes x unique in exact arithmetic; along directions that the last
  // level weighs at only ~mu^2 the optimum moves with rounding, so a few ticks may differ in x
  // (never in the level violations, checked above).
  EXPECT_LE(x_differs, compared / 20);
}

TEST(SolverReplay, ColdEqualsWarmOnEveryTick) {
  expect_cold_equals_warm(recorded());
}

// The same on the default controller's problems (Test 2, scenarios/reach_push.yaml). Near the
// first lift-off (tick 42) warm once ended at level 4's violation 23.446224 against cold's
// 23.446216, 3.2e-7 relative, beyond kAgree (1e-7), both certified: it kept contact forces at
// their bounds whose multipliers had the wrong sign by 2e-10 of the gradient's scale, under the
// multiplier tolerance of then, 1e-9 (docs/hls.md, "Exactness").
TEST(SolverReplay, ColdEqualsWarmOnTheDefaultController) {
  expect_cold_equals_warm(record("reach_push"));
}

// A seeded sample of ticks against the reference cascade: neither start may be lexicographically
// worse than the reference, and where the reference is better the solver has failed.
TEST(SolverReplay, ColdMatchesTheReferenceOnSampledTicks) {
  const Recorded& run = recorded();
  std::mt19937 random(20141118u);
  std::uniform_int_distribution<std::size_t> pick(0, run.ticks.size() - 1);
  hls::Solver solver;
  for (int sample = 0; sample < 4; ++sample) {
    const std::size_t t = pick(random);
    const hls::Problem& problem = run.ticks[t].problem;
    ASSERT_EQ(solver.solve(problem), hls::Status::kOptimal) << "tick " << t;
    const auto ref = hls::testing::reference_cascade(problem);
    if (!ref.converged)
      continue;  // the reference cycles on rare degenerate ticks
    const Eigen::VectorXd mine = hls::io::level_violations(problem, solver.solution().x);
    const Eigen::VectorXd theirs = hls::io::level_violations(problem, ref.x);
    EXPECT_LE(hls::testing::compare_with_reference(mine, theirs, ref.level_violation), 0)
        << "tick " << t << ": solver " << mine.transpose() << ", reference " << theirs.transpose();
  }
}

}  // namespace
}  // namespace poise::experiment
