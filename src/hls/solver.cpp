// The hierarchical least-squares active-set solver.
//
// Levels are solved in priority order. Every row the solver holds lives in one orthogonal frame
// Q (n x n) as f = a^T Q, stored in F, whose rows are kept in three blocks:
//
//   F rows [0, rh)            "hard" rows of the levels above (frozen equalities and active
//                             inequalities), lower triangular in columns [0, rh): the hard
//                             step constraint H p = 0 is simply "the first rh coordinates of
//                             Q^T p are zero";
//   F rows [rh, rh+rw)        working rows of the current level that are linearly independent
//                             ("pivots"), lower triangular in columns [rh, rh+rw);
//   F rows [rh+rw, rh+rw+md)  dependent working rows, dense in columns [rh, rh+rw);
//   F rows [.., +hd)          frozen equalities of the levels above that depend on the hard
//                             rows (kept so that they stay satisfied when a hard inequality
//                             they depend on leaves), dense in columns [0, rh).
//
// Columns [rh+rw, n) of Q span the freedom left for the levels below. Every active-set change
// updates Q and F with Householder reflections (a row enters) or chains of Givens rotations
// (a row leaves, or a hard row is inserted before the current level's block); nothing is
// refactorized from scratch. See docs/hls.md for the method and its conventions.
#include "poise/hls/solver.hpp"

#include <Eigen/Dense>
#include <Eigen/Jacobi>

#include <algorithm>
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

namespace {

enum class Role : std::uint8_t {
  kNone,     // not held: must stay inside [lower, upper] (levels above and current level)
  kWork,     // working row of the current level (least-squares target at `side`)
  kHard,     // hard row of a level above, held in the factorization
  kImplied,  // frozen equality of a level above, implied by the hard rows (not stored)
  kSkipped,  // hard row found dependent when blocking: ignored for the rest of the level
};

struct RowInfo {
  int level = 0;
  int index = 0;      // row index within the level's general rows or bound rows
  int variable = -1;  // >= 0 for a simple-bound row
  double lower = 0.0;
  double upper = 0.0;
  double norm = 0.0;  // ||a||
  Role role = Role::kNone;
  ActiveState side = ActiveState::kInactive;
  bool frozen = false;  // an equality for the levels below (l == u or optimal violation != 0)
};

}  // namespace

struct Solver::Impl {
  Options options;
  Solution solution;

  // Shape the workspace is sized for.
  int n = -1;
  std::vector<int> shape_general, shape_bounds;

  // Per row, global numbering: level by level, general rows then bound rows.
  std::vector<RowInfo> rows;
  std::vector<int> level_begin;  // size levels + 1

  Eigen::MatrixXd Q;       // n x n orthogonal frame
  Eigen::MatrixXd F;       // capacity x n, rows in the frame (see the file comment)
  std::vector<int> f_row;  // F row -> global row id
  std::vector<int> f_pos;  // global row id -> F row, -1 if not stored
  int rh = 0, rw = 0, md = 0, hd = 0;

  Eigen::VectorXd x, p, x_level_start;
  Eigen::VectorXd a_dense;  // one row's coefficients, contiguous
  Eigen::VectorXd f_new;    // one row in the frame
  Eigen::VectorXd householder_work;
  Eigen::VectorXd rhs, y, residual, gradient_h;
  Eigen::MatrixXd ls;                   // least-squares workspace
  std::vector<Eigen::VectorXd> ax, ap;  // per level: A x and A p

  const Problem* problem = nullptr;
  int iterations = 0;
  int degenerate_streak = 0;

  int stored() const { return rh + rw + md + hd; }
  int work_end() const { return rh + rw + md; }

  void reserve(const Problem& problem);
  bool same_shape(const Problem& problem) const;
  Status solve(const Problem& problem, const WarmStart& guess);

  // Row access.
  double row_dot(int g, const Eigen::VectorXd& v) const;
  double row_ax(int g) const;
  double row_ap(int g) const;
  void load_frame_row(int g, Eigen::VectorXd& out);

  // Factorization updates.
  void move_f_row(int from, int to);
  void erase_f_row(int t);
  void insert_f_row(int t, int g, const Eigen::VectorXd& frame_row);
  void swap_f_rows(int s, int t);
  void reflect_columns(int c0, int length, Eigen::VectorXd& v, int row_begin, int row_end);
  void rotate_columns(int c1, int c2, const Eigen::JacobiRotation<double>& G, int row_begin,
                      int row_end);
  void add_work(int g);
  void remove_work(int g);
  bool add_hard(int g);
  void remove_hard(int g);
  void close_work_block_gap();
  void retriangularize_work(int first_pivot);

  // Active-set pieces.
  double tolerance_for(int g) const;
  void compute_step(int k);
  void update_products(int k);
  bool ratio_test(int k, double& alpha, int& blocking, ActiveState& side);
  bool pick_leaving(int k, int& leaving);
  void start_level(int k, const WarmStart& guess);
  void freeze_level(int k);
  void record_multipliers(int k);
  void fill_solution(Status status);
};

// ---------------------------------------------------------------------------------------------
// Sizing

bool Solver::Impl::same_shape(const Problem& pr) const {
  if (pr.num_variables != n || static_cast<int>(shape_general.size()) != pr.num_levels()) {
    return false;
  }
  for (int k = 0; k < pr.num_levels(); ++k) {
    if (pr.levels[k].rows() != shape_general[k] || pr.levels[k].bounds.size() != shape_bounds[k]) {
      return false;
    }
  }
  return true;
}

void Solver::Impl::reserve(const Problem& pr) {
  n = pr.num_variables;
  const int levels = pr.num_levels();
  shape_general.resize(levels);
  shape_bounds.resize(levels);
  level_begin.assign(levels + 1, 0);
  int total = 0;
  for (int k = 0; k < levels; ++k) {
    shape_general[k] = pr.levels[k].rows();
    shape_bounds[k] = pr.levels[k].bounds.size();
    level_begin[k] = total;
    total += shape_general[k] + shape_bounds[k];
  }
  level_begin[levels] = total;
  rows.assign(total, RowInfo{});
  const int capacity = total + 1;
  Q.setIdentity(n, n);
  F.setZero(capacity, n);
  f_row.assign(capacity, -1);
  f_pos.assign(total, -1);
  x.setZero(n);
  p.setZero(n);
  x_level_start.setZero(n);
  a_dense.setZero(n);
  f_new.setZero(n);
  householder_work.setZero(std::max(capacity, n) + 1);
  rhs.setZero(capacity + n);
  y.setZero(n);
  residual.setZero(capacity);
  gradient_h.setZero(n);
  ls.setZero(capacity + n, n);
  ax.resize(levels);
  ap.resize(levels);
  for (int k = 0; k < levels; ++k) {
    ax[k].setZero(shape_general[k]);
    ap[k].setZero(shape_general[k]);
  }
  solution.x.setZero(n);
  solution.level_violation.setZero(levels);
  solution.active.resize(levels);
  solution.multipliers.resize(levels);
  int prefix = 0;
  for (int k = 0; k < levels; ++k) {
    solution.active[k].general.assign(shape_general[k], ActiveState::kInactive);
    solution.active[k].bounds.assign(shape_bounds[k], ActiveState::kInactive);
    prefix += shape_general[k] + shape_bounds[k];
    solution.multipliers[k].setZero(prefix);
  }
}

// ---------------------------------------------------------------------------------------------
// Row access

double Solver::Impl::row_dot(int g, const Eigen::VectorXd& v) const {
  const RowInfo& r = rows[g];
  if (r.variable >= 0) {
    return v[r.variable];
  }
  return problem->levels[r.level].A.row(r.index).dot(v);
}

double Solver::Impl::row_ax(int g) const {
  const RowInfo& r = rows[g];
  return r.variable >= 0 ? x[r.variable] : ax[r.level][r.index];
}

double Solver::Impl::row_ap(int g) const {
  const RowInfo& r = rows[g];
  return r.variable >= 0 ? p[r.variable] : ap[r.level][r.index];
}

// out = (a_g^T Q)^T.
void Solver::Impl::load_frame_row(int g, Eigen::VectorXd& out) {
  const RowInfo& r = rows[g];
  if (r.variable >= 0) {
    out = Q.row(r.variable).transpose();
  } else {
    a_dense = problem->levels[r.level].A.row(r.index).transpose();
    out.noalias() = Q.transpose() * a_dense;
  }
}

// ---------------------------------------------------------------------------------------------
// Factorization updates

void Solver::Impl::move_f_row(int from, int to) {
  F.row(to) = F.row(from);
  f_row[to] = f_row[from];
  f_pos[f_row[to]] = to;
}

void Solver::Impl::swap_f_rows(int s, int t) {
  if (s == t)
    return;
  F.row(s).swap(F.row(t));
  std::swap(f_row[s], f_row[t]);
  f_pos[f_row[s]] = s;
  f_pos[f_row[t]] = t;
}

void Solver::Impl::erase_f_row(int t) {
  f_pos[f_row[t]] = -1;
  const int end = stored();
  for (int i = t; i + 1 < end; ++i) {
    move_f_row(i + 1, i);
  }
  F.row(end - 1).setZero();
  f_row[end - 1] = -1;
}

void Solver::Impl::insert_f_row(int t, int g, const Eigen::VectorXd& frame_row) {
  const int end = stored();
  for (int i = end; i > t; --i) {
    move_f_row(i - 1, i);
  }
  F.row(t) = frame_row.transpose();
  f_row[t] = g;
  f_pos[g] = t;
}

// Householder reflection P with v[c0 : c0+length] P = (beta, 0, ..., 0): applied to the columns
// [c0, c0+length) of Q and of F rows [row_begin, row_end), and to v itself.
void Solver::Impl::reflect_columns(int c0, int length, Eigen::VectorXd& v, int row_begin,
                                   int row_end) {
  if (length <= 1)
    return;
  auto segment = v.segment(c0, length);
  // A lone nonzero (a simple bound in an untouched frame) is a column swap, not a reflection.
  int nonzero = -1, count = 0;
  for (int i = 0; i < length; ++i) {
    if (segment[i] != 0.0) {
      nonzero = i;
      ++count;
    }
  }
  if (count == 1) {
    if (nonzero != 0) {
      Q.col(c0).swap(Q.col(c0 + nonzero));
      if (row_end > row_begin) {
        F.col(c0)
            .segment(row_begin, row_end - row_begin)
            .swap(F.col(c0 + nonzero).segment(row_begin, row_end - row_begin));
      }
      std::swap(segment[0], segment[nonzero]);
    }
    return;
  }
  if (count == 0)
    return;
  double tau = 0.0, beta = 0.0;
  segment.makeHouseholderInPlace(tau, beta);
  const auto essential = segment.tail(length - 1);
  Q.middleCols(c0, length).applyHouseholderOnTheRight(essential, tau, householder_work.data());
  if (row_end > row_begin) {
    F.block(row_begin, c0, row_end - row_begin, length)
        .applyHouseholderOnTheRight(essential, tau, householder_work.data());
  }
  segment[0] = beta;
  segment.tail(length - 1).setZero();
}

void Solver::Impl::rotate_columns(int c1, int c2, const Eigen::JacobiRotation<double>& G,
                                  int row_begin, int row_end) {
  Q.applyOnTheRight(c1, c2, G);
  if (row_end > row_begin) {
    F.middleRows(row_begin, row_end - row_begin).applyOnTheRight(c1, c2, G);
  }
}

double Solver::Impl::tolerance_for(int g) const {
  return options.rank_tolerance * std::max(rows[g].norm, 1e-300);
}

// A working row of the current level enters: a new pivot if it reaches into the free columns,
// else a dependent row.
void Solver::Impl::add_work(int g) {
  load_frame_row(g, f_new);
  const int c0 = rh + rw;
  const int length = n - c0;
  const double free_norm = length > 0 ? f_new.segment(c0, length).norm() : 0.0;
  const int t = work_end();
  if (length > 0 && free_norm > tolerance_for(g)) {
    reflect_columns(c0, length, f_new, 0, 0);  // stored rows are zero in the free columns
    insert_f_row(t, g, f_new);
    ++md;
    swap_f_rows(t, rh + rw);  // first dependent row moves to the end
    --md;
    ++rw;
  } else {
    if (length > 0)
      f_new.segment(c0, length).setZero();
    insert_f_row(t, g, f_new);
    ++md;
  }
  rows[g].role = Role::kWork;
}

// After the working pivots lost one column of rank at the block's end (column rh+rw, now
// zero for every pivot), promotes the dependent row reaching furthest into it, or frees it.
void Solver::Impl::close_work_block_gap() {
  const int c = rh + rw;
  if (c >= n)
    return;
  int best = -1;
  double best_ratio = 1.0;
  for (int t = rh + rw; t < work_end(); ++t) {
    const double ratio = std::abs(F(t, c)) / tolerance_for(f_row[t]);
    if (ratio > best_ratio) {
      best_ratio = ratio;
      best = t;
    }
  }
  if (best >= 0) {
    swap_f_rows(best, rh + rw);
    ++rw;
    --md;
  } else {
    for (int t = rh + rw; t < work_end(); ++t)
      F(t, c) = 0.0;  // below the rank tolerance
  }
}

void Solver::Impl::remove_work(int g) {
  const int t = f_pos[g];
  rows[g].role = Role::kNone;
  if (t >= rh + rw) {  // dependent: no factorization change
    swap_f_rows(t, work_end() - 1);
    erase_f_row(work_end() - 1);
    --md;
    return;
  }
  erase_f_row(t);
  --rw;
  // Pivots after t now reach one column beyond their diagonal: rotate it back.
  Eigen::JacobiRotation<double> G;
  for (int i = t; i < rh + rw; ++i) {
    G.makeGivens(F(i, i), F(i, i + 1));
    rotate_columns(i, i + 1, G, rh, stored());
    F(i, i + 1) = 0.0;
  }
  close_work_block_gap();
}

// A hard row (of a level above) enters, placed at the end of the hard block; the working block
// shifts by one column and stays lower triangular. Returns false if the row depends on the
// hard rows already held.
bool Solver::Impl::add_hard(int g) {
  load_frame_row(g, f_new);
  const double tail_norm = f_new.segment(rh, n - rh).norm();
  if (tail_norm <= tolerance_for(g)) {
    return false;
  }
  const int c_free = rh + rw;
  reflect_columns(c_free, n - c_free, f_new, 0, 0);
  Eigen::JacobiRotation<double> G;
  for (int c = std::min(c_free, n - 1); c > rh; --c) {
    if (f_new[c] == 0.0)
      continue;
    G.makeGivens(f_new[c - 1], f_new[c]);
    rotate_columns(c - 1, c, G, rh, stored());
    f_new.applyOnTheLeft(c - 1, c, G.transpose());
    f_new[c] = 0.0;
  }
  insert_f_row(rh, g, f_new);
  ++rh;
  rows[g].role = Role::kHard;
  // The new row may have taken rank from the working pivots.
  for (int j = 0; j < rw; ++j) {
    const int i = rh + j;
    if (i >= n || std::abs(F(i, i)) <= tolerance_for(f_row[i])) {
      retriangularize_work(j);
      break;
    }
  }
  return true;
}

void Solver::Impl::remove_hard(int g) {
  const int t = f_pos[g];
  rows[g].role = Role::kNone;
  erase_f_row(t);
  --rh;
  Eigen::JacobiRotation<double> G;
  for (int i = t; i < rh; ++i) {
    G.makeGivens(F(i, i), F(i, i + 1));
    rotate_columns(i, i + 1, G, t, stored());
    F(i, i + 1) = 0.0;
  }
  // Column rh left the hard rows. A frozen equality that reaches into it takes its place.
  int best = -1;
  double best_ratio = 1.0;
  for (int i = work_end(); i < stored(); ++i) {
    const double ratio = std::abs(F(i, rh)) / tolerance_for(f_row[i]);
    if (ratio > best_ratio) {
      best_ratio = ratio;
      best = i;
    }
  }
  if (best >= 0) {
    const int promoted = f_row[best];
    f_new = F.row(best).transpose();
    erase_f_row(best);
    --hd;
    insert_f_row(rh, promoted, f_new);
    ++rh;
    rows[promoted].role = Role::kHard;
    return;
  }
  for (int i = work_end(); i < stored(); ++i)
    F(i, rh) = 0.0;
  // Column rh left the hard block: the working pivots each reach one column too far.
  for (int j = 0; j < rw; ++j) {
    const int i = rh + j;
    G.makeGivens(F(i, i), F(i, i + 1));
    rotate_columns(i, i + 1, G, rh, stored());
    F(i, i + 1) = 0.0;
  }
  close_work_block_gap();
}

// Re-triangularizes the working block from pivot `first_pivot` on (pivots that lost rank become
// dependent rows, dependent rows that gained rank become pivots).
void Solver::Impl::retriangularize_work(int first_pivot) {
  const int end = std::min(rh + rw, n);  // working rows are zero beyond
  int c = rh + first_pivot;
  int next_pivot = c;
  const int total = work_end();
  for (int t = rh + first_pivot; t < total; ++t) {
    if (c < end) {
      f_new = F.row(t).transpose();
      reflect_columns(c, end - c, f_new, t + 1, total);
      F.row(t) = f_new.transpose();
    }
    if (c < end && std::abs(F(t, c)) > tolerance_for(f_row[t])) {
      swap_f_rows(t, next_pivot);
      ++next_pivot;
      ++c;
    } else if (c < end) {
      F.row(t).segment(c, end - c).setZero();
    }
  }
  rw = next_pivot - rh;
  md = total - next_pivot;
  for (int t = rh + rw; t < total; ++t) {
    if (end > rh + rw)
      F.row(t).segment(rh + rw, end - rh - rw).setZero();
  }
}

// ---------------------------------------------------------------------------------------------
// The active-set method of one level

void Solver::Impl::update_products(int k) {
  for (int j = 0; j <= k; ++j) {
    const Level& level = problem->levels[j];
    if (level.rows() > 0) {
      ap[j].noalias() = level.A * p;
    }
  }
}

// p = the minimal-norm step (within the hard rows' nullspace) to the least-squares optimum of
// the working rows (with the level's damping on the displacement from the level's start).
void Solver::Impl::compute_step(int k) {
  p.setZero();
  if (rw == 0)
    return;
  const int m = rw + md;
  for (int i = 0; i < m; ++i) {
    const int g = f_row[rh + i];
    const RowInfo& r = rows[g];
    const double target = r.side == ActiveState::kUpper ? r.upper : r.lower;
    rhs[i] = target - row_ax(g);
  }
  const double damping = problem->levels[k].damping;
  auto yw = y.head(rw);
  if (md == 0 && damping == 0.0) {
    yw = rhs.head(rw);
    F.block(rh, rh, rw, rw).triangularView<Eigen::Lower>().solveInPlace(yw);
  } else {
    int rows_ls = m;
    ls.topLeftCorner(m, rw) = F.block(rh, rh, m, rw);
    if (damping > 0.0) {
      ls.block(m, 0, rw, rw).setIdentity();
      ls.block(m, 0, rw, rw) *= damping;
      gradient_h.head(rw).noalias() = Q.middleCols(rh, rw).transpose() * (x - x_level_start);
      rhs.segment(m, rw) = -damping * gradient_h.head(rw);
      rows_ls += rw;
    }
    // Householder QR of the (rows_ls x rw) full-column-rank block, applied to rhs.
    for (int j = 0; j < rw; ++j) {
      auto column = ls.col(j).segment(j, rows_ls - j);
      double tau = 0.0, beta = 0.0;
      column.makeHouseholderInPlace(tau, beta);
      const auto essential = column.tail(rows_ls - j - 1);
      ls.block(j, j + 1, rows_ls - j, rw - j - 1)
          .applyHouseholderOnTheLeft(essential, tau, householder_work.data());
      rhs.segment(j, rows_ls - j)
          .applyHouseholderOnTheLeft(essential, tau, householder_work.data());
      ls(j, j) = beta;
    }
    yw = rhs.head(rw);
    ls.topLeftCorner(rw, rw).triangularView<Eigen::Upper>().solveInPlace(yw);
  }
  p.noalias() = Q.middleCols(rh, rw) * yw;
}

// Largest step in [0, 1] keeping every row that is not held inside its sides.
bool Solver::Impl::ratio_test(int k, double& alpha, int& blocking, ActiveState& side) {
  alpha = 1.0;
  blocking = -1;
  const double p_norm = p.norm();
  if (p_norm == 0.0)
    return false;
  const bool bland = degenerate_streak > 3;
  const double tie = 1e-12;
  double best_ap = 0.0;
  for (int g = 0; g < level_begin[k + 1]; ++g) {
    const RowInfo& r = rows[g];
    if (r.role != Role::kNone)
      continue;
    const double a_p = row_ap(g);
    const double significant = 1e-12 * r.norm * p_norm;
    double step;
    ActiveState s;
    if (a_p > significant && r.upper < kInfinity) {
      step = std::max(0.0, (r.upper - row_ax(g)) / a_p);
      s = ActiveState::kUpper;
    } else if (a_p < -significant && r.lower > -kInfinity) {
      step = std::max(0.0, (r.lower - row_ax(g)) / a_p);
      s = ActiveState::kLower;
    } else {
      continue;
    }
    const double scaled = std::abs(a_p) / r.norm;
    const bool better =
        step < alpha - tie || (step <= alpha + tie && blocking >= 0 && !bland && scaled > best_ap);
    if (better || (blocking < 0 && step < alpha)) {
      alpha = std::min(step, alpha);
      if (step < alpha)
        alpha = step;
      blocking = g;
      side = s;
      best_ap = scaled;
    }
  }
  if (blocking >= 0)
    alpha = std::min(alpha, 1.0);
  return blocking >= 0;
}

// Chooses a held inequality whose multiplier has the wrong sign; false if none (optimal).
bool Solver::Impl::pick_leaving(int k, int& leaving) {
  leaving = -1;
  const int m = rw + md;
  double scale = 1.0;
  for (int i = 0; i < m; ++i) {
    const int g = f_row[rh + i];
    residual[i] = row_ax(g) - (rows[g].side == ActiveState::kUpper ? rows[g].upper : rows[g].lower);
    scale = std::max(scale, std::abs(residual[i]));
  }
  const double tol = options.multiplier_tolerance * scale;
  const bool bland = degenerate_streak > 3;
  double worst = 0.0;
  auto consider = [&](int g, double wrongness) {
    if (wrongness <= tol)
      return;
    if (bland ? (leaving < 0 || g < leaving) : wrongness > worst) {
      worst = wrongness;
      leaving = g;
    }
  };
  for (int i = 0; i < m; ++i) {
    const int g = f_row[rh + i];
    const RowInfo& r = rows[g];
    if (r.side == ActiveState::kUpper && r.lower < r.upper)
      consider(g, -residual[i]);
    if (r.side == ActiveState::kLower && r.lower < r.upper)
      consider(g, residual[i]);
  }
  bool any_hard_inequality = false;
  for (int t = 0; t < rh && !any_hard_inequality; ++t) {
    any_hard_inequality = !rows[f_row[t]].frozen;
  }
  if (any_hard_inequality) {
    // Q_H^T gradient = F_W(:, H)^T residual (+ damping), then L_H^T mu = that.
    auto mu = gradient_h.head(rh);
    mu.noalias() = F.block(rh, 0, m, rh).transpose() * residual.head(m);
    const double damping = problem->levels[k].damping;
    if (damping > 0.0) {
      mu.noalias() += damping * damping * (Q.leftCols(rh).transpose() * (x - x_level_start));
    }
    F.topLeftCorner(rh, rh).transpose().triangularView<Eigen::Upper>().solveInPlace(mu);
    for (int t = 0; t < rh; ++t) {
      const int g = f_row[t];
      const RowInfo& r = rows[g];
      if (r.frozen)
        continue;
      // grad f = H^T mu: at an upper side optimality needs mu <= 0, at a lower side mu >= 0.
      if (r.side == ActiveState::kUpper)
        consider(g, mu[t]);
      if (r.side == ActiveState::kLower)
        consider(g, -mu[t]);
    }
  }
  return leaving >= 0;
}

void Solver::Impl::start_level(int k, const WarmStart& guess) {
  const Level& level = problem->levels[k];
  if (level.rows() > 0)
    ax[k].noalias() = level.A * x;
  x_level_start = x;
  const LevelActiveSet* warm = nullptr;
  if (guess.active != nullptr && static_cast<int>(guess.active->size()) == problem->num_levels()) {
    warm = &(*guess.active)[k];
    if (static_cast<int>(warm->general.size()) != level.rows() ||
        static_cast<int>(warm->bounds.size()) != level.bounds.size()) {
      warm = nullptr;
    }
  }
  const double tol = options.feasibility_tolerance;
  // Bounds first: in an untouched frame they enter as column swaps.
  for (int pass = 0; pass < 2; ++pass) {
    for (int g = level_begin[k]; g < level_begin[k + 1]; ++g) {
      RowInfo& r = rows[g];
      if ((pass == 0) != (r.variable >= 0))
        continue;
      const double value = row_ax(g);
      ActiveState side = ActiveState::kInactive;
      if (r.lower == r.upper) {
        side = ActiveState::kEquality;
      } else if (value > r.upper + tol * (1.0 + std::abs(r.upper))) {
        side = ActiveState::kUpper;
      } else if (value < r.lower - tol * (1.0 + std::abs(r.lower))) {
        side = ActiveState::kLower;
      } else if (warm != nullptr) {
        const ActiveState w = r.variable >= 0 ? warm->bounds[r.index] : warm->general[r.index];
        if (w == ActiveState::kUpper && r.upper < kInfinity)
          side = w;
        if (w == ActiveState::kLower && r.lower > -kInfinity)
          side = w;
      }
      r.side = side;
      if (side != ActiveState::kInactive)
        add_work(g);
    }
  }
}

// The level is optimal: its working rows become hard rows for the levels below (equalities if
// their violation is not zero, active inequalities otherwise); dependent ones are implied.
void Solver::Impl::freeze_level(int k) {
  (void)k;
  const double tol = options.feasibility_tolerance;
  for (int i = 0; i < rw + md; ++i) {
    const int t = rh + i;
    const int g = f_row[t];
    RowInfo& r = rows[g];
    const double target = r.side == ActiveState::kUpper ? r.upper : r.lower;
    const double violation = row_ax(g) - target;
    r.frozen = r.lower == r.upper || std::abs(violation) > tol * (1.0 + std::abs(target));
    if (r.frozen && r.lower < r.upper) {
      r.side = violation > 0.0 ? ActiveState::kUpper : ActiveState::kLower;
    }
    if (i < rw) {
      r.role = Role::kHard;
    } else {
      r.role = r.frozen ? Role::kImplied : Role::kNone;
      if (!r.frozen)
        r.side = ActiveState::kInactive;
    }
  }
  // Dependent rows: frozen ones join the implied block, the others are dropped.
  for (int t = work_end() - 1; t >= rh + rw; --t) {
    if (rows[f_row[t]].role == Role::kImplied) {
      ++hd;
    } else {
      erase_f_row(t);
    }
    --md;
  }
  rh += rw;
  rw = 0;
  md = 0;
  for (int g = 0; g < level_begin[k + 1]; ++g) {
    if (rows[g].role == Role::kSkipped)
      rows[g].role = Role::kNone;
  }
}

void Solver::Impl::record_multipliers(int k) {
  Eigen::VectorXd& out = solution.multipliers[k];
  out.setZero();
  const int m = rw + md;
  for (int i = 0; i < m; ++i) {
    const int g = f_row[rh + i];
    residual[i] = row_ax(g) - (rows[g].side == ActiveState::kUpper ? rows[g].upper : rows[g].lower);
    out[g] = residual[i];
  }
  if (rh > 0) {
    auto mu = gradient_h.head(rh);
    mu.noalias() = F.block(rh, 0, m, rh).transpose() * residual.head(m);
    const double damping = problem->levels[k].damping;
    if (damping > 0.0) {
      mu.noalias() += damping * damping * (Q.leftCols(rh).transpose() * (x - x_level_start));
    }
    F.topLeftCorner(rh, rh).transpose().triangularView<Eigen::Upper>().solveInPlace(mu);
    for (int t = 0; t < rh; ++t)
      out[f_row[t]] = -mu[t];
  }
}

void Solver::Impl::fill_solution(Status status) {
  const int levels = problem->num_levels();
  solution.x = x;
  for (int k = 0; k < levels; ++k) {
    const Level& level = problem->levels[k];
    if (level.rows() > 0)
      ax[k].noalias() = level.A * x;
    double sum = 0.0;
    for (int g = level_begin[k]; g < level_begin[k + 1]; ++g) {
      const RowInfo& r = rows[g];
      const double value = row_ax(g);
      const double v =
          value > r.upper ? value - r.upper : (value < r.lower ? value - r.lower : 0.0);
      sum += v * v;
      ActiveState state = ActiveState::kInactive;
      if (r.lower == r.upper) {
        state = ActiveState::kEquality;
      } else if (r.role == Role::kWork || r.role == Role::kHard || r.role == Role::kImplied) {
        state = r.side;
      }
      (r.variable >= 0 ? solution.active[k].bounds : solution.active[k].general)[r.index] = state;
    }
    solution.level_violation[k] = std::sqrt(sum);
  }
  solution.iterations = iterations;
  solution.status = status;
}

Status Solver::Impl::solve(const Problem& pr, const WarmStart& guess) {
  pr.validate();
  if (!same_shape(pr))
    reserve(pr);
  problem = &pr;
  const int levels = pr.num_levels();
  // Reset the factorization and the per-row state.
  Q.setIdentity();
  F.setZero();
  std::fill(f_row.begin(), f_row.end(), -1);
  std::fill(f_pos.begin(), f_pos.end(), -1);
  rh = rw = md = hd = 0;
  for (int k = 0; k < levels; ++k) {
    const Level& level = pr.levels[k];
    for (int i = 0; i < level.rows(); ++i) {
      RowInfo& r = rows[level_begin[k] + i];
      r = RowInfo{};
      r.level = k;
      r.index = i;
      r.lower = level.lower[i];
      r.upper = level.upper[i];
      r.norm = level.A.row(i).norm();
    }
    for (int i = 0; i < level.bounds.size(); ++i) {
      RowInfo& r = rows[level_begin[k] + level.rows() + i];
      r = RowInfo{};
      r.level = k;
      r.index = i;
      r.variable = level.bounds.index[i];
      r.lower = level.bounds.lower[i];
      r.upper = level.bounds.upper[i];
      r.norm = 1.0;
    }
  }
  if (guess.x != nullptr && guess.x->size() == n && guess.x->allFinite()) {
    x = *guess.x;
  } else {
    x.setZero();
  }
  iterations = 0;
  Status status = Status::kOptimal;
  for (int k = 0; k < levels && status == Status::kOptimal; ++k) {
    start_level(k, guess);
    degenerate_streak = 0;
    while (true) {
      compute_step(k);
      update_products(k);
      double alpha = 1.0;
      int blocking = -1;
      ActiveState side = ActiveState::kInactive;
      ratio_test(k, alpha, blocking, side);
      if (alpha > 0.0) {
        x.noalias() += alpha * p;
        for (int j = 0; j <= k; ++j) {
          if (pr.levels[j].rows() > 0)
            ax[j].noalias() += alpha * ap[j];
        }
      }
      if (blocking >= 0) {
        degenerate_streak = alpha <= 1e-14 ? degenerate_streak + 1 : 0;
        if (iterations >= options.max_iterations) {
          status = Status::kIterationLimit;
          break;
        }
        ++iterations;
        rows[blocking].side = side;
        if (rows[blocking].level < k) {
          if (!add_hard(blocking))
            rows[blocking].role = Role::kSkipped;
        } else {
          add_work(blocking);
        }
        continue;
      }
      int leaving = -1;
      if (!pick_leaving(k, leaving))
        break;
      if (iterations >= options.max_iterations) {
        status = Status::kIterationLimit;
        break;
      }
      ++iterations;
      if (rows[leaving].role == Role::kWork) {
        remove_work(leaving);
      } else {
        remove_hard(leaving);
      }
      rows[leaving].side = ActiveState::kInactive;
    }
    if (!x.allFinite()) {
      status = Status::kNumericalError;
      break;
    }
    if (options.compute_multipliers)
      record_multipliers(k);
    if (status == Status::kOptimal)
      freeze_level(k);
  }
  if (!x.allFinite()) {
    status = Status::kNumericalError;
    x.setZero();
  }
  fill_solution(status);
  return status;
}

// ---------------------------------------------------------------------------------------------
// Public wrappers

Solver::Solver() : impl_(new Impl) {}
Solver::Solver(const Options& options) : impl_(new Impl) {
  impl_->options = options;
}
Solver::~Solver() {
  delete impl_;
}
Solver::Solver(Solver&& other) noexcept : impl_(other.impl_) {
  other.impl_ = new Impl;
}
Solver& Solver::operator=(Solver&& other) noexcept {
  std::swap(impl_, other.impl_);
  return *this;
}

void Solver::reserve(const Problem& problem) {
  problem.validate();
  impl_->reserve(problem);
}

Status Solver::solve(const Problem& problem) {
  return impl_->solve(problem, WarmStart{});
}

Status Solver::solve(const Problem& problem, const Solution& previous) {
  WarmStart guess;
  guess.x = &previous.x;
  guess.active = &previous.active;
  return impl_->solve(problem, guess);
}

Status Solver::solve(const Problem& problem, const WarmStart& guess) {
  return impl_->solve(problem, guess);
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
