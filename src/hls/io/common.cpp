#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "detail.hpp"

namespace poise::hls::io {

namespace {

// Distance from `value` to the interval [lower, upper].
double interval_distance(double value, double lower, double upper) {
  if (value < lower)
    return lower - value;
  if (value > upper)
    return value - upper;
  return 0.0;
}

}  // namespace

const char* to_string(Format format) {
  switch (format) {
    case Format::kJson:
      return "json";
    case Format::kLexls:
      return "lexls";
  }
  return "unknown";
}

Format parse_format(const std::string& name) {
  if (name == "json")
    return Format::kJson;
  if (name == "lexls")
    return Format::kLexls;
  throw std::invalid_argument("unknown problem file format '" + name +
                              "' (expected json or lexls)");
}

Format format_from_path(const std::string& path) {
  const auto ends_with = [&](const std::string& suffix) {
    return path.size() >= suffix.size() &&
           path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends_with(".json"))
    return Format::kJson;
  if (ends_with(".dat"))
    return Format::kLexls;
  throw std::invalid_argument(path +
                              ": cannot tell the format from the suffix (expected .json or "
                              ".dat, or give the format explicitly)");
}

ProblemFile read_problem_file(const std::string& path, std::optional<Format> format) {
  const Format chosen = format ? *format : format_from_path(path);
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open for reading");
  return chosen == Format::kJson ? read_json(in, path) : read_lexls(in, path);
}

void write_problem_file(const std::string& path, const ProblemFile& file,
                        std::optional<Format> format) {
  const Format chosen = format ? *format : format_from_path(path);
  std::ofstream out(path);
  if (!out)
    throw std::runtime_error(path + ": cannot open for writing");
  if (chosen == Format::kJson) {
    write_json(out, file);
  } else {
    write_lexls(out, file);
  }
  out.flush();
  if (!out)
    throw std::runtime_error(path + ": write failed");
}

Eigen::VectorXd level_violations(const Problem& problem, const Eigen::VectorXd& x) {
  if (x.size() != problem.num_variables) {
    throw std::invalid_argument("level_violations: x has " + std::to_string(x.size()) +
                                " entries, expected " + std::to_string(problem.num_variables));
  }
  Eigen::VectorXd violation(problem.num_levels());
  for (int k = 0; k < problem.num_levels(); ++k) {
    const Level& level = problem.levels[k];
    double squared = 0.0;
    for (int i = 0; i < level.rows(); ++i) {
      const double d = interval_distance(level.A.row(i).dot(x), level.lower[i], level.upper[i]);
      squared += d * d;
    }
    for (int i = 0; i < level.bounds.size(); ++i) {
      const double d =
          interval_distance(x[level.bounds.index[i]], level.bounds.lower[i], level.bounds.upper[i]);
      squared += d * d;
    }
    violation[k] = std::sqrt(squared);
  }
  return violation;
}

bool active_set_fits(const Problem& problem, const ActiveSet& active) {
  if (static_cast<int>(active.size()) != problem.num_levels())
    return false;
  for (int k = 0; k < problem.num_levels(); ++k) {
    if (static_cast<int>(active[k].general.size()) != problem.levels[k].rows())
      return false;
    if (static_cast<int>(active[k].bounds.size()) != problem.levels[k].bounds.size())
      return false;
  }
  return true;
}

namespace detail {

std::string format_number(double value) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument("format_number: non-finite value");
  }
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

void validate_file(const ProblemFile& file, const std::string& source) {
  try {
    file.problem.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  const int n = file.problem.num_variables;
  const auto check_vector = [&](const std::optional<Eigen::VectorXd>& v, const char* name) {
    if (!v)
      return;
    if (v->size() != n) {
      throw std::invalid_argument(source + ": " + name + ": expected " + std::to_string(n) +
                                  " numbers, got " + std::to_string(v->size()));
    }
    if (!v->allFinite()) {
      throw std::invalid_argument(source + ": " + name + ": expected finite numbers");
    }
  };
  check_vector(file.solution_guess, "solution_guess");
  check_vector(file.solution, "solution");
  if (file.active_set && !active_set_fits(file.problem, *file.active_set)) {
    throw std::invalid_argument(source +
                                ": active_set: expected one state per general row and per bound "
                                "row of every level");
  }
}

}  // namespace detail

}  // namespace poise::hls::io
