// First correct-but-slow version: refactorizes at every iteration (replaced by the updating
// solver in the next commit).
#include "poise/hls/solver.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <vector>

namespace poise::hls {

const char* to_string(Status status) {
  switch (status) {
    case Status::kOptimal:
      return "optimal";
    case Status::kIterationLimit:
      return "iteration_limit";
    case Status::kNumericalError:
      return "numerical_error";
  }
  return "unknown";
}

struct Solver::Impl {
  Options options;
  Solution solution;
};

Solver::Solver() : impl_(new Impl) {}
Solver::Solver(const Options& options) : impl_(new Impl) {
  impl_->options = options;
}
Solver::~Solver() {
  delete impl_;
}
Solver::Solver(Solver&& other) noexcept : impl_(other.impl_) {
  other.impl_ = nullptr;
}
Solver& Solver::operator=(Solver&& other) noexcept {
  if (this != &other) {
    delete impl_;
    impl_ = other.impl_;
    other.impl_ = nullptr;
  }
  return *this;
}

void Solver::reserve(const Problem& problem) {
  problem.validate();
}

Status Solver::solve(const Problem& problem) {
  return solve(problem, WarmStart{});
}

Status Solver::solve(const Problem& problem, const Solution& previous) {
  WarmStart guess;
  guess.x = &previous.x;
  guess.active = &previous.active;
  return solve(problem, guess);
}

namespace {

struct Row {
  Eigen::VectorXd a;
  double lower, upper;
  int level, index;
  bool bound;
  bool frozen_equality = false;  // hard equality at `target`
  double target = 0.0;
  ActiveState state = ActiveState::kInactive;
};

}  // namespace

Status Solver::solve(const Problem& problem, const WarmStart& guess) {
  problem.validate();
  const Options& opt = impl_->options;
  const int n = problem.num_variables;
  Solution& sol = impl_->solution;
  sol.x = Eigen::VectorXd::Zero(n);
  if (guess.x != nullptr && guess.x->size() == n && guess.x->allFinite()) {
    sol.x = *guess.x;
  }
  Eigen::VectorXd& x = sol.x;
  std::vector<Row> rows;
  std::vector<int> level_begin;
  for (int k = 0; k < problem.num_levels(); ++k) {
    level_begin.push_back(static_cast<int>(rows.size()));
    const Level& level = problem.levels[k];
    for (int i = 0; i < level.rows(); ++i) {
      rows.push_back({level.A.row(i).transpose(), level.lower[i], level.upper[i], k, i, false});
    }
    for (int i = 0; i < level.bounds.size(); ++i) {
      Row row{Eigen::VectorXd::Zero(n), level.bounds.lower[i], level.bounds.upper[i], k, i, true};
      row.a[level.bounds.index[i]] = 1.0;
      rows.push_back(row);
    }
  }
  level_begin.push_back(static_cast<int>(rows.size()));
  const double tol = opt.feasibility_tolerance;
  int iterations = 0;
  Status status = Status::kOptimal;
  auto target_of = [](const Row& r) { return r.state == ActiveState::kUpper ? r.upper : r.lower; };
  for (int k = 0; k < problem.num_levels() && status == Status::kOptimal; ++k) {
    const int begin = level_begin[k], end = level_begin[k + 1];
    for (int g = begin; g < end; ++g) {
      Row& r = rows[g];
      const double ax = r.a.dot(x);
      if (r.lower == r.upper) {
        r.state = ActiveState::kEquality;
      } else if (ax > r.upper + tol) {
        r.state = ActiveState::kUpper;
      } else if (ax < r.lower - tol) {
        r.state = ActiveState::kLower;
      } else {
        r.state = ActiveState::kInactive;
      }
    }
    while (true) {
      // Hard active rows of the levels above.
      std::vector<int> hard;
      for (int g = 0; g < begin; ++g) {
        if (rows[g].frozen_equality || rows[g].state != ActiveState::kInactive) {
          hard.push_back(g);
        }
      }
      std::vector<int> work;
      for (int g = begin; g < end; ++g) {
        if (rows[g].state != ActiveState::kInactive) {
          work.push_back(g);
        }
      }
      Eigen::MatrixXd Z = Eigen::MatrixXd::Identity(n, n);
      Eigen::MatrixXd Ht(n, static_cast<int>(hard.size()));
      for (std::size_t h = 0; h < hard.size(); ++h) {
        Ht.col(static_cast<int>(h)) = rows[hard[h]].a;
      }
      if (!hard.empty()) {
        Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Ht);
        qr.setThreshold(opt.rank_tolerance);
        const int rank = static_cast<int>(qr.rank());
        Eigen::MatrixXd Q = qr.householderQ();
        Z = Q.rightCols(n - rank);
      }
      Eigen::MatrixXd Aw(static_cast<int>(work.size()), n);
      Eigen::VectorXd d(static_cast<int>(work.size()));
      for (std::size_t w = 0; w < work.size(); ++w) {
        Aw.row(static_cast<int>(w)) = rows[work[w]].a.transpose();
        d[static_cast<int>(w)] = target_of(rows[work[w]]) - rows[work[w]].a.dot(x);
      }
      Eigen::VectorXd p = Eigen::VectorXd::Zero(n);
      if (!work.empty() && Z.cols() > 0) {
        Eigen::MatrixXd M = Aw * Z;
        Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(M);
        cod.setThreshold(opt.rank_tolerance);
        p = Z * cod.solve(d);
      }
      // Ratio test over hard inactive inequalities and level rows outside the working set.
      double alpha = 1.0;
      int blocking = -1;
      ActiveState blocking_side = ActiveState::kInactive;
      for (int g = 0; g < end; ++g) {
        const Row& r = rows[g];
        if (r.frozen_equality || r.state != ActiveState::kInactive) {
          continue;
        }
        const double ap = r.a.dot(p);
        const double ax = r.a.dot(x);
        if (ap > 1e-14 && r.upper < kInfinity) {
          const double step = std::max(0.0, (r.upper - ax) / ap);
          if (step < alpha) {
            alpha = step, blocking = g, blocking_side = ActiveState::kUpper;
          }
        } else if (ap < -1e-14 && r.lower > -kInfinity) {
          const double step = std::max(0.0, (r.lower - ax) / ap);
          if (step < alpha) {
            alpha = step, blocking = g, blocking_side = ActiveState::kLower;
          }
        }
      }
      x += alpha * p;
      if (blocking >= 0) {
        rows[blocking].state = blocking_side;
        if (++iterations >= opt.max_iterations) {
          status = Status::kIterationLimit;
          break;
        }
        continue;
      }
      // Multipliers: residuals of working rows, then of hard inequality rows.
      Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
      int worst = -1;
      double worst_value = opt.multiplier_tolerance;
      for (int w : work) {
        const Row& r = rows[w];
        const double residual = r.a.dot(x) - target_of(r);
        g += residual * r.a;
        if (r.state == ActiveState::kUpper && -residual > worst_value) {
          worst = w, worst_value = -residual;
        } else if (r.state == ActiveState::kLower && residual > worst_value) {
          worst = w, worst_value = residual;
        }
      }
      if (!hard.empty()) {
        Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Ht);
        cod.setThreshold(opt.rank_tolerance);
        const Eigen::VectorXd mu = cod.solve(g);
        for (std::size_t h = 0; h < hard.size(); ++h) {
          const Row& r = rows[hard[h]];
          if (r.frozen_equality) {
            continue;
          }
          const double m = mu[static_cast<int>(h)];
          if (r.state == ActiveState::kUpper && m > worst_value) {
            worst = hard[h], worst_value = m;
          } else if (r.state == ActiveState::kLower && -m > worst_value) {
            worst = hard[h], worst_value = -m;
          }
        }
      }
      if (worst < 0) {
        break;
      }
      rows[worst].state = ActiveState::kInactive;
      if (++iterations >= opt.max_iterations) {
        status = Status::kIterationLimit;
        break;
      }
    }
    // Freeze the level: violated or equality rows keep their value, others stay inequalities.
    for (int g = begin; g < end; ++g) {
      Row& r = rows[g];
      if (r.state == ActiveState::kInactive) {
        continue;
      }
      const double ax = r.a.dot(x);
      if (r.state == ActiveState::kEquality || std::abs(ax - target_of(r)) > tol) {
        r.frozen_equality = true;
        r.target = ax;
      }
    }
  }
  // Report.
  sol.level_violation = Eigen::VectorXd::Zero(problem.num_levels());
  sol.active.assign(static_cast<std::size_t>(problem.num_levels()), {});
  for (int k = 0; k < problem.num_levels(); ++k) {
    const Level& level = problem.levels[k];
    sol.active[k].general.assign(static_cast<std::size_t>(level.rows()), ActiveState::kInactive);
    sol.active[k].bounds.assign(static_cast<std::size_t>(level.bounds.size()),
                                ActiveState::kInactive);
    double sum = 0.0;
    for (int g = level_begin[k]; g < level_begin[k + 1]; ++g) {
      const Row& r = rows[g];
      const double ax = r.a.dot(x);
      const double v = ax > r.upper ? ax - r.upper : (ax < r.lower ? ax - r.lower : 0.0);
      sum += v * v;
      (r.bound ? sol.active[k].bounds : sol.active[k].general)[r.index] = r.state;
    }
    sol.level_violation[k] = std::sqrt(sum);
  }
  sol.iterations = iterations;
  sol.status = status;
  return status;
}

const Solution& Solver::solution() const {
  return impl_->solution;
}
const Options& Solver::options() const {
  return impl_->options;
}
void Solver::set_options(const Options& options) {
  impl_->options = options;
}

}  // namespace poise::hls
