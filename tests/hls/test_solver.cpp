// The solver against the independent reference cascade, on random and degenerate hierarchies.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "poise/hls/solver.hpp"
#include "random_problems.hpp"
#include "reference_cascade.hpp"

namespace poise::hls {
namespace {

using testing::ProblemGenerator;
using testing::reference_cascade;

double row_violation(double ax, double lower, double upper) {
  if (ax > upper)
    return ax - upper;
  if (ax < lower)
    return ax - lower;
  return 0.0;
}

// ||v_k|| of x, recomputed from the problem.
Eigen::VectorXd violations_of(const Problem& problem, const Eigen::VectorXd& x) {
  Eigen::VectorXd out(problem.num_levels());
  for (int k = 0; k < problem.num_levels(); ++k) {
    const Level& level = problem.levels[static_cast<std::size_t>(k)];
    double sum = 0.0;
    for (int i = 0; i < level.rows(); ++i) {
      const double v = row_violation(level.A.row(i).dot(x), level.lower[i], level.upper[i]);
      sum += v * v;
    }
    for (int i = 0; i < level.bounds.size(); ++i) {
      const double v =
          row_violation(x[level.bounds.index[i]], level.bounds.lower[i], level.bounds.upper[i]);
      sum += v * v;
    }
    out[k] = std::sqrt(sum);
  }
  return out;
}

int reference_failures = 0;

// Under the sanitizers (CI label `sanitize`, often unoptimized) run a fifth of the random trials.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kTrialDivisor = 5;
#else
constexpr int kTrialDivisor = 1;
#endif

bool close(double a, double b, double tol = 1e-7) {
  return std::abs(a - b) <= tol * std::max(1.0, std::abs(b));
}

std::string describe(const Problem& p) {
  std::ostringstream s;
  s << "n=" << p.num_variables << " levels=" << p.num_levels() << " rows:";
  for (const Level& l : p.levels)
    s << " " << l.rows() << "+" << l.bounds.size() << "b";
  return s.str();
}

// Solves cold and checks each level's violation against the reference; returns false on a
// mismatch (and reports it through gtest).
::testing::AssertionResult matches_reference(Solver& solver, const Problem& problem,
                                             const std::string& what) {
  const Status status = solver.solve(problem);
  const Solution& sol = solver.solution();
  if (status != Status::kOptimal) {
    return ::testing::AssertionFailure()
           << what << ": status " << to_string(status) << " " << describe(problem);
  }
  if (!sol.x.allFinite()) {
    return ::testing::AssertionFailure() << what << ": non-finite x";
  }
  const auto ref = reference_cascade(problem);
  if (!ref.converged) {
    ++reference_failures;  // the reference cycles on rare degenerate draws; counted, bounded
    return ::testing::AssertionSuccess();
  }
  const Eigen::VectorXd mine = violations_of(problem, sol.x);
  for (int k = 0; k < problem.num_levels(); ++k) {
    if (!close(mine[k], ref.level_violation[k]) || !close(sol.level_violation[k], mine[k], 1e-9)) {
      return ::testing::AssertionFailure()
             << what << ": level " << k << " violation " << mine[k] << " (reported "
             << sol.level_violation[k] << ") vs reference " << ref.level_violation[k] << " "
             << describe(problem) << " iterations " << sol.iterations;
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(SolverReference, ThousandsOfSmallRandomHierarchies) {
  ProblemGenerator gen(12345);
  Solver solver;
  for (int trial = 0; trial < 3000 / kTrialDivisor; ++trial) {
    const Problem problem = gen.random_problem(6, 4, 6, 3);
    ASSERT_TRUE(matches_reference(solver, problem, "small trial " + std::to_string(trial)));
  }
  EXPECT_LE(reference_failures, 10) << "the reference failed too often to be a reference";
}

TEST(SolverReference, MediumRandomHierarchies) {
  ProblemGenerator gen(777);
  Solver solver;
  for (int trial = 0; trial < 300 / kTrialDivisor; ++trial) {
    const Problem problem = gen.random_problem(16, 5, 14, 8);
    ASSERT_TRUE(matches_reference(solver, problem, "medium trial " + std::to_string(trial)));
  }
}

TEST(SolverReference, ControllerShapedHierarchies) {
  ProblemGenerator gen(99);
  Solver solver;
  for (int trial = 0; trial < 40 / kTrialDivisor; ++trial) {
    const Problem problem = gen.controller_like(24, 12, 16, 8, 2, 14, trial % 2 == 0 ? 0.3 : 2.0);
    ASSERT_TRUE(matches_reference(solver, problem, "controller trial " + std::to_string(trial)));
  }
}

TEST(SolverReference, DegenerateFamilies) {
  Solver solver;
  for (unsigned seed = 1; seed <= 60 / kTrialDivisor; ++seed) {
    for (const auto& named : testing::degenerate_families(seed)) {
      ASSERT_TRUE(
          matches_reference(solver, named.problem, named.name + " seed " + std::to_string(seed)));
    }
  }
}

TEST(SolverWarmStart, WarmAndColdAgree) {
  ProblemGenerator gen(4242);
  Solver cold, warm;
  for (int trial = 0; trial < 400 / kTrialDivisor; ++trial) {
    Problem problem = gen.random_problem(10, 4, 10, 5);
    warm.solve(problem);
    for (int step = 0; step < 4; ++step) {
      // Perturb every number a little, as consecutive control ticks do.
      for (Level& level : problem.levels) {
        for (int i = 0; i < level.rows(); ++i) {
          level.A.row(i) += 0.05 * Eigen::VectorXd::NullaryExpr(level.A.cols(), [&] {
                                     return gen.normal();
                                   }).transpose();
          const double shift = 0.05 * gen.normal();
          level.lower[i] += shift;
          level.upper[i] += shift;
        }
      }
      const Solution previous = warm.solution();
      ASSERT_EQ(warm.solve(problem, previous), Status::kOptimal);
      ASSERT_EQ(cold.solve(problem), Status::kOptimal);
      const Eigen::VectorXd vw = violations_of(problem, warm.solution().x);
      const Eigen::VectorXd vc = violations_of(problem, cold.solution().x);
      for (int k = 0; k < problem.num_levels(); ++k) {
        ASSERT_TRUE(close(vw[k], vc[k])) << "trial " << trial << " step " << step << " level " << k
                                         << ": warm " << vw[k] << " cold " << vc[k];
      }
    }
  }
}

TEST(SolverWarmStart, ResolvingTheSameProblemFromItsSolutionIsImmediate) {
  ProblemGenerator gen(5);
  Solver solver;
  for (int trial = 0; trial < 100 / kTrialDivisor; ++trial) {
    const Problem problem = gen.controller_like(20, 8, 14, 6, 2, 12, 0.3);
    ASSERT_EQ(solver.solve(problem), Status::kOptimal);
    const Solution first = solver.solution();
    ASSERT_EQ(solver.solve(problem, first), Status::kOptimal);
    EXPECT_LE(solver.solution().iterations, first.iterations);
    for (int k = 0; k < problem.num_levels(); ++k) {
      EXPECT_TRUE(close(solver.solution().level_violation[k], first.level_violation[k]));
    }
  }
}

TEST(SolverOptions, IterationCapReturnsIterationLimitWithFiniteX) {
  ProblemGenerator gen(31);
  Options options;
  options.max_iterations = 2;
  Solver solver(options);
  int limited = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Problem problem = gen.controller_like(20, 6, 20, 10, 2, 15, 0.1);
    const Status status = solver.solve(problem);
    EXPECT_TRUE(solver.solution().x.allFinite());
    EXPECT_EQ(solver.solution().level_violation.size(), problem.num_levels());
    if (status == Status::kIterationLimit) {
      ++limited;
      EXPECT_LE(solver.solution().iterations, options.max_iterations);
    }
  }
  EXPECT_GT(limited, 0);
}

TEST(SolverActiveSet, StatesAreConsistentWithX) {
  ProblemGenerator gen(8);
  Solver solver;
  for (int trial = 0; trial < 300 / kTrialDivisor; ++trial) {
    const Problem problem = gen.random_problem(8, 4, 8, 4);
    ASSERT_EQ(solver.solve(problem), Status::kOptimal);
    const Solution& sol = solver.solution();
    ASSERT_EQ(static_cast<int>(sol.active.size()), problem.num_levels());
    for (int k = 0; k < problem.num_levels(); ++k) {
      const Level& level = problem.levels[static_cast<std::size_t>(k)];
      ASSERT_EQ(static_cast<int>(sol.active[k].general.size()), level.rows());
      ASSERT_EQ(static_cast<int>(sol.active[k].bounds.size()), level.bounds.size());
      for (int i = 0; i < level.rows(); ++i) {
        const double ax = level.A.row(i).dot(sol.x);
        const ActiveState s = sol.active[k].general[static_cast<std::size_t>(i)];
        const double scale = 1e-6 * (1.0 + std::abs(ax));
        if (level.lower[i] == level.upper[i]) {
          EXPECT_EQ(s, ActiveState::kEquality);
        } else if (s == ActiveState::kInactive) {
          EXPECT_LE(ax, level.upper[i] + scale);
          EXPECT_GE(ax, level.lower[i] - scale);
        } else if (s == ActiveState::kUpper) {
          EXPECT_GE(ax, level.upper[i] - scale);
        } else if (s == ActiveState::kLower) {
          EXPECT_LE(ax, level.lower[i] + scale);
        }
      }
    }
  }
}

}  // namespace
}  // namespace poise::hls

namespace poise::hls {
namespace {

// Lexicographic multipliers: at each level k, sum_i a_i lambda_i = 0 over the rows of levels
// 0..k (level k's own rows carry their violation, so this is level k's stationarity).
TEST(SolverMultipliers, SatisfyStationarityAndSigns) {
  testing::ProblemGenerator gen(606);
  Options options;
  options.compute_multipliers = true;
  Solver solver(options);
  for (int trial = 0; trial < 200 / kTrialDivisor; ++trial) {
    const Problem problem = gen.random_problem(8, 4, 8, 4);
    ASSERT_EQ(solver.solve(problem), Status::kOptimal);
    const Solution& sol = solver.solution();
    ASSERT_EQ(static_cast<int>(sol.multipliers.size()), problem.num_levels());
    for (int k = 0; k < problem.num_levels(); ++k) {
      Eigen::VectorXd sum = Eigen::VectorXd::Zero(problem.num_variables);
      int g = 0;
      double scale = 1.0;
      for (int j = 0; j <= k; ++j) {
        const Level& level = problem.levels[static_cast<std::size_t>(j)];
        for (int i = 0; i < level.rows(); ++i, ++g) {
          const double lambda = sol.multipliers[k][g];
          sum += lambda * level.A.row(i).transpose();
          scale = std::max(scale, std::abs(lambda) * level.A.row(i).norm());
        }
        for (int i = 0; i < level.bounds.size(); ++i, ++g) {
          const double lambda = sol.multipliers[k][g];
          sum[level.bounds.index[i]] += lambda;
          scale = std::max(scale, std::abs(lambda));
        }
      }
      ASSERT_EQ(g, sol.multipliers[k].size());
      EXPECT_LE(sum.norm(), 1e-7 * scale) << "trial " << trial << " level " << k;
    }
  }
}

}  // namespace
}  // namespace poise::hls
