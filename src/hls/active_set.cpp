// One level's active-set method: the least-squares step of the working rows within the hard
// rows' nullspace, the ratio test, the multipliers that choose a leaving row, and the
// refinement of the hard rows at the level's optimum.
#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "detail/solver_impl.hpp"

namespace poise::hls {

void Solver::Impl::compute_slopes(int k) {
  for (int g = 0; g < rows.level_begin(k + 1); ++g)
    row_slope[g] = rows.dot(g, p);
}

// Householder QR of working_qr's top (rows_data + [damping > 0] * cols) x cols block: the data
// rows F[hard.., hard..hard+cols) and, with damping, mu I below them. Reused while the frame and
// the block shape are unchanged (the refinement step of a level re-solves with the same rows).
// False if it was reused.
bool Solver::Impl::factorize_least_squares(int rows_data, int cols, double damping) {
  const int rows_ls = rows_data + (damping > 0.0 ? cols : 0);
  const detail::FactorKey key{frame.version(), rows_ls, cols, frame.hard};
  if (working_qr_key == key)
    return false;
  working_qr.topLeftCorner(rows_data, cols) =
      frame.F().block(frame.hard, frame.hard, rows_data, cols);
  if (damping > 0.0) {
    working_qr.block(rows_data, 0, cols, cols).setIdentity();
    working_qr.block(rows_data, 0, cols, cols) *= damping;
  }
  for (int j = 0; j < cols; ++j) {
    auto column = working_qr.col(j).segment(j, rows_ls - j);
    double tau = 0.0, beta = 0.0;
    column.makeHouseholderInPlace(tau, beta);
    const auto essential = column.tail(rows_ls - j - 1);
    working_qr.block(j, j + 1, rows_ls - j, cols - j - 1)
        .applyHouseholderOnTheLeft(essential, tau, householder_scratch.data());
    working_qr(j, j) = beta;
    working_qr_tau[j] = tau;
  }
  working_qr_key = key;
  return true;
}

// step_coords.head(cols) = the least-squares solution for step_rhs.head(rows_ls) with the
// factorization above.
void Solver::Impl::solve_least_squares(int rows_ls, int cols) {
  for (int j = 0; j < cols; ++j) {
    const auto essential = working_qr.col(j).segment(j + 1, rows_ls - j - 1);
    step_rhs.segment(j, rows_ls - j)
        .applyHouseholderOnTheLeft(essential, working_qr_tau[j], householder_scratch.data());
  }
  auto yw = step_coords.head(cols);
  yw = step_rhs.head(cols);
  working_qr.topLeftCorner(cols, cols).triangularView<Eigen::Upper>().solveInPlace(yw);
}

// p = the least-squares step of the working rows within the hard rows' nullspace: the
// minimal-norm one, or with damping mu the minimiser of ||A_W (x+p) - t||^2 + mu^2 ||x+p||^2.
void Solver::Impl::compute_step(int k) {
  p.setZero();
  const double damping = problem->levels[k].damping;
  if (frame.unreduced_work) {
    compute_damped_step(damping);
    return;
  }
  for (int attempt = 0; frame.pivots > 0; ++attempt) {
    const int m = frame.pivots + frame.dependent;
    for (int i = 0; i < m; ++i) {
      const int g = frame.row_id(frame.hard + i);
      step_rhs[i] = target_of(g) - row_value[g];
    }
    const double r_norm = step_rhs.head(m).norm();
    auto yw = step_coords.head(frame.pivots);
    if (frame.dependent == 0 && damping == 0.0) {
      yw = step_rhs.head(frame.pivots);
      frame.F()
          .block(frame.hard, frame.hard, frame.pivots, frame.pivots)
          .triangularView<Eigen::Lower>()
          .solveInPlace(yw);
    } else {
      if (damping > 0.0)
        step_rhs.segment(m, frame.pivots).noalias() =
            -damping * (frame.Q().middleCols(frame.hard, frame.pivots).transpose() * x);
      factorize_least_squares(m, frame.pivots, damping);
      solve_least_squares(working_qr_key.rows, frame.pivots);
    }
    // ||B y|| <= ||r||, so ||r|| / ||y|| bounds the working block's smallest singular value
    // from above. A step that reveals a singular value below the rank tolerance comes from a
    // block that updates one row at a time made ill-conditioned although every diagonal passed:
    // the block is triangularized afresh with row pivoting (rank-revealing) and solved again.
    double min_norm = kInfinity;
    for (int j = 0; j < frame.pivots; ++j)
      min_norm = std::min(min_norm, rows[frame.row_id(frame.hard + j)].norm);
    if (attempt == 0 && r_norm < options.rank_tolerance * min_norm * yw.norm()) {
      frame.dependent += frame.pivots;
      frame.pivots = 0;
      promote_dependent();
      continue;
    }
    p.noalias() = frame.Q().middleCols(frame.hard, frame.pivots) * yw;
    break;
  }
  // Damping also takes x's part in the directions no row of the level reaches to zero.
  const int free = n - frame.hard - frame.pivots;
  if (damping > 0.0 && free > 0) {
    auto yf = step_coords.head(free);
    yf.noalias() = frame.Q().rightCols(free).transpose() * x;
    p.noalias() -= frame.Q().rightCols(free) * yf;
  }
}

// The damped last level's step (detail/damped_qr.hpp), its QR reused while it matches the frame.
void Solver::Impl::compute_damped_step(double damping) {
  if (frame.hard == n)
    return;
  if (!damped.valid(frame))
    damped.factorize(frame, damping);
  auto r_data = step_rhs.head(damped.data_rows());
  for (int i = 0; i < damped.data_rows(); ++i) {
    const int g = damped.row_id(i);
    r_data[i] = target_of(g) - row_value[g];
  }
  damped.add_step(frame, damping, x, r_data, step_coords, p);
}

// Largest step in [0, 1] keeping every row that is not held inside its sides and every implied
// row at its frozen value.
bool Solver::Impl::ratio_test(int k, double& alpha, int& blocking, ActiveState& side) {
  alpha = 1.0;
  blocking = -1;
  const double p_norm = p.norm();
  if (p_norm == 0.0)
    return false;
  const double x_norm = x.norm();
  const bool bland = degenerate_streak > 3;
  // Steps closer than this are a tie, broken by the steeper row. It is a distance along p over
  // |p|: a row that is not chosen overshoots its side by the difference times its slope (a
  // fixed 1e-12 let a bound be crossed by 3e-4 when |p| was 1e13).
  const double tie = 1e-12 * (1.0 + x_norm) / p_norm;
  double best_ap = 0.0;
  for (int g = 0; g < rows.level_begin(k + 1); ++g) {
    const RowInfo& r = rows[g];
    const double a_p = row_slope[g];
    double step;
    ActiveState s;
    if (r.role == Role::kImplied) {
      // Implied to within the dependence tolerance: a step may move it by its tiny independent
      // part only within a drift budget far inside the certificate's primal tolerance; the
      // step that would exceed the budget stops on it and the row becomes a hard pivot. (Made
      // a pivot at the first move, as it once was, a row independent by 3e-11 became a pivot
      // that small: multipliers of 1e11, and signs too noisy to pick the leaving bounds.)
      if (std::abs(a_p) <= 10.0 * kSlopeTolerance * r.norm * p_norm)
        continue;
      const double budget =
          kImpliedDrift * options.primal_tolerance * (std::abs(r.frozen_value) + r.norm * x_norm);
      const double drift = row_value[g] - r.frozen_value;
      step = std::max(0.0, (budget - (a_p > 0.0 ? drift : -drift)) / std::abs(a_p));
      s = r.side;
    } else if (r.role != Role::kNone) {
      continue;
    } else {
      const double significant = kSlopeTolerance * r.norm * p_norm;
      if (a_p > significant && r.upper < kInfinity) {
        step = std::max(0.0, (r.upper - row_value[g]) / a_p);
        s = ActiveState::kUpper;
      } else if (a_p < -significant && r.lower > -kInfinity) {
        step = std::max(0.0, (r.lower - row_value[g]) / a_p);
        s = ActiveState::kLower;
      } else {
        continue;
      }
    }
    const double scaled = std::abs(a_p) / r.norm;
    const bool better =
        step < alpha - tie || (step <= alpha + tie && blocking >= 0 && !bland && scaled > best_ap);
    if (better || (blocking < 0 && step < alpha)) {
      alpha = std::min(step, alpha);
      blocking = g;
      side = s;
      best_ap = scaled;
    }
  }
  return blocking >= 0;
}

// Some working row is off its target beyond the feasibility tolerance. Only then does the
// level's objective have a gradient: the least-squares gradient of every working row whose
// residual is above rounding (gradient_residual). Dropping the residuals within the
// feasibility tolerance instead made it another function's gradient: rows with targets of 1e3
// have a tolerance of 1e-6, and at a level's optimum their residuals of 1e-6 weighed as much as
// the others' 1e-4 (a cold solve refused as not stationary at its optimum).
bool Solver::Impl::level_unsatisfied() const {
  for (int t = frame.hard; t < frame.work_end(); ++t) {
    const int g = frame.row_id(t);
    if (std::abs(row_value[g] - target_of(g)) > feasibility_tolerance(target_of(g)))
      return true;
  }
  return false;
}

// A working row's residual as the level's gradient takes it: zero at rounding level (an
// unsatisfiable all-zero row makes a level unsatisfied, and the 1e-14 residuals of the rows it
// leaves exact are no gradient: their multipliers would be noise over noise).
double Solver::Impl::gradient_residual(int g, double x_norm) const {
  const double r = row_value[g] - target_of(g);
  const double rounding = kResidualRounding * (std::abs(target_of(g)) + rows[g].norm * x_norm);
  return std::abs(r) > rounding ? r : 0.0;
}

// Multipliers of the hard rows from the raw gradient of the level's objective:
//   gradient = sum over working rows of (a x - target) a  +  damping^2 x,
//   L_H^T mu = Q_H^T gradient, and the KKT multipliers are -mu (gradient + A_H^T (-mu) = 0).
void Solver::Impl::compute_hard_multipliers(int k) {
  const double damping = problem->levels[k].damping;
  gradient.setZero();
  gradient_scale = 0.0;
  if (level_unsatisfied()) {
    const double x_norm = x.norm();
    for (int t = frame.hard; t < frame.work_end(); ++t) {
      const int g = frame.row_id(t);
      const double r = gradient_residual(g, x_norm);
      rows.add_to(g, r, gradient);
      gradient_scale += std::abs(r) * rows[g].norm;
    }
  }
  if (damping > 0.0) {
    gradient.noalias() += damping * damping * x;
    gradient_scale += damping * damping * x.norm();
  }
  auto m = hard_multipliers.head(frame.hard);
  if (frame.hard == 0)
    return;
  frame.solve_hard_multipliers(gradient, m);
}

// A working inequality that the step carried across its interval, beyond its other side, now
// targets that side (no factorization change). True if any row switched.
bool Solver::Impl::switch_crossed_rows() {
  bool switched = false;
  for (int t = frame.hard; t < frame.work_end(); ++t) {
    RowInfo& r = rows[frame.row_id(t)];
    const double v = row_value[frame.row_id(t)];
    if (r.lower == r.upper || r.frozen)
      continue;
    if (r.side == ActiveState::kUpper && v < r.lower - feasibility_tolerance(r.lower)) {
      r.side = ActiveState::kLower;
      switched = true;
    } else if (r.side == ActiveState::kLower && v > r.upper + feasibility_tolerance(r.upper)) {
      r.side = ActiveState::kUpper;
      switched = true;
    }
  }
  return switched;
}

// Chooses a held inequality whose multiplier has the wrong sign; false if none (optimal). A
// wrong sign counts beyond Options::multiplier_tolerance of the gradient's scale and beyond the
// multipliers' own rounding (kLeavingRounding of their scale): below either it is noise, and a
// row released on noise comes back at the next step and the level cycles.
bool Solver::Impl::pick_leaving(int k, int& leaving) {
  leaving = -1;
  compute_hard_multipliers(k);
  if (gradient_scale == 0.0)
    return false;
  const bool bland = degenerate_streak > 3;
  double multiplier_scale = 0.0;
  for (int t = 0; t < frame.hard; ++t)
    multiplier_scale += std::abs(hard_multipliers[t]) * rows[frame.row_id(t)].norm;
  const double tolerance =
      options.multiplier_tolerance + kLeavingRounding * multiplier_scale / gradient_scale;
  double worst = 0.0;
  auto consider = [&](int g, double wrongness) {
    if (wrongness <= tolerance)
      return;
    if (bland ? (leaving < 0 || g < leaving) : wrongness > worst) {
      worst = wrongness;
      leaving = g;
    }
  };
  // A working inequality inside its sides (beyond the feasibility tolerance) has the wrong
  // sign of multiplier: its violation.
  for (int t = frame.hard; t < frame.work_end(); ++t) {
    const int g = frame.row_id(t);
    const RowInfo& r = rows[g];
    if (r.lower == r.upper)
      continue;
    const double residual = row_value[g] - target_of(g);
    if (std::abs(residual) <= feasibility_tolerance(target_of(g)))
      continue;
    const double sign = r.side == ActiveState::kUpper ? -1.0 : 1.0;
    consider(g, sign * residual * r.norm / gradient_scale);
  }
  // Active hard inequalities: at an upper side the KKT multiplier -mu must be >= 0.
  for (int t = 0; t < frame.hard; ++t) {
    const int g = frame.row_id(t);
    const RowInfo& r = rows[g];
    if (r.frozen)
      continue;
    const double sign = r.side == ActiveState::kUpper ? 1.0 : -1.0;
    consider(g, sign * hard_multipliers[t] * r.norm / gradient_scale);
  }
  return leaving >= 0;
}

// Rows of level k violated beyond the feasibility tolerance and not yet held join the working
// set at the violated side.
void Solver::Impl::add_violated_rows(int k) {
  int count = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (int g = rows.level_begin(k); g < rows.level_begin(k + 1); ++g) {
      RowInfo& r = rows[g];
      if ((pass == 0) != (r.variable >= 0) || r.role != Role::kNone)
        continue;
      ActiveState side = ActiveState::kInactive;
      if (r.lower == r.upper) {
        side = ActiveState::kEquality;
      } else if (row_value[g] > r.upper + feasibility_tolerance(r.upper)) {
        side = ActiveState::kUpper;
      } else if (row_value[g] < r.lower - feasibility_tolerance(r.lower)) {
        side = ActiveState::kLower;
      }
      if (side != ActiveState::kInactive) {
        r.side = side;
        pending_rows[count++] = g;
      }
    }
  }
  append_rows(count);
  promote_dependent();
}

void Solver::Impl::start_level(int k, const WarmStart& guess) {
  frame.mark_changed();  // no factorization of the level above is reused
  const Level& level = problem->levels[k];
  for (int g = rows.level_begin(k); g < rows.level_begin(k + 1); ++g)
    row_value[g] = rows.dot(g, x);
  const LevelActiveSet* warm = nullptr;
  if (guess.active != nullptr && static_cast<int>(guess.active->size()) == problem->num_levels()) {
    warm = &(*guess.active)[k];
    if (static_cast<int>(warm->general.size()) != level.rows() ||
        static_cast<int>(warm->bounds.size()) != level.bounds.size()) {
      warm = nullptr;
    }
  }
  // Bounds first: in an untouched frame they enter as column swaps.
  int count = 0;
  for (int pass = 0; pass < 2 && warm != nullptr; ++pass) {
    for (int g = rows.level_begin(k); g < rows.level_begin(k + 1); ++g) {
      RowInfo& r = rows[g];
      if ((pass == 0) != (r.variable >= 0) || r.lower == r.upper)
        continue;
      const ActiveState w = r.variable >= 0 ? warm->bounds[r.index] : warm->general[r.index];
      const bool fits = (w == ActiveState::kUpper && r.upper < kInfinity &&
                         row_value[g] >= r.lower - feasibility_tolerance(r.lower)) ||
                        (w == ActiveState::kLower && r.lower > -kInfinity &&
                         row_value[g] <= r.upper + feasibility_tolerance(r.upper));
      if (fits) {
        r.side = w;
        pending_rows[count++] = g;
      }
    }
  }
  append_rows(count);
  add_violated_rows(k);
}

double Solver::Impl::wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double Solver::Impl::thread_cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool Solver::Impl::budget_spent(bool now) {
  if (options.iteration_budget > 0 && earlier_iterations + iterations >= options.iteration_budget)
    return true;
  if (!has_deadline || (!now && --clock_countdown > 0))
    return false;
  clock_countdown = kClockStride;
  if (wall_now() - wall_start < options.time_budget)
    return false;
  return options.budget_clock == Options::Clock::kWall ||
         thread_cpu_now() - cpu_start >= options.time_budget;
}

bool Solver::Impl::count_iteration(Status& stop) {
  if (iterations >= options.max_iterations) {
    stop = Status::kIterationLimit;
    return false;
  }
  if (budget_spent()) {
    stop = Status::kBudget;
    return false;
  }
  ++iterations;
  return true;
}

Status Solver::Impl::iterate(int k) {
  bool refined = false;
  while (true) {
    compute_step(k);
    compute_slopes(k);
    double alpha = 1.0;
    int blocking = -1;
    ActiveState side = ActiveState::kInactive;
    ratio_test(k, alpha, blocking, side);
    if (alpha > 0.0) {
      x.noalias() += alpha * p;
      for (int g = 0; g < rows.level_begin(k + 1); ++g)
        row_value[g] += alpha * row_slope[g];
    }
    if (blocking >= 0) {
      degenerate_streak = alpha <= 1e-14 ? degenerate_streak + 1 : 0;
      Status stop;
      if (!count_iteration(stop))
        return stop;
      RowInfo& r = rows[blocking];
      const double bound = side == ActiveState::kUpper ? r.upper : r.lower;
      if (r.variable >= 0 && r.role == Role::kNone &&
          std::abs(row_value[blocking] - bound) <= feasibility_tolerance(bound)) {
        // A bound reached by the step is met exactly (rounding would leave it a few ulps off).
        x[r.variable] = bound;
        row_value[blocking] = bound;
      }
      if (r.role == Role::kImplied) {
        frame.erase_row(frame.position(blocking));
        --frame.implied;
        r.role = Role::kNone;
        if (!add_hard(blocking, true))
          r.role = Role::kSkipped;
      } else {
        r.side = side;
        if (r.level < k) {
          // Only a frozen row must be held however small its independent part (its level's
          // optimum depends on it). An inequality of a level above that the hard rows nearly
          // imply (below the dependence tolerance) is skipped instead: as a pivot of 1e-12 it
          // made the multipliers 1e13 and their signs meaningless.
          if (!add_hard(blocking, r.frozen))
            r.role = Role::kSkipped;
        } else {
          add_work(blocking);
        }
      }
      if (options.check_invariants)
        check_invariants("blocking row entered");
      refined = false;
      continue;
    }
    if (switch_crossed_rows()) {
      Status stop;
      if (!count_iteration(stop))
        return stop;
      refined = false;
      continue;
    }
    int leaving = -1;
    if (!pick_leaving(k, leaving)) {
      if (refined)
        return Status::kOptimal;
      // Optimal for the factorization: put the hard rows back on their targets and take the
      // working rows' least-squares step once more from there (it keeps the hard rows).
      restore_hard_rows(k);
      refresh_values(rows.level_begin(k + 1));
      refined = true;
      continue;
    }
    Status stop;
    if (!count_iteration(stop))
      return stop;
    if (rows[leaving].role == Role::kWork) {
      remove_work(leaving);
    } else {
      remove_hard(leaving);
    }
    rows[leaving].side = ActiveState::kInactive;
    refined = false;
    if (options.check_invariants)
      check_invariants("row left");
  }
}

// One step of iterative refinement of the hard rows: the updates of Q accumulate rounding, and
// every step p of a later level moves a hard row by (a^T Q)_free y, which grows with |y|. The
// correction dx = Q_H L_H^{-1} (target - A_H x) puts the hard rows back on their targets to
// rounding (A_H Q_H = L_H). Skipped if it would be large (a badly conditioned hard block).
// Beyond rounding it is not free: the hard block's condition number multiplies the residuals
// (7e-13 became a correction of 4e-9 once), and a row that is not held, a bound that had just
// left, was taken 4e-9 out of its sides. So a correction beyond 1e-12 |x| is cut short where
// it would take a row that is not held out of its sides (the rows of levels 0..k).
void Solver::Impl::restore_hard_rows(int k) {
  if (frame.hard == 0)
    return;
  auto z = hard_multipliers.head(frame.hard);
  for (int t = 0; t < frame.hard; ++t) {
    const int g = frame.row_id(t);
    z[t] = target_of(g) - rows.dot(g, x);
  }
  frame.F().topLeftCorner(frame.hard, frame.hard).triangularView<Eigen::Lower>().solveInPlace(z);
  const double x_scale = 1.0 + x.norm();
  const double z_norm = z.norm();
  if (!(z_norm <= 1e-8 * x_scale))
    return;
  if (z_norm <= 1e-12 * x_scale) {
    x.noalias() += frame.Q().leftCols(frame.hard) * z;
    return;
  }
  p.noalias() = frame.Q().leftCols(frame.hard) * z;  // p is free: the next step recomputes it
  double fraction = 1.0;
  for (int g = 0; g < rows.level_begin(k + 1); ++g) {
    const RowInfo& r = rows[g];
    if (r.role != Role::kNone)
      continue;
    const double a_dx = rows.dot(g, p);
    const double v = rows.dot(g, x);
    if (a_dx > 0.0 && v + a_dx > r.upper)
      fraction = std::min(fraction, std::max(0.0, r.upper - v) / a_dx);
    else if (a_dx < 0.0 && v + a_dx < r.lower)
      fraction = std::min(fraction, std::max(0.0, v - r.lower) / -a_dx);
  }
  x.noalias() += fraction * p;
}

}  // namespace poise::hls
