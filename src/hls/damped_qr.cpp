#include "detail/damped_qr.hpp"

#include <Eigen/Dense>

#include "detail/kernels.hpp"

namespace poise::hls::detail {

void DampedQR::reserve(int capacity, int n) {
  householder_.setZero(capacity + kLanes, n);  // + padding rows to whole vectors
  r_.setZero(n, n);
  tau_.setZero(n);
  dots_.setZero(n);
  frame_col_.assign(n, 0);
  row_id_.assign(capacity, -1);
  version_ = -1;
  rows_ = cols_ = 0;
  hard_ = -1;
}

namespace {

// Data rows rounded up to whole vectors (the extra rows are zero).
int padded(int rows) {
  return (rows + kLanes - 1) / kLanes * kLanes;
}

}  // namespace

void DampedQR::make_reflector(double* d, int j, int chunks, double damping) {
  Lanes squares = {};
  for (int k = 0; k < chunks; ++k) {
    const Lanes v = load_lanes(d + k * kLanes);
    squares += v * v;
  }
  const double sigma2 = sum_lanes(squares);
  double tau = 0.0, beta = damping;
  if (sigma2 > 0.0) {
    beta = -std::sqrt(damping * damping + sigma2);
    const double divisor = damping - beta;
    for (int k = 0; k < chunks; ++k)
      store_lanes(d + k * kLanes, load_lanes(d + k * kLanes) / divisor);
    tau = (beta - damping) / beta;
  }
  r_(j, j) = beta;
  tau_[j] = tau;
}

void DampedQR::factorize(const Frame& frame, double damping) {
  const int n = frame.size(), rh = frame.hard, md = frame.dependent;
  const int cols = n - rh;
  const int padded = detail::padded(md);
  householder_.topLeftCorner(md, cols) = frame.F().block(rh, rh, md, cols);
  for (int i = 0; i < md; ++i)
    row_id_[i] = frame.row_id(rh + i);
  if (padded > md)
    householder_.block(md, 0, padded - md, cols).setZero();
  r_.topLeftCorner(cols, cols).setZero();
  cols_ = cols;
  for (int j = 0; j < cols; ++j)
    frame_col_[j] = rh + j;
  // Right-looking, one pass over each later column per reflector: column j + 1 takes
  // reflector j and gives reflector j + 1 first, so that the pass that applies reflector j to
  // a later column also forms that column's dot product with reflector j + 1 (for the next
  // pass), four columns at a time. The padding rows are zero and stay zero.
  double* const base = householder_.data();
  const Eigen::Index ld = householder_.outerStride();
  const int chunks = padded / kLanes;
  double* const dots = dots_.data();  // dots[c] = reflector j . column c
  if (cols > 0)
    make_reflector(base, 0, chunks, damping);
  for (int c = 1; c < cols; ++c) {
    const double* x = base + c * ld;
    Lanes sum = {};
    for (int k = 0; k < chunks; ++k)
      sum += load_lanes(base + k * kLanes) * load_lanes(x + k * kLanes);
    dots[c] = sum_lanes(sum);
  }
  for (int j = 0; j + 1 < cols; ++j) {
    const double* d = base + j * ld;
    const double tau = tau_[j];
    double* next = base + (j + 1) * ld;
    const double f_next = tau * dots[j + 1];
    r_(j, j + 1) = -f_next;
    for (int k = 0; k < chunks; ++k) {
      store_lanes(next + k * kLanes,
                  load_lanes(next + k * kLanes) - f_next * load_lanes(d + k * kLanes));
    }
    make_reflector(next, j + 1, chunks, damping);
    int c = j + 2;
    for (; c + 4 <= cols; c += 4) {
      double* c0 = base + c * ld;
      double* c1 = c0 + ld;
      double* c2 = c1 + ld;
      double* c3 = c2 + ld;
      const double f0 = tau * dots[c], f1 = tau * dots[c + 1];
      const double f2 = tau * dots[c + 2], f3 = tau * dots[c + 3];
      r_(j, c) = -f0;
      r_(j, c + 1) = -f1;
      r_(j, c + 2) = -f2;
      r_(j, c + 3) = -f3;
      Lanes a0 = {}, a1 = {}, a2 = {}, a3 = {};
      for (int k = 0; k < chunks; ++k) {
        const Lanes v = load_lanes(d + k * kLanes), u = load_lanes(next + k * kLanes);
        const Lanes x0 = load_lanes(c0 + k * kLanes) - f0 * v;
        const Lanes x1 = load_lanes(c1 + k * kLanes) - f1 * v;
        const Lanes x2 = load_lanes(c2 + k * kLanes) - f2 * v;
        const Lanes x3 = load_lanes(c3 + k * kLanes) - f3 * v;
        store_lanes(c0 + k * kLanes, x0);
        store_lanes(c1 + k * kLanes, x1);
        store_lanes(c2 + k * kLanes, x2);
        store_lanes(c3 + k * kLanes, x3);
        a0 += u * x0;
        a1 += u * x1;
        a2 += u * x2;
        a3 += u * x3;
      }
      dots[c] = sum_lanes(a0);
      dots[c + 1] = sum_lanes(a1);
      dots[c + 2] = sum_lanes(a2);
      dots[c + 3] = sum_lanes(a3);
    }
    for (; c < cols; ++c) {
      double* c0 = base + c * ld;
      const double f0 = tau * dots[c];
      r_(j, c) = -f0;
      Lanes a0 = {};
      for (int k = 0; k < chunks; ++k) {
        const Lanes x0 = load_lanes(c0 + k * kLanes) - f0 * load_lanes(d + k * kLanes);
        store_lanes(c0 + k * kLanes, x0);
        a0 += load_lanes(next + k * kLanes) * x0;
      }
      dots[c] = sum_lanes(a0);
    }
  }
  version_ = frame.version();
  rows_ = md;
  hard_ = rh;
}

void DampedQR::extend(const Frame& frame, double damping) {
  const int rh = frame.hard, md = rows_;
  const int c = cols_;
  const int padded = detail::padded(md);
  householder_.col(c).segment(md, padded - md).setZero();  // make_reflector reads whole vectors
  auto column = householder_.col(c).head(md);
  for (int i = 0; i < md; ++i)
    column[i] = frame.F()(frame.position(row_id_[i]), rh);
  for (int j = 0; j < c; ++j) {
    const auto v = householder_.col(j).head(md);
    const double w = v.dot(column);
    r_(j, c) = -tau_[j] * w;
    column -= (tau_[j] * w) * v;
  }
  r_.row(c).head(c).setZero();
  frame_col_[c] = rh;
  cols_ = c + 1;
  make_reflector(householder_.col(c).data(), c, padded / kLanes, damping);
  version_ = frame.version();
  hard_ = rh;
}

void DampedQR::add_step(const Frame& frame, double damping, const Eigen::VectorXd& x,
                        Eigen::Ref<Eigen::VectorXd> r_data, Eigen::Ref<Eigen::VectorXd> coords,
                        Eigen::VectorXd& p) const {
  const Eigen::MatrixXd& Q = frame.Q();
  const int cols = cols_, md = rows_;
  auto r_damp = coords.head(cols);
  for (int j = 0; j < cols; ++j)
    r_damp[j] = -damping * Q.col(frame_col_[j]).dot(x);
  for (int j = 0; j < cols; ++j) {
    if (tau_[j] == 0.0)
      continue;
    const auto v = householder_.col(j).head(md);
    const double w = r_damp[j] + v.dot(r_data);
    r_damp[j] -= tau_[j] * w;
    r_data -= (tau_[j] * w) * v;
  }
  r_.topLeftCorner(cols, cols).triangularView<Eigen::Upper>().solveInPlace(r_damp);
  for (int j = 0; j < cols; ++j)
    p += r_damp[j] * Q.col(frame_col_[j]);
}

}  // namespace poise::hls::detail
