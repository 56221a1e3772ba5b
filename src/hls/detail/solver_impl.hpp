// The solver's state and the methods that act on it (private to src/hls). Which file holds what:
//
//   detail/kernels.hpp   vector types and the Householder kernels of Q's columns and F's rows
//   detail/rows.hpp      RowSet: the problem's rows (metadata, sparse copy); rows.cpp loads them
//   detail/frame.hpp     Frame: Q, F, the four row blocks, deferred reflections (frame.cpp)
//   detail/damped_qr.hpp DampedQR: the damped last level's QR (damped_qr.cpp)
//   blocks.cpp           the working and hard blocks: rows entering and leaving, refactorizing
//   active_set.cpp       one level's active-set method: steps, ratio test, multipliers
//   solver.cpp           sizing, the level loop and its certificate, the public Solver
//
// Levels are solved in priority order. Every row the solver holds lives in the frame (F = A Q,
// detail/frame.hpp). A row of a level above is either a pivot of the hard block (it removes a
// direction from every later step) or implied by the hard block to within
// Options::dependence_tolerance, and an implied row that a step would still move is promoted to
// a pivot before the step is taken. After each level a certificate re-checks its KKT
// conditions on the raw rows, not on the factorization (docs/hls.md).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <vector>

#include "detail/damped_qr.hpp"
#include "detail/frame.hpp"
#include "detail/rows.hpp"
#include "poise/hls/solver.hpp"

namespace poise::hls {
namespace detail {

// What a factorization of F's rows was made of: it is reused while all of it still holds.
struct FactorKey {
  long frame_version = -1;
  int rows = 0, cols = 0, hard = -1;
  bool operator==(const FactorKey&) const = default;
};

}  // namespace detail

struct Solver::Impl {
  using Frame = detail::Frame;
  using Role = detail::Role;
  using RowInfo = detail::RowInfo;

  // A step moves a row when |a p| exceeds this times ||a|| ||p||; below it the change is rounding.
  static constexpr double kSlopeTolerance = 1e-12;
  // The certificate's allowance for rounding in g - sum mu_h a_h: about the unit roundoff times
  // sum |mu_h| ||a_h||, with a wide margin (docs/hls.md, "Certificate").
  static constexpr double kMultiplierRounding = 1e-8;
  static constexpr double kMultiplierGrowth = 1e10;
  // The rounding of the hard rows' multipliers, relative to their scale sum |mu_t| ||a_t||, that
  // a wrong sign must exceed before its row leaves (on top of Options::multiplier_tolerance):
  // g = sum mu_t a_t is solved to about the unit roundoff (1.1e-16) times that scale, which can
  // be far above the gradient's (5.8e4 times once, with a wrong sign of 1.27e-11 s, 2 u of it,
  // that released, came back at once and cycled until the iteration cap). 1e-14 is 90 u; the
  // controller's multipliers have about the gradient's scale (1.04 times at Test 2's tick 42),
  // so it stays far below its weakest real wrong signs there (2e-10 of the gradient's scale).
  static constexpr double kLeavingRounding = 1e-14;
  // How far a frozen row implied by the hard rows may drift from its frozen value, as a fraction
  // of the certificate's primal tolerance (relative to |value| + ||a|| ||x||).
  static constexpr double kImpliedDrift = 0.01;
  // A working row's residual below this times |target| + ||a|| ||x|| is rounding.
  static constexpr double kResidualRounding = 1e-12;
  // An inequality of a level above whose part independent of the hard rows is below this times
  // ||a|| is skipped when it blocks a step, not made a pivot: held as a pivot of 2.4e-10, a bound
  // made the multipliers 2e12 times the gradient's scale, and the certificate could not tell a
  // point 0.15 % above the last level's optimum from rounding. A skipped row moves by at most
  // this times ||a|| ||p|| per step, and the certificate checks it.
  static constexpr double kNearlyImpliedInequality = 1e-9;
  // The refactorization after a failed certificate treats rows implied to within this times ||a||
  // as dependent: two pivots of 8e-7 and 2e-8 made a square hard block whose multipliers (8e13)
  // were noise, and the level could not be certified; without those rows it continues to the
  // optimum. (Later steps that move such a row take it back as a pivot.)
  static constexpr double kRefactorDependence = 1e-6;
  // A row's downdated tail norm (promote_dependent) is computed afresh once it has fallen below
  // this fraction of its last exact value (both squared: the downdate keeps about 1e-8 of
  // relative accuracy, and a tail near the rank tolerance is always an exact one).
  static constexpr double kTailRecompute = 1e-8;

  // The clock is read once per this many active-set changes (and at each level's start): a
  // read of the wall clock costs about 0.03 us, an iteration of the controller's problems 2 to
  // 30 us.
  static constexpr int kClockStride = 4;

  Options options;
  Solution solution;
  // The warm attempt's solution while a cold restart runs (swapped, never copied: sized by
  // reserve, so the swap allocates nothing).
  Solution spare;

  // Shape the workspace is sized for.
  int n = -1;
  std::vector<int> shape_general, shape_bounds;

  detail::RowSet rows;
  Eigen::VectorXd row_value;  // a x per row
  Eigen::VectorXd row_slope;  // a p per row

  Frame frame;
  detail::DampedQR damped;
  double refactor_dependence = 0.0;  // kRefactorDependence while refactorize() runs, else 0

  Eigen::VectorXd x, p;       // the iterate and the step
  Eigen::VectorXd frame_row;  // one row in the frame
  // The least-squares step of the working rows: right-hand side (data rows, then damping rows)
  // and solution in the working pivot columns.
  Eigen::VectorXd step_rhs, step_coords;
  Eigen::VectorXd gradient;          // the level's raw gradient (compute_hard_multipliers, certify)
  Eigen::VectorXd hard_multipliers;  // per hard row, from the gradient
  Eigen::VectorXd stationarity_residual;  // certify_level's gradient - sum mu_t a_t
  // The working pivots' least-squares QR (factorize_least_squares): Householder vectors below
  // its diagonal, their coefficients in working_qr_tau, made of working_qr_key.
  Eigen::MatrixXd working_qr;
  Eigen::VectorXd working_qr_tau;
  detail::FactorKey working_qr_key;
  Eigen::VectorXd householder_scratch;
  std::vector<int> pending_rows;  // scratch list of row ids

  // promote_dependent's squared tail norms per F row: downdated, and their last exact value.
  Eigen::VectorXd tail_sq, tail_sq_exact;

  const Problem* problem = nullptr;
  int iterations = 0;  // of this attempt (Options::max_iterations)
  // The solve's budget, over both attempts: iterations of the attempts before this one, the
  // deadline and the countdown to the next clock read.
  int earlier_iterations = 0;
  bool has_deadline = false;
  // The solve's start on the wall clock and, with Clock::kThreadCpu, on the thread's CPU clock
  // (s). A thread's CPU time never runs ahead of the wall clock, so the CPU clock, a system call,
  // is read only once the wall clock says the budget may be spent.
  double wall_start = 0.0, cpu_start = 0.0;
  int clock_countdown = 0;
  static double wall_now();
  static double thread_cpu_now();
  int degenerate_streak = 0;
  double gradient_scale = 0.0;  // of the last multiplier computation

  void reserve(const Problem& problem);
  bool same_shape(const Problem& problem) const;
  Status solve(const Problem& problem, const WarmStart& guess);
  Status solve_once(const Problem& problem, const WarmStart& guess);
  // True once the budget is spent; reads the clock every kClockStride calls, or now if `now`.
  bool budget_spent(bool now = false);
  // Counts one active-set change; false (and `stop` says why) at the attempt's cap or when the
  // solve's budget is spent.
  bool count_iteration(Status& stop);

  // Rows.
  void append_rows(int count);  // pending_rows[0, count) join the dependent block
  double target_of(int g) const {
    const RowInfo& r = rows[g];
    if (r.frozen)
      return r.frozen_value;
    return r.side == ActiveState::kUpper ? r.upper : r.lower;
  }
  double rank_tolerance(int g) const { return options.rank_tolerance * rows[g].norm; }
  double dependence_tolerance(int g) const {
    return std::max(options.dependence_tolerance, refactor_dependence) * rows[g].norm;
  }
  double feasibility_tolerance(double side) const {
    return options.feasibility_tolerance * (1.0 + std::abs(side));
  }
  void refresh_values(int end_row) {
    for (int g = 0; g < end_row; ++g)
      row_value[g] = rows.dot(g, x);
  }
  void check_invariants(const char* where) { frame.check(rows, where, iterations); }

  // Working and hard blocks (blocks.cpp).
  void add_work(int g);
  void remove_work(int g);
  void append_dependent(int g);
  void promote_dependent();
  bool add_hard(int g, bool moved = false);
  void remove_hard(int g);
  bool close_hard_gap();
  void store_implied(int g);
  void refactorize(int k);

  // One level's active-set method (active_set.cpp).
  void compute_step(int k);
  void compute_damped_step(double damping);
  bool factorize_least_squares(int rows_data, int cols, double damping);
  void solve_least_squares(int rows_ls, int cols);
  void compute_slopes(int k);
  bool ratio_test(int k, double& alpha, int& blocking, ActiveState& side);
  bool level_unsatisfied() const;
  double gradient_residual(int g, double x_norm) const;
  void compute_hard_multipliers(int k);
  bool switch_crossed_rows();
  bool pick_leaving(int k, int& leaving);
  void add_violated_rows(int k);
  void start_level(int k, const WarmStart& guess);
  Status iterate(int k);
  void restore_hard_rows(int k);

  // The level loop (solver.cpp).
  bool certify_level(int k, Certificate& c);
  double primal_residual(int end_row, double x_norm) const;
  void freeze_level(int k);
  void record_multipliers(int k);
  void fill_solution(Status status);
};

}  // namespace poise::hls
