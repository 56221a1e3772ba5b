// The hierarchical least-squares active-set solver.
//
// Levels are solved in priority order. Every row the solver holds lives in one orthogonal frame
// Q (n x n) as f = a^T Q, stored in F (row-major), whose rows are kept in four blocks:
//
//   F rows [0, rh)            "hard" rows of the levels above (frozen equalities and active
//                             inequalities), lower triangular in columns [0, rh): the hard
//                             step constraint H p = 0 is "the first rh coordinates of Q^T p
//                             are zero";
//   F rows [rh, rh+rw)        working rows of the current level that are pivots of its
//                             least-squares problem, lower triangular in columns [rh, rh+rw);
//   F rows [rh+rw, +md)       the other working rows ("dependent"): their part in the free
//                             columns [rh+rw, n) is below the rank tolerance;
//   F rows [.., +hd)          frozen rows of the levels above that the hard rows imply to
//                             within the dependence tolerance.
//
// Exactness (docs/hls.md): a stored row is never truncated, so F = A Q to rounding at all
// times; the structural zeros of the triangular blocks are the only entries set by hand. A row
// of a level above is either a pivot of the hard block (it removes a direction from every later
// step) or implied by the hard block to within Options::dependence_tolerance, and an implied
// row that a step would still move is promoted to a pivot before the step is taken. After each
// level a certificate re-checks its KKT conditions on the raw rows, not on the factorization.
#include "poise/hls/solver.hpp"

#include <Eigen/Dense>
#include <Eigen/Jacobi>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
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
    case Status::kCertificateFailed:
      return "certificate_failed";
  }
  return "unknown";
}

double Certificate::worst() const {
  return std::max({primal, stationarity, sign});
}

namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A step moves a row when |a p| exceeds this times ||a|| ||p||; below it the change is rounding.
constexpr double kSlopeTolerance = 1e-12;
// The certificate's allowance for rounding in g - sum mu_h a_h: about the unit roundoff times
// sum |mu_h| ||a_h||, with a wide margin (docs/hls.md, "Certificate").
constexpr double kMultiplierRounding = 1e-8;
constexpr double kMultiplierGrowth = 1e10;
// How far a frozen row implied by the hard rows may drift from its frozen value, as a fraction
// of the certificate's primal tolerance (relative to |value| + ||a|| ||x||).
constexpr double kImpliedDrift = 0.01;
// A working row's residual below this times |target| + ||a|| ||x|| is rounding.
constexpr double kResidualRounding = 1e-12;
// An inequality of a level above whose part independent of the hard rows is below this times
// ||a|| is skipped when it blocks a step, not made a pivot: held as a pivot of 2.4e-10, a bound
// made the multipliers 2e12 times the gradient's scale, and the certificate could not tell a
// point 0.15 % above the last level's optimum from rounding. A skipped row moves by at most
// this times ||a|| ||p|| per step, and the certificate checks it.
constexpr double kNearlyImpliedInequality = 1e-9;
// The refactorization after a failed certificate treats rows implied to within this times ||a||
// as dependent: two pivots of 8e-7 and 2e-8 made a square hard block whose multipliers (8e13)
// were noise, and the level could not be certified; without those rows it continues to the
// optimum. (Later steps that move such a row take it back as a pivot.)
constexpr double kRefactorDependence = 1e-6;
// A row's downdated tail norm (promote_dependent) is computed afresh once it has fallen below
// this fraction of its last exact value (both squared: the downdate keeps about 1e-8 of
// relative accuracy, and a tail near the rank tolerance is always an exact one).
constexpr double kTailRecompute = 1e-8;

// The damped last level's QR (factorize_damped) runs on GCC/Clang vector types as wide as the
// target has (a wider one would change the ABI): at its sizes (about 110 x 45) Eigen's
// matrix-vector and rank-one kernels are bound by their cost per call and by memory traffic,
// and a loop that applies one reflector and forms the next one's dot product in the same pass
// over a column takes 0.55 of the time (docs/notes/hls-speed.md, sixth pass).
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

void reflect_columns(double* B, Eigen::Index ld, int rows, int len, const double* essential,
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
void reflect_rows(double* B, Eigen::Index ld, int rows, int len, const double* v, double tau) {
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

enum class Role : std::uint8_t {
  kNone,     // not held: must stay inside [lower, upper] (levels above and current level)
  kWork,     // working row of the current level (least-squares target at `side`)
  kHard,     // row of a level above held as a pivot of the hard block
  kImplied,  // frozen row of a level above implied by the hard rows (stored, guarded)
  kSkipped,  // blocking row found dependent on the hard rows: ignored until a hard row leaves
};

struct RowInfo {
  int level = 0;
  int index = 0;                 // row index within the level's general rows or bound rows
  int variable = -1;             // >= 0 for a simple-bound row
  int nz_begin = 0, nz_end = 0;  // general rows: range in the sparse copy of the row
  double lower = 0.0;
  double upper = 0.0;
  double norm = 0.0;  // ||a||
  Role role = Role::kNone;
  ActiveState side = ActiveState::kInactive;
  bool frozen = false;        // held at frozen_value by the levels below (see freeze_level)
  double frozen_value = 0.0;  // a x when the row's level was frozen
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
  // The general rows' nonzeros (rows are mostly sparse in controller problems). A level's rows
  // are counted column by column (A is column-major), then each row's pattern is reused from
  // the previous solve when it is unchanged (a control loop refills the same pattern).
  std::vector<int> nz_col;
  std::vector<double> nz_val;
  Eigen::ArrayXd row_count, row_sumsq;
  Eigen::VectorXd value;  // a x per row
  Eigen::VectorXd slope;  // a p per row

  Eigen::MatrixXd Q;  // n x n orthogonal frame
  // A row-major copy of Q for loading many rows at once (a row's frame row sums rows of Q,
  // strided in Q itself), valid while q_version == q_rows_version.
  RowMajorMatrix q_rows;
  long q_version = 0, q_rows_version = -1;
  // While Q is a permutation (from the identity by column swaps only: simple bounds entering an
  // untouched frame), Q(v, var_col[v]) = 1 and a row's frame row is a scatter of its nonzeros.
  bool frame_permutation = true;
  std::vector<int> var_col, col_var;
  // Reflections of a row-pivoted triangularization that starts in a permutation frame are not
  // applied to Q one by one: Q's block [c0, n) is then P H_0 ... H_{k-1}, formed when the
  // triangularization ends (flush_deferred_frame). Meanwhile only F is read, and Q is stale.
  bool defer_frame = false;
  int deferred_c0 = 0, deferred_count = 0;
  Eigen::MatrixXd deferred_v;  // (n - c0) x count, unit lower trapezoidal
  Eigen::VectorXd deferred_tau;
  // The rows of deferred_v that change Q, and the product of the reflections on them (both
  // padded with zero rows to whole vectors from any row).
  Eigen::MatrixXd deferred_va, deferred_product;
  std::vector<int> column_order;  // those rows' positions in the block
  Eigen::VectorXd reached;        // flush_deferred_frame's scratch
  RowMajorMatrix F;               // capacity x n, rows in the frame (see the file comment)
  std::vector<int> f_row;         // F row -> global row id
  std::vector<int> f_pos;         // global row id -> F row, -1 if not stored
  int rh = 0, rw = 0, md = 0, hd = 0;
  double refactor_dependence = 0.0;  // kRefactorDependence while refactorize() runs, else 0
  // The current level is the last one and damped: its working rows stay unreduced (all in the
  // dependent block) and each step is one QR of [F_W; mu I] in the free columns (see
  // compute_damped_step). Its pivots would only serve later levels, and there are none.
  bool unreduced = false;
  // Bumped by every change of F or Q: the least-squares factorization in `ls` (Householder
  // vectors below its diagonal, their coefficients in ls_tau) is reused while it matches.
  long frame_version = 0, ls_version = -1;
  int ls_rows = 0, ls_cols = 0, ls_rh = -1;

  Eigen::VectorXd x, p;
  Eigen::VectorXd f_new;  // one row in the frame
  Eigen::VectorXd reflector;
  Eigen::VectorXd householder_work;
  Eigen::VectorXd rhs, y, gradient, frame_gradient, mu, residual_n;
  Eigen::MatrixXd ls;           // least-squares workspace
  Eigen::VectorXd ls_tau;       // its Householder coefficients
  Eigen::VectorXd damped_dots;  // factorize_damped's scratch
  // The damped last level's QR (compute_damped_step): the data rows' Householder parts in the
  // top rows of ls, R in ls_r, and the frame column of each factorized column.
  Eigen::MatrixXd ls_r;
  std::vector<int> ls_frame_col;
  std::vector<int> ls_row;    // the row id of each data row (F moves rows between solves of ls)
  std::vector<int> row_list;  // scratch list of row ids
  Eigen::VectorXd tail_sq, tail_exact;  // promote_dependent's tail norms, per F row

  const Problem* problem = nullptr;
  int iterations = 0;
  int degenerate_streak = 0;
  double gradient_scale = 0.0;  // of the last multiplier computation

  int stored() const { return rh + rw + md + hd; }
  int work_end() const { return rh + rw + md; }

  void reserve(const Problem& problem);
  bool same_shape(const Problem& problem) const;
  bool load_rows(const Problem& problem);
  Status solve(const Problem& problem, const WarmStart& guess);
  Status solve_once(const Problem& problem, const WarmStart& guess);

  // Row access.
  double dot(int g, const Eigen::VectorXd& v) const;
  void add_row_to(int g, double factor, Eigen::VectorXd& out) const;  // out += factor a
  void load_frame_row(int g, double* out) const;
  void load_frame_row(int g, Eigen::VectorXd& out) const { load_frame_row(g, out.data()); }
  void append_rows(int count);
  double target_of(int g) const;
  double rank_tolerance(int g) const { return options.rank_tolerance * rows[g].norm; }
  double dependence_tolerance(int g) const {
    return std::max(options.dependence_tolerance, refactor_dependence) * rows[g].norm;
  }
  double feasibility_tolerance(double side) const {
    return options.feasibility_tolerance * (1.0 + std::abs(side));
  }
  void refresh_values(int end_row);
  void reset_frame();  // Q = I

  // Factorization primitives.
  void move_f_row(int from, int to);
  void swap_f_rows(int s, int t);
  void erase_f_row(int t);
  double* open_f_row(int t, int g);
  void shift_f_rows_down(int from, int to);
  void shift_f_rows_up(int from, int to);
  void insert_f_row(int t, int g, const Eigen::VectorXd& frame_row);
  void reflect_segment(Eigen::Ref<Eigen::RowVectorXd> v, int c, int row_begin);
  void reflect_row_tail(int t, int c);
  void flush_deferred_frame();
  void rotate(int c1, int c2, const Eigen::JacobiRotation<double>& G, int row_begin);
  double tail_norm(int t, int c) const;
  double tail_squared(int t, int c) const;  // tail_norm squared

  // Working and hard block updates.
  void add_work(int g);
  void remove_work(int g);
  void append_dependent(int g);
  void promote_dependent();
  bool add_hard(int g, bool moved = false);
  void remove_hard(int g);
  bool close_hard_gap();
  void store_implied(int g);
  void refactorize(int k);
  void check_invariants(const char* where);

  // Active-set pieces.
  void compute_step(int k);
  void compute_damped_step(double damping);
  bool damped_factorization_valid() const;
  // The damped QR's data rows rounded up to whole vectors (the extra rows are zero).
  int padded_rows() const { return (md + kLanes - 1) / kLanes * kLanes; }
  void damped_reflector(double* d, int j, int chunks, double damping);
  void factorize_damped(double damping);
  void extend_damped(double damping);
  bool factorize_least_squares(int rows_data, int cols, double damping);
  void solve_least_squares(int rows_ls, int cols);
  void compute_slopes(int k);
  bool ratio_test(int k, double& alpha, int& blocking, ActiveState& side);
  bool level_unsatisfied() const;
  double gradient_residual(int g, double x_norm) const;
  void compute_hard_multipliers(int k);
  bool switch_crossed_rows();
  bool pick_leaving(int k, int& leaving);
  void start_level(int k, const WarmStart& guess);
  Status iterate(int k);
  void restore_hard_rows(int k);
  bool certify_level(int k, Certificate& c);
  void add_violated_rows(int k);
  void freeze_level(int k);
  void record_multipliers(int k);
  void fill_solution(Status status);
};

// ---------------------------------------------------------------------------------------------
// Sizing and rows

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
  int total = 0, general = 0;
  for (int k = 0; k < levels; ++k) {
    shape_general[k] = pr.levels[k].rows();
    shape_bounds[k] = pr.levels[k].bounds.size();
    level_begin[k] = total;
    total += shape_general[k] + shape_bounds[k];
    general += shape_general[k];
  }
  level_begin[levels] = total;
  rows.assign(total, RowInfo{});
  nz_col.assign(static_cast<std::size_t>(general) * n, 0);
  nz_val.assign(static_cast<std::size_t>(general) * n, 0.0);
  const int widest = *std::max_element(shape_general.begin(), shape_general.end());
  row_count.setZero(std::max(widest, 1));
  row_sumsq.setZero(std::max(widest, 1));
  value.setZero(total);
  slope.setZero(total);
  row_list.assign(total, 0);
  tail_sq.setZero(total + 1);
  tail_exact.setZero(total + 1);
  const int capacity = total + 1;
  Q.setIdentity(n, n);
  q_rows.setZero(n, n);
  q_rows_version = -1;
  var_col.assign(n, 0);
  col_var.assign(n, 0);
  reset_frame();
  F.setZero(capacity, n);
  f_row.assign(capacity, -1);
  f_pos.assign(total, -1);
  x.setZero(n);
  p.setZero(n);
  f_new.setZero(n);
  reflector.setZero(n);
  householder_work.setZero(std::max(capacity, n) + 1);
  rhs.setZero(capacity + n);
  y.setZero(n);
  gradient.setZero(n);
  frame_gradient.setZero(n);
  mu.setZero(n);
  residual_n.setZero(n);
  ls.setZero(capacity + n + kLanes, n);  // + the damped QR's padding rows
  ls_tau.setZero(n);
  damped_dots.setZero(n);
  ls_r.setZero(n, n);
  ls_frame_col.assign(n, 0);
  ls_row.assign(capacity, -1);
  deferred_v.setZero(n, n);
  deferred_tau.setZero(n);
  deferred_va.setZero(n + kLanes, n);
  deferred_product.setZero(n + kLanes, n);
  reached.setZero(n);
  column_order.assign(n, 0);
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

// Row metadata and the sparse copy of every general row (exact zeros dropped). False if a value
// may be invalid (a non-finite row norm, sides out of order or NaN, a bound index out of range):
// the caller then runs Problem::validate(), which names the field.
bool Solver::Impl::load_rows(const Problem& pr) {
  bool plausible = true;
  auto sides_plausible = [](double lower, double upper) {
    return lower <= upper && lower != kInfinity && upper != -kInfinity;  // false for NaN
  };
  int nz = 0;
  for (int k = 0; k < pr.num_levels(); ++k) {
    const Level& level = pr.levels[k];
    const int m = level.rows();
    auto count = row_count.head(m);
    auto sumsq = row_sumsq.head(m);
    count.setZero();
    sumsq.setZero();
    for (int j = 0; j < n && m > 0; ++j) {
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
      RowInfo& r = rows[level_begin[k] + i];
      // The previous pattern still holds if the row has as many nonzeros, all at its places.
      const int row_nonzeros = static_cast<int>(count[i]);
      bool same = r.nz_begin == nz && r.nz_end - r.nz_begin == row_nonzeros;
      r = RowInfo{};
      r.level = k;
      r.index = i;
      r.lower = level.lower[i];
      r.upper = level.upper[i];
      r.nz_begin = nz;
      r.nz_end = nz + row_nonzeros;
      for (int e = r.nz_begin; same && e < r.nz_end; ++e) {
        nz_val[e] = level.A(i, nz_col[e]);
        same = nz_val[e] != 0.0;
      }
      if (!same) {
        int e = r.nz_begin;
        for (int j = 0; j < n; ++j) {
          const double a = level.A(i, j);
          if (a != 0.0) {
            nz_col[e] = j;
            nz_val[e] = a;
            ++e;
          }
        }
      }
      nz = r.nz_end;
      r.norm = std::sqrt(sumsq[i]);
      plausible = plausible && std::isfinite(r.norm) && sides_plausible(r.lower, r.upper);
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
      if (r.variable < 0 || r.variable >= n) {
        r.variable = 0;  // never used: validate() throws
        plausible = false;
      }
      plausible = plausible && sides_plausible(r.lower, r.upper);
    }
  }
  return plausible;
}

namespace {

// The sizes validate() checks, in O(levels): a problem whose sizes are right can be read.
bool shapes_plausible(const Problem& pr) {
  if (pr.num_variables < 0)
    return false;
  for (const Level& level : pr.levels) {
    const Eigen::Index rows = level.A.rows();
    if ((rows > 0 && level.A.cols() != pr.num_variables) || level.lower.size() != rows ||
        level.upper.size() != rows || level.bounds.lower.size() != level.bounds.index.size() ||
        level.bounds.upper.size() != level.bounds.index.size() || !std::isfinite(level.damping) ||
        level.damping < 0.0) {
      return false;
    }
  }
  return true;
}

}  // namespace

double Solver::Impl::dot(int g, const Eigen::VectorXd& v) const {
  const RowInfo& r = rows[g];
  if (r.variable >= 0)
    return v[r.variable];
  double sum = 0.0;
  for (int e = r.nz_begin; e < r.nz_end; ++e)
    sum += nz_val[e] * v[nz_col[e]];
  return sum;
}

void Solver::Impl::add_row_to(int g, double factor, Eigen::VectorXd& out) const {
  const RowInfo& r = rows[g];
  if (r.variable >= 0) {
    out[r.variable] += factor;
    return;
  }
  for (int e = r.nz_begin; e < r.nz_end; ++e)
    out[nz_col[e]] += factor * nz_val[e];
}

// out = (a_g^T Q)^T (n entries).
void Solver::Impl::load_frame_row(int g, double* out) const {
  const RowInfo& r = rows[g];
  if (frame_permutation) {
    std::fill(out, out + n, 0.0);
    if (r.variable >= 0) {
      out[var_col[r.variable]] = 1.0;
      return;
    }
    for (int e = r.nz_begin; e < r.nz_end; ++e)
      out[var_col[nz_col[e]]] = nz_val[e];
    return;
  }
  Eigen::Map<Eigen::VectorXd> result(out, n);
  if (q_rows_version != q_version) {
    if (r.variable >= 0) {
      result = Q.row(r.variable).transpose();
      return;
    }
    result.setZero();
    for (int e = r.nz_begin; e < r.nz_end; ++e)
      result += nz_val[e] * Q.row(nz_col[e]).transpose();
    return;
  }
  // From the row-major copy (contiguous rows): a sum of a few scaled rows (3 on average in the
  // controller's levels), kept in registers across the row's nonzeros.
  if (r.variable >= 0) {
    result = q_rows.row(r.variable).transpose();
    return;
  }
  const double* const base = q_rows.data();
  const Eigen::Index ld = q_rows.outerStride();
  int j = 0;
  for (; j + 4 * kLanes <= n; j += 4 * kLanes) {
    Lanes a0 = {}, a1 = {}, a2 = {}, a3 = {};
    for (int e = r.nz_begin; e < r.nz_end; ++e) {
      const double a = nz_val[e];
      const double* row = base + nz_col[e] * ld + j;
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
  for (; j + kLanes <= n; j += kLanes) {
    Lanes a0 = {};
    for (int e = r.nz_begin; e < r.nz_end; ++e)
      a0 += nz_val[e] * load_lanes(base + nz_col[e] * ld + j);
    store_lanes(out + j, a0);
  }
  for (; j < n; ++j) {
    double sum = 0.0;
    for (int e = r.nz_begin; e < r.nz_end; ++e)
      sum += nz_val[e] * base[nz_col[e] * ld + j];
    out[j] = sum;
  }
}

// Appends the rows row_list[0, count) to the working block as dependent rows. When they read
// more rows of Q than Q has, Q is first copied row-major (one pass instead of strided reads).
void Solver::Impl::append_rows(int count) {
  if (!frame_permutation && q_rows_version != q_version) {
    long reads = 0;
    for (int i = 0; i < count; ++i) {
      const RowInfo& r = rows[row_list[i]];
      reads += r.variable >= 0 ? 1 : r.nz_end - r.nz_begin;
    }
    if (reads > n) {
      q_rows = Q;
      q_rows_version = q_version;
    }
  }
  for (int i = 0; i < count; ++i)
    append_dependent(row_list[i]);
}

double Solver::Impl::target_of(int g) const {
  const RowInfo& r = rows[g];
  if (r.frozen)
    return r.frozen_value;
  return r.side == ActiveState::kUpper ? r.upper : r.lower;
}

void Solver::Impl::reset_frame() {
  ++q_version;
  Q.setIdentity();
  frame_permutation = true;
  for (int j = 0; j < n; ++j)
    var_col[j] = col_var[j] = j;
}

void Solver::Impl::refresh_values(int end_row) {
  for (int g = 0; g < end_row; ++g)
    value[g] = dot(g, x);
}

// ---------------------------------------------------------------------------------------------
// Factorization primitives

void Solver::Impl::move_f_row(int from, int to) {
  ++frame_version;
  F.row(to) = F.row(from);
  f_row[to] = f_row[from];
  f_pos[f_row[to]] = to;
}

void Solver::Impl::swap_f_rows(int s, int t) {
  if (s == t)
    return;
  ++frame_version;
  F.row(s).swap(F.row(t));
  std::swap(f_row[s], f_row[t]);
  f_pos[f_row[s]] = s;
  f_pos[f_row[t]] = t;
}

// F rows [from, to) move one row down (toward row 0) or up.
void Solver::Impl::shift_f_rows_down(int from, int to) {
  for (int i = from; i < to; ++i)
    move_f_row(i, i - 1);
}

void Solver::Impl::shift_f_rows_up(int from, int to) {
  for (int i = to; i > from; --i)
    move_f_row(i - 1, i);
}

// Inserting and removing F rows keep the blocks contiguous and in order, except the damped last
// level's working rows (unreduced: no pivots among them, and its QR keys its rows by id), which
// move as a block by taking their last row to their start or their first row to their end: a
// hard row entering or leaving there moves one of them instead of all 110.

// Removes F row t; the caller adjusts the block counts.
void Solver::Impl::erase_f_row(int t) {
  ++frame_version;
  f_pos[f_row[t]] = -1;
  const int pivots_end = rh + rw, dependent_end = work_end(), end = stored();
  if (unreduced && t < dependent_end && dependent_end > pivots_end) {
    if (t < pivots_end) {
      shift_f_rows_down(t + 1, pivots_end);
      move_f_row(dependent_end - 1, pivots_end - 1);
    } else if (t != dependent_end - 1) {
      move_f_row(dependent_end - 1, t);
    }
    shift_f_rows_down(dependent_end, end);
  } else {
    shift_f_rows_down(t + 1, end);
  }
  f_row[end - 1] = -1;
}

// Inserts a row at F row t; the caller adjusts the block counts.
void Solver::Impl::insert_f_row(int t, int g, const Eigen::VectorXd& frame_row) {
  std::copy(frame_row.data(), frame_row.data() + n, open_f_row(t, g));
}

// Makes room for row g at F row t (the rows from t on move up) and returns that row, to be
// filled by the caller; the caller adjusts the block counts.
double* Solver::Impl::open_f_row(int t, int g) {
  ++frame_version;
  const int pivots_end = rh + rw, dependent_end = work_end(), end = stored();
  if (unreduced && t <= pivots_end && dependent_end > pivots_end) {
    shift_f_rows_up(dependent_end, end);
    move_f_row(pivots_end, dependent_end);
    shift_f_rows_up(t, pivots_end);
  } else {
    shift_f_rows_up(t, end);
  }
  f_row[t] = g;
  f_pos[g] = t;
  return F.row(t).data();
}

// The Householder reflection P of columns [c, n) with v[c:] P = (beta, 0, ..., 0), applied to
// Q, to F rows [row_begin, stored()) and to v. A lone nonzero is a column swap instead (a
// simple bound in an untouched frame fixes its variable without arithmetic).
void Solver::Impl::reflect_segment(Eigen::Ref<Eigen::RowVectorXd> v, int c, int row_begin) {
  const int length = n - c;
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
  ++frame_version;
  ++q_version;
  const int rows_affected = stored() - row_begin;
  if (count == 1 && deferred_count > 0)
    flush_deferred_frame();  // a swap after deferred reflections: Q must be explicit
  if (count == 1) {
    if (nonzero != 0) {
      Q.col(c).swap(Q.col(c + nonzero));
      if (frame_permutation) {
        std::swap(col_var[c], col_var[c + nonzero]);
        var_col[col_var[c]] = c;
        var_col[col_var[c + nonzero]] = c + nonzero;
      }
      if (rows_affected > 0) {
        F.col(c)
            .segment(row_begin, rows_affected)
            .swap(F.col(c + nonzero).segment(row_begin, rows_affected));
      }
      std::swap(segment[0], segment[nonzero]);
    }
    return;
  }
  auto h = reflector.head(length);
  h = segment.transpose();
  double tau = 0.0, beta = 0.0;
  h.makeHouseholderInPlace(tau, beta);
  const auto essential = h.tail(length - 1);
  if (defer_frame && frame_permutation && deferred_count == 0)
    deferred_c0 = c;
  if (defer_frame && (deferred_count > 0 || frame_permutation) &&
      c == deferred_c0 + deferred_count) {
    // Reflection j of the batch acts on columns [c0 + j, n): column j of V, zero above row j.
    auto v = deferred_v.col(deferred_count).head(n - deferred_c0);
    const int j = c - deferred_c0;
    v.head(j).setZero();
    v[j] = 1.0;
    v.tail(length - 1) = essential;
    deferred_tau[deferred_count++] = tau;
  } else {
    if (deferred_count > 0)
      flush_deferred_frame();
    reflect_columns(Q.col(c).data(), Q.outerStride(), n, length, essential.data(), tau);
  }
  frame_permutation = false;
  if (rows_affected > 0) {
    h[0] = 1.0;
    reflect_rows(&F(row_begin, c), F.outerStride(), rows_affected, length, h.data(), tau);
  }
  segment[0] = beta;
  segment.tail(length - 1).setZero();
}

// Forms Q's block [c0, n) from the permutation it was and the deferred reflections: rows
// col_var[c0 + i] take row i of H = H_0 ... H_{k-1}. Only the positions that some reflector
// reaches change (the others keep their unit column; the controller's level 1 leaves the
// preview's free variables untouched, about a third of the block), so H is accumulated on
// those alone, backward (H_j acts on positions j and later, so X = H_j ... H_{k-1} differs
// from I only from position j on), in vector loops down each column.
void Solver::Impl::flush_deferred_frame() {
  const int k = deferred_count;
  if (k == 0)
    return;
  deferred_count = 0;
  ++q_version;
  const int c0 = deferred_c0, len = n - c0;
  // Positions 0 .. k-1 are reached (v_j[j] = 1), later ones where some v_j is nonzero.
  reached.head(len).setZero();
  for (int l = 0; l < k; ++l) {
    const double* v = deferred_v.col(l).data();
    for (int i = k; i < len; ++i)
      reached[i] = v[i] != 0.0 ? 1.0 : reached[i];
  }
  int active = 0;
  for (int i = 0; i < len; ++i) {
    if (i < k || reached[i] != 0.0)
      column_order[active++] = i;
  }
  const int padded = active + kLanes;
  const Eigen::Index ld = deferred_product.outerStride();
  const Eigen::Index ldv = deferred_va.outerStride();
  for (int l = 0; l < k; ++l) {
    double* va = deferred_va.col(l).data();
    for (int a = 0; a < active; ++a)
      va[a] = deferred_v(column_order[a], l);
    std::fill(va + active, va + padded, 0.0);
  }
  auto X = deferred_product.topLeftCorner(padded, active);
  X.setZero();
  for (int a = 0; a < active; ++a)
    X(a, a) = 1.0;
  double* const x0 = deferred_product.data();
  for (int j = k - 1; j >= 0; --j) {
    const double* v = deferred_va.data() + j * ldv + j;
    const double tau = deferred_tau[j];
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
    const int j = column_order[b];
    const double* col = x0 + b * ld;
    for (int a = 0; a < active; ++a)
      Q(col_var[c0 + column_order[a]], c0 + j) = col[a];
  }
}

// Collapses F row t's columns [c, n) into column c (rows from c on take the reflection too).
void Solver::Impl::reflect_row_tail(int t, int c) {
  f_new = F.row(t).transpose();
  reflect_segment(f_new.transpose(), c, c);
  F.row(t) = f_new.transpose();
}

void Solver::Impl::rotate(int c1, int c2, const Eigen::JacobiRotation<double>& G, int row_begin) {
  ++frame_version;
  ++q_version;
  frame_permutation = false;
  Q.applyOnTheRight(c1, c2, G);
  const int count = stored() - row_begin;
  if (count > 0)
    F.middleRows(row_begin, count).applyOnTheRight(c1, c2, G);
}

double Solver::Impl::tail_norm(int t, int c) const {
  return std::sqrt(tail_squared(t, c));
}

double Solver::Impl::tail_squared(int t, int c) const {
  return c < n ? F.row(t).segment(c, n - c).squaredNorm() : 0.0;
}

// ---------------------------------------------------------------------------------------------
// Working block

// A working row of the current level enters: a pivot if it reaches far enough into the free
// columns, else a dependent row (kept whole).
void Solver::Impl::add_work(int g) {
  if (unreduced) {
    append_dependent(g);
    return;
  }
  load_frame_row(g, f_new);
  const int t = work_end();
  insert_f_row(t, g, f_new);
  ++md;
  rows[g].role = Role::kWork;
  const int c = rh + rw;
  if (c < n && tail_norm(t, c) > rank_tolerance(g)) {
    reflect_row_tail(t, c);
    swap_f_rows(t, c);  // the first dependent row moves to t
    ++rw;
    --md;
  }
}

// A working row joins the dependent block unreduced; promote_dependent() then picks the pivots
// (used when many rows enter at once: a row-pivoted triangularization is rank-revealing where
// adding rows one by one in index order is not).
void Solver::Impl::append_dependent(int g) {
  load_frame_row(g, open_f_row(work_end(), g));
  ++md;
  rows[g].role = Role::kWork;
}

// Dependent working rows that reach into the free columns beyond the rank tolerance become
// pivots, the largest first (a row-pivoted Householder triangularization from column rh+rw).
void Solver::Impl::promote_dependent() {
  if (unreduced || md == 0 || rh + rw >= n)
    return;
  defer_frame = true;
  // Each row's squared norm beyond the pivot columns, downdated by the entry that each pivot's
  // column takes from it (the reflections are orthogonal on the tail) and computed afresh when
  // the downdate has cancelled most of the last exact value (as LAPACK's pivoted QR does).
  for (int t = rh + rw; t < work_end(); ++t)
    tail_sq[t] = tail_exact[t] = tail_squared(t, rh + rw);
  while (md > 0 && rh + rw < n) {
    const int c = rh + rw;
    int best = -1;
    double best_ratio = 1.0;
    for (int t = c; t < work_end(); ++t) {
      const double ratio = std::sqrt(tail_sq[t]) / std::max(rank_tolerance(f_row[t]), 1e-300);
      if (ratio > best_ratio) {
        best_ratio = ratio;
        best = t;
      }
    }
    if (best < 0)
      break;
    swap_f_rows(best, c);
    std::swap(tail_sq[best], tail_sq[c]);
    std::swap(tail_exact[best], tail_exact[c]);
    reflect_row_tail(c, c);
    ++rw;
    --md;
    for (int t = c + 1; t < work_end() && c + 1 < n; ++t) {
      const double f = F(t, c);
      tail_sq[t] -= f * f;
      if (tail_sq[t] <= kTailRecompute * tail_exact[t])
        tail_sq[t] = tail_exact[t] = tail_squared(t, c + 1);
    }
  }
  defer_frame = false;
  flush_deferred_frame();
}

void Solver::Impl::remove_work(int g) {
  const int t = f_pos[g];
  rows[g].role = Role::kNone;
  if (t >= rh + rw) {  // dependent: no factorization change
    erase_f_row(t);
    --md;
    return;
  }
  erase_f_row(t);
  --rw;
  // Pivots after t now reach one column beyond their diagonal: rotate it back.
  Eigen::JacobiRotation<double> G;
  for (int i = t; i < rh + rw; ++i) {
    G.makeGivens(F(i, i), F(i, i + 1));
    rotate(i, i + 1, G, i);
    F(i, i + 1) = 0.0;
  }
  promote_dependent();
}

// ---------------------------------------------------------------------------------------------
// Hard block

// A row of a level above enters the hard block (at its end); the working block shifts by one
// column and is re-triangularized where it lost rank. Returns false, changing nothing, if the
// row is implied by the hard rows already held (f_new then holds its frame row). `moved`: a
// step has just moved the row by more than rounding (the ratio test stopped on it), which
// proves it independent: then only a tail at rounding level counts as implied.
bool Solver::Impl::add_hard(int g, bool moved) {
  load_frame_row(g, f_new);
  double implied_below = moved ? kSlopeTolerance * rows[g].norm : dependence_tolerance(g);
  if (!moved && !rows[g].frozen)
    implied_below = std::max(implied_below, kNearlyImpliedInequality * rows[g].norm);
  if (f_new.segment(rh, n - rh).norm() <= implied_below)
    return false;
  const int c_free = rh + rw;
  if (c_free < n)
    reflect_segment(f_new.transpose(), c_free, c_free);
  // Bring the row's remaining part across the working pivot columns down to column rh.
  Eigen::JacobiRotation<double> G;
  for (int c = std::min(c_free, n - 1); c > rh; --c) {
    if (f_new[c] == 0.0)
      continue;
    G.makeGivens(f_new[c - 1], f_new[c]);
    rotate(c - 1, c, G, rh);
    f_new.applyOnTheLeft(c - 1, c, G.transpose());
    f_new[c] = 0.0;
  }
  insert_f_row(rh, g, f_new);
  ++rh;
  rows[g].role = Role::kHard;
  // The new row may have taken rank from the working pivots: from the first pivot whose
  // diagonal fell below the rank tolerance on, the working rows are triangularized afresh.
  for (int j = 0; j < rw; ++j) {
    const int i = rh + j;
    if (i >= n || std::abs(F(i, i)) <= rank_tolerance(f_row[i])) {
      md += rw - j;
      rw = j;
      promote_dependent();
      break;
    }
  }
  return true;
}

// Stores a frozen row that the hard block implies (its frame row is in f_new).
void Solver::Impl::store_implied(int g) {
  insert_f_row(stored(), g, f_new);
  ++hd;
  rows[g].role = Role::kImplied;
}

void Solver::Impl::remove_hard(int g) {
  // The damped last level's QR survives a hard row leaving: the free columns it holds are not
  // touched, and the freed column is appended to it (extend_damped).
  const bool extend = unreduced && damped_factorization_valid();
  const int t = f_pos[g];
  rows[g].role = Role::kNone;
  erase_f_row(t);
  --rh;
  Eigen::JacobiRotation<double> G;
  for (int i = t; i < rh; ++i) {
    G.makeGivens(F(i, i), F(i, i + 1));
    rotate(i, i + 1, G, i);
    F(i, i + 1) = 0.0;
  }
  const bool reshaped = close_hard_gap();
  if (extend && !reshaped)
    extend_damped(problem->levels.back().damping);
  // Rows skipped as dependent may depend on the row that left.
  for (int k = 0; k < static_cast<int>(rows.size()); ++k) {
    if (rows[k].role == Role::kSkipped)
      rows[k].role = Role::kNone;
  }
}

// Column rh has just left the hard block: the working pivots move back by one column, a
// dependent working row may take the freed column, and an implied row that now reaches beyond
// the hard block becomes a hard pivot again (recomputed from its raw row).
// True if an implied row had to become a hard pivot again (the frame changed beyond column rh).
bool Solver::Impl::close_hard_gap() {
  bool reshaped = false;
  Eigen::JacobiRotation<double> G;
  for (int j = 0; j < rw; ++j) {
    const int i = rh + j;
    G.makeGivens(F(i, i), F(i, i + 1));
    rotate(i, i + 1, G, i);
    F(i, i + 1) = 0.0;
  }
  promote_dependent();
  for (int t = work_end(); t < stored();) {
    const int g = f_row[t];
    if (tail_norm(t, rh) > dependence_tolerance(g)) {
      erase_f_row(t);
      --hd;
      rows[g].role = Role::kNone;
      if (!add_hard(g))
        store_implied(g);
      reshaped = true;
      t = work_end();  // the blocks moved: start over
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
  ++frame_version;
  reset_frame();
  int count = 0;
  for (int t = 0; t < stored(); ++t) {
    row_list[count++] = f_row[t];
    f_pos[f_row[t]] = -1;
    f_row[t] = -1;
  }
  rh = rw = md = hd = 0;
  // Hard rows first (in their order), then the working rows.
  for (int i = 0; i < count; ++i) {
    const int g = row_list[i];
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
    const int g = row_list[i];
    if (rows[g].role == Role::kWork && rows[g].level == k)
      add_work(g);
  }
  for (int g = 0; g < level_begin[k]; ++g) {
    if (rows[g].role == Role::kSkipped)
      rows[g].role = Role::kNone;
  }
  add_violated_rows(k);
  refactor_dependence = 0.0;
}

// ---------------------------------------------------------------------------------------------
// Invariant check (Options::check_invariants)

void Solver::Impl::check_invariants(const char* where) {
  double worst_frame = 0.0, worst_shape = 0.0;
  int worst_t = -1;
  for (int t = 0; t < stored(); ++t) {
    const int g = f_row[t];
    if (g < 0 || f_pos[g] != t)
      throw std::logic_error(std::string("hls invariant (") + where + "): row index mismatch");
    load_frame_row(g, frame_gradient);
    const double scale = std::max(1.0, rows[g].norm);
    const double e = (frame_gradient - F.row(t).transpose()).norm() / scale;
    if (e > worst_frame) {
      worst_frame = e;
      worst_t = t;
    }
    if (t < rh + rw) {  // pivots: exact zeros beyond the diagonal
      const int c = t + 1;
      if (c < n)
        worst_shape = std::max(worst_shape, F.row(t).segment(c, n - c).norm() / scale);
    }
  }
  const double orthogonality =
      (Q.transpose() * Q - Eigen::MatrixXd::Identity(n, n)).lpNorm<Eigen::Infinity>();
  if (worst_frame > 1e-10 || worst_shape > 0.0 || orthogonality > 1e-10) {
    std::ostringstream message;
    message << "hls invariant (" << where << ", iteration " << iterations
            << "): |F - A Q| = " << worst_frame << " at F row " << worst_t << ", pivot structure "
            << worst_shape << ", |Q^T Q - I| = " << orthogonality << " (rh " << rh << ", rw " << rw
            << ", md " << md << ", hd " << hd << ")";
    throw std::logic_error(message.str());
  }
}

// ---------------------------------------------------------------------------------------------
// The active-set method of one level

void Solver::Impl::compute_slopes(int k) {
  for (int g = 0; g < level_begin[k + 1]; ++g)
    slope[g] = dot(g, p);
}

// Householder QR of ls's top (rows_data + [damping > 0] * cols) x cols block: the data rows
// F[rh.., rh..rh+cols) and, with damping, mu I below them. Reused while the frame and the block
// shape are unchanged (the refinement step of a level re-solves with the same rows). Returns
// the row count of the factorized block.
bool Solver::Impl::factorize_least_squares(int rows_data, int cols, double damping) {
  const int rows_ls = rows_data + (damping > 0.0 ? cols : 0);
  if (ls_version == frame_version && ls_rows == rows_ls && ls_cols == cols && ls_rh == rh)
    return false;
  ls.topLeftCorner(rows_data, cols) = F.block(rh, rh, rows_data, cols);
  if (damping > 0.0) {
    ls.block(rows_data, 0, cols, cols).setIdentity();
    ls.block(rows_data, 0, cols, cols) *= damping;
  }
  for (int j = 0; j < cols; ++j) {
    auto column = ls.col(j).segment(j, rows_ls - j);
    double tau = 0.0, beta = 0.0;
    column.makeHouseholderInPlace(tau, beta);
    const auto essential = column.tail(rows_ls - j - 1);
    ls.block(j, j + 1, rows_ls - j, cols - j - 1)
        .applyHouseholderOnTheLeft(essential, tau, householder_work.data());
    ls(j, j) = beta;
    ls_tau[j] = tau;
  }
  ls_version = frame_version;
  ls_rows = rows_ls;
  ls_cols = cols;
  ls_rh = rh;
  return true;
}

// y.head(cols) = the least-squares solution for rhs.head(ls_rows) with the factorization above.
void Solver::Impl::solve_least_squares(int rows_ls, int cols) {
  for (int j = 0; j < cols; ++j) {
    const auto essential = ls.col(j).segment(j + 1, rows_ls - j - 1);
    rhs.segment(j, rows_ls - j)
        .applyHouseholderOnTheLeft(essential, ls_tau[j], householder_work.data());
  }
  auto yw = y.head(cols);
  yw = rhs.head(cols);
  ls.topLeftCorner(cols, cols).triangularView<Eigen::Upper>().solveInPlace(yw);
}

// p = the least-squares step of the working rows within the hard rows' nullspace: the
// minimal-norm one, or with damping mu the minimiser of ||A_W (x+p) - t||^2 + mu^2 ||x+p||^2.
void Solver::Impl::compute_step(int k) {
  p.setZero();
  const double damping = problem->levels[k].damping;
  if (unreduced) {
    compute_damped_step(damping);
    return;
  }
  for (int attempt = 0; rw > 0; ++attempt) {
    const int m = rw + md;
    for (int i = 0; i < m; ++i) {
      const int g = f_row[rh + i];
      rhs[i] = target_of(g) - value[g];
    }
    const double r_norm = rhs.head(m).norm();
    auto yw = y.head(rw);
    if (md == 0 && damping == 0.0) {
      yw = rhs.head(rw);
      F.block(rh, rh, rw, rw).triangularView<Eigen::Lower>().solveInPlace(yw);
    } else {
      if (damping > 0.0)
        rhs.segment(m, rw).noalias() = -damping * (Q.middleCols(rh, rw).transpose() * x);
      factorize_least_squares(m, rw, damping);
      solve_least_squares(ls_rows, rw);
    }
    // ||B y|| <= ||r||, so ||r|| / ||y|| bounds the working block's smallest singular value
    // from above. A step that reveals a singular value below the rank tolerance comes from a
    // block that updates one row at a time made ill-conditioned although every diagonal passed:
    // the block is triangularized afresh with row pivoting (rank-revealing) and solved again.
    double min_norm = kInfinity;
    for (int j = 0; j < rw; ++j)
      min_norm = std::min(min_norm, rows[f_row[rh + j]].norm);
    if (attempt == 0 && r_norm < options.rank_tolerance * min_norm * yw.norm()) {
      md += rw;
      rw = 0;
      promote_dependent();
      continue;
    }
    p.noalias() = Q.middleCols(rh, rw) * yw;
    break;
  }
  // Damping also takes x's part in the directions no row of the level reaches to zero.
  const int free = n - rh - rw;
  if (damping > 0.0 && free > 0) {
    auto yf = y.head(free);
    yf.noalias() = Q.rightCols(free).transpose() * x;
    p.noalias() -= Q.rightCols(free) * yf;
  }
}

// The step of the damped last level, whose working rows are unreduced: with Z = Q[:, rh:n] the
// hard rows' nullspace, p = Z y for the y minimising ||F_W y - r||^2 + mu^2 ||Z^T x + y||^2, the
// level's objective along x + Z y (the part of x outside Z is fixed by the hard rows). mu > 0
// gives the stacked matrix [mu I; F_W] full column rank, so an unpivoted QR is exact. Its
// reflector j touches only damping row j and the data rows (damping row i > j is still mu e_i),
// so the damping rows cost nothing beyond R's diagonal, and a column freed by a hard row that
// leaves is appended without refactorizing.
bool Solver::Impl::damped_factorization_valid() const {
  return ls_version == frame_version && ls_rh == rh && ls_cols == n - rh && ls_rows == md;
}

// Reflector j of the damped QR from damping row j (mu e_j) and its data column d (padded to
// `chunks` vectors): d becomes its Householder part, R(j, j) = beta.
void Solver::Impl::damped_reflector(double* d, int j, int chunks, double damping) {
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
  ls_r(j, j) = beta;
  ls_tau[j] = tau;
}

void Solver::Impl::factorize_damped(double damping) {
  const int cols = n - rh;
  const int padded = padded_rows();
  ls.topLeftCorner(md, cols) = F.block(rh, rh, md, cols);
  for (int i = 0; i < md; ++i)
    ls_row[i] = f_row[rh + i];
  if (padded > md)
    ls.block(md, 0, padded - md, cols).setZero();
  ls_r.topLeftCorner(cols, cols).setZero();
  ls_cols = cols;
  for (int j = 0; j < cols; ++j)
    ls_frame_col[j] = rh + j;
  // Right-looking, one pass over each later column per reflector: column j + 1 takes
  // reflector j and gives reflector j + 1 first, so that the pass that applies reflector j to
  // a later column also forms that column's dot product with reflector j + 1 (for the next
  // pass), four columns at a time. The padding rows are zero and stay zero.
  double* const base = ls.data();
  const Eigen::Index ld = ls.outerStride();
  const int chunks = padded / kLanes;
  double* const dots = damped_dots.data();  // dots[c] = reflector j . column c
  if (cols > 0)
    damped_reflector(base, 0, chunks, damping);
  for (int c = 1; c < cols; ++c) {
    const double* x = base + c * ld;
    Lanes sum = {};
    for (int k = 0; k < chunks; ++k)
      sum += load_lanes(base + k * kLanes) * load_lanes(x + k * kLanes);
    dots[c] = sum_lanes(sum);
  }
  for (int j = 0; j + 1 < cols; ++j) {
    const double* d = base + j * ld;
    const double tau = ls_tau[j];
    double* next = base + (j + 1) * ld;
    const double f_next = tau * dots[j + 1];
    ls_r(j, j + 1) = -f_next;
    for (int k = 0; k < chunks; ++k) {
      store_lanes(next + k * kLanes,
                  load_lanes(next + k * kLanes) - f_next * load_lanes(d + k * kLanes));
    }
    damped_reflector(next, j + 1, chunks, damping);
    int c = j + 2;
    for (; c + 4 <= cols; c += 4) {
      double* c0 = base + c * ld;
      double* c1 = c0 + ld;
      double* c2 = c1 + ld;
      double* c3 = c2 + ld;
      const double f0 = tau * dots[c], f1 = tau * dots[c + 1];
      const double f2 = tau * dots[c + 2], f3 = tau * dots[c + 3];
      ls_r(j, c) = -f0;
      ls_r(j, c + 1) = -f1;
      ls_r(j, c + 2) = -f2;
      ls_r(j, c + 3) = -f3;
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
      ls_r(j, c) = -f0;
      Lanes a0 = {};
      for (int k = 0; k < chunks; ++k) {
        const Lanes x0 = load_lanes(c0 + k * kLanes) - f0 * load_lanes(d + k * kLanes);
        store_lanes(c0 + k * kLanes, x0);
        a0 += load_lanes(next + k * kLanes) * x0;
      }
      dots[c] = sum_lanes(a0);
    }
  }
  ls_version = frame_version;
  ls_rows = md;
  ls_rh = rh;
}

// Frame column rh has just been freed: it joins the factorization as its last column.
void Solver::Impl::extend_damped(double damping) {
  const int c = ls_cols;
  const int padded = padded_rows();
  ls.col(c).segment(md, padded - md).setZero();  // damped_reflector reads whole vectors
  auto column = ls.col(c).head(md);
  for (int i = 0; i < md; ++i)
    column[i] = F(f_pos[ls_row[i]], rh);
  for (int j = 0; j < c; ++j) {
    const auto v = ls.col(j).head(md);
    const double w = v.dot(column);
    ls_r(j, c) = -ls_tau[j] * w;
    column -= (ls_tau[j] * w) * v;
  }
  ls_r.row(c).head(c).setZero();
  ls_frame_col[c] = rh;
  ls_cols = c + 1;
  damped_reflector(ls.col(c).data(), c, padded / kLanes, damping);
  ls_version = frame_version;
  ls_rh = rh;
}

void Solver::Impl::compute_damped_step(double damping) {
  const int cols = n - rh;
  if (cols == 0)
    return;
  if (!damped_factorization_valid())
    factorize_damped(damping);
  auto r_damp = y.head(cols);
  for (int j = 0; j < cols; ++j)
    r_damp[j] = -damping * Q.col(ls_frame_col[j]).dot(x);
  auto r_data = rhs.head(md);
  for (int i = 0; i < md; ++i) {
    const int g = ls_row[i];
    r_data[i] = target_of(g) - value[g];
  }
  for (int j = 0; j < cols; ++j) {
    if (ls_tau[j] == 0.0)
      continue;
    const auto v = ls.col(j).head(md);
    const double w = r_damp[j] + v.dot(r_data);
    r_damp[j] -= ls_tau[j] * w;
    r_data -= (ls_tau[j] * w) * v;
  }
  ls_r.topLeftCorner(cols, cols).triangularView<Eigen::Upper>().solveInPlace(r_damp);
  for (int j = 0; j < cols; ++j)
    p += r_damp[j] * Q.col(ls_frame_col[j]);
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
  for (int g = 0; g < level_begin[k + 1]; ++g) {
    const RowInfo& r = rows[g];
    const double a_p = slope[g];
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
      const double drift = value[g] - r.frozen_value;
      step = std::max(0.0, (budget - (a_p > 0.0 ? drift : -drift)) / std::abs(a_p));
      s = r.side;
    } else if (r.role != Role::kNone) {
      continue;
    } else {
      const double significant = kSlopeTolerance * r.norm * p_norm;
      if (a_p > significant && r.upper < kInfinity) {
        step = std::max(0.0, (r.upper - value[g]) / a_p);
        s = ActiveState::kUpper;
      } else if (a_p < -significant && r.lower > -kInfinity) {
        step = std::max(0.0, (r.lower - value[g]) / a_p);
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
  for (int t = rh; t < work_end(); ++t) {
    const int g = f_row[t];
    if (std::abs(value[g] - target_of(g)) > feasibility_tolerance(target_of(g)))
      return true;
  }
  return false;
}

// A working row's residual as the level's gradient takes it: zero at rounding level (an
// unsatisfiable all-zero row makes a level unsatisfied, and the 1e-14 residuals of the rows it
// leaves exact are no gradient: their multipliers would be noise over noise).
double Solver::Impl::gradient_residual(int g, double x_norm) const {
  const double r = value[g] - target_of(g);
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
    for (int t = rh; t < work_end(); ++t) {
      const int g = f_row[t];
      const double r = gradient_residual(g, x_norm);
      add_row_to(g, r, gradient);
      gradient_scale += std::abs(r) * rows[g].norm;
    }
  }
  if (damping > 0.0) {
    gradient.noalias() += damping * damping * x;
    gradient_scale += damping * damping * x.norm();
  }
  auto m = mu.head(rh);
  if (rh == 0)
    return;
  m.noalias() = Q.leftCols(rh).transpose() * gradient;
  F.topLeftCorner(rh, rh).transpose().triangularView<Eigen::Upper>().solveInPlace(m);
}

// A working inequality that the step carried across its interval, beyond its other side, now
// targets that side (no factorization change). True if any row switched.
bool Solver::Impl::switch_crossed_rows() {
  bool switched = false;
  for (int t = rh; t < work_end(); ++t) {
    RowInfo& r = rows[f_row[t]];
    const double v = value[f_row[t]];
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

// Chooses a held inequality whose multiplier has the wrong sign; false if none (optimal).
bool Solver::Impl::pick_leaving(int k, int& leaving) {
  leaving = -1;
  compute_hard_multipliers(k);
  if (gradient_scale == 0.0)
    return false;
  const bool bland = degenerate_streak > 3;
  double worst = 0.0;
  auto consider = [&](int g, double wrongness) {
    if (wrongness <= options.multiplier_tolerance)
      return;
    if (bland ? (leaving < 0 || g < leaving) : wrongness > worst) {
      worst = wrongness;
      leaving = g;
    }
  };
  // A working inequality inside its sides (beyond the feasibility tolerance) has the wrong
  // sign of multiplier: its violation.
  for (int t = rh; t < work_end(); ++t) {
    const int g = f_row[t];
    const RowInfo& r = rows[g];
    if (r.lower == r.upper)
      continue;
    const double residual = value[g] - target_of(g);
    if (std::abs(residual) <= feasibility_tolerance(target_of(g)))
      continue;
    const double sign = r.side == ActiveState::kUpper ? -1.0 : 1.0;
    consider(g, sign * residual * r.norm / gradient_scale);
  }
  // Active hard inequalities: at an upper side the KKT multiplier -mu must be >= 0.
  for (int t = 0; t < rh; ++t) {
    const int g = f_row[t];
    const RowInfo& r = rows[g];
    if (r.frozen)
      continue;
    const double sign = r.side == ActiveState::kUpper ? 1.0 : -1.0;
    consider(g, sign * mu[t] * r.norm / gradient_scale);
  }
  return leaving >= 0;
}

// Rows of level k violated beyond the feasibility tolerance and not yet held join the working
// set at the violated side.
void Solver::Impl::add_violated_rows(int k) {
  int count = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (int g = level_begin[k]; g < level_begin[k + 1]; ++g) {
      RowInfo& r = rows[g];
      if ((pass == 0) != (r.variable >= 0) || r.role != Role::kNone)
        continue;
      ActiveState side = ActiveState::kInactive;
      if (r.lower == r.upper) {
        side = ActiveState::kEquality;
      } else if (value[g] > r.upper + feasibility_tolerance(r.upper)) {
        side = ActiveState::kUpper;
      } else if (value[g] < r.lower - feasibility_tolerance(r.lower)) {
        side = ActiveState::kLower;
      }
      if (side != ActiveState::kInactive) {
        r.side = side;
        row_list[count++] = g;
      }
    }
  }
  append_rows(count);
  promote_dependent();
}

void Solver::Impl::start_level(int k, const WarmStart& guess) {
  ++frame_version;  // no factorization of the level above is reused
  const Level& level = problem->levels[k];
  for (int g = level_begin[k]; g < level_begin[k + 1]; ++g)
    value[g] = dot(g, x);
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
    for (int g = level_begin[k]; g < level_begin[k + 1]; ++g) {
      RowInfo& r = rows[g];
      if ((pass == 0) != (r.variable >= 0) || r.lower == r.upper)
        continue;
      const ActiveState w = r.variable >= 0 ? warm->bounds[r.index] : warm->general[r.index];
      const bool fits = (w == ActiveState::kUpper && r.upper < kInfinity &&
                         value[g] >= r.lower - feasibility_tolerance(r.lower)) ||
                        (w == ActiveState::kLower && r.lower > -kInfinity &&
                         value[g] <= r.upper + feasibility_tolerance(r.upper));
      if (fits) {
        r.side = w;
        row_list[count++] = g;
      }
    }
  }
  append_rows(count);
  add_violated_rows(k);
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
      for (int g = 0; g < level_begin[k + 1]; ++g)
        value[g] += alpha * slope[g];
    }
    if (blocking >= 0) {
      degenerate_streak = alpha <= 1e-14 ? degenerate_streak + 1 : 0;
      if (iterations >= options.max_iterations)
        return Status::kIterationLimit;
      ++iterations;
      RowInfo& r = rows[blocking];
      const double bound = side == ActiveState::kUpper ? r.upper : r.lower;
      if (r.variable >= 0 && r.role == Role::kNone &&
          std::abs(value[blocking] - bound) <= feasibility_tolerance(bound)) {
        // A bound reached by the step is met exactly (rounding would leave it a few ulps off).
        x[r.variable] = bound;
        value[blocking] = bound;
      }
      if (r.role == Role::kImplied) {
        erase_f_row(f_pos[blocking]);
        --hd;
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
      if (iterations >= options.max_iterations)
        return Status::kIterationLimit;
      ++iterations;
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
      refresh_values(level_begin[k + 1]);
      refined = true;
      continue;
    }
    if (iterations >= options.max_iterations)
      return Status::kIterationLimit;
    ++iterations;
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
  if (rh == 0)
    return;
  auto z = mu.head(rh);
  for (int t = 0; t < rh; ++t) {
    const int g = f_row[t];
    z[t] = target_of(g) - dot(g, x);
  }
  F.topLeftCorner(rh, rh).triangularView<Eigen::Lower>().solveInPlace(z);
  const double x_scale = 1.0 + x.norm();
  const double z_norm = z.norm();
  if (!(z_norm <= 1e-8 * x_scale))
    return;
  if (z_norm <= 1e-12 * x_scale) {
    x.noalias() += Q.leftCols(rh) * z;
    return;
  }
  p.noalias() = Q.leftCols(rh) * z;  // p is free: the next step recomputes it
  double fraction = 1.0;
  for (int g = 0; g < level_begin[k + 1]; ++g) {
    const RowInfo& r = rows[g];
    if (r.role != Role::kNone)
      continue;
    const double a_dx = dot(g, p);
    const double v = dot(g, x);
    if (a_dx > 0.0 && v + a_dx > r.upper)
      fraction = std::min(fraction, std::max(0.0, r.upper - v) / a_dx);
    else if (a_dx < 0.0 && v + a_dx < r.lower)
      fraction = std::min(fraction, std::max(0.0, v - r.lower) / -a_dx);
  }
  x.noalias() += fraction * p;
}

// The level's KKT conditions checked on the raw rows (docs/hls.md, "Certificate"): rows of the
// levels above at their frozen values or inside their sides, stationarity of the level's
// gradient against the hard rows' multipliers, and the multipliers' signs. Writes the
// level's residuals into c; true if all are within tolerance.
bool Solver::Impl::certify_level(int k, Certificate& c) {
  refresh_values(level_begin[k + 1]);
  const double x_norm = x.norm();
  c = Certificate{};
  for (int g = 0; g < level_begin[k]; ++g) {
    const RowInfo& r = rows[g];
    double violation, reference;
    if (r.frozen) {
      violation = std::abs(value[g] - r.frozen_value);
      reference = std::abs(r.frozen_value);
    } else {
      // Not held: inside its sides within the feasibility tolerance, as its level's iterations
      // had it (a row of level 1 left 3.5e-7 beyond a side of 456, within that level's
      // tolerance, refused level 2 once).
      const double side = value[g] > r.upper ? r.upper : r.lower;
      violation = std::max({value[g] - r.upper, r.lower - value[g], 0.0});
      violation = std::max(0.0, violation - feasibility_tolerance(side));
      reference = std::abs(side);
    }
    if (violation > 0.0) {
      const double rel = violation / (reference + r.norm * x_norm + 1e-300);
      c.primal = std::max(c.primal, rel);
    }
  }
  // The level's raw gradient: the working rows' residuals when the level is not satisfied
  // (as compute_hard_multipliers has it), and every other row's violation beyond the
  // feasibility tolerance (at an optimum there is none: such a row would have entered).
  const double damping = problem->levels[k].damping;
  gradient.setZero();
  double scale = 0.0;
  const bool unsatisfied = level_unsatisfied();
  for (int g = level_begin[k]; g < level_begin[k + 1]; ++g) {
    const RowInfo& r = rows[g];
    double v = 0.0;
    if (r.role == Role::kWork) {
      v = unsatisfied ? gradient_residual(g, x_norm) : 0.0;
    } else if (value[g] > r.upper + feasibility_tolerance(r.upper)) {
      v = value[g] - r.upper;
    } else if (value[g] < r.lower - feasibility_tolerance(r.lower)) {
      v = value[g] - r.lower;
    }
    if (v == 0.0)  // satisfied, or within the feasibility tolerance of a side it need not hold
      continue;
    add_row_to(g, v, gradient);
    scale += std::abs(v) * r.norm;
  }
  if (damping > 0.0) {
    gradient.noalias() += damping * damping * x;
    scale += damping * damping * x.norm();
  }
  if (scale > 0.0 && rh > 0) {
    auto m = mu.head(rh);
    m.noalias() = Q.leftCols(rh).transpose() * gradient;
    F.topLeftCorner(rh, rh).transpose().triangularView<Eigen::Upper>().solveInPlace(m);
    residual_n = gradient;
    // The residual is judged against the gradient's scale, plus what rounding in the sum can
    // explain (kMultiplierRounding times the multipliers' scale). Multipliers beyond
    // kMultiplierGrowth times the gradient's scale come from nearly dependent hard rows: they
    // are not unique, their signs mean nothing, and their rounding would excuse a residual as
    // large as the gradient (a warm start from a random guess once stopped 0.3 % above the last
    // level's optimum with multipliers of 1e13 and a certificate of 2e-13). Such a level fails
    // and is refactorized, which takes nearly dependent rows out of the hard block.
    double multiplier_scale = 0.0;
    for (int t = 0; t < rh; ++t) {
      const int g = f_row[t];
      add_row_to(g, -m[t], residual_n);
      multiplier_scale += std::abs(m[t]) * rows[g].norm;
      if (!rows[g].frozen) {
        const double sign = rows[g].side == ActiveState::kUpper ? 1.0 : -1.0;
        c.sign = std::max(c.sign, sign * m[t] * rows[g].norm / scale);
      }
    }
    // Also with the hard rows spanning every direction (rh = n): a tiny pivot among them
    // blocks a direction that is free in fact, and skipping this check there certified a warm
    // start 1.6 % above the last level's optimum (NoLevelIsCertifiedOnItsSignsAlone).
    c.stationarity =
        residual_n.norm() /
        (scale + kMultiplierRounding * std::min(multiplier_scale, kMultiplierGrowth * scale));
  } else if (scale > 0.0) {
    c.stationarity = gradient.norm() / scale;
  }
  return c.primal <= options.primal_tolerance && c.stationarity <= options.certificate_tolerance &&
         c.sign <= options.certificate_tolerance;
}

// The level is optimal: its working rows are held exactly by the levels below. A row with a
// nonzero violation (or an equality) is frozen at its value; a row at zero violation stays an
// active inequality that may leave later. Pivots join the hard block; a dependent row that
// still reaches beyond the hard block becomes a hard pivot too, the others are implied.
void Solver::Impl::freeze_level(int k) {
  (void)k;
  int count = 0;
  for (int t = rh; t < work_end(); ++t) {
    const int g = f_row[t];
    RowInfo& r = rows[g];
    const double target = r.side == ActiveState::kUpper ? r.upper : r.lower;
    const double violation = value[g] - target;
    r.frozen = r.lower == r.upper || std::abs(violation) > feasibility_tolerance(target);
    if (r.frozen) {
      r.frozen_value = value[g];
      if (r.lower < r.upper)
        r.side = violation > 0.0 ? ActiveState::kUpper : ActiveState::kLower;
    }
    if (t < rh + rw) {
      r.role = Role::kHard;
    } else {
      row_list[count++] = g;
    }
  }
  for (int t = work_end() - 1; t >= rh + rw; --t) {
    erase_f_row(t);
    --md;
  }
  rh += rw;
  rw = 0;
  for (int i = 0; i < count; ++i) {
    const int g = row_list[i];
    RowInfo& r = rows[g];
    r.role = Role::kNone;
    if (!r.frozen) {
      r.side = ActiveState::kInactive;
      continue;
    }
    if (!add_hard(g))
      store_implied(g);
  }
  for (int g = 0; g < level_begin[k + 1]; ++g) {
    if (rows[g].role == Role::kSkipped)
      rows[g].role = Role::kNone;
  }
}

void Solver::Impl::record_multipliers(int k) {
  Eigen::VectorXd& out = solution.multipliers[k];
  out.setZero();
  compute_hard_multipliers(k);
  for (int t = rh; t < work_end(); ++t) {
    const int g = f_row[t];
    out[g] = value[g] - target_of(g);
  }
  for (int t = 0; t < rh; ++t)
    out[f_row[t]] = -mu[t];
}

void Solver::Impl::fill_solution(Status status) {
  const int levels = problem->num_levels();
  solution.x = x;
  refresh_values(level_begin[levels]);
  for (int k = 0; k < levels; ++k) {
    double sum = 0.0;
    for (int g = level_begin[k]; g < level_begin[k + 1]; ++g) {
      const RowInfo& r = rows[g];
      const double v =
          value[g] > r.upper ? value[g] - r.upper : (value[g] < r.lower ? value[g] - r.lower : 0.0);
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

namespace {

// The guess is used (solve_once reads it) if it has a finite x of the right size that is not
// zero, or an active set shaped like the problem. A zero x without an active set is a cold start:
// restarting it would repeat it.
bool uses_guess(const Problem& pr, const WarmStart& guess) {
  const bool x_used = guess.x != nullptr && guess.x->size() == pr.num_variables &&
                      guess.x->allFinite() && !guess.x->isZero(0.0);
  const bool active_used =
      guess.active != nullptr && static_cast<int>(guess.active->size()) == pr.num_levels();
  return x_used || active_used;
}

}  // namespace

// A warm start can reach a point whose certificate fails even after refactorizing (a random
// guess in the hunts of docs/notes/hls-speed.md, once in 900 trials): the active set it was led to
// is not optimal, and refusing would leave the caller without a solution. The cold start, which
// takes rows in priority order from x = 0, is the path the method's proof covers (docs/hls.md):
// the solve continues from there, and says certificate_failed only if that fails too.
//
// A warm start can also be far worse than a cold one: when the problem changed a lot since the
// guess (a push, a new step in the preview), the guessed active set is left one row per
// iteration (a soak tick took 206 iterations warm, 28 cold, and hit the controller's cap of
// 200). A warm start that reaches max_iterations is solved again cold, with a budget of its
// own. (Half the budget for the warm attempt and the rest for the cold one was tried: warm
// solves of 115 and 145 iterations, whose cold solves need more than the remaining 100, then
// ended at the cap; docs/notes/hls-speed.md.)
Status Solver::Impl::solve(const Problem& pr, const WarmStart& guess) {
  const bool warm = uses_guess(pr, guess);
  Status status = solve_once(pr, guess);
  if (warm && (status == Status::kCertificateFailed || status == Status::kIterationLimit)) {
    const int warm_iterations = iterations;
    status = solve_once(pr, WarmStart{});
    solution.iterations += warm_iterations;
    solution.certificate.cold_restart = true;
  }
  return status;
}

Status Solver::Impl::solve_once(const Problem& pr, const WarmStart& guess) {
  // Validation is folded into reading the rows; the full check (which names the bad field and
  // throws) runs only when the sizes or a value look wrong.
  if (!shapes_plausible(pr))
    pr.validate();
  if (!same_shape(pr))
    reserve(pr);
  problem = &pr;
  const int levels = pr.num_levels();
  reset_frame();  // F needs no reset: only its rows [0, stored()) are ever read
  ++frame_version;
  std::fill(f_row.begin(), f_row.end(), -1);
  std::fill(f_pos.begin(), f_pos.end(), -1);
  rh = rw = md = hd = 0;
  if (!load_rows(pr))
    pr.validate();
  if (guess.x != nullptr && guess.x->size() == n && guess.x->allFinite()) {
    x = *guess.x;
  } else {
    x.setZero();
  }
  iterations = 0;
  solution.certificate = Certificate{};
  Status status = Status::kOptimal;
  for (int k = 0; k < levels && status == Status::kOptimal; ++k) {
    const bool last = k + 1 == levels;
    unreduced = last && pr.levels[k].damping > 0.0;
    start_level(k, guess);
    if (options.check_invariants)
      check_invariants("level start");
    degenerate_streak = 0;
    Certificate level_certificate;  // of the level's last check
    for (int attempt = 0;; ++attempt) {
      status = iterate(k);
      if (status != Status::kOptimal || !x.allFinite())
        break;
      if (certify_level(k, level_certificate))
        break;
      if (attempt == 1) {
        status = Status::kCertificateFailed;
        break;
      }
      ++solution.certificate.refactorizations;
      refactorize(k);
      degenerate_streak = 0;
    }
    // The level's residuals are those of its last attempt: a first attempt that failed and was
    // refactorized does not count against a level certified after it.
    Certificate& worst = solution.certificate;
    worst.primal = std::max(worst.primal, level_certificate.primal);
    worst.stationarity = std::max(worst.stationarity, level_certificate.stationarity);
    worst.sign = std::max(worst.sign, level_certificate.sign);
    if (!x.allFinite()) {
      status = Status::kNumericalError;
      break;
    }
    if (options.compute_multipliers)
      record_multipliers(k);
    // The last level is not frozen: no level below needs its rows held.
    if (status == Status::kOptimal && !last) {
      freeze_level(k);
      if (options.check_invariants)
        check_invariants("level frozen");
    }
  }
  unreduced = false;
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
