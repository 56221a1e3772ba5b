// The JSON problem format: see docs/hls-files.md.
#include <nlohmann/json.hpp>

#include <cmath>
#include <initializer_list>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "detail.hpp"

namespace poise::hls::io {

namespace {

using nlohmann::json;

constexpr const char* kStateNames[] = {"inactive", "lower", "upper", "equality"};

std::string short_dump(const json& value) {
  std::string text = value.dump();
  constexpr std::size_t kMaxChars = 40;
  if (text.size() > kMaxChars)
    text = text.substr(0, kMaxChars) + "...";
  return text;
}

// Reads one JSON document; every error names the source and the field path.
class JsonReader {
 public:
  explicit JsonReader(std::string source) : source_(std::move(source)) {}

  ProblemFile read(const json& root) {
    expect_object(root, "(top level)");
    check_keys(root, "(top level)",
               {"description", "variables", "levels", "solution_guess", "solution", "active_set"});
    ProblemFile file;
    if (root.contains("description")) {
      if (!root["description"].is_string()) {
        fail("description", "expected a string, got " + short_dump(root["description"]));
      }
      file.description = root["description"].get<std::string>();
    }
    Problem& problem = file.problem;
    problem.num_variables = read_count(require(root, "variables", ""), "variables");
    const json& levels = require(root, "levels", "");
    expect_array(levels, "levels");
    problem.levels.resize(levels.size());
    for (std::size_t k = 0; k < levels.size(); ++k) {
      read_level(levels[k], "levels[" + std::to_string(k) + "]", problem.num_variables,
                 problem.levels[k]);
    }
    if (root.contains("solution_guess")) {
      file.solution_guess =
          read_finite_vector(root["solution_guess"], "solution_guess", problem.num_variables);
    }
    if (root.contains("solution")) {
      file.solution = read_finite_vector(root["solution"], "solution", problem.num_variables);
    }
    if (root.contains("active_set")) {
      file.active_set = read_active_set(root["active_set"], problem);
    }
    return file;
  }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw std::invalid_argument(source_ + ": " + path + ": " + message);
  }

  void expect_object(const json& value, const std::string& path) const {
    if (!value.is_object())
      fail(path, "expected an object, got " + short_dump(value));
  }
  void expect_array(const json& value, const std::string& path) const {
    if (!value.is_array())
      fail(path, "expected an array, got " + short_dump(value));
  }

  const json& require(const json& object, const char* key, const std::string& parent) const {
    if (!object.contains(key)) {
      fail(parent.empty() ? key : parent + "." + key, "missing (required)");
    }
    return object[key];
  }

  void check_keys(const json& object, const std::string& path,
                  std::initializer_list<const char*> allowed) const {
    for (auto it = object.begin(); it != object.end(); ++it) {
      bool known = false;
      std::string expected;
      for (const char* key : allowed) {
        known = known || it.key() == key;
        expected += expected.empty() ? key : std::string(", ") + key;
      }
      if (!known) {
        fail(path == "(top level)" ? it.key() : path + "." + it.key(),
             "unknown field (expected one of: " + expected + ")");
      }
    }
  }

  int read_count(const json& value, const std::string& path) const {
    if (!value.is_number_integer() || value.get<long long>() < 0 ||
        value.get<long long>() > 1'000'000'000) {
      fail(path, "expected a non-negative integer, got " + short_dump(value));
    }
    return static_cast<int>(value.get<long long>());
  }

  double read_number(const json& value, const std::string& path) const {
    if (!value.is_number())
      fail(path, "expected a number, got " + short_dump(value));
    return value.get<double>();
  }

  // A side of an interval: a number, or null for "unbounded" (returned as `if_null`).
  double read_side(const json& value, const std::string& path, double if_null) const {
    if (value.is_null())
      return if_null;
    if (!value.is_number())
      fail(path, "expected a number or null, got " + short_dump(value));
    return value.get<double>();
  }

  void expect_size(const json& array, const std::string& path, std::size_t expected,
                   const std::string& what) const {
    expect_array(array, path);
    if (array.size() != expected) {
      fail(path, "expected " + std::to_string(expected) + " " + what + ", got " +
                     std::to_string(array.size()));
    }
  }

  Eigen::VectorXd read_sides(const json& array, const std::string& path, std::size_t expected,
                             double if_null, const std::string& what) const {
    expect_size(array, path, expected, what);
    Eigen::VectorXd sides(static_cast<Eigen::Index>(expected));
    for (std::size_t i = 0; i < expected; ++i) {
      sides[static_cast<Eigen::Index>(i)] =
          read_side(array[i], path + "[" + std::to_string(i) + "]", if_null);
    }
    return sides;
  }

  Eigen::VectorXd read_finite_vector(const json& array, const std::string& path,
                                     int expected) const {
    expect_size(array, path, static_cast<std::size_t>(expected), "numbers");
    Eigen::VectorXd values(expected);
    for (int i = 0; i < expected; ++i) {
      values[i] = read_number(array[i], path + "[" + std::to_string(i) + "]");
    }
    return values;
  }

  void read_level(const json& value, const std::string& path, int num_variables,
                  Level& level) const {
    expect_object(value, path);
    check_keys(value, path, {"A", "lower", "upper", "bounds", "damping"});
    const int general_fields = static_cast<int>(value.contains("A")) +
                               static_cast<int>(value.contains("lower")) +
                               static_cast<int>(value.contains("upper"));
    if (general_fields != 0 && general_fields != 3) {
      fail(path, "\"A\", \"lower\" and \"upper\" go together: give all three or none");
    }
    level.A.resize(0, num_variables);
    level.lower.resize(0);
    level.upper.resize(0);
    if (general_fields == 3) {
      const json& rows = value["A"];
      expect_array(rows, path + ".A");
      // Sizes first: the matrix is allocated only for numbers that are really in the file
      // ("variables": 1e9 with one empty row would otherwise ask for 8 GB).
      for (std::size_t i = 0; i < rows.size(); ++i) {
        expect_size(rows[i], path + ".A[" + std::to_string(i) + "]",
                    static_cast<std::size_t>(num_variables), "numbers");
      }
      level.A.resize(static_cast<Eigen::Index>(rows.size()), num_variables);
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const std::string row_path = path + ".A[" + std::to_string(i) + "]";
        for (int j = 0; j < num_variables; ++j) {
          level.A(static_cast<Eigen::Index>(i), j) =
              read_number(rows[i][j], row_path + "[" + std::to_string(j) + "]");
        }
      }
      const std::string per_row = "entries (one per row of A)";
      level.lower = read_sides(value["lower"], path + ".lower", rows.size(), -kInfinity, per_row);
      level.upper = read_sides(value["upper"], path + ".upper", rows.size(), kInfinity, per_row);
    }
    if (value.contains("bounds"))
      read_bounds(value["bounds"], path + ".bounds", num_variables, level.bounds);
    if (value.contains("damping")) {
      level.damping = read_number(value["damping"], path + ".damping");
      if (!(level.damping >= 0.0))
        fail(path + ".damping", "expected a number >= 0");
    }
  }

  void read_bounds(const json& value, const std::string& path, int num_variables,
                   SimpleBounds& bounds) const {
    expect_object(value, path);
    check_keys(value, path, {"index", "lower", "upper"});
    const json& index = require(value, "index", path);
    expect_array(index, path + ".index");
    const std::size_t count = index.size();
    bounds.index.resize(static_cast<Eigen::Index>(count));
    for (std::size_t i = 0; i < count; ++i) {
      const std::string item = path + ".index[" + std::to_string(i) + "]";
      if (!index[i].is_number_integer() || index[i].get<long long>() < 0 ||
          index[i].get<long long>() >= num_variables) {
        fail(item, "expected a variable index in 0.." + std::to_string(num_variables - 1) +
                       ", got " + short_dump(index[i]));
      }
      bounds.index[static_cast<Eigen::Index>(i)] = static_cast<int>(index[i].get<long long>());
    }
    const std::string per_index = "entries (one per index)";
    bounds.lower =
        read_sides(require(value, "lower", path), path + ".lower", count, -kInfinity, per_index);
    bounds.upper =
        read_sides(require(value, "upper", path), path + ".upper", count, kInfinity, per_index);
  }

  ActiveState read_state(const json& value, const std::string& path) const {
    if (value.is_string()) {
      const std::string name = value.get<std::string>();
      for (int s = 0; s < 4; ++s) {
        if (name == kStateNames[s])
          return static_cast<ActiveState>(s);
      }
    }
    fail(path,
         "expected \"inactive\", \"lower\", \"upper\" or \"equality\", got " + short_dump(value));
  }

  ActiveSet read_active_set(const json& value, const Problem& problem) const {
    const std::string path = "active_set";
    expect_size(value, path, problem.levels.size(), "entries (one per level)");
    ActiveSet active(problem.levels.size());
    for (std::size_t k = 0; k < problem.levels.size(); ++k) {
      const std::string level_path = path + "[" + std::to_string(k) + "]";
      const json& entry = value[k];
      expect_object(entry, level_path);
      check_keys(entry, level_path, {"general", "bounds"});
      const auto read_states = [&](const char* key, int expected,
                                   std::vector<ActiveState>& states) {
        const std::string states_path = level_path + "." + key;
        if (!entry.contains(key)) {
          if (expected == 0)
            return;
          fail(states_path, "missing (the level has " + std::to_string(expected) + " rows)");
        }
        expect_size(entry[key], states_path, static_cast<std::size_t>(expected), "states");
        states.resize(static_cast<std::size_t>(expected));
        for (int i = 0; i < expected; ++i) {
          states[static_cast<std::size_t>(i)] =
              read_state(entry[key][i], states_path + "[" + std::to_string(i) + "]");
        }
      };
      read_states("general", problem.levels[k].rows(), active[k].general);
      read_states("bounds", problem.levels[k].bounds.size(), active[k].bounds);
    }
    return active;
  }

  std::string source_;
};

// Writing: hand-formatted so that a matrix shows one row per line.
std::string side_text(double value, double unbounded, const std::string& path) {
  if (value == unbounded)
    return "null";
  if (std::isinf(value)) {
    throw std::invalid_argument(path + ": " + (value > 0 ? "+" : "-") +
                                "infinity on this side cannot be written (null means " +
                                (unbounded > 0 ? "+" : "-") + "infinity here)");
  }
  return detail::format_number(value);
}

template <typename Vector, typename ToText>
std::string list_text(const Vector& values, ToText to_text) {
  std::string text = "[";
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(values.size()); ++i) {
    if (i > 0)
      text += ", ";
    text += to_text(i);
  }
  return text + "]";
}

std::string numbers_text(const Eigen::VectorXd& values) {
  return list_text(values, [&](Eigen::Index i) { return detail::format_number(values[i]); });
}

std::string sides_text(const Eigen::VectorXd& values, double unbounded, const std::string& path) {
  return list_text(values, [&](Eigen::Index i) {
    return side_text(values[i], unbounded, path + "[" + std::to_string(i) + "]");
  });
}

std::string states_text(const std::vector<ActiveState>& states) {
  return list_text(states, [&](Eigen::Index i) {
    return std::string("\"") + kStateNames[static_cast<int>(states[static_cast<std::size_t>(i)])] +
           "\"";
  });
}

void write_level(std::ostream& out, const Level& level, const std::string& path) {
  std::vector<std::string> fields;
  if (level.rows() > 0) {
    std::string a = "\"A\": [\n";
    for (int i = 0; i < level.rows(); ++i) {
      a += "        " + numbers_text(level.A.row(i).transpose()) +
           (i + 1 < level.rows() ? ",\n" : "\n");
    }
    a += "      ]";
    fields.push_back(a);
    fields.push_back("\"lower\": " + sides_text(level.lower, -kInfinity, path + ".lower"));
    fields.push_back("\"upper\": " + sides_text(level.upper, kInfinity, path + ".upper"));
  }
  if (level.bounds.size() > 0) {
    const SimpleBounds& b = level.bounds;
    fields.push_back(
        "\"bounds\": {\"index\": " +
        list_text(b.index, [&](Eigen::Index i) { return std::to_string(b.index[i]); }) +
        ", \"lower\": " + sides_text(b.lower, -kInfinity, path + ".bounds.lower") +
        ", \"upper\": " + sides_text(b.upper, kInfinity, path + ".bounds.upper") + "}");
  }
  if (level.damping != 0.0) {
    fields.push_back("\"damping\": " + detail::format_number(level.damping));
  }
  out << "    {";
  for (std::size_t f = 0; f < fields.size(); ++f) {
    out << (f == 0 ? "\n      " : ",\n      ") << fields[f];
  }
  out << (fields.empty() ? "}" : "\n    }");
}

}  // namespace

ProblemFile read_json(std::istream& in, const std::string& source) {
  json root;
  try {
    root = json::parse(in);
  } catch (const json::exception& e) {
    throw std::invalid_argument(source + ": not valid JSON: " + e.what());
  }
  ProblemFile file = JsonReader(source).read(root);
  detail::validate_file(file, source);
  return file;
}

void write_json(std::ostream& out, const ProblemFile& file) {
  detail::validate_file(file, "write_json");
  const Problem& problem = file.problem;
  out << "{\n";
  if (!file.description.empty()) {
    out << "  \"description\": " << nlohmann::json(file.description).dump() << ",\n";
  }
  out << "  \"variables\": " << problem.num_variables << ",\n  \"levels\": [";
  for (int k = 0; k < problem.num_levels(); ++k) {
    out << (k == 0 ? "\n" : ",\n");
    write_level(out, problem.levels[k], "levels[" + std::to_string(k) + "]");
  }
  out << (problem.num_levels() > 0 ? "\n  ]" : "]");
  if (file.active_set) {
    out << ",\n  \"active_set\": [";
    for (std::size_t k = 0; k < file.active_set->size(); ++k) {
      const LevelActiveSet& level = (*file.active_set)[k];
      out << (k == 0 ? "\n" : ",\n") << "    {\"general\": " << states_text(level.general)
          << ", \"bounds\": " << states_text(level.bounds) << "}";
    }
    out << "\n  ]";
  }
  if (file.solution_guess)
    out << ",\n  \"solution_guess\": " << numbers_text(*file.solution_guess);
  if (file.solution)
    out << ",\n  \"solution\": " << numbers_text(*file.solution);
  out << "\n}\n";
}

}  // namespace poise::hls::io
