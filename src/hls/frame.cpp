#include "detail/frame.hpp"

#include <Eigen/Householder>

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

#include "detail/kernels.hpp"

namespace poise::hls::detail {

void Frame::reserve(int n, int total_rows, int capacity) {
  n_ = n;
  q_.setIdentity(n_, n_);
  q_row_major_.setZero(n_, n_);
  q_row_major_version_ = -1;
  column_of_variable_.assign(n_, 0);
  variable_of_column_.assign(n_, 0);
  f_.setZero(capacity, n_);
  row_id_.assign(capacity, -1);
  position_.assign(total_rows, -1);
  householder_.setZero(n_);
  row_scratch_.setZero(n_);
  deferred_vectors_.setZero(n_, n_);
  deferred_tau_.setZero(n_);
  reached_vectors_.setZero(n_ + kLanes, n_);
  reached_product_.setZero(n_ + kLanes, n_);
  reached_.setZero(n_);
  reached_positions_.assign(n_, 0);
  clear();
}

// F needs no reset: only its rows [0, stored()) are ever read.
void Frame::clear() {
  reset_q();
  ++version_;
  std::fill(row_id_.begin(), row_id_.end(), -1);
  std::fill(position_.begin(), position_.end(), -1);
  hard = pivots = dependent = implied = 0;
}

int Frame::clear_into(std::vector<int>& ids) {
  ++version_;
  reset_q();
  int count = 0;
  for (int t = 0; t < stored(); ++t) {
    ids[count++] = row_id_[t];
    position_[row_id_[t]] = -1;
    row_id_[t] = -1;
  }
  hard = pivots = dependent = implied = 0;
  return count;
}

void Frame::reset_q() {
  ++q_version_;
  q_.setIdentity();
  permutation_ = true;
  for (int j = 0; j < n_; ++j)
    column_of_variable_[j] = variable_of_column_[j] = j;
}

void Frame::load_row(const RowSet& rows, int g, double* out) const {
  const RowInfo& r = rows[g];
  const int* const nonzero_col = rows.nonzero_col();
  const double* const nonzero_value = rows.nonzero_value();
  if (permutation_) {
    std::fill(out, out + n_, 0.0);
    if (r.variable >= 0) {
      out[column_of_variable_[r.variable]] = 1.0;
      return;
    }
    for (int e = r.nonzeros_begin; e < r.nonzeros_end; ++e)
      out[column_of_variable_[nonzero_col[e]]] = nonzero_value[e];
    return;
  }
  Eigen::Map<Eigen::VectorXd> result(out, n_);
  if (q_row_major_version_ != q_version_) {
    if (r.variable >= 0) {
      result = q_.row(r.variable).transpose();
      return;
    }
    result.setZero();
    for (int e = r.nonzeros_begin; e < r.nonzeros_end; ++e)
      result += nonzero_value[e] * q_.row(nonzero_col[e]).transpose();
    return;
  }
  // From the row-major copy (contiguous rows): a sum of a few scaled rows (3 on average in the
  // controller's levels), kept in registers across the row's nonzeros.
  if (r.variable >= 0) {
    result = q_row_major_.row(r.variable).transpose();
    return;
  }
  const double* const base = q_row_major_.data();
  const Eigen::Index ld = q_row_major_.outerStride();
  int j = 0;
  for (; j + 4 * kLanes <= n_; j += 4 * kLanes) {
    Lanes a0 = {}, a1 = {}, a2 = {}, a3 = {};
    for (int e = r.nonzeros_begin; e < r.nonzeros_end; ++e) {
      const double a = nonzero_value[e];
      const double* row = base + nonzero_col[e] * ld + j;
      a0 += a * load_lanes(row);
      a1 += a * load_lanes(row + kLanes);
      a2 += a * load_lanes(row + 2 * kLanes);
      a3 += a * load_lanes(row + 3 * kLanes);
    }
    store_lanes(out + j, a0);
    store_lanes(out + j + kLanes, a1);
    store_lanes(out + j + 2 * kLanes, a2);
    store_lanes(out + j + 3 * kLanes, a3);
  }
  for (; j + kLanes <= n_; j += kLanes) {
    Lanes a0 = {};
    for (int e = r.nonzeros_begin; e < r.nonzeros_end; ++e)
      a0 += nonzero_value[e] * load_lanes(base + nonzero_col[e] * ld + j);
    store_lanes(out + j, a0);
  }
  for (; j < n_; ++j) {
    double sum = 0.0;
    for (int e = r.nonzeros_begin; e < r.nonzeros_end; ++e)
      sum += nonzero_value[e] * base[nonzero_col[e] * ld + j];
    out[j] = sum;
  }
}

void Frame::prepare_loads(const RowSet& rows, const std::vector<int>& ids, int count) {
  if (!permutation_ && q_row_major_version_ != q_version_) {
    long reads = 0;
    for (int i = 0; i < count; ++i) {
      const RowInfo& r = rows[ids[i]];
      reads += r.variable >= 0 ? 1 : r.nonzeros_end - r.nonzeros_begin;
    }
    if (reads > n_) {
      q_row_major_ = q_;
      q_row_major_version_ = q_version_;
    }
  }
}

void Frame::move_row(int from, int to) {
  ++version_;
  f_.row(to) = f_.row(from);
  row_id_[to] = row_id_[from];
  position_[row_id_[to]] = to;
}

void Frame::swap_rows(int s, int t) {
  if (s == t)
    return;
  ++version_;
  f_.row(s).swap(f_.row(t));
  std::swap(row_id_[s], row_id_[t]);
  position_[row_id_[s]] = s;
  position_[row_id_[t]] = t;
}

void Frame::shift_rows_down(int from, int to) {
  for (int i = from; i < to; ++i)
    move_row(i, i - 1);
}

void Frame::shift_rows_up(int from, int to) {
  for (int i = to; i > from; --i)
    move_row(i - 1, i);
}

// Inserting and removing F rows keep the blocks contiguous and in order, except the damped last
// level's working rows (unreduced: no pivots among them, and its QR keys its rows by id), which
// move as a block by taking their last row to their start or their first row to their end: a
// hard row entering or leaving there moves one of them instead of all 110.

void Frame::erase_row(int t) {
  ++version_;
  position_[row_id_[t]] = -1;
  const int pivot_rows_end = pivots_end(), dependent_end = work_end(), end = stored();
  if (unreduced_work && t < dependent_end && dependent_end > pivot_rows_end) {
    if (t < pivot_rows_end) {
      shift_rows_down(t + 1, pivot_rows_end);
      move_row(dependent_end - 1, pivot_rows_end - 1);
    } else if (t != dependent_end - 1) {
      move_row(dependent_end - 1, t);
    }
    shift_rows_down(dependent_end, end);
  } else {
    shift_rows_down(t + 1, end);
  }
  row_id_[end - 1] = -1;
}

void Frame::insert_row(int t, int g, const Eigen::VectorXd& frame_row) {
  std::copy(frame_row.data(), frame_row.data() + n_, open_row(t, g));
}

double* Frame::open_row(int t, int g) {
  ++version_;
  const int pivot_rows_end = pivots_end(), dependent_end = work_end(), end = stored();
  if (unreduced_work && t <= pivot_rows_end && dependent_end > pivot_rows_end) {
    shift_rows_up(dependent_end, end);
    move_row(pivot_rows_end, dependent_end);
    shift_rows_up(t, pivot_rows_end);
  } else {
    shift_rows_up(t, end);
  }
  row_id_[t] = g;
  position_[g] = t;
  return f_.row(t).data();
}

// The Householder reflection P of columns [c, n) with v[c:] P = (beta, 0, ..., 0), applied to
// Q, to F rows [row_begin, stored()) and to v. A lone nonzero is a column swap instead (a
// simple bound in an untouched frame fixes its variable without arithmetic).
void Frame::reflect_segment(Eigen::Ref<Eigen::RowVectorXd> v, int c, int row_begin) {
  const int length = n_ - c;
  if (length <= 1)
    return;
  auto segment = v.segment(c, length);
  int nonzero = -1, count = 0;
  for (int i = 0; i < length; ++i) {
    if (segment[i] != 0.0) {
      nonzero = i;
      ++count;
    }
  }
  if (count == 0)
    return;
  ++version_;
  ++q_version_;
  const int rows_affected = stored() - row_begin;
  if (count == 1 && deferred_count_ > 0)
    flush_deferred();  // a swap after deferred reflections: Q must be explicit
  if (count == 1) {
    if (nonzero != 0) {
      q_.col(c).swap(q_.col(c + nonzero));
      if (permutation_) {
        std::swap(variable_of_column_[c], variable_of_column_[c + nonzero]);
        column_of_variable_[variable_of_column_[c]] = c;
        column_of_variable_[variable_of_column_[c + nonzero]] = c + nonzero;
      }
      if (rows_affected > 0) {
        f_.col(c)
            .segment(row_begin, rows_affected)
            .swap(f_.col(c + nonzero).segment(row_begin, rows_affected));
      }
      std::swap(segment[0], segment[nonzero]);
    }
    return;
  }
  auto h = householder_.head(length);
  h = segment.transpose();
  double tau = 0.0, beta = 0.0;
  h.makeHouseholderInPlace(tau, beta);
  const auto essential = h.tail(length - 1);
  if (defer_ && permutation_ && deferred_count_ == 0)
    deferred_first_col_ = c;
  if (defer_ && (deferred_count_ > 0 || permutation_) &&
      c == deferred_first_col_ + deferred_count_) {
    // Reflection j of the batch acts on columns [c0 + j, n): column j of V, zero above row j.
    auto v = deferred_vectors_.col(deferred_count_).head(n_ - deferred_first_col_);
    const int j = c - deferred_first_col_;
    v.head(j).setZero();
    v[j] = 1.0;
    v.tail(length - 1) = essential;
    deferred_tau_[deferred_count_++] = tau;
  } else {
    if (deferred_count_ > 0)
      flush_deferred();
    reflect_columns(q_.col(c).data(), q_.outerStride(), n_, length, essential.data(), tau);
  }
  permutation_ = false;
  if (rows_affected > 0) {
    h[0] = 1.0;
    reflect_rows(&f_(row_begin, c), f_.outerStride(), rows_affected, length, h.data(), tau);
  }
  segment[0] = beta;
  segment.tail(length - 1).setZero();
}

// Forms Q's block [c0, n) from the permutation it was and the deferred reflections: rows
// variable_of_column_[c0 + i] take row i of H = H_0 ... H_{k-1}. Only the positions that some
// reflector reaches change (the others keep their unit column; the controller's level 1 leaves the
// preview's free variables untouched, about a third of the block), so H is accumulated on
// those alone, backward (H_j acts on positions j and later, so X = H_j ... H_{k-1} differs
// from I only from position j on), in vector loops down each column.
void Frame::flush_deferred() {
  const int k = deferred_count_;
  if (k == 0)
    return;
  deferred_count_ = 0;
  ++q_version_;
  const int c0 = deferred_first_col_, len = n_ - c0;
  // Positions 0 .. k-1 are reached (v_j[j] = 1), later ones where some v_j is nonzero.
  reached_.head(len).setZero();
  for (int l = 0; l < k; ++l) {
    const double* v = deferred_vectors_.col(l).data();
    for (int i = k; i < len; ++i)
      reached_[i] = v[i] != 0.0 ? 1.0 : reached_[i];
  }
  int active = 0;
  for (int i = 0; i < len; ++i) {
    if (i < k || reached_[i] != 0.0)
      reached_positions_[active++] = i;
  }
  const int padded = active + kLanes;
  const Eigen::Index ld = reached_product_.outerStride();
  const Eigen::Index ldv = reached_vectors_.outerStride();
  for (int l = 0; l < k; ++l) {
    double* va = reached_vectors_.col(l).data();
    for (int a = 0; a < active; ++a)
      va[a] = deferred_vectors_(reached_positions_[a], l);
    std::fill(va + active, va + padded, 0.0);
  }
  auto X = reached_product_.topLeftCorner(padded, active);
  X.setZero();
  for (int a = 0; a < active; ++a)
    X(a, a) = 1.0;
  double* const x0 = reached_product_.data();
  for (int j = k - 1; j >= 0; --j) {
    const double* v = reached_vectors_.data() + j * ldv + j;
    const double tau = deferred_tau_[j];
    const int chunks = (active - j + kLanes - 1) / kLanes;
    int c = j;
    for (; c + 4 <= active; c += 4) {  // four columns at a time: independent dot products
      double* x[4] = {x0 + c * ld + j, x0 + (c + 1) * ld + j, x0 + (c + 2) * ld + j,
                      x0 + (c + 3) * ld + j};
      Lanes s0 = {}, s1 = {}, s2 = {}, s3 = {};
      for (int q = 0; q < chunks; ++q) {
        const Lanes u = load_lanes(v + q * kLanes);
        s0 += u * load_lanes(x[0] + q * kLanes);
        s1 += u * load_lanes(x[1] + q * kLanes);
        s2 += u * load_lanes(x[2] + q * kLanes);
        s3 += u * load_lanes(x[3] + q * kLanes);
      }
      const double w[4] = {tau * sum_lanes(s0), tau * sum_lanes(s1), tau * sum_lanes(s2),
                           tau * sum_lanes(s3)};
      for (int q = 0; q < chunks; ++q) {
        const Lanes u = load_lanes(v + q * kLanes);
        for (int i = 0; i < 4; ++i)
          store_lanes(x[i] + q * kLanes, load_lanes(x[i] + q * kLanes) - w[i] * u);
      }
    }
    for (; c < active; ++c) {
      double* col = x0 + c * ld + j;
      Lanes sum = {};
      for (int q = 0; q < chunks; ++q)
        sum += load_lanes(v + q * kLanes) * load_lanes(col + q * kLanes);
      const double w = tau * sum_lanes(sum);
      for (int q = 0; q < chunks; ++q)
        store_lanes(col + q * kLanes,
                    load_lanes(col + q * kLanes) - w * load_lanes(v + q * kLanes));
    }
  }
  for (int b = 0; b < active; ++b) {
    const int j = reached_positions_[b];
    const double* col = x0 + b * ld;
    for (int a = 0; a < active; ++a)
      q_(variable_of_column_[c0 + reached_positions_[a]], c0 + j) = col[a];
  }
}

void Frame::reflect_row_tail(int t, int c) {
  row_scratch_ = f_.row(t).transpose();
  reflect_segment(row_scratch_.transpose(), c, c);
  f_.row(t) = row_scratch_.transpose();
}

void Frame::rotate(int c1, int c2, const Eigen::JacobiRotation<double>& G, int row_begin) {
  ++version_;
  ++q_version_;
  permutation_ = false;
  q_.applyOnTheRight(c1, c2, G);
  const int count = stored() - row_begin;
  if (count > 0)
    f_.middleRows(row_begin, count).applyOnTheRight(c1, c2, G);
}

void Frame::rotate_back(int begin, int end) {
  Eigen::JacobiRotation<double> G;
  for (int i = begin; i < end; ++i) {
    G.makeGivens(f_(i, i), f_(i, i + 1));
    rotate(i, i + 1, G, i);
    f_(i, i + 1) = 0.0;
  }
}

void Frame::check(const RowSet& rows, const char* where, int iteration) {
  double worst_frame = 0.0, worst_shape = 0.0;
  int worst_t = -1;
  for (int t = 0; t < stored(); ++t) {
    const int g = row_id_[t];
    if (g < 0 || position_[g] != t)
      throw std::logic_error(std::string("hls invariant (") + where + "): row index mismatch");
    load_row(rows, g, row_scratch_);
    const double scale = std::max(1.0, rows[g].norm);
    const double e = (row_scratch_ - f_.row(t).transpose()).norm() / scale;
    if (e > worst_frame) {
      worst_frame = e;
      worst_t = t;
    }
    if (t < pivots_end()) {  // pivots: exact zeros beyond the diagonal
      const int c = t + 1;
      if (c < n_)
        worst_shape = std::max(worst_shape, f_.row(t).segment(c, n_ - c).norm() / scale);
    }
  }
  const double orthogonality =
      (q_.transpose() * q_ - Eigen::MatrixXd::Identity(n_, n_)).lpNorm<Eigen::Infinity>();
  if (worst_frame > 1e-10 || worst_shape > 0.0 || orthogonality > 1e-10) {
    std::ostringstream message;
    message << "hls invariant (" << where << ", iteration " << iteration
            << "): |F - A Q| = " << worst_frame << " at F row " << worst_t << ", pivot structure "
            << worst_shape << ", |Q^T Q - I| = " << orthogonality << " (blocks: hard " << hard
            << ", pivots " << pivots << ", dependent " << dependent << ", implied " << implied
            << ")";
    throw std::logic_error(message.str());
  }
}

}  // namespace poise::hls::detail
