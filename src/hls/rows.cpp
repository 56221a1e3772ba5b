#include "detail/rows.hpp"

#include <algorithm>
#include <cmath>

namespace poise::hls::detail {

void RowSet::reserve(const Problem& pr) {
  n_ = pr.num_variables;
  const int levels = pr.num_levels();
  level_begin_.assign(levels + 1, 0);
  int total = 0, general = 0, widest = 0;
  for (int k = 0; k < levels; ++k) {
    const int rows = pr.levels[k].rows();
    level_begin_[k] = total;
    total += rows + static_cast<int>(pr.levels[k].bounds.size());
    general += rows;
    widest = std::max(widest, rows);
  }
  level_begin_[levels] = total;
  info_.assign(total, RowInfo{});
  nonzero_col_.assign(static_cast<std::size_t>(general) * n_, 0);
  nonzero_value_.assign(static_cast<std::size_t>(general) * n_, 0.0);
  nonzero_count_.setZero(std::max(widest, 1));
  squared_norm_.setZero(std::max(widest, 1));
}

bool RowSet::load(const Problem& pr) {
  bool plausible = true;
  auto sides_plausible = [](double lower, double upper) {
    return lower <= upper && lower != kInfinity && upper != -kInfinity;  // false for NaN
  };
  int nz = 0;
  for (int k = 0; k < pr.num_levels(); ++k) {
    const Level& level = pr.levels[k];
    const int m = level.rows();
    auto count = nonzero_count_.head(m);
    auto sumsq = squared_norm_.head(m);
    count.setZero();
    sumsq.setZero();
    for (int j = 0; j < n_ && m > 0; ++j) {
      const double* column = level.A.col(j).data();
      double* c = count.data();
      double* q = sumsq.data();
      for (int i = 0; i < m; ++i) {  // vectorized; in column order, as a row's own sum would be
        const double a = column[i];
        q[i] += a * a;
        c[i] += a != 0.0 ? 1.0 : 0.0;
      }
    }
    for (int i = 0; i < m; ++i) {
      RowInfo& r = info_[level_begin_[k] + i];
      // The previous pattern still holds if the row has as many nonzeros, all at its places.
      const int row_nonzeros = static_cast<int>(count[i]);
      bool same = r.nonzeros_begin == nz && r.nonzeros_end - r.nonzeros_begin == row_nonzeros;
      r = RowInfo{};
      r.level = k;
      r.index = i;
      r.lower = level.lower[i];
      r.upper = level.upper[i];
      r.nonzeros_begin = nz;
      r.nonzeros_end = nz + row_nonzeros;
      for (int e = r.nonzeros_begin; same && e < r.nonzeros_end; ++e) {
        nonzero_value_[e] = level.A(i, nonzero_col_[e]);
        same = nonzero_value_[e] != 0.0;
      }
      if (!same) {
        int e = r.nonzeros_begin;
        for (int j = 0; j < n_; ++j) {
          const double a = level.A(i, j);
          if (a != 0.0) {
            nonzero_col_[e] = j;
            nonzero_value_[e] = a;
            ++e;
          }
        }
      }
      nz = r.nonzeros_end;
      r.norm = std::sqrt(sumsq[i]);
      plausible = plausible && std::isfinite(r.norm) && sides_plausible(r.lower, r.upper);
    }
    for (int i = 0; i < level.bounds.size(); ++i) {
      RowInfo& r = info_[level_begin_[k] + level.rows() + i];
      r = RowInfo{};
      r.level = k;
      r.index = i;
      r.variable = level.bounds.index[i];
      r.lower = level.bounds.lower[i];
      r.upper = level.bounds.upper[i];
      r.norm = 1.0;
      if (r.variable < 0 || r.variable >= n_) {
        r.variable = 0;  // never used: validate() throws
        plausible = false;
      }
      plausible = plausible && sides_plausible(r.lower, r.upper);
    }
  }
  return plausible;
}

}  // namespace poise::hls::detail
