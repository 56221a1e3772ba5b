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
  kOptimal,            // the exact lexicographic optimum: every level passed its certificate
  kIterationLimit,     // the cap was reached; the solution is the best iterate so far
  kNumericalError,     // a factorization broke down; the solution is the last good iterate
  kCertificateFailed,  // a level's KKT check failed even after refactorizing from the raw
                       // data; x is the last iterate, not a certified optimum
  kBudget,  // Options::time_budget or iteration_budget ran out: levels [0, certified_levels)
            // are certified and x satisfies their rows; the levels below are the iterate's
};

const char* to_string(Status status);

struct Options {
  // Active-set changes, summed over all levels, per attempt (a cold restart has its own).
  int max_iterations = 500;
  // A row counts as violated when it is outside [l, u] by more than this times (1 + |side|).
  double feasibility_tolerance = 1e-9;
  // An active inequality leaves when its multiplier has the wrong sign by more than this,
  // relative to the level's gradient scale s (sum over its rows of |v_i| ||a_i||), plus the
  // multipliers' own rounding (docs/hls.md, "Method"). Relative to s, the test does not change
  // with the units of the rows or the variables. Why 1e-12: rounding in the gradient and the
  // multipliers follows the values behind them (|t_i| + ||a_i|| ||x|| per residual, the hard
  // block's conditioning), not s: a wrong sign of 8.6e-14 s was noise on a test fixture (a hard
  // block of condition near 1e4; released, the row came back at once and the level cycled), and
  // 1e-12 keeps ten times above it. A weakly weighted row's real gradient can be far smaller
  // than s: the controller's contact-force regularization (weight 1e-7) holds a force at its
  // bound with 2e-10 s, which 1e-9 took for zero (warm starts certified up to 7e-6 above cold's
  // last level on Test 2).
  double multiplier_tolerance = 1e-12;
  // A working row of the current level is a pivot of its least-squares problem when its part
  // outside the rows already held exceeds this times ||a|| (conditioning of the step).
  double rank_tolerance = 1e-10;
  // A row of a level above (held exactly) counts as implied by the rows already held when its
  // part outside them is below this times ||a||; otherwise it removes a direction. An implied
  // row is still watched by every step (it is never dropped), so this only sets conditioning.
  double dependence_tolerance = 1e-10;
  // Certificate of every level (docs/hls.md): the largest relative KKT residual (stationarity,
  // multiplier signs) and the largest relative violation of a row of a level above accepted
  // before a level may be called optimal.
  double certificate_tolerance = 1e-7;
  double primal_tolerance = 1e-11;
  // A deadline for one solve() (both attempts of a warm start that restarts cold): seconds from
  // its call on `budget_clock`, and active-set changes. 0: none. The clock is read every few
  // iterations and at each level's start, so a solve may overrun the time by a few iterations.
  // A solve that reaches either returns Status::kBudget (docs/hls.md, "Budget").
  double time_budget = 0.0;
  int iteration_budget = 0;
  // kThreadCpu: the calling thread's CPU time, what the solve itself costs (time the thread is
  // preempted does not count, so a loaded machine does not change the result); kWall: the
  // monotonic wall clock, for a real-time thread whose period is wall time.
  enum class Clock { kThreadCpu, kWall };
  Clock budget_clock = Clock::kThreadCpu;
  bool compute_multipliers = false;  // fill Solution::multipliers
  // Verify the factorization against the raw rows after every update and throw
  // std::logic_error when it drifts (slow; for tests).
  bool check_invariants = false;
};

// What the solver verified of each level's optimality from the raw problem data (not from its
// factorization), the worst over the levels solved. All values are relative (docs/hls.md).
struct Certificate {
  // The worst over the levels of each level's last check (a check that failed and was
  // followed by a refactorization and a check that passed does not count).
  double primal = 0.0;        // a row of a level above off its frozen value or its sides
  double stationarity = 0.0;  // || grad_k + sum_h mu_h a_h || over the gradient's scale
  double sign = 0.0;          // an active inequality's multiplier of the wrong sign
  int refactorizations = 0;   // levels whose first check failed and were refactorized
  // A warm start was solved again from a cold start (the values above are then the cold
  // solve's): its certificate failed even after refactorizing, or it reached
  // Options::max_iterations.
  bool cold_restart = false;
  double worst() const;
};

struct Solution {
  Eigen::VectorXd x;
  Eigen::VectorXd level_violation;  // ||v_k|| per level
  ActiveSet active;                 // per level, per row
  int iterations = 0;               // active-set changes of the last solve
  Status status = Status::kOptimal;
  // Levels [0, certified_levels) passed their certificate: x satisfies their rows (at the
  // frozen values, inside the sides of the rest). All levels when status is kOptimal.
  int certified_levels = 0;
  Certificate certificate;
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
