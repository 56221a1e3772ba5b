// Solver timing on random 3-level, 90-variable hierarchies shaped like the controller's: level 0 =
// 60 equalities + 60 general inequalities + 20 bounds, level 1 = 2 equalities, level 2 = 60
// equalities. "margin" sets how many inequalities end active (small margin: ~25, large: ~4).
// Cold solves and warm-started perturbed sequences (2000 steps), with a yardstick: one
// ColPivHouseholderQR of the stacked rows of the same problem.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include "poise/hls/solver.hpp"

namespace {

using poise::hls::Level;
using poise::hls::Problem;
using poise::hls::Solver;

struct Generator {
  std::mt19937 rng{7};
  std::normal_distribution<double> normal{0.0, 1.0};
  double operator()() { return normal(rng); }
};

Problem make_problem(Generator& gen, double margin) {
  const int n = 90;
  Problem problem;
  problem.num_variables = n;
  Eigen::VectorXd x0(n);
  for (int j = 0; j < n; ++j)
    x0[j] = gen();
  Level l0;
  l0.resize(120, n, 20);
  for (int i = 0; i < 120; ++i) {
    for (int j = 0; j < n; ++j)
      l0.A(i, j) = gen();
    const double ax = l0.A.row(i).dot(x0);
    if (i < 60) {
      l0.lower[i] = l0.upper[i] = ax;
    } else {
      l0.lower[i] = ax - margin * (1.0 + std::abs(gen()));
      l0.upper[i] = ax + margin * (1.0 + std::abs(gen()));
    }
  }
  for (int i = 0; i < 20; ++i) {
    l0.bounds.index[i] = i;
    l0.bounds.lower[i] = x0[i] - margin * (1.0 + std::abs(gen()));
    l0.bounds.upper[i] = x0[i] + margin * (1.0 + std::abs(gen()));
  }
  problem.levels.push_back(l0);
  for (int rows : {2, 60}) {
    Level level;
    level.resize(rows, n);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < n; ++j)
        level.A(i, j) = gen();
      level.lower[i] = level.upper[i] = 5.0 * gen();
    }
    problem.levels.push_back(level);
  }
  return problem;
}

void perturb(Generator& gen, Problem& problem, double size) {
  for (Level& level : problem.levels) {
    level.A.array() +=
        size * 0.01 *
        Eigen::ArrayXXd::NullaryExpr(level.A.rows(), level.A.cols(), [&] { return gen(); });
    for (int i = 0; i < level.rows(); ++i) {
      const double shift = size * gen();
      level.lower[i] += shift;
      level.upper[i] += shift;
    }
  }
}

int active_inequalities(const poise::hls::Solution& s) {
  int count = 0;
  for (std::size_t i = 60; i < s.active[0].general.size(); ++i) {
    count += s.active[0].general[i] != poise::hls::ActiveState::kInactive;
  }
  for (auto b : s.active[0].bounds)
    count += b != poise::hls::ActiveState::kInactive;
  return count;
}

void report(benchmark::State& state, std::vector<double>& times_us, std::vector<int>& iters,
            double active_mean, double yardstick_us) {
  std::sort(times_us.begin(), times_us.end());
  double sum = 0.0, it_sum = 0.0;
  for (double t : times_us)
    sum += t;
  for (int i : iters)
    it_sum += i;
  const double mean = sum / times_us.size();
  state.counters["mean_us"] = mean;
  state.counters["median_us"] = times_us[times_us.size() / 2];
  state.counters["max_us"] = times_us.back();
  state.counters["iter_mean"] = it_sum / iters.size();
  state.counters["iter_max"] = *std::max_element(iters.begin(), iters.end());
  state.counters["active_ineq"] = active_mean;
  state.counters["qr_us"] = yardstick_us;
  state.counters["mean_over_qr"] = mean / yardstick_us;
}

double yardstick(const Problem& problem) {
  Eigen::MatrixXd stacked(problem.levels[0].rows() + 62, problem.num_variables);
  stacked << problem.levels[0].A, problem.levels[1].A, problem.levels[2].A;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(stacked.rows(), stacked.cols());
  const int reps = 50;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) {
    qr.compute(stacked);
    benchmark::DoNotOptimize(qr.matrixQR().data());
  }
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::micro>(t1 - t0).count() / reps;
}

void run(benchmark::State& state, bool warm) {
  const double margin = state.range(0) / 100.0;
  const int steps = warm ? 2000 : 200;
  for (auto _ : state) {
    Generator gen;
    Problem problem = make_problem(gen, margin);
    Solver solver;
    solver.reserve(problem);
    solver.solve(problem);
    std::vector<double> times;
    std::vector<int> iters;
    double active_sum = 0.0;
    for (int s = 0; s < steps; ++s) {
      if (warm) {
        perturb(gen, problem, 0.002);
      } else {
        problem = make_problem(gen, margin);
      }
      const poise::hls::Solution previous = solver.solution();
      const auto t0 = std::chrono::steady_clock::now();
      if (warm) {
        solver.solve(problem, previous);
      } else {
        solver.solve(problem);
      }
      const auto t1 = std::chrono::steady_clock::now();
      times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      iters.push_back(solver.solution().iterations);
      active_sum += active_inequalities(solver.solution());
    }
    report(state, times, iters, active_sum / steps, yardstick(problem));
  }
}

void BM_Cold(benchmark::State& state) {
  run(state, false);
}
void BM_Warm(benchmark::State& state) {
  run(state, true);
}

}  // namespace

// Argument: inequality margin x100 (400 -> few active, 5 -> many active).
BENCHMARK(BM_Cold)->Arg(400)->Arg(5)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Warm)->Arg(400)->Arg(5)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
