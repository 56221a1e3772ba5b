// The solver's vector kernels (private to src/hls): GCC/Clang vector types as wide as the
// target has, and the Householder reflections of Q's columns and F's rows built on them.
//
// The damped last level's QR (damped_qr.cpp), the frame's reflections and the accumulation of
// deferred reflections (frame.cpp) run on these types rather than on Eigen's kernels: at their
// sizes (about 110 x 45 for the damped QR) Eigen's matrix-vector and rank-one kernels are bound
// by their cost per call and by memory traffic, and a loop that applies one reflector and forms
// the next one's dot product in the same sweep over a column takes 0.55 of Eigen's time on the
// recorded controller ticks (bench_hls_replay). A wider vector than the target has would
// change the ABI.
#pragma once

#include <Eigen/Core>

#include <cstring>

namespace poise::hls::detail {

#if defined(__AVX512F__)
constexpr int kLanes = 8;
#elif defined(__AVX__)
constexpr int kLanes = 4;
#else
constexpr int kLanes = 2;
#endif
typedef double Lanes __attribute__((vector_size(kLanes * sizeof(double))));

inline Lanes load_lanes(const double* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline void store_lanes(double* p, Lanes v) {
  std::memcpy(p, &v, sizeof v);
}

inline double sum_lanes(Lanes v) {  // pairwise: a shorter chain of dependent additions
  double t[kLanes];
  std::memcpy(t, &v, sizeof v);
  for (int width = kLanes / 2; width > 0; width /= 2) {
    for (int i = 0; i < width; ++i)
      t[i] += t[i + width];
  }
  return t[0];
}

// B := B (I - tau v v^T) for a column-major block B (rows x len, leading dimension ld) and v =
// (1, essential): the Householder reflections of Q's and F's columns (reflect_segment), whose
// blocks (Q's 88 rows; F's 561 entries on average) are too small for Eigen's kernels to pay
// their cost per call. Rows go in vectors of W lanes, `group` vectors at a time so that their
// dot products run in parallel; each group's rows are read twice (dot, then update) while they
// are in L1. The loads are local lambdas: V passed as a template argument (to a shared
// load_lanes) would lose its vector attribute and load one double.
template <int W, int group>
int reflect_row_groups(double* B, Eigen::Index ld, int r, int rows, int len,
                       const double* essential, double tau) {
  typedef double V __attribute__((vector_size(W * sizeof(double))));
  auto load = [](const double* p) {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  auto store = [](double* p, V v) { std::memcpy(p, &v, sizeof v); };
  for (; r + group * W <= rows; r += group * W) {
    V w[group];
    for (int i = 0; i < group; ++i)
      w[i] = load(B + r + i * W);
    for (int j = 1; j < len; ++j) {
      const double* column = B + j * ld + r;
      const double e = essential[j - 1];
      for (int i = 0; i < group; ++i)
        w[i] += e * load(column + i * W);
    }
    for (int i = 0; i < group; ++i) {
      w[i] *= tau;
      store(B + r + i * W, load(B + r + i * W) - w[i]);
    }
    for (int j = 1; j < len; ++j) {
      double* column = B + j * ld + r;
      const double e = essential[j - 1];
      for (int i = 0; i < group; ++i)
        store(column + i * W, load(column + i * W) - e * w[i]);
    }
  }
  return r;
}

inline void reflect_columns(double* B, Eigen::Index ld, int rows, int len, const double* essential,
                            double tau) {
  if (rows <= 0 || len <= 0 || tau == 0.0)
    return;
  int r = reflect_row_groups<kLanes, 8>(B, ld, 0, rows, len, essential, tau);
  r = reflect_row_groups<kLanes, 4>(B, ld, r, rows, len, essential, tau);
  r = reflect_row_groups<kLanes, 2>(B, ld, r, rows, len, essential, tau);
  r = reflect_row_groups<kLanes, 1>(B, ld, r, rows, len, essential, tau);
  if constexpr (kLanes > 4)
    r = reflect_row_groups<4, 1>(B, ld, r, rows, len, essential, tau);
  if constexpr (kLanes > 2)
    r = reflect_row_groups<2, 1>(B, ld, r, rows, len, essential, tau);
  reflect_row_groups<1, 1>(B, ld, r, rows, len, essential, tau);
}

// The same for a row-major block (F's rows): each row's dot product and update run along the
// row, two rows at a time. v is the whole reflector (v[0] = 1).
inline void reflect_rows(double* B, Eigen::Index ld, int rows, int len, const double* v,
                         double tau) {
  if (rows <= 0 || len <= 0 || tau == 0.0)
    return;
  const int whole = len - len % kLanes;
  int i = 0;
  for (; i + 2 <= rows; i += 2) {
    double* b0 = B + i * ld;
    double* b1 = b0 + ld;
    Lanes s0 = {}, s1 = {};
    for (int j = 0; j < whole; j += kLanes) {
      const Lanes u = load_lanes(v + j);
      s0 += u * load_lanes(b0 + j);
      s1 += u * load_lanes(b1 + j);
    }
    double w0 = sum_lanes(s0), w1 = sum_lanes(s1);
    for (int j = whole; j < len; ++j) {
      w0 += v[j] * b0[j];
      w1 += v[j] * b1[j];
    }
    w0 *= tau;
    w1 *= tau;
    for (int j = 0; j < whole; j += kLanes) {
      const Lanes u = load_lanes(v + j);
      store_lanes(b0 + j, load_lanes(b0 + j) - w0 * u);
      store_lanes(b1 + j, load_lanes(b1 + j) - w1 * u);
    }
    for (int j = whole; j < len; ++j) {
      b0[j] -= w0 * v[j];
      b1[j] -= w1 * v[j];
    }
  }
  if (i < rows) {
    double* b0 = B + i * ld;
    Lanes s0 = {};
    for (int j = 0; j < whole; j += kLanes)
      s0 += load_lanes(v + j) * load_lanes(b0 + j);
    double w0 = sum_lanes(s0);
    for (int j = whole; j < len; ++j)
      w0 += v[j] * b0[j];
    w0 *= tau;
    for (int j = 0; j < whole; j += kLanes)
      store_lanes(b0 + j, load_lanes(b0 + j) - w0 * load_lanes(v + j));
    for (int j = whole; j < len; ++j)
      b0[j] -= w0 * v[j];
  }
}

}  // namespace poise::hls::detail
