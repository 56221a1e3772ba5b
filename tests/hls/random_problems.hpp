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

  // The features of the whole-body controller's own hierarchies (docs/wbc.md) that small random
  // problems lack, at its size when nq = 36, nf = 14, np = 38: variables [accelerations | contact
  // forces | preview]; level 0 simple bounds with many l = u (a foot in the air) and boxes;
  // level 1 dense "dynamics" rows of large norm, equalities on the accelerations, inequalities
  // on the forces, and rows that are combinations of others up to a relative 1e-12..1e-8
  // ("nearly dependent"), all-zero rows and duplicates; level 2 two equalities with
  // coefficients up to 300 over the preview block; level 3 a few equalities that may exhaust
  // the freedom; level 4 many weighted objectives of norms 0.02..10 (identity and difference
  // rows, dense rows) with a small damping. Cold starts from x = 0 take many degenerate steps.
  Problem controller_realistic(int nq, int nf, int np) {
    const int n = nq + nf + np;
    Problem problem;
    problem.num_variables = n;
    Eigen::VectorXd x0(n);
    for (int j = 0; j < n; ++j)
      x0[j] = j < nq ? 5.0 * normal() : (j < nq + nf ? 100.0 + 50.0 * normal() : 0.02 * normal());
    std::vector<Eigen::VectorXd> history;
    auto block_row = [&](int begin, int count, double scale, double density) {
      Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
      for (int j = begin; j < begin + count; ++j)
        if (chance(density))
          a[j] = scale * normal();
      return a;
    };
    auto nearly_dependent = [&](double relative) {
      Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
      const int terms = integer(2, 3);
      for (int t = 0; t < terms && !history.empty(); ++t)
        a += normal() * history[integer(0, static_cast<int>(history.size()) - 1)];
      Eigen::VectorXd noise(n);
      for (int j = 0; j < n; ++j)
        noise[j] = normal();
      return Eigen::VectorXd(a + relative * a.norm() * noise / noise.norm());
    };
    auto rounding = [&]() { return chance(0.5) ? 0.0 : std::pow(10.0, uniform(-15.0, -13.0)); };
    auto add_row = [&](Level& level, const Eigen::VectorXd& a, int kind, double margin) {
      const int i = level.rows();
      level.A.conservativeResize(i + 1, n);
      level.lower.conservativeResize(i + 1);
      level.upper.conservativeResize(i + 1);
      level.A.row(i) = a.transpose();
      const double ax = a.dot(x0);
      if (kind == 0) {  // equality (consistent with x0 or not)
        const bool consistent = !chance(0.3);
        level.lower[i] = level.upper[i] = ax + (consistent ? 0.0 : normal());
        // Only rows that x0 satisfies exactly are combined into nearly dependent ones: a
        // combination of conflicting targets perturbed by 1e-10 would make the exact optimum
        // ~1e10 away, an ill-posed problem that no tolerance can decide.
        if (consistent)
          history.push_back(a);
      } else if (kind == 3) {  // equality that x0 satisfies
        level.lower[i] = level.upper[i] = ax;
        history.push_back(a);
      } else if (kind == 4) {  // two-sided around x0
        level.lower[i] = ax - margin * uniform(0.0, 1.0);
        level.upper[i] = ax + margin * uniform(0.0, 1.0);
      } else if (kind == 1) {  // two-sided, x0 inside or just outside
        level.lower[i] = ax - margin * uniform(-0.2, 1.0);
        level.upper[i] = ax + margin * uniform(-0.2, 1.0);
        if (level.lower[i] > level.upper[i])
          std::swap(level.lower[i], level.upper[i]);
      } else {  // one-sided
        level.lower[i] = -kInfinity;
        level.upper[i] = ax + margin * uniform(-0.3, 1.0);
      }
    };
    auto empty_level = [&]() {
      Level level;
      level.resize(0, n);
      return level;
    };
    // Level 0: bounds.
    Level l0 = empty_level();
    std::vector<int> index;
    std::vector<double> lower, upper;
    for (int j = 0; j < n; ++j) {
      if (j < nq && chance(0.8)) {  // acceleration limits, rarely active
        index.push_back(j);
        lower.push_back(x0[j] - 50.0 * uniform(0.2, 1.0));
        upper.push_back(x0[j] + 50.0 * uniform(0.2, 1.0));
      } else if (j >= nq && j < nq + nf) {
        index.push_back(j);
        if (chance(0.4)) {  // a contact in the air: fixed to zero
          lower.push_back(0.0);
          upper.push_back(0.0);
        } else {
          lower.push_back(0.0);
          upper.push_back(kInfinity);
        }
      } else if (j >= nq + nf) {  // CoP / footstep boxes, often active
        index.push_back(j);
        const double half = uniform(0.02, 0.07);
        lower.push_back(-half);
        upper.push_back(half);
      }
    }
    l0.bounds.index = Eigen::Map<Eigen::VectorXi>(index.data(), static_cast<int>(index.size()));
    l0.bounds.lower = Eigen::Map<Eigen::VectorXd>(lower.data(), static_cast<int>(lower.size()));
    l0.bounds.upper = Eigen::Map<Eigen::VectorXd>(upper.data(), static_cast<int>(upper.size()));
    problem.levels.push_back(l0);
    // Level 1: whole-body constraints.
    Level l1 = empty_level();
    for (int i = 0; i < 6; ++i) {  // dynamics: accelerations and forces, large norm
      Eigen::VectorXd a = block_row(0, nq, 30.0, 0.7) + block_row(nq, nf, 1.0, 0.9);
      add_row(l1, a, 0, 0.0);
    }
    for (int i = 0; i < nq / 3; ++i)  // contacts held: equalities on the accelerations
      add_row(l1, block_row(0, nq, 1.0, 0.4), 0, 0.0);
    for (int i = 0; i < nq / 2; ++i)  // torque limits: dense two-sided rows
      add_row(l1, block_row(0, nq, 20.0, 0.6) + block_row(nq, nf, 0.5, 0.5), 1, 200.0);
    for (int i = 0; i < nf / 2; ++i)  // CoP in sole, friction: one-sided on the forces
      add_row(l1, block_row(nq, nf, 0.1, 0.8), 2, 5.0);
    for (int i = 0; i < 3; ++i)  // coupling rows between the blocks
      add_row(l1, block_row(0, nq, 1.0, 0.5) + block_row(nq + nf, np, 10.0, 0.3), 0, 0.0);
    for (int i = 0; i < 3; ++i)
      add_row(l1, nearly_dependent(rounding()), chance(0.5) ? 3 : 4, 1.0);
    add_row(l1, Eigen::VectorXd::Zero(n), 1, 1.0);             // all zero (inert or violated)
    add_row(l1, l1.A.row(integer(0, 5)).transpose(), 0, 0.0);  // a duplicated dynamics row
    problem.levels.push_back(l1);
    // Level 2: capturability-like, large coefficients over the preview.
    Level l2 = empty_level();
    for (int i = 0; i < 2; ++i) {
      Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
      for (int j = nq + nf + i; j < n; j += 2)
        a[j] = -300.0 * std::exp(-0.15 * (j - nq - nf)) * uniform(0.5, 1.0);
      a[nq + nf + i] = 12.0;
      add_row(l2, a, 0, 0.0);
      l2.lower[i] = l2.upper[i] = a.dot(x0) + 5.0 * normal();
    }
    problem.levels.push_back(l2);
    // Level 3: orientations; sometimes as many rows as the freedom left.
    Level l3 = empty_level();
    history.clear();  // near dependence only within a level: across levels it is ill-posed
    const int orientation_rows = chance(0.3) ? nq : 6;
    for (int i = 0; i < orientation_rows; ++i)
      add_row(l3, block_row(0, nq, 1.0, 0.5), 3, 0.0);
    // Independent by a relative 1e-11 only, consistent with the rows it nearly repeats: held
    // exactly, then moved by the large steps of level 4 unless its whole row is kept.
    add_row(l3, nearly_dependent(1e-11), 3, 0.0);
    problem.levels.push_back(l3);
    // Level 4: weighted objectives.
    Level l4 = empty_level();
    for (int j = 0; j < nq; ++j) {  // posture: one acceleration each, small weight
      Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
      a[j] = chance(0.5) ? 0.0224 : 0.158;
      add_row(l4, a, 0, 0.0);
    }
    for (int j = nq + nf; j < n; ++j) {  // CoP centring and velocity
      Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
      a[j] = 12.25;
      add_row(l4, a, 0, 0.0);
      if (j + 2 < n) {
        Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
        d[j] = -2.236;
        d[j + 2] = 2.236;
        add_row(l4, d, 0, 0.0);
      }
    }
    for (int j = nq; j < nq + nf; ++j) {  // contact forces small
      Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
      a[j] = 0.01;
      add_row(l4, a, 0, 0.0);
    }
    for (int i = 0; i < 3; ++i)  // hand: dense over the accelerations
      add_row(l4, block_row(0, nq, 1.0, 0.8), 0, 0.0);
    l4.damping = 1e-8;
    problem.levels.push_back(l4);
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
