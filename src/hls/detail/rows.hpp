// The problem's rows as the solver reads them (private to src/hls): per row its level, sides,
// norm and role, and a sparse copy of every general row.
//
// Rows are numbered globally: level by level, general rows then bound rows. A simple-bound row
// has `variable` >= 0 and no sparse entries; a general row's nonzeros are
// [nonzeros_begin, nonzeros_end) of the sparse copy.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "poise/hls/problem.hpp"

namespace poise::hls::detail {

enum class Role : std::uint8_t {
  kNone,     // not held: must stay inside [lower, upper] (levels above and current level)
  kWork,     // working row of the current level (least-squares target at `side`)
  kHard,     // row of a level above held as a pivot of the hard block
  kImplied,  // frozen row of a level above implied by the hard rows (stored, guarded)
  kSkipped,  // blocking row found dependent on the hard rows: ignored until a hard row leaves
};

struct RowInfo {
  int level = 0;
  int index = 0;      // row index within the level's general rows or bound rows
  int variable = -1;  // >= 0 for a simple-bound row
  int nonzeros_begin = 0, nonzeros_end = 0;  // general rows: range in the sparse copy
  double lower = 0.0;
  double upper = 0.0;
  double norm = 0.0;  // ||a||
  Role role = Role::kNone;
  ActiveState side = ActiveState::kInactive;
  bool frozen = false;        // held at frozen_value by the levels below (see freeze_level)
  double frozen_value = 0.0;  // a x when the row's level was frozen
};

class RowSet {
 public:
  // Sizes the rows and the sparse copy for problems of this shape.
  void reserve(const Problem& problem);

  // Row metadata and the sparse copy of every general row (exact zeros dropped). False if a
  // value may be invalid (a non-finite row norm, sides out of order or NaN, a bound index out
  // of range): the caller then runs Problem::validate(), which names the field.
  bool load(const Problem& problem);

  int size() const { return static_cast<int>(info_.size()); }
  // First global row of level k; level_begin(levels) = size().
  int level_begin(int k) const { return level_begin_[k]; }
  RowInfo& operator[](int g) { return info_[g]; }
  const RowInfo& operator[](int g) const { return info_[g]; }

  // a_g . v
  double dot(int g, const Eigen::VectorXd& v) const {
    const RowInfo& r = info_[g];
    if (r.variable >= 0)
      return v[r.variable];
    double sum = 0.0;
    for (int e = r.nonzeros_begin; e < r.nonzeros_end; ++e)
      sum += nonzero_value_[e] * v[nonzero_col_[e]];
    return sum;
  }
  // out += factor a_g
  void add_to(int g, double factor, Eigen::VectorXd& out) const {
    const RowInfo& r = info_[g];
    if (r.variable >= 0) {
      out[r.variable] += factor;
      return;
    }
    for (int e = r.nonzeros_begin; e < r.nonzeros_end; ++e)
      out[nonzero_col_[e]] += factor * nonzero_value_[e];
  }

  // The sparse copy: column and value of each nonzero.
  const int* nonzero_col() const { return nonzero_col_.data(); }
  const double* nonzero_value() const { return nonzero_value_.data(); }

 private:
  int n_ = 0;
  std::vector<RowInfo> info_;
  std::vector<int> level_begin_;  // size levels + 1
  // A level's rows are counted column by column (A is column-major), then each row's pattern
  // is reused from the previous load when it is unchanged (a control loop refills the same
  // pattern).
  std::vector<int> nonzero_col_;
  std::vector<double> nonzero_value_;
  Eigen::ArrayXd nonzero_count_, squared_norm_;  // per row of the level being loaded
};

}  // namespace poise::hls::detail
