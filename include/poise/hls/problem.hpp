// A hierarchy of least-squares levels with inequalities: the problem the hls solver takes.
//
// Variables x in R^n; levels k = 0..P-1 in priority order (0 highest). Level k holds general rows
// (a_i, l_i, u_i) and simple-bound rows (variable j, l_j, u_j). The solver minimises
// lexicographically ||v_0||^2, then ||v_1||^2, ... subject to l <= A_k x - v_k <= u for every row.
// A row with l == u is an equality; infinite sides are allowed (a row with both sides infinite
// is inert). Rows never change meaning between solves, so a caller can size a Problem once and
// refill its numbers every control tick without allocating.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace poise::hls {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Simple bounds l_j <= x[index_j] <= u_j of one level. Handled without adding rows to the
// factorization: an active bound fixes its variable.
struct SimpleBounds {
  Eigen::VectorXi index;  // 0-based variable indices
  Eigen::VectorXd lower;  // -kInfinity allowed
  Eigen::VectorXd upper;  // +kInfinity allowed

  int size() const { return static_cast<int>(index.size()); }
  void resize(int count);  // sets every row to index 0, (-inf, +inf)
};

struct Level {
  Eigen::MatrixXd A;      // general rows, rows() x num_variables (rows() may be 0)
  Eigen::VectorXd lower;  // size rows()
  Eigen::VectorXd upper;  // size rows()
  SimpleBounds bounds;    // optional simple-bound rows of this level
  // Tikhonov weight mu of this level: it minimises ||v_k||^2 + mu^2 ||x||^2. With mu > 0 the
  // level's x is unique (warm and cold starts agree); 0 = off.
  double damping = 0.0;

  int rows() const { return static_cast<int>(A.rows()); }
  // Sizes the level: `general` rows of `num_variables` columns, `bound_rows` bounds. Rows start
  // zero and inert (-inf, +inf).
  void resize(int general, int num_variables, int bound_rows = 0);
};

struct Problem {
  int num_variables = 0;
  std::vector<Level> levels;

  int num_levels() const { return static_cast<int>(levels.size()); }

  // Throws std::invalid_argument naming the level, row and field for: mismatched sizes,
  // lower > upper, NaN anywhere, infinite matrix coefficients, a bound index out of range.
  void validate() const;
};

// Per-row state in an active set.
enum class ActiveState : std::uint8_t {
  kInactive = 0,
  kLower = 1,     // held at its lower side
  kUpper = 2,     // held at its upper side
  kEquality = 3,  // l == u
};

// One level's active set: one state per general row, one per simple-bound row.
struct LevelActiveSet {
  std::vector<ActiveState> general;
  std::vector<ActiveState> bounds;
};

using ActiveSet = std::vector<LevelActiveSet>;

const char* to_string(ActiveState state);

}  // namespace poise::hls
