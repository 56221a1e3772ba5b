// The working and hard blocks of the frame (detail/frame.hpp): rows of the current level
// entering and leaving the working block, rows of the levels above entering and leaving the
// hard block, and the frame rebuilt from the raw rows after a failed certificate.
#include <Eigen/Jacobi>

#include <algorithm>
#include <cmath>

#include "detail/solver_impl.hpp"

namespace poise::hls {

// Working block

// Appends the rows pending_rows[0, count) to the working block as dependent rows.
void Solver::Impl::append_rows(int count) {
  frame.prepare_loads(rows, pending_rows, count);
  for (int i = 0; i < count; ++i)
    append_dependent(pending_rows[i]);
}

// A working row of the current level enters: a pivot if it reaches far enough into the free
// columns, else a dependent row (kept whole).
void Solver::Impl::add_work(int g) {
  if (frame.unreduced_work) {
    append_dependent(g);
    return;
  }
  frame.load_row(rows, g, frame_row);
  const int t = frame.work_end();
  frame.insert_row(t, g, frame_row);
  ++frame.dependent;
  rows[g].role = Role::kWork;
  const int c = frame.pivots_end();
  if (c < n && frame.tail_norm(t, c) > rank_tolerance(g)) {
    frame.reflect_row_tail(t, c);
    frame.swap_rows(t, c);  // the first dependent row moves to t
    ++frame.pivots;
    --frame.dependent;
  }
}

// A working row joins the dependent block unreduced; promote_dependent() then picks the
// pivots (used when many rows enter at once: a row-pivoted triangularization is rank-revealing
// where adding rows one by one in index order is not).
void Solver::Impl::append_dependent(int g) {
  frame.load_row(rows, g, frame.open_row(frame.work_end(), g));
  ++frame.dependent;
  rows[g].role = Role::kWork;
}

// Dependent working rows that reach into the free columns beyond the rank tolerance become
// pivots, the largest first (a row-pivoted Householder triangularization from column
// pivots_end()).
void Solver::Impl::promote_dependent() {
  if (frame.unreduced_work || frame.dependent == 0 || frame.pivots_end() >= n)
    return;
  frame.begin_deferral();
  // Each row's squared norm beyond the pivot columns, downdated by the entry that each pivot's
  // column takes from it (the reflections are orthogonal on the tail) and computed afresh when
  // the downdate has cancelled most of the last exact value (as LAPACK's pivoted QR does).
  for (int t = frame.pivots_end(); t < frame.work_end(); ++t)
    tail_sq[t] = tail_sq_exact[t] = frame.tail_squared(t, frame.pivots_end());
  while (frame.dependent > 0 && frame.pivots_end() < n) {
    const int c = frame.pivots_end();
    int best = -1;
    double best_ratio = 1.0;
    for (int t = c; t < frame.work_end(); ++t) {
      const double ratio =
          std::sqrt(tail_sq[t]) / std::max(rank_tolerance(frame.row_id(t)), 1e-300);
      if (ratio > best_ratio) {
        best_ratio = ratio;
        best = t;
      }
    }
    if (best < 0)
      break;
    frame.swap_rows(best, c);
    std::swap(tail_sq[best], tail_sq[c]);
    std::swap(tail_sq_exact[best], tail_sq_exact[c]);
    frame.reflect_row_tail(c, c);
    ++frame.pivots;
    --frame.dependent;
    for (int t = c + 1; t < frame.work_end() && c + 1 < n; ++t) {
      const double f = frame.F()(t, c);
      tail_sq[t] -= f * f;
      if (tail_sq[t] <= kTailRecompute * tail_sq_exact[t])
        tail_sq[t] = tail_sq_exact[t] = frame.tail_squared(t, c + 1);
    }
  }
  frame.end_deferral();
}

void Solver::Impl::remove_work(int g) {
  const int t = frame.position(g);
  rows[g].role = Role::kNone;
  if (t >= frame.pivots_end()) {  // dependent: no factorization change
    frame.erase_row(t);
    --frame.dependent;
    return;
  }
  frame.erase_row(t);
  --frame.pivots;
  // Pivots after t now reach one column beyond their diagonal: rotate it back.
  frame.rotate_back(t, frame.pivots_end());
  promote_dependent();
}

// Hard block

// A row of a level above enters the hard block (at its end); the working block shifts by one
// column and is re-triangularized where it lost rank. Returns false, changing nothing, if the
// row is implied by the hard rows already held (frame_row then holds its frame row). `moved`: a
// step has just moved the row by more than rounding (the ratio test stopped on it), which
// proves it independent: then only a tail at rounding level counts as implied.
bool Solver::Impl::add_hard(int g, bool moved) {
  frame.load_row(rows, g, frame_row);
  double implied_below = moved ? kSlopeTolerance * rows[g].norm : dependence_tolerance(g);
  if (!moved && !rows[g].frozen)
    implied_below = std::max(implied_below, kNearlyImpliedInequality * rows[g].norm);
  if (frame_row.segment(frame.hard, n - frame.hard).norm() <= implied_below)
    return false;
  const int c_free = frame.pivots_end();
  if (c_free < n)
    frame.reflect_segment(frame_row.transpose(), c_free, c_free);
  // Bring the row's remaining part across the working pivot columns down to column `hard`.
  Eigen::JacobiRotation<double> G;
  for (int c = std::min(c_free, n - 1); c > frame.hard; --c) {
    if (frame_row[c] == 0.0)
      continue;
    G.makeGivens(frame_row[c - 1], frame_row[c]);
    frame.rotate(c - 1, c, G, frame.hard);
    frame_row.applyOnTheLeft(c - 1, c, G.transpose());
    frame_row[c] = 0.0;
  }
  frame.insert_row(frame.hard, g, frame_row);
  ++frame.hard;
  rows[g].role = Role::kHard;
  // The new row may have taken rank from the working pivots: from the first pivot whose
  // diagonal fell below the rank tolerance on, the working rows are triangularized afresh.
  for (int j = 0; j < frame.pivots; ++j) {
    const int i = frame.hard + j;
    if (i >= n || std::abs(frame.F()(i, i)) <= rank_tolerance(frame.row_id(i))) {
      frame.dependent += frame.pivots - j;
      frame.pivots = j;
      promote_dependent();
      break;
    }
  }
  return true;
}

// Stores a frozen row that the hard block implies (its frame row is in frame_row).
void Solver::Impl::store_implied(int g) {
  frame.insert_row(frame.stored(), g, frame_row);
  ++frame.implied;
  rows[g].role = Role::kImplied;
}

void Solver::Impl::remove_hard(int g) {
  // The damped last level's QR survives a hard row leaving: the free columns it holds are not
  // touched, and the freed column is appended to it (DampedQR::extend).
  const bool extend = frame.unreduced_work && damped.valid(frame);
  const int t = frame.position(g);
  rows[g].role = Role::kNone;
  frame.erase_row(t);
  --frame.hard;
  frame.rotate_back(t, frame.hard);
  const bool reshaped = close_hard_gap();
  if (extend && !reshaped)
    damped.extend(frame, problem->levels.back().damping);
  // Rows skipped as dependent may depend on the row that left.
  for (int k = 0; k < static_cast<int>(rows.size()); ++k) {
    if (rows[k].role == Role::kSkipped)
      rows[k].role = Role::kNone;
  }
}

// Column `hard` has just left the hard block: the working pivots move back by one column, a
// dependent working row may take the freed column, and an implied row that now reaches beyond
// the hard block becomes a hard pivot again (recomputed from its raw row). True if an implied
// row had to become a hard pivot again (the frame changed beyond column `hard`).
bool Solver::Impl::close_hard_gap() {
  bool reshaped = false;
  frame.rotate_back(frame.hard, frame.pivots_end());
  promote_dependent();
  for (int t = frame.work_end(); t < frame.stored();) {
    const int g = frame.row_id(t);
    if (frame.tail_norm(t, frame.hard) > dependence_tolerance(g)) {
      frame.erase_row(t);
      --frame.implied;
      rows[g].role = Role::kNone;
      if (!add_hard(g))
        store_implied(g);
      reshaped = true;
      t = frame.work_end();  // the blocks moved: start over
    } else {
      ++t;
    }
  }
  return reshaped;
}

// Rebuilds the frame from the raw rows for the current roles (after a failed certificate), with
// rows implied to within kRefactorDependence taken as dependent.
void Solver::Impl::refactorize(int k) {
  refactor_dependence = kRefactorDependence;
  const int count = frame.clear_into(pending_rows);
  // Hard rows first (in their order), then the working rows.
  for (int i = 0; i < count; ++i) {
    const int g = pending_rows[i];
    if (rows[g].role != Role::kHard && rows[g].role != Role::kImplied)
      continue;
    rows[g].role = Role::kNone;
    if (!add_hard(g)) {
      if (rows[g].frozen) {
        store_implied(g);
      } else {
        rows[g].side = ActiveState::kInactive;
      }
    }
  }
  for (int i = 0; i < count; ++i) {
    const int g = pending_rows[i];
    if (rows[g].role == Role::kWork && rows[g].level == k)
      add_work(g);
  }
  for (int g = 0; g < rows.level_begin(k); ++g) {
    if (rows[g].role == Role::kSkipped)
      rows[g].role = Role::kNone;
  }
  add_violated_rows(k);
  refactor_dependence = 0.0;
}

}  // namespace poise::hls
