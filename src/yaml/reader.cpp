#include "poise/yaml/reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace poise::yaml {

namespace {

std::string range_text(Range range) {
  switch (range) {
    case Range::kPositive:
      return "a positive ";
    case Range::kNonNegative:
      return "a non-negative ";
    default:
      return "a ";
  }
}

}  // namespace

Reader::Reader(std::string origin) : origin_(std::move(origin)) {}

void Reader::fail(const YAML::Node& at, const std::string& field,
                  const std::string& message) const {
  throw std::invalid_argument(where(at, field.empty() ? "(top level)" : field) + ": " + message);
}

std::string Reader::where(const YAML::Node& at, const std::string& field) const {
  std::ostringstream out;
  out << origin_;
  const YAML::Mark mark = at.IsDefined() ? at.Mark() : YAML::Mark::null_mark();
  if (mark.line >= 0)
    out << ":" << mark.line + 1;
  out << ": " << field;
  return out.str();
}

void Reader::expected(const YAML::Node& at, const std::string& field,
                      const std::string& what) const {
  fail(at, field, "expected " + what + ", got " + describe(at));
}

std::string Reader::describe(const YAML::Node& node) {
  if (!node.IsDefined())
    return "nothing";
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "an empty value";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size()) + " item(s)";
    case YAML::NodeType::Map:
      return "a map";
    default:
      return "an undefined value";
  }
}

namespace {

void unique_keys_below(const Reader& r, const YAML::Node& node, const std::string& field) {
  if (node.IsSequence()) {
    std::size_t i = 0;
    for (const YAML::Node& item : node)
      unique_keys_below(r, item, field + "[" + std::to_string(i++) + "]");
    return;
  }
  if (!node.IsMap())
    return;
  std::vector<std::pair<std::string, int>> seen;  // key, line
  for (const auto& entry : node) {
    if (!entry.first.IsScalar())
      continue;
    const std::string& name = entry.first.Scalar();
    for (const auto& [other, line] : seen) {
      if (other == name) {
        r.fail(entry.first, Reader::join_field(field, name),
               "key '" + name + "' given twice" +
                   (line >= 0 ? " (first at line " + std::to_string(line + 1) + ")" : "") +
                   "; a map's keys must be unique: merge the two into one");
      }
    }
    seen.emplace_back(name, entry.first.Mark().line);
  }
  for (const auto& entry : node) {
    unique_keys_below(
        r, entry.second,
        Reader::join_field(field, entry.first.IsScalar() ? entry.first.Scalar() : "?"));
  }
}

}  // namespace

void Reader::require_unique_keys(const YAML::Node& root) const {
  unique_keys_below(*this, root, "");
}

void Reader::check_keys(const YAML::Node& map, const std::string& field,
                        const std::vector<std::string>& valid) const {
  if (!map.IsMap())
    expected(map, field, "a map with keys " + join(valid));
  for (const auto& entry : map) {
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : "?";
    if (std::find(valid.begin(), valid.end(), key) == valid.end()) {
      fail(entry.first, join_field(field, key),
           "unknown key '" + key + "'; valid keys: " + join(valid));
    }
  }
}

double Reader::number(const YAML::Node& node, const std::string& field, Range range,
                      const std::string& noun) const {
  const std::string what = range_text(range) + noun;
  if (!node.IsScalar())
    expected(node, field, what);
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value))
    expected(node, field, what);
  if ((range == Range::kPositive && !(value > 0.0)) ||
      (range == Range::kNonNegative && !(value >= 0.0))) {
    expected(node, field, what);
  }
  return value;
}

int Reader::integer(const YAML::Node& node, const std::string& field, Range range) const {
  const std::string what = range_text(range) + "integer";
  if (!node.IsScalar())
    expected(node, field, what);
  long long value = 0;
  if (!YAML::convert<long long>::decode(node, value))
    expected(node, field, what);
  if (value > 1000000 || value < -1000000)
    expected(node, field, what + " of sane size");
  if ((range == Range::kPositive && value <= 0) || (range == Range::kNonNegative && value < 0))
    expected(node, field, what);
  return static_cast<int>(value);
}

std::uint64_t Reader::seed(const YAML::Node& node, const std::string& field) const {
  const std::string what = "a non-negative integer seed (at most 18446744073709551615)";
  if (!node.IsScalar())
    expected(node, field, what);
  const std::string& text = node.Scalar();
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty())
    expected(node, field, what);
  return value;
}

bool Reader::boolean(const YAML::Node& node, const std::string& field) const {
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value))
    expected(node, field, "true or false");
  return value;
}

std::string Reader::text(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar())
    expected(node, field, "a text");
  return node.Scalar();
}

std::string Reader::join_field(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string Reader::join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names)
    out += (out.empty() ? "" : ", ") + name;
  return out;
}

}  // namespace poise::yaml
