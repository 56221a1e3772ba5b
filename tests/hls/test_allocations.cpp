// solve() performs no heap allocation once reserve()d: global operator new is replaced by a
// counting one in this test binary.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "poise/hls/solver.hpp"
#include "random_problems.hpp"

namespace {
long g_allocations = 0;
}

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size))
    return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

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
    const long before = g_allocations;
    solver.solve(problem, previous);  // warm
    const long after_warm = g_allocations;
    solver.solve(problem);  // cold
    const long after_cold = g_allocations;
    EXPECT_EQ(after_warm - before, 0) << "warm solve allocated, step " << step;
    EXPECT_EQ(after_cold - after_warm, 0) << "cold solve allocated, step " << step;
    previous = solver.solution();  // (copy allocates nothing either: same sizes)
  }
}

}  // namespace
}  // namespace poise::hls
