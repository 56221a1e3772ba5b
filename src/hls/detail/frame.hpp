// The frame (private to src/hls): the orthogonal basis Q in which the solver holds its rows, and
// F, every held row a expressed in it (f = a^T Q, one F row each).
//
// Invariants (checked by check() under Options::check_invariants):
// - Q is orthogonal and F = A Q to rounding for every stored row: a stored row is never
//   truncated; the structural zeros of the triangular blocks are the only entries set by hand.
//   While reflections are deferred (begin_deferral ... end_deferral) Q is stale and only F may be
//   read.
// - row_id(position(g)) = g for every stored row g, and position(g) = -1 for the others.
// - F's rows [0, stored()) form four consecutive blocks:
//     [0, hard)                 rows of the levels above held as pivots (frozen equalities and
//                               active inequalities), lower triangular in columns [0, hard):
//                               a step p keeps them iff the first `hard` coordinates of Q^T p
//                               are zero;
//     [hard, pivots_end())      working rows of the current level that are pivots of its
//                               least-squares problem, lower triangular in columns
//                               [hard, pivots_end());
//     [pivots_end(), work_end())  the other ("dependent") working rows: their part in the free
//                               columns [pivots_end(), n) is below the rank tolerance;
//     [work_end(), stored())    frozen rows of the levels above implied by the hard rows.
//   The block counts are public: the solver's block updates (blocks.cpp), a level's freeze and
//   the step's re-triangularization (solver.cpp, active_set.cpp) set them with the rows.
// - With unreduced_work (the damped last level) no working row is a pivot and the dependent
//   block's order is free: its QR (DampedQR) keys rows by id.
#pragma once

#include <Eigen/Core>
#include <Eigen/Jacobi>

#include <cmath>
#include <vector>

#include "detail/rows.hpp"

namespace poise::hls::detail {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class Frame {
 public:
  // Block counts of F's rows, in F's order (see above).
  int hard = 0;
  int pivots = 0;
  int dependent = 0;
  int implied = 0;
  // The current level is the last one and damped: its working rows stay unreduced (all in the
  // dependent block) and each step is one QR of [F_W; mu I] in the free columns. Their pivots
  // would only serve later levels, and there are none.
  bool unreduced_work = false;

  int pivots_end() const { return hard + pivots; }
  int work_end() const { return hard + pivots + dependent; }
  int stored() const { return hard + pivots + dependent + implied; }
  int size() const { return n_; }

  // Sizes for n variables, `total_rows` rows and up to `capacity` stored rows; then clear().
  void reserve(int n, int total_rows, int capacity);
  // Q = I and no rows stored.
  void clear();
  // The same, returning the row ids that were stored, in F's order, in ids[0, count).
  int clear_into(std::vector<int>& ids);

  // Bumped by every change of F or Q: a factorization of F's rows is reused while it matches.
  long version() const { return version_; }
  void mark_changed() { ++version_; }

  const Eigen::MatrixXd& Q() const { return q_; }
  const RowMajorMatrix& F() const { return f_; }
  // The multipliers m of the hard rows for a gradient: F_hᵀ m = Q_hᵀ gradient, F_h the leading
  // `hard` × `hard` triangle (m: `hard` entries).
  template <class Gradient, class Multipliers>
  void solve_hard_multipliers(const Gradient& gradient, Multipliers&& m) const {
    m.noalias() = q_.leftCols(hard).transpose() * gradient;
    f_.topLeftCorner(hard, hard)
        .transpose()
        .template triangularView<Eigen::Upper>()
        .solveInPlace(m);
  }
  int row_id(int t) const { return row_id_[t]; }
  int position(int g) const { return position_[g]; }

  // out = (a_g^T Q)^T (n entries).
  void load_row(const RowSet& rows, int g, double* out) const;
  void load_row(const RowSet& rows, int g, Eigen::VectorXd& out) const {
    load_row(rows, g, out.data());
  }
  // Rows ids[0, count) are about to be loaded: when they read more rows of Q than Q has, Q is
  // copied row-major first (one pass instead of strided reads).
  void prepare_loads(const RowSet& rows, const std::vector<int>& ids, int count);

  // F rows. The callers adjust the block counts.
  void swap_rows(int s, int t);
  void erase_row(int t);
  // Makes room for row g at F row t (the rows from t on move up) and returns that row.
  double* open_row(int t, int g);
  void insert_row(int t, int g, const Eigen::VectorXd& frame_row);

  // The Householder reflection P of columns [c, n) with v[c:] P = (beta, 0, ..., 0), applied to
  // Q, to F rows [row_begin, stored()) and to v.
  void reflect_segment(Eigen::Ref<Eigen::RowVectorXd> v, int c, int row_begin);
  // Collapses F row t's columns [c, n) into column c (rows from c on take the reflection too).
  void reflect_row_tail(int t, int c);
  // A Givens rotation of columns c1, c2 of Q and of F rows [row_begin, stored()).
  void rotate(int c1, int c2, const Eigen::JacobiRotation<double>& G, int row_begin);
  // F rows [begin, end) reach one column beyond their diagonal (a row before them left):
  // rotations take it back, row by row, and set it to zero.
  void rotate_back(int begin, int end);
  // Between these, the reflections of a row-pivoted triangularization that starts in a
  // permutation frame are collected instead of applied to Q one by one; end_deferral() forms
  // Q's block from them at once.
  void begin_deferral() { defer_ = true; }
  void end_deferral() {
    defer_ = false;
    flush_deferred();
  }

  double tail_squared(int t, int c) const {
    return c < n_ ? f_.row(t).segment(c, n_ - c).squaredNorm() : 0.0;
  }
  double tail_norm(int t, int c) const { return std::sqrt(tail_squared(t, c)); }

  // Throws std::logic_error when F drifted from A Q, a pivot lost its structural zeros or Q is
  // no longer orthogonal (`where` and `iteration` go into the message).
  void check(const RowSet& rows, const char* where, int iteration);

 private:
  void move_row(int from, int to);
  void shift_rows_down(int from, int to);  // rows [from, to) move one row toward row 0
  void shift_rows_up(int from, int to);    // rows [from, to) move one row away from row 0
  void reset_q();
  void flush_deferred();

  int n_ = 0;
  long version_ = 0;
  Eigen::MatrixXd q_;  // n x n
  // A row-major copy of Q for loading many rows at once (a row's frame row sums rows of Q,
  // strided in Q itself), valid while q_version_ == q_row_major_version_.
  RowMajorMatrix q_row_major_;
  long q_version_ = 0, q_row_major_version_ = -1;
  // While Q is a permutation (from the identity by column swaps only: simple bounds entering an
  // untouched frame), Q(v, column_of_variable_[v]) = 1 and a row's frame row is a scatter of
  // its nonzeros.
  bool permutation_ = true;
  std::vector<int> column_of_variable_, variable_of_column_;
  RowMajorMatrix f_;             // capacity x n
  std::vector<int> row_id_;      // F row -> global row id, -1 if unused
  std::vector<int> position_;    // global row id -> F row, -1 if not stored
  Eigen::VectorXd householder_;  // reflect_segment's vector
  Eigen::VectorXd row_scratch_;  // reflect_row_tail's copy of the row; check()'s frame row

  // Deferred reflections: Q's block [deferred_first_col_, n) is P H_0 ... H_{k-1} (P the
  // permutation Q was), formed by flush_deferred.
  bool defer_ = false;
  int deferred_first_col_ = 0, deferred_count_ = 0;
  Eigen::MatrixXd deferred_vectors_;  // (n - first col) x count, unit lower trapezoidal
  Eigen::VectorXd deferred_tau_;
  // The rows of deferred_vectors_ that change Q, and the product of the reflections on them
  // (both padded with zero rows to whole vectors from any row).
  Eigen::MatrixXd reached_vectors_, reached_product_;
  std::vector<int> reached_positions_;  // those rows' positions in the block
  Eigen::VectorXd reached_;             // per position: 1 if some reflector reaches it
};

}  // namespace poise::hls::detail
