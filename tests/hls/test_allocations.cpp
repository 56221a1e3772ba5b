// solve() performs no heap allocation once reserve()d (allocations counted by
// tests/common/allocation_counter.hpp, hence its own executable).
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "poise/hls/solver.hpp"
#include "random_problems.hpp"

namespace poise::hls {
namespace {

TEST(SolverAllocations, SolveAllocatesNothingAfterReserve) {
  testing::ProblemGenerator gen(2024);
  Problem problem = gen.controller_like(40, 20, 30, 12, 2, 25, 0.2);
  Solver solver;
  solver.reserve(problem);
  Solution previous;
  previous.x.setZero(problem.num_variables);
  solver.solve(problem);
  previous = solver.solution();
  for (int step = 0; step < 20; ++step) {
    for (Level& level : problem.levels) {
      for (int i = 0; i < level.rows(); ++i) {
        const double shift = 0.01 * gen.normal();
        level.lower[i] += shift;
        level.upper[i] += shift;
      }
    }
    const long warm = test::allocations_in([&] { solver.solve(problem, previous); });
    const long cold = test::allocations_in([&] { solver.solve(problem); });
    EXPECT_EQ(warm, 0) << "warm solve allocated, step " << step;
    EXPECT_EQ(cold, 0) << "cold solve allocated, step " << step;
    previous = solver.solution();  // (copy allocates nothing either: same sizes)
  }
}

}  // namespace
}  // namespace poise::hls
