// Reading YAML values with errors that say where and what was wrong: every error of a Reader
// reads "<origin>:<line>: <field>: <message>", most of them
// "<origin>:<line>: <field>: expected <what>, got <value>". One module below the robot
// description reader (robot.yaml) and the scenario reader, which are siblings and so cannot
// share code with each other (docs/architecture.md).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <vector>

namespace poise::yaml {

enum class Range { kAny, kPositive, kNonNegative };

// Reads the values of one file (`origin` names it in every error). The errors are
// std::invalid_argument.
class Reader {
 public:
  explicit Reader(std::string origin);

  [[noreturn]] void fail(const YAML::Node& at, const std::string& field,
                         const std::string& message) const;

  // "<origin>:<line>: <field>", the prefix of this node's errors (for checks made later, e.g.
  // body names against the model).
  std::string where(const YAML::Node& at, const std::string& field) const;

  // "expected <what>, got <describe(at)>".
  [[noreturn]] void expected(const YAML::Node& at, const std::string& field,
                             const std::string& what) const;

  // The value as an error shows it: 'text', a list of N item(s), a map, an empty value, nothing.
  static std::string describe(const YAML::Node& node);

  // No map anywhere in the document gives a key twice. yaml-cpp keeps the first and drops the
  // second without a word, so a second `controller:` line was silently ignored; the error names
  // the second one's line and field and the first one's line.
  void require_unique_keys(const YAML::Node& root) const;

  // Every key of the map must be one of `valid`.
  void check_keys(const YAML::Node& map, const std::string& field,
                  const std::vector<std::string>& valid) const;

  // A finite number in `range`; `noun` follows the range in the error: "number", "number of s"
  // or "number, m" gives "expected a positive number, m".
  double number(const YAML::Node& node, const std::string& field, Range range,
                const std::string& noun) const;
  // An integer in `range`, at most 10^6 in size.
  int integer(const YAML::Node& node, const std::string& field, Range range) const;
  // A seed: a decimal integer 0 .. 2^64 - 1.
  std::uint64_t seed(const YAML::Node& node, const std::string& field) const;
  bool boolean(const YAML::Node& node, const std::string& field) const;
  // Any scalar, the empty one included.
  std::string text(const YAML::Node& node, const std::string& field) const;

  // "parent.key", or "key" at the top level.
  static std::string join_field(const std::string& parent, const std::string& key);
  // "a, b, c".
  static std::string join(const std::vector<std::string>& names);

 private:
  std::string origin_;
};

}  // namespace poise::yaml
