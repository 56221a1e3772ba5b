// Problem sizing, validation and names of the active-set states.
#include "poise/hls/problem.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace poise::hls {
namespace {

[[noreturn]] void fail(int level, const char* kind, int row, const std::string& what) {
  std::ostringstream message;
  message << "hls::Problem: level " << level;
  if (row >= 0) {
    message << ", " << kind << " row " << row;
  }
  message << ": " << what;
  throw std::invalid_argument(message.str());
}

// Checks one (lower, upper) pair: no NaN, lower <= upper.
void check_sides(int level, const char* kind, int row, double lower, double upper) {
  if (std::isnan(lower)) {
    fail(level, kind, row, "field 'lower' is NaN, expected a number or -inf");
  }
  if (std::isnan(upper)) {
    fail(level, kind, row, "field 'upper' is NaN, expected a number or +inf");
  }
  if (lower > upper) {
    std::ostringstream what;
    what << "field 'lower' (" << lower << ") > field 'upper' (" << upper
         << "), expected lower <= upper";
    fail(level, kind, row, what.str());
  }
  if (lower == kInfinity) {
    fail(level, kind, row, "field 'lower' is +inf, expected a finite number or -inf");
  }
  if (upper == -kInfinity) {
    fail(level, kind, row, "field 'upper' is -inf, expected a finite number or +inf");
  }
}

}  // namespace

void SimpleBounds::resize(int count) {
  index.setZero(count);
  lower.setConstant(count, -kInfinity);
  upper.setConstant(count, kInfinity);
}

void Level::resize(int general, int num_variables, int bound_rows) {
  A.setZero(general, num_variables);
  lower.setConstant(general, -kInfinity);
  upper.setConstant(general, kInfinity);
  bounds.resize(bound_rows);
}

void Problem::validate() const {
  if (num_variables < 0) {
    throw std::invalid_argument("hls::Problem: field 'num_variables' is " +
                                std::to_string(num_variables) + ", expected >= 0");
  }
  for (int k = 0; k < num_levels(); ++k) {
    const Level& level = levels[static_cast<std::size_t>(k)];
    const int rows = level.rows();
    if (rows > 0 && level.A.cols() != num_variables) {
      fail(k, "general", -1,
           "field 'A' has " + std::to_string(level.A.cols()) +
               " columns, expected num_variables = " + std::to_string(num_variables));
    }
    if (level.lower.size() != rows) {
      fail(k, "general", -1,
           "field 'lower' has size " + std::to_string(level.lower.size()) +
               ", expected A.rows() = " + std::to_string(rows));
    }
    if (level.upper.size() != rows) {
      fail(k, "general", -1,
           "field 'upper' has size " + std::to_string(level.upper.size()) +
               ", expected A.rows() = " + std::to_string(rows));
    }
    if (!std::isfinite(level.damping) || level.damping < 0.0) {
      fail(k, "general", -1, "field 'damping' is not a finite number >= 0");
    }
    const bool all_finite = level.A.allFinite();  // one vectorized pass; the loop names the entry
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < level.A.cols() && !all_finite; ++j) {
        if (!std::isfinite(level.A(i, j))) {
          fail(
              k, "general", i,
              "field 'A' column " + std::to_string(j) + " is not finite, expected a finite number");
        }
      }
      check_sides(k, "general", i, level.lower[i], level.upper[i]);
    }
    const SimpleBounds& bounds = level.bounds;
    const int count = bounds.size();
    if (bounds.lower.size() != count || bounds.upper.size() != count) {
      fail(k, "bound", -1,
           "fields 'bounds.lower'/'bounds.upper' have sizes " +
               std::to_string(bounds.lower.size()) + "/" + std::to_string(bounds.upper.size()) +
               ", expected bounds.index.size() = " + std::to_string(count));
    }
    for (int i = 0; i < count; ++i) {
      const int j = bounds.index[i];
      if (j < 0 || j >= num_variables) {
        fail(k, "bound", i,
             "field 'bounds.index' is " + std::to_string(j) + ", expected 0 <= index < " +
                 std::to_string(num_variables));
      }
      check_sides(k, "bound", i, bounds.lower[i], bounds.upper[i]);
    }
  }
}

const char* to_string(ActiveState state) {
  switch (state) {
    case ActiveState::kInactive:
      return "inactive";
    case ActiveState::kLower:
      return "lower";
    case ActiveState::kUpper:
      return "upper";
    case ActiveState::kEquality:
      return "equality";
  }
  return "unknown";
}

}  // namespace poise::hls
