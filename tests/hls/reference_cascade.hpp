// An independent reference for the hls solver: a cascade of convex QPs, one per level, solved
// with a textbook primal active-set method on the explicit-slack formulation
//     min 1/2 ||v_k||^2 + 1/2 mu_k^2 ||x||^2  over (x, v_k)   (mu_k: the level's damping)
//     s.t. l_i + v*_i <= a_i x <= u_i + v*_i   for every row i of the levels above (v* fixed)
//          l_i <= a_i x - v_i <= u_i           for every row i of level k,
// each KKT system solved densely with a complete orthogonal decomposition, Bland's rule
// against cycling. Slow and simple on purpose: it shares no code and no formulation choice
// with the solver (no nullspace basis, no freezing of rows as equalities, no simple-bound
// special case).
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "poise/hls/problem.hpp"

namespace poise::hls::testing {

struct ReferenceResult {
  Eigen::VectorXd x;
  Eigen::VectorXd level_violation;  // ||v_k|| per level
  bool converged = true;
};

namespace detail {

struct RefRow {
  Eigen::VectorXd a;  // over x
  double lower, upper;
  int level;
  double v_star = 0.0;  // optimal violation once the row's level is solved
};

inline double violation(double ax, double lower, double upper) {
  if (ax > upper)
    return ax - upper;
  if (ax < lower)
    return ax - lower;
  return 0.0;
}

}  // namespace detail

inline ReferenceResult reference_cascade(const Problem& problem, int max_iterations = 2000) {
  using detail::RefRow;
  const int n = problem.num_variables;
  std::vector<RefRow> rows;
  for (int k = 0; k < problem.num_levels(); ++k) {
    const Level& level = problem.levels[static_cast<std::size_t>(k)];
    for (int i = 0; i < level.rows(); ++i) {
      rows.push_back({level.A.row(i).transpose(), level.lower[i], level.upper[i], k});
    }
    for (int i = 0; i < level.bounds.size(); ++i) {
      RefRow row{Eigen::VectorXd::Zero(n), level.bounds.lower[i], level.bounds.upper[i], k};
      row.a[level.bounds.index[i]] = 1.0;
      rows.push_back(row);
    }
  }
  ReferenceResult result;
  result.x = Eigen::VectorXd::Zero(n);
  result.level_violation = Eigen::VectorXd::Zero(problem.num_levels());
  const double tol = 1e-10;
  for (int k = 0; k < problem.num_levels(); ++k) {
    // Constraint list over y = (x, v), v the slacks of level k's rows.
    std::vector<int> ids;  // rows of levels <= k
    std::vector<int> slack_of;
    int m = 0;
    for (int g = 0; g < static_cast<int>(rows.size()); ++g) {
      if (rows[g].level > k)
        continue;
      ids.push_back(g);
      slack_of.push_back(rows[g].level == k ? m++ : -1);
    }
    const int nc = static_cast<int>(ids.size());
    const int ny = n + m;
    const double damping = problem.levels[static_cast<std::size_t>(k)].damping;
    const double mu2 = damping * damping;
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(nc, ny);
    Eigen::VectorXd lo(nc), hi(nc);
    for (int c = 0; c < nc; ++c) {
      const RefRow& r = rows[ids[c]];
      C.row(c).head(n) = r.a.transpose();
      if (slack_of[c] >= 0) {
        C(c, n + slack_of[c]) = -1.0;
        lo[c] = r.lower;
        hi[c] = r.upper;
      } else {
        lo[c] = r.lower + r.v_star;
        hi[c] = r.upper + r.v_star;
      }
    }
    // Feasible start: x from the level above, v = current violation of level k's rows.
    Eigen::VectorXd y = Eigen::VectorXd::Zero(ny);
    y.head(n) = result.x;
    for (int c = 0; c < nc; ++c) {
      if (slack_of[c] >= 0) {
        const RefRow& r = rows[ids[c]];
        y[n + slack_of[c]] = detail::violation(r.a.dot(result.x), r.lower, r.upper);
      }
    }
    // Working set: side +1 upper, -1 lower (equalities: +1). Kept linearly independent.
    std::vector<int> work, side;
    auto independent_of_work = [&](int c) {
      if (work.empty())
        return C.row(c).norm() > 1e-12;
      Eigen::MatrixXd S(work.size() + 1, ny);
      for (std::size_t w = 0; w < work.size(); ++w)
        S.row(static_cast<int>(w)) = C.row(work[w]);
      S.row(static_cast<int>(work.size())) = C.row(c);
      Eigen::FullPivHouseholderQR<Eigen::MatrixXd> qr(S.transpose());
      qr.setThreshold(1e-11);
      return qr.rank() == static_cast<Eigen::Index>(work.size() + 1);
    };
    for (int c = 0; c < nc; ++c) {
      const double cy = C.row(c).dot(y);
      const bool eq = hi[c] - lo[c] <= 0.0;
      const bool at_hi =
          std::isfinite(hi[c]) && std::abs(cy - hi[c]) <= 1e-9 * (1 + std::abs(hi[c]));
      const bool at_lo =
          std::isfinite(lo[c]) && std::abs(cy - lo[c]) <= 1e-9 * (1 + std::abs(lo[c]));
      if ((eq || ((at_hi || at_lo) && slack_of[c] >= 0)) && independent_of_work(c)) {
        work.push_back(c);
        side.push_back(at_lo && !eq ? -1 : +1);
      }
    }
    int iter = 0;
    bool done = false;
    while (!done) {
      if (++iter > max_iterations) {
        result.converged = false;
        break;
      }
      const int nw = static_cast<int>(work.size());
      Eigen::MatrixXd K = Eigen::MatrixXd::Zero(ny + nw, ny + nw);
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(ny + nw);
      for (int j = n; j < ny; ++j)
        K(j, j) = 1.0;
      for (int j = 0; j < n; ++j)  // the level's damping, mu^2 ||x||^2 (docs/hls.md)
        K(j, j) = mu2;
      for (int w = 0; w < nw; ++w) {
        K.block(ny + w, 0, 1, ny) = C.row(work[w]);
        K.block(0, ny + w, ny, 1) = C.row(work[w]).transpose();
      }
      rhs.head(ny).tail(m) = -y.tail(m);  // -gradient of 1/2 ||v||^2 + 1/2 mu^2 ||x||^2
      rhs.head(n) = -mu2 * y.head(n);
      Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(K);
      cod.setThreshold(1e-12);
      const Eigen::VectorXd sol = cod.solve(rhs);
      const Eigen::VectorXd s = sol.head(ny);
      const Eigen::VectorXd lambda = sol.tail(nw);  // K: G s + C^T lambda = -g
      if (s.norm() > 1e-10 * (1.0 + y.norm())) {
        double alpha = 1.0;
        int block = -1, block_side = 0;
        for (int c = 0; c < nc; ++c) {
          bool in_work = false;
          for (int w : work)
            in_work = in_work || w == c;
          if (in_work)
            continue;
          const double cs = C.row(c).dot(s), cy = C.row(c).dot(y);
          double step = 2.0;
          int sd = 0;
          const double significant = 1e-12 * C.row(c).norm() * s.norm();
          if (cs > significant && hi[c] < kInfinity) {
            step = std::max(0.0, (hi[c] - cy) / cs), sd = +1;
          } else if (cs < -significant && lo[c] > -kInfinity) {
            step = std::max(0.0, (lo[c] - cy) / cs), sd = -1;
          }
          if (step < alpha) {  // strict: smallest index wins ties (Bland)
            alpha = step, block = c, block_side = sd;
          }
        }
        y += alpha * s;
        if (block >= 0) {
          work.push_back(block);
          side.push_back(block_side);
          continue;
        }
      }
      // Stationary on the working set: multiplier signs. K states grad f = -C_W^T lambda, so an
      // optimum needs lambda >= 0 at an upper side and lambda <= 0 at a lower side.
      int leave = -1;
      for (int w = 0; w < nw; ++w) {
        const int c = work[w];
        if (hi[c] - lo[c] <= 0.0)
          continue;
        const double mult = lambda[w];
        if ((side[w] > 0 && mult < -tol) || (side[w] < 0 && mult > tol)) {
          if (leave < 0 || c < work[leave])
            leave = w;  // Bland: smallest constraint index
        }
      }
      if (leave < 0) {
        done = true;
      } else {
        work.erase(work.begin() + leave);
        side.erase(side.begin() + leave);
      }
    }
    result.x = y.head(n);
    double sum = 0.0;
    for (int c = 0; c < nc; ++c) {
      if (slack_of[c] < 0)
        continue;
      RefRow& r = rows[ids[c]];
      r.v_star = detail::violation(r.a.dot(result.x), r.lower, r.upper);
      sum += r.v_star * r.v_star;
    }
    result.level_violation[k] = std::sqrt(sum);
  }
  return result;
}

}  // namespace poise::hls::testing
