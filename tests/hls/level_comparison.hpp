// Comparing two solutions of one hierarchy by their level violations (io::level_violations):
// agreement within a relative tolerance, and the lexicographic order that strict priorities
// define. Shared by the exactness tests and the replay of recorded controller problems.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace poise::hls::testing {

// Levels agree when |a - b| <= kAgree * max(1, |b|).
constexpr double kAgree = 1e-7;

inline bool agree(double a, double b) {
  return std::abs(a - b) <= kAgree * std::max(1.0, std::abs(b));
}

// The first level where a and b differ; -1 if they agree on all.
inline int first_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  for (int k = 0; k < a.size(); ++k)
    if (!agree(a[k], b[k]))
      return k;
  return -1;
}

// +1 if `mine` is worse than `theirs` (by more than kAgree at the first level where they part),
// -1 if it is better there (by more than rounding, 1e-13 relative: the other solution then gave
// up a level above for one below, which strict priorities forbid), 0 if they agree throughout.
inline int lexicographic_compare(const Eigen::VectorXd& mine, const Eigen::VectorXd& theirs) {
  for (int k = 0; k < mine.size(); ++k) {
    const double s = std::max(1.0, std::abs(theirs[k]));
    if (mine[k] > theirs[k] + kAgree * s)
      return +1;
    if (mine[k] < theirs[k] - 1e-13 * s)
      return -1;
  }
  return 0;
}

// A reference's final x violating level k by less than its own optimum for level k (its stage
// k) by more than this, relative.
constexpr double kLeftOptimum = 1e-10;

// How many leading levels a reference solution can judge another by. Level k's optimum bounds
// its violation at every point that keeps the levels above it optimal; a final x that violates
// level k by less has relaxed the levels above within the reference's tolerances and bought
// something below with it, so the levels after k say nothing. (Fixture
// medium_seed755_trial24.json: the reference cascade ends level 1 9.4e-9 below its optimum, well
// inside kAgree, and level 2 1e-6 below the solver.)
inline int comparable_levels(const Eigen::VectorXd& final_violation,
                             const Eigen::VectorXd& level_optimum) {
  for (int k = 0; k < final_violation.size(); ++k) {
    const double s = std::max(1.0, std::abs(level_optimum[k]));
    if (final_violation[k] < level_optimum[k] - kLeftOptimum * s)
      return k + 1;
  }
  return static_cast<int>(final_violation.size());
}

// lexicographic_compare against a reference solution (its final violations `theirs` and its
// own optimum of each level), on the levels it can judge by (comparable_levels).
inline int compare_with_reference(const Eigen::VectorXd& mine, const Eigen::VectorXd& theirs,
                                  const Eigen::VectorXd& reference_optimum) {
  const int levels = comparable_levels(theirs, reference_optimum);
  return lexicographic_compare(mine.head(levels), theirs.head(levels));
}

}  // namespace poise::hls::testing
