// The damped last level's QR (private to src/hls).
//
// With the level's working rows unreduced in the frame (Frame::unreduced_work) and Z = Q[:, h:n]
// the hard rows' nullspace (h = Frame::hard), the step is p = Z y for the y minimising
// ||F_W y - r||^2 + mu^2 ||Z^T x + y||^2: the level's objective along x + Z y (the part of x
// outside Z is fixed by the hard rows). mu > 0 gives the stacked matrix [mu I; F_W] full column
// rank, so an unpivoted QR is exact. Its reflector j touches only damping row j and the data
// rows (damping row i > j is still mu e_i), so the damping rows cost nothing beyond R's
// diagonal, and a column freed by a hard row that leaves is appended without refactorizing.
//
// Invariant: while valid(frame), the factorization is that of the frame's dependent rows (by
// id: data row i is row_id(i), wherever the frame keeps it) over the frame columns
// frame_col_[0, cols_), which are the free columns [hard, n) in some order.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "detail/frame.hpp"

namespace poise::hls::detail {

class DampedQR {
 public:
  // Up to `capacity` data rows over n columns.
  void reserve(int capacity, int n);

  bool valid(const Frame& frame) const {
    return version_ == frame.version() && hard_ == frame.hard &&
           cols_ == frame.size() - frame.hard && rows_ == frame.dependent;
  }
  // Factorizes [F_W; mu I] over the free columns.
  void factorize(const Frame& frame, double damping);
  // Frame column `hard` has just been freed (a hard row left, the free columns held did not
  // change): it joins the factorization as its last column.
  void extend(const Frame& frame, double damping);

  int data_rows() const { return rows_; }
  int row_id(int i) const { return row_id_[i]; }
  // p += Z y for the data rows' residuals r_data (target - a x of data row i, overwritten);
  // `coords` (n entries) is scratch.
  void add_step(const Frame& frame, double damping, const Eigen::VectorXd& x,
                Eigen::Ref<Eigen::VectorXd> r_data, Eigen::Ref<Eigen::VectorXd> coords,
                Eigen::VectorXd& p) const;

 private:
  // Reflector j from damping row j (mu e_j) and its data column d (padded to `chunks`
  // vectors): d becomes its Householder part, R(j, j) = beta.
  void make_reflector(double* d, int j, int chunks, double damping);

  Eigen::MatrixXd householder_;  // the data rows' Householder parts, column by column
  Eigen::MatrixXd r_;            // R (cols x cols, upper triangular)
  Eigen::VectorXd tau_;          // the reflectors' coefficients
  Eigen::VectorXd dots_;         // factorize's scratch: reflector j . column c
  std::vector<int> frame_col_;   // the frame column of each factorized column
  std::vector<int> row_id_;      // the row id of each data row (F moves rows between solves)
  // What the factorization was made of (valid()).
  long version_ = -1;
  int rows_ = 0, cols_ = 0, hard_ = -1;
};

}  // namespace poise::hls::detail
