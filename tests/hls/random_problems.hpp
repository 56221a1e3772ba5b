// Random and degenerate hierarchies for the hls tests.
#pragma once

#include <Eigen/Core>

#include <random>
#include <string>
#include <vector>

#include "poise/hls/problem.hpp"

namespace poise::hls::testing {

struct NamedProblem {
  std::string name;
  Problem problem;
};

class ProblemGenerator {
 public:
  explicit ProblemGenerator(unsigned seed) : rng_(seed) {}

  double normal() { return normal_(rng_); }
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }

  // Random sides around `center`: equality, two-sided, one-sided or inert.
  void random_sides(double center, double& lower, double& upper) {
    const int kind = integer(0, 9);
    const double width = uniform(0.0, 2.0);
    const double shift = uniform(-1.5, 1.5);
    if (kind <= 2) {
      lower = upper = center + shift;
    } else if (kind <= 5) {
      lower = center + shift - width;
      upper = center + shift + width;
    } else if (kind == 6) {
      lower = -kInfinity;
      upper = center + shift;
    } else if (kind == 7) {
      lower = center + shift;
      upper = kInfinity;
    } else if (kind == 8) {
      lower = center + shift - width;
      upper = center + shift - width;  // another equality
    } else {
      lower = -kInfinity;
      upper = kInfinity;
    }
  }

  // Mixed rows, bounds at any level, dependent/duplicated/zero rows sprinkled in.
  Problem random_problem(int max_variables, int max_levels, int max_rows, int max_bounds) {
    Problem problem;
    const int n = integer(1, max_variables);
    problem.num_variables = n;
    const int levels = integer(1, max_levels);
    Eigen::VectorXd x_center(n);
    for (int j = 0; j < n; ++j)
      x_center[j] = normal();
    std::vector<Eigen::VectorXd> previous_rows;
    for (int k = 0; k < levels; ++k) {
      Level level;
      const int rows = integer(0, max_rows);
      const int bounds = integer(0, max_bounds);
      level.resize(rows, n, bounds);
      for (int i = 0; i < rows; ++i) {
        Eigen::VectorXd a(n);
        const int pattern = integer(0, 19);
        if (pattern == 0 && !previous_rows.empty()) {
          a = previous_rows[static_cast<std::size_t>(
              integer(0, static_cast<int>(previous_rows.size()) - 1))];
        } else if (pattern == 1 && previous_rows.size() >= 2) {
          a = normal() * previous_rows[0] + normal() * previous_rows.back();
        } else if (pattern == 2) {
          a.setZero();
        } else if (pattern == 3) {
          a.setZero();
          a[integer(0, n - 1)] = normal();
        } else {
          for (int j = 0; j < n; ++j)
            a[j] = chance(0.2) ? 0.0 : normal();
        }
        previous_rows.push_back(a);
        level.A.row(i) = a.transpose();
        random_sides(a.dot(x_center), level.lower[i], level.upper[i]);
      }
      for (int i = 0; i < bounds; ++i) {
        const int j = integer(0, n - 1);
        level.bounds.index[i] = j;
        random_sides(x_center[j], level.bounds.lower[i], level.bounds.upper[i]);
      }
      if (chance(0.1))
        level.damping = 0.0;
      problem.levels.push_back(level);
    }
    return problem;
  }

  // A feasible-first-level hierarchy shaped like the controller (scaled down or full size).
  Problem controller_like(int n, int eq0, int ineq0, int bounds0, int eq1, int eq2,
                          double inequality_margin) {
    Problem problem;
    problem.num_variables = n;
    Eigen::VectorXd x0(n);
    for (int j = 0; j < n; ++j)
      x0[j] = normal();
    Level l0;
    l0.resize(eq0 + ineq0, n, bounds0);
    for (int i = 0; i < eq0 + ineq0; ++i) {
      for (int j = 0; j < n; ++j)
        l0.A(i, j) = normal();
      const double ax = l0.A.row(i).dot(x0);
      if (i < eq0) {
        l0.lower[i] = l0.upper[i] = ax;
      } else {
        l0.lower[i] = ax - uniform(0.0, inequality_margin) - 0.01;
        l0.upper[i] = ax + uniform(0.0, inequality_margin) + 0.01;
      }
    }
    for (int i = 0; i < bounds0; ++i) {
      const int j = i % n;
      l0.bounds.index[i] = j;
      l0.bounds.lower[i] = x0[j] - uniform(0.0, inequality_margin) - 0.01;
      l0.bounds.upper[i] = x0[j] + uniform(0.0, inequality_margin) + 0.01;
    }
    problem.levels.push_back(l0);
    for (int rows : {eq1, eq2}) {
      Level level;
      level.resize(rows, n);
      for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < n; ++j)
          level.A(i, j) = normal();
        level.lower[i] = level.upper[i] = 3.0 * normal();
      }
      problem.levels.push_back(level);
    }
    return problem;
  }

 private:
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

// Hand-made degenerate families; each entry names what it exercises.
inline std::vector<NamedProblem> degenerate_families(unsigned seed) {
  ProblemGenerator gen(seed);
  std::vector<NamedProblem> out;
  auto add = [&](const std::string& name, Problem p) { out.push_back({name, std::move(p)}); };
  const int n = gen.integer(2, 6);
  auto random_row = [&](Level& level, int i) {
    for (int j = 0; j < level.A.cols(); ++j)
      level.A(i, j) = gen.normal();
  };
  {  // duplicated and redundant rows, same and different sides
    Problem p;
    p.num_variables = n;
    Level l;
    l.resize(6, n);
    random_row(l, 0);
    l.A.row(1) = l.A.row(0);
    l.A.row(2) = 2.0 * l.A.row(0);
    random_row(l, 3);
    l.A.row(4) = l.A.row(0) - 0.5 * l.A.row(3);
    random_row(l, 5);
    l.lower << 1, 1, 2, -kInfinity, -kInfinity, 0.0;
    l.upper << 1, 1, 2, 0.5, 5.0, kInfinity;
    p.levels.push_back(l);
    Level l2;
    l2.resize(3, n);
    random_row(l2, 0);
    l2.A.row(1) = l2.A.row(0);
    random_row(l2, 2);
    l2.lower << 3, 3, -1;
    l2.upper << 3, 3, -1;
    p.levels.push_back(l2);
    add("duplicated_rows", p);
  }
  {  // conflicting equalities within one level, then a free level below
    Problem p;
    p.num_variables = n;
    Level l;
    l.resize(3, n);
    random_row(l, 0);
    l.A.row(1) = l.A.row(0);
    l.A.row(2) = -l.A.row(0);
    l.lower << 1, 2, 0.5;
    l.upper << 1, 2, 0.5;
    p.levels.push_back(l);
    Level l2;
    l2.resize(n, n);
    for (int i = 0; i < n; ++i)
      random_row(l2, i);
    l2.lower.setConstant(1.0);
    l2.upper.setConstant(1.0);
    p.levels.push_back(l2);
    add("conflicting_equalities", p);
  }
  {  // conflicting inequalities (infeasible level), then a level below
    Problem p;
    p.num_variables = n;
    Level l;
    l.resize(2, n, 2);
    random_row(l, 0);
    l.A.row(1) = l.A.row(0);
    l.lower << 1, -kInfinity;
    l.upper << kInfinity, -1;
    l.bounds.index << 0, 0;
    l.bounds.lower << 2, -kInfinity;
    l.bounds.upper << kInfinity, 1;
    p.levels.push_back(l);
    Level l2;
    l2.resize(n, n);
    for (int i = 0; i < n; ++i)
      random_row(l2, i);
    l2.lower.setConstant(-0.3);
    l2.upper.setConstant(0.3);
    p.levels.push_back(l2);
    add("conflicting_inequalities", p);
  }
  {  // empty levels in between and zero rows (feasible and infeasible)
    Problem p;
    p.num_variables = n;
    p.levels.emplace_back();
    p.levels.back().resize(0, n);
    Level l;
    l.resize(3, n);
    l.A.row(1).setZero();
    l.A.row(2).setZero();
    random_row(l, 0);
    l.lower << 1, -1, 0.5;
    l.upper << 1, 1, 0.7;  // row 2: 0 in [0.5, 0.7] impossible
    p.levels.push_back(l);
    p.levels.emplace_back();
    p.levels.back().resize(0, n);
    Level l2;
    l2.resize(n, n);
    for (int i = 0; i < n; ++i)
      random_row(l2, i);
    l2.lower.setConstant(2.0);
    l2.upper.setConstant(2.0);
    p.levels.push_back(l2);
    add("empty_levels_zero_rows", p);
  }
  {  // variables fixed by bounds l == u, at several levels, with general rows wanting else
    Problem p;
    p.num_variables = n;
    Level l;
    l.resize(0, n, 2);
    l.bounds.index << 0, n - 1;
    l.bounds.lower << 0.5, -0.25;
    l.bounds.upper << 0.5, -0.25;
    p.levels.push_back(l);
    Level l2;
    l2.resize(n, n, 1);
    for (int i = 0; i < n; ++i)
      random_row(l2, i);
    l2.lower.setConstant(1.0);
    l2.upper.setConstant(1.0);
    l2.bounds.index << n / 2;
    l2.bounds.lower << 3.0;
    l2.bounds.upper << 3.0;
    p.levels.push_back(l2);
    add("fixed_variables", p);
  }
  {  // many inequalities active at one vertex (degenerate point), objective pushing into it
    Problem p;
    p.num_variables = n;
    Level l;
    const int m = 3 * n;
    l.resize(m, n);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j)
        l.A(i, j) = std::abs(gen.normal()) + 0.1;
      l.lower[i] = -kInfinity;
      l.upper[i] = 0.0;  // all pass through x = 0
    }
    p.levels.push_back(l);
    Level l2;
    l2.resize(n, n);
    l2.A.setIdentity();
    l2.lower.setConstant(1.0);
    l2.upper.setConstant(1.0);
    p.levels.push_back(l2);
    Level l3;
    l3.resize(1, n);
    l3.A.setOnes();
    l3.lower.setConstant(-5.0);
    l3.upper.setConstant(-5.0);
    p.levels.push_back(l3);
    add("degenerate_vertex", p);
  }
  {  // unbounded sides and inert rows everywhere, rank-deficient level
    Problem p;
    p.num_variables = n;
    Level l;
    l.resize(4, n, 2);
    for (int i = 0; i < 4; ++i)
      random_row(l, i);
    l.A.row(3) = l.A.row(1) + l.A.row(2);
    l.lower << -kInfinity, -kInfinity, 1.0, -kInfinity;
    l.upper << kInfinity, 0.0, kInfinity, 0.5;
    l.bounds.index << 0, 1 % n;
    l.bounds.lower << -kInfinity, -kInfinity;
    l.bounds.upper << kInfinity, -2.0;
    p.levels.push_back(l);
    Level l2;
    l2.resize(2 * n, n);
    for (int i = 0; i < 2 * n; ++i)
      random_row(l2, i);
    l2.lower.setConstant(-kInfinity);
    l2.upper.setConstant(-1.0);
    p.levels.push_back(l2);
    add("unbounded_sides", p);
  }
  {  // bounds and general rows on the same variable at every level, conflicting across levels
    Problem p;
    p.num_variables = n;
    for (int k = 0; k < 3; ++k) {
      Level l;
      l.resize(1, n, 2);
      l.A.setZero();
      l.A(0, 0) = 1.0;
      l.lower[0] = -kInfinity;
      l.upper[0] = 1.0 - k;
      l.bounds.index << 0, k % n;
      l.bounds.lower << 0.5 - k, -1.0;
      l.bounds.upper << kInfinity, -1.0 + 0.5 * k;
      p.levels.push_back(l);
    }
    add("bounds_all_levels", p);
  }
  {  // badly scaled rows
    Problem p;
    p.num_variables = n;
    Level l;
    l.resize(n, n);
    for (int i = 0; i < n; ++i) {
      random_row(l, i);
      const double scale = std::pow(10.0, gen.integer(-3, 3));
      l.A.row(i) *= scale;
      l.lower[i] = -scale;
      l.upper[i] = scale * 0.1;
    }
    p.levels.push_back(l);
    Level l2;
    l2.resize(n, n);
    for (int i = 0; i < n; ++i)
      random_row(l2, i);
    l2.lower.setConstant(10.0);
    l2.upper.setConstant(10.0);
    p.levels.push_back(l2);
    add("badly_scaled", p);
  }
  return out;
}

}  // namespace poise::hls::testing
