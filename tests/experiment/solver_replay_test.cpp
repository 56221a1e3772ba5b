// "Cold = warm = reference" on the controller's own problems: a short run of Test 2 with pushes
// (scenarios/reach_push.yaml, physics) is recorded inside the test (RunOptions::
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

#include "poise/experiment/closed_loop.hpp"
#include "poise/hls/io.hpp"
#include "poise/hls/solver.hpp"
#include "poise/scenario/scenario.hpp"
#include "reference_cascade.hpp"

namespace poise::experiment {
namespace {

namespace fs = std::filesystem;

// Levels agree when |a - b| <= kAgree * max(1, |b|) (the violations are O(1e-3..1e2)).
constexpr double kAgree = 1e-7;

bool agree(double a, double b) {
  return std::abs(a - b) <= kAgree * std::max(1.0, std::abs(b));
}

// ||v_k|| of x per level, from the raw rows.
Eigen::VectorXd violations_of(const hls::Problem& problem, const Eigen::VectorXd& x) {
  auto viol = [](double ax, double lo, double up) {
    return ax > up ? ax - up : (ax < lo ? ax - lo : 0.0);
  };
  Eigen::VectorXd out(problem.num_levels());
  for (int k = 0; k < problem.num_levels(); ++k) {
    const hls::Level& level = problem.levels[static_cast<std::size_t>(k)];
    double sum = 0.0;
    for (int i = 0; i < level.rows(); ++i) {
      const double v = viol(level.A.row(i).dot(x), level.lower[i], level.upper[i]);
      sum += v * v;
    }
    for (int i = 0; i < level.bounds.size(); ++i) {
      const double v = viol(x[level.bounds.index[i]], level.bounds.lower[i], level.bounds.upper[i]);
      sum += v * v;
    }
    out[k] = std::sqrt(sum);
  }
  return out;
}

// Lexicographic comparison of the solver's level violations with the reference's: +1 if the
// solver is worse (by more than kAgree at the first level where they part), -1 if it is better
// there (by more than rounding, 1e-13 relative: the reference then gave up a level above for
// one below, which strict priorities forbid), 0 if they agree on every level.
int lexicographic_compare(const Eigen::VectorXd& mine, const Eigen::VectorXd& theirs) {
  for (int k = 0; k < mine.size(); ++k) {
    const double s = std::max(1.0, std::abs(theirs[k]));
    if (mine[k] > theirs[k] + kAgree * s)
      return +1;
    if (mine[k] < theirs[k] - 1e-13 * s)
      return -1;
  }
  return 0;
}

// The first level where a and b differ; -1 if they agree on all.
int first_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  for (int k = 0; k < a.size(); ++k)
    if (!agree(a[k], b[k]))
      return k;
  return -1;
}

struct Recorded {
  std::vector<hls::io::ProblemFile> ticks;
};

// 1.2 s of Test 2 with a push at 0.6 s, recorded once for all the tests of this file.
const Recorded& recorded() {
  static const Recorded result = [] {
    scenario::Scenario s = scenario::load(fs::path(POISE_SCENARIOS_DIR) / "reach_push.yaml");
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
  }();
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
TEST(SolverReplay, ColdEqualsWarmOnEveryTick) {
  const Recorded& run = recorded();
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
    const Eigen::VectorXd vc = violations_of(problem, cold.solution().x);
    const Eigen::VectorXd vw = violations_of(problem, warm.solution().x);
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
    const Eigen::VectorXd mine = violations_of(problem, solver.solution().x);
    const Eigen::VectorXd theirs = violations_of(problem, ref.x);
    EXPECT_LE(lexicographic_compare(mine, theirs), 0)
        << "tick " << t << ": solver " << mine.transpose() << ", reference " << theirs.transpose();
  }
}

}  // namespace
}  // namespace poise::experiment
