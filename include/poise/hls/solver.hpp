// The dedicated hierarchical least-squares active-set solver.
//
// Usage (control loop):
//   poise::hls::Solver solver;           // or Solver(options)
//   solver.reserve(problem);             // sizes the workspace once: solve() never allocates
//   solver.solve(problem);               // cold start
//   ... refill problem numbers ...
//   solver.solve(problem, solver.solution());   // warm start from the previous x and active set
#pragma once

#include <Eigen/Core>

#include "poise/hls/problem.hpp"

namespace poise::hls {

enum class Status {
  kOptimal,         // the exact lexicographic optimum (within tolerances)
  kIterationLimit,  // the cap was reached; the solution is the best iterate so far
  kNumericalError,  // a factorization broke down; the solution is the last good iterate
};

const char* to_string(Status status);

struct Options {
  int max_iterations = 500;  // active-set changes, summed over all levels
  double feasibility_tolerance = 1e-9;
  double multiplier_tolerance = 1e-9;
  double rank_tolerance = 1e-10;     // relative pivot threshold for rank decisions
  bool compute_multipliers = false;  // fill Solution::multipliers
};

struct Solution {
  Eigen::VectorXd x;
  Eigen::VectorXd level_violation;  // ||v_k|| per level
  ActiveSet active;                 // per level, per row
  int iterations = 0;               // active-set changes of the last solve
  Status status = Status::kOptimal;
  // Lexicographic multipliers, if requested: multipliers[k] holds, for levels 0..k, the
  // multipliers of level k's optimality conditions, general rows then bound rows of each level.
  std::vector<Eigen::VectorXd> multipliers;
};

// A previous solution (or any guess) to start from.
struct WarmStart {
  const Eigen::VectorXd* x = nullptr;  // optional
  const ActiveSet* active = nullptr;   // optional; rows whose state no longer fits are dropped
};

class Solver {
 public:
  Solver();
  explicit Solver(const Options& options);
  ~Solver();
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;

  // Sizes the workspace for problems of this shape (variables, levels, rows per level).
  // solve() on a problem of the reserved shape performs no heap allocation.
  void reserve(const Problem& problem);

  // Validates (throws std::invalid_argument on bad input) and solves from a cold start.
  Status solve(const Problem& problem);
  // Solves starting from a guess (e.g. the previous tick's solution()).
  Status solve(const Problem& problem, const Solution& previous);
  Status solve(const Problem& problem, const WarmStart& guess);

  const Solution& solution() const;
  const Options& options() const;
  void set_options(const Options& options);

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace poise::hls
