#include "poise/scenario/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <variant>

namespace poise::scenario {

namespace {

// ---------------------------------------------------------------------------------------------
// Names

struct SiteSpelling {
  SiteName site;
  const char* text;
};
constexpr SiteSpelling kSiteSpellings[] = {
    {SiteName::kLeftSole, "left_sole"},   {SiteName::kRightSole, "right_sole"},
    {SiteName::kRightHand, "right_hand"}, {SiteName::kLeftHand, "left_hand"},
    {SiteName::kTorso, "torso"},          {SiteName::kHead, "head"},
};

// ---------------------------------------------------------------------------------------------
// Controller keys: the one table of valid `controller:` keys, their types, ranges and meanings.

enum class Range { kAny, kPositive, kNonNegative };

using BoolField = std::optional<bool> ControllerOverrides::*;
using IntField = std::optional<int> ControllerOverrides::*;
using NumberField = std::optional<double> ControllerOverrides::*;
using GaitField = std::optional<GaitMode> ControllerOverrides::*;

struct ControllerKeySpec {
  const char* name;
  std::variant<BoolField, IntField, NumberField, GaitField> field;
  Range range;
  const char* meaning;
};

const std::vector<ControllerKeySpec>& controller_key_specs() {
  using C = ControllerOverrides;
  static const std::vector<ControllerKeySpec> specs = {
      {"capturability", &C::capturability, Range::kAny,
       "terminal capturability constraint (eq. 14, level 2) on/off"},
      {"gait", &C::gait, Range::kAny,
       "fixed (the paper's timeline, the default) or adaptive (step timing decided every tick, "
       "stepping on "
       "demand)"},
      {"turning", &C::turning, Range::kAny,
       "footsteps turn towards a far reaching target or at a walk_velocity task's yaw rate "
       "(off: every step parallel to its stance foot, the paper)"},
      {"preview_intervals", &C::preview_intervals, Range::kPositive,
       "number N of preview intervals"},
      {"preview_interval", &C::preview_interval, Range::kPositive,
       "duration T of one preview interval, s"},
      {"step_duration", &C::step_duration, Range::kPositive,
       "one step: single support + transitional double support, s"},
      {"tds_duration", &C::tds_duration, Range::kNonNegative,
       "transitional double support at the end of each step, s"},
      {"initial_double_support", &C::initial_double_support, Range::kNonNegative,
       "double support before the first step, s"},
      {"step_height", &C::step_height, Range::kPositive, "swing foot apex height, m"},
      {"step_length", &C::step_length, Range::kPositive,
       "longest forward step in the stance foot's frame, m (the recovery reach grows to "
       "contain it)"},
      {"max_step_turn", &C::max_step_turn, Range::kNonNegative,
       "largest yaw of a step relative to its stance foot when turning, rad"},
      {"com_height", &C::com_height, Range::kPositive,
       "CoM height of the point-mass model and of the CoM height task, m"},
      {"hand_kp", &C::hand_kp, Range::kNonNegative,
       "hand position stiffness, 1/s^2 (damping critical)"},
      {"posture_kp", &C::posture_kp, Range::kNonNegative,
       "joint posture stiffness, 1/s^2 (damping critical)"},
      {"torso_kp", &C::torso_kp, Range::kNonNegative, "torso orientation stiffness, 1/s^2"},
      {"swing_kp", &C::swing_kp, Range::kNonNegative, "swing foot orientation stiffness, 1/s^2"},
      {"com_height_kp", &C::com_height_kp, Range::kNonNegative, "CoM height stiffness, 1/s^2"},
      {"hand_weight", &C::hand_weight, Range::kNonNegative, "weight of the hand objective"},
      {"posture_weight", &C::posture_weight, Range::kNonNegative,
       "weight of the joint posture objective"},
      {"swing_jerk_weight", &C::swing_jerk_weight, Range::kNonNegative,
       "weight of the swing foot jerk objective"},
      {"cop_centering_weight", &C::cop_centering_weight, Range::kNonNegative,
       "weight of the CoP centring objective"},
      {"cop_velocity_weight", &C::cop_velocity_weight, Range::kNonNegative,
       "weight of the CoP velocity objective"},
      {"max_iterations", &C::max_iterations, Range::kPositive,
       "solver cap on active-set changes per solve"},
      {"com_disturbance_gain", &C::com_disturbance_gain, Range::kNonNegative,
       "CoM disturbance observer gain, 1/s (0: off, the paper)"},
      {"com_disturbance_max_offset", &C::com_disturbance_max_offset, Range::kNonNegative,
       "largest CoM offset the disturbance estimate may explain, m"},
      {"joint_disturbance_gain", &C::joint_disturbance_gain, Range::kNonNegative,
       "joint disturbance observer gain, 1/s (0: off)"},
      {"velocity_filter", &C::velocity_filter, Range::kPositive,
       "gain in (0, 1] of the measured-velocity filter (1: unfiltered, the paper)"},
  };
  return specs;
}

// ---------------------------------------------------------------------------------------------
// Error reporting: "<origin>:<line>: <field>: expected <what>, got <value>"

class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& field,
                         const std::string& message) const {
    std::ostringstream out;
    out << origin_;
    const YAML::Mark mark = at.IsDefined() ? at.Mark() : YAML::Mark::null_mark();
    if (mark.line >= 0)
      out << ":" << mark.line + 1;
    out << ": " << (field.empty() ? std::string("(top level)") : field) << ": " << message;
    throw std::invalid_argument(out.str());
  }

  // "<origin>:<line>: <field>", the prefix of this node's errors (for checks made later, e.g.
  // body names against the model).
  std::string where(const YAML::Node& at, const std::string& field) const {
    std::ostringstream out;
    out << origin_;
    const YAML::Mark mark = at.IsDefined() ? at.Mark() : YAML::Mark::null_mark();
    if (mark.line >= 0)
      out << ":" << mark.line + 1;
    out << ": " << field;
    return out.str();
  }

  [[noreturn]] void expected(const YAML::Node& at, const std::string& field,
                             const std::string& what) const {
    fail(at, field, "expected " + what + ", got " + describe(at));
  }

  static std::string describe(const YAML::Node& node) {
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

  // Every key of the map must be one of `valid`.
  void check_keys(const YAML::Node& map, const std::string& field,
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

  double number(const YAML::Node& node, const std::string& field, Range range,
                const std::string& unit) const {
    const std::string what = range_text(range) + unit;
    if (!node.IsScalar())
      expected(node, field, what);
    double value = 0.0;
    if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
      expected(node, field, what);
    }
    if ((range == Range::kPositive && !(value > 0.0)) ||
        (range == Range::kNonNegative && !(value >= 0.0))) {
      expected(node, field, what);
    }
    return value;
  }

  int integer(const YAML::Node& node, const std::string& field, Range range) const {
    const std::string what = range_text(range) + "integer";
    if (!node.IsScalar())
      expected(node, field, what);
    long long value = 0;
    if (!YAML::convert<long long>::decode(node, value))
      expected(node, field, what);
    if (value > 1000000 || value < -1000000)
      expected(node, field, what + " of sane size");
    if ((range == Range::kPositive && value <= 0) || (range == Range::kNonNegative && value < 0)) {
      expected(node, field, what);
    }
    return static_cast<int>(value);
  }

  // A seed: a decimal integer 0 .. 2^64 - 1.
  std::uint64_t seed(const YAML::Node& node, const std::string& field) const {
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

  bool boolean(const YAML::Node& node, const std::string& field) const {
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
      expected(node, field, "true or false");
    }
    return value;
  }

  std::string text(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar())
      expected(node, field, "a text");
    return node.Scalar();
  }

  Eigen::Vector3d vector3(const YAML::Node& node, const std::string& field,
                          const std::string& unit) const {
    const std::string what = "a list of 3 numbers [x, y, z] in " + unit;
    if (!node.IsSequence() || node.size() != 3)
      expected(node, field, what);
    Eigen::Vector3d value;
    for (std::size_t i = 0; i < 3; ++i) {
      double component = 0.0;
      if (!node[i].IsScalar() || !YAML::convert<double>::decode(node[i], component) ||
          !std::isfinite(component)) {
        expected(node[i], field + "[" + std::to_string(i) + "]", "a number in " + unit);
      }
      value[static_cast<Eigen::Index>(i)] = component;
    }
    return value;
  }

  template <typename Parse>
  auto enumerated(const YAML::Node& node, const std::string& field, Parse parse) const {
    if (!node.IsScalar())
      expected(node, field, "one of the names listed in docs/scenarios.md");
    try {
      return parse(node.Scalar());
    } catch (const std::invalid_argument& e) {
      fail(node, field, e.what());
    }
  }

  static std::string join_field(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
  }

  static std::string join(const std::vector<std::string>& names) {
    std::string out;
    for (const auto& name : names)
      out += (out.empty() ? "" : ", ") + name;
    return out;
  }

 private:
  static std::string range_text(Range range) {
    switch (range) {
      case Range::kPositive:
        return "a positive ";
      case Range::kNonNegative:
        return "a non-negative ";
      default:
        return "a ";
    }
  }

  std::string origin_;
};

std::string number_unit(const char* unit) {
  return std::string("number") + unit;
}

// ---------------------------------------------------------------------------------------------
// Sections

HandTarget read_hand_target(const Reader& r, const YAML::Node& node) {
  const std::string field = "hand_target";
  r.check_keys(node, field, {"site", "waypoints"});
  HandTarget target;
  if (node["site"]) {
    target.site = r.enumerated(node["site"], field + ".site", parse_site_name);
    if (target.site != SiteName::kRightHand && target.site != SiteName::kLeftHand) {
      r.expected(node["site"], field + ".site", "right_hand or left_hand");
    }
  }
  const YAML::Node waypoints = node["waypoints"];
  if (!waypoints)
    r.fail(node, field + ".waypoints", "missing; expected a list of {t, position}");
  if (!waypoints.IsSequence() || waypoints.size() == 0) {
    r.expected(waypoints, field + ".waypoints", "a non-empty list of {t, position}");
  }
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const std::string item = field + ".waypoints[" + std::to_string(i) + "]";
    const YAML::Node w = waypoints[i];
    r.check_keys(w, item, {"t", "position"});
    if (!w["t"])
      r.fail(w, item + ".t", "missing; expected a time in s");
    if (!w["position"])
      r.fail(w, item + ".position", "missing; expected [x, y, z] in m");
    Waypoint waypoint;
    waypoint.t = r.number(w["t"], item + ".t", Range::kNonNegative, number_unit(" of s"));
    if (!target.waypoints.empty() && !(waypoint.t > target.waypoints.back().t)) {
      r.expected(w["t"], item + ".t",
                 "a time later than the previous waypoint's " +
                     std::to_string(target.waypoints.back().t) + " s");
    }
    waypoint.position_world = r.vector3(w["position"], item + ".position", "m (world frame)");
    target.waypoints.push_back(waypoint);
  }
  return target;
}

std::vector<Push> read_pushes(const Reader& r, const YAML::Node& node) {
  if (!node.IsSequence())
    r.expected(node, "pushes", "a list of {t, impulse, site}");
  std::vector<Push> pushes;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string item = "pushes[" + std::to_string(i) + "]";
    const YAML::Node p = node[i];
    r.check_keys(p, item, {"t", "impulse", "site"});
    if (!p["t"])
      r.fail(p, item + ".t", "missing; expected a time in s");
    if (!p["impulse"])
      r.fail(p, item + ".impulse", "missing; expected [x, y, z] in N*s");
    Push push;
    push.t = r.number(p["t"], item + ".t", Range::kNonNegative, number_unit(" of s"));
    push.impulse_world = r.vector3(p["impulse"], item + ".impulse", "N*s (world frame)");
    if (p["site"])
      push.site = r.enumerated(p["site"], item + ".site", parse_site_name);
    pushes.push_back(push);
  }
  std::stable_sort(pushes.begin(), pushes.end(),
                   [](const Push& a, const Push& b) { return a.t < b.t; });
  return pushes;
}

// A YAML value as JSON, with the line of every value by its path. Plain scalars follow YAML 1.2's
// core schema (true/false, null/~, integers, floats; anything else is text: "y" and "on" stay
// texts, so `axes: [x, y]` means what it says); quoted scalars are texts.
nlohmann::json to_json(const Reader& r, const YAML::Node& node, const std::string& path,
                       const std::string& field, std::map<std::string, int>& lines) {
  if (node.Mark().line >= 0)
    lines[path] = node.Mark().line + 1;
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return nullptr;
    case YAML::NodeType::Sequence: {
      nlohmann::json out = nlohmann::json::array();
      for (std::size_t i = 0; i < node.size(); ++i) {
        const std::string index = "[" + std::to_string(i) + "]";
        out.push_back(to_json(r, node[i], path + index, field + index, lines));
      }
      return out;
    }
    case YAML::NodeType::Map: {
      nlohmann::json out = nlohmann::json::object();
      for (const auto& entry : node) {
        if (!entry.first.IsScalar())
          r.expected(entry.first, field, "a map with text keys");
        const std::string key = entry.first.Scalar();
        if (out.contains(key))
          r.fail(entry.first, Reader::join_field(field, key), "given twice");
        out[key] = to_json(r, entry.second, Reader::join_field(path, key),
                           Reader::join_field(field, key), lines);
      }
      return out;
    }
    case YAML::NodeType::Scalar:
      break;
    default:
      r.expected(node, field, "a value");
  }
  const std::string& text = node.Scalar();
  if (node.Tag() == "!")  // quoted
    return text;
  if (text == "true")
    return true;
  if (text == "false")
    return false;
  if (text == "null" || text == "~")
    return nullptr;
  if (!text.empty()) {
    const char* begin = text.c_str();
    char* end = nullptr;
    errno = 0;
    const long long integer = std::strtoll(begin, &end, 10);
    if (*end == '\0' && errno == 0)
      return integer;
    errno = 0;
    const double number = std::strtod(begin, &end);
    if (*end == '\0' && errno == 0 && std::isfinite(number))
      return number;
  }
  return text;
}

const std::vector<std::string> kTaskKeys = {"type", "enabled", "level", "weight"};

// A task entry's map: the task keys, the rest as parameters. `in_hierarchy`: the level is the
// list's index and the name may be given as `name:`.
TaskEntry read_task_entry(const Reader& r, const YAML::Node& node, TaskEntry entry,
                          bool in_hierarchy) {
  entry.line = node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  if (node.IsNull())
    return entry;
  if (!node.IsMap()) {
    r.expected(node, entry.field,
               "a map of the task's keys (type, enabled, level, weight) and parameters");
  }
  for (const auto& item : node) {
    if (!item.first.IsScalar())
      r.expected(item.first, entry.field, "a map with text keys");
    const std::string key = item.first.Scalar();
    const std::string field = Reader::join_field(entry.field, key);
    const YAML::Node& value = item.second;
    if (value.Mark().line >= 0)
      entry.lines[key] = value.Mark().line + 1;
    if (key == "name" && in_hierarchy) {
      continue;  // read by the caller
    } else if (key == "type") {
      entry.type = r.text(value, field);
    } else if (key == "enabled") {
      entry.enabled = r.boolean(value, field);
    } else if (key == "level") {
      if (in_hierarchy) {
        r.fail(item.first, field,
               "not in a hierarchy list: a task's level is the place of its list");
      }
      entry.level = r.number(value, field, Range::kNonNegative, "number (the level)");
    } else if (key == "weight") {
      entry.weight = r.number(value, field, Range::kNonNegative, "number");
    } else {
      entry.params[key] = to_json(r, value, key, field, entry.lines);
    }
  }
  return entry;
}

// Task names (they name log columns and summary fields, and to_yaml writes them as flow keys,
// which YAML limits to 1024 characters): 1 to 64 printable ASCII characters.
void check_task_name(const Reader& r, const YAML::Node& at, const std::string& field,
                     const std::string& name) {
  const bool valid =
      !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
        return static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) < 0x7f;
      });
  if (!valid)
    r.expected(at, field, "a task name of 1 to 64 printable ASCII characters");
}

std::vector<TaskEntry> read_tasks(const Reader& r, const YAML::Node& node) {
  if (!node.IsMap())
    r.expected(node, "controller.tasks", "a map {task name: {type, level, weight, ...}}");
  std::vector<TaskEntry> tasks;
  for (const auto& item : node) {
    if (!item.first.IsScalar() || item.first.Scalar().empty())
      r.expected(item.first, "controller.tasks", "task names as keys");
    TaskEntry entry;
    entry.name = item.first.Scalar();
    check_task_name(r, item.first, "controller.tasks", entry.name);
    entry.field = "controller.tasks." + entry.name;
    for (const TaskEntry& other : tasks) {
      if (other.name == entry.name)
        r.fail(item.first, entry.field, "given twice");
    }
    tasks.push_back(read_task_entry(r, item.second, entry, false));
    if (tasks.back().line == 0 && item.first.Mark().line >= 0)
      tasks.back().line = item.first.Mark().line + 1;
  }
  return tasks;
}

std::vector<std::vector<TaskEntry>> read_hierarchy(const Reader& r, const YAML::Node& node) {
  const std::string what =
      "a list of levels, each a list of tasks (a name, or a map {name, type, weight, ...})";
  if (!node.IsSequence() || node.size() == 0)
    r.expected(node, "controller.hierarchy", what);
  std::vector<std::vector<TaskEntry>> levels;
  std::vector<std::string> names;
  for (std::size_t k = 0; k < node.size(); ++k) {
    const std::string level_field = "controller.hierarchy[" + std::to_string(k) + "]";
    const YAML::Node& level = node[k];
    if (!level.IsSequence() || level.size() == 0)
      r.expected(level, level_field, "a non-empty list of tasks");
    std::vector<TaskEntry> tasks;
    for (std::size_t i = 0; i < level.size(); ++i) {
      const YAML::Node& item = level[i];
      const std::string item_field = level_field + "[" + std::to_string(i) + "]";
      TaskEntry entry;
      if (item.IsScalar()) {
        entry.name = item.Scalar();
      } else if (item.IsMap()) {
        if (!item["name"])
          r.fail(item, item_field + ".name", "missing; expected the task's name");
        entry.name = r.text(item["name"], item_field + ".name");
      } else {
        r.expected(item, item_field, "a task name or a map {name, type, weight, ...}");
      }
      check_task_name(r, item, item_field, entry.name);
      if (std::find(names.begin(), names.end(), entry.name) != names.end())
        r.fail(item, level_field + "." + entry.name, "this task is already in the hierarchy");
      names.push_back(entry.name);
      entry.field = level_field + "." + entry.name;
      entry.level = static_cast<double>(k);
      tasks.push_back(item.IsMap() ? read_task_entry(r, item, entry, true) : entry);
      if (tasks.back().line == 0 && item.Mark().line >= 0)
        tasks.back().line = item.Mark().line + 1;
    }
    levels.push_back(std::move(tasks));
  }
  return levels;
}

ControllerOverrides read_controller(const Reader& r, const YAML::Node& node) {
  std::vector<std::string> valid;
  for (const auto& spec : controller_key_specs())
    valid.emplace_back(spec.name);
  valid.emplace_back("hierarchy");
  valid.emplace_back("tasks");
  r.check_keys(node, "controller", valid);
  ControllerOverrides overrides;
  if (node["hierarchy"])
    overrides.hierarchy = read_hierarchy(r, node["hierarchy"]);
  if (node["tasks"])
    overrides.tasks = read_tasks(r, node["tasks"]);
  for (const auto& spec : controller_key_specs()) {
    const YAML::Node value = node[spec.name];
    if (!value)
      continue;
    const std::string field = std::string("controller.") + spec.name;
    std::visit(
        [&](auto member) {
          using Member = decltype(member);
          if constexpr (std::is_same_v<Member, BoolField>) {
            overrides.*member = r.boolean(value, field);
          } else if constexpr (std::is_same_v<Member, IntField>) {
            overrides.*member = r.integer(value, field, spec.range);
          } else if constexpr (std::is_same_v<Member, GaitField>) {
            overrides.*member = r.enumerated(value, field, parse_gait_mode);
          } else {
            overrides.*member = r.number(value, field, spec.range, "number");
          }
        },
        spec.field);
  }
  return overrides;
}

// `simulation.model_errors`: mass (list), com_shift (list), friction, torque_limits.
ModelErrors read_model_errors(const Reader& r, const YAML::Node& node) {
  const std::string field = "simulation.model_errors";
  r.check_keys(node, field, {"mass", "com_shift", "friction", "torque_limits"});
  ModelErrors errors;
  if (const YAML::Node mass = node["mass"]) {
    if (!mass.IsSequence())
      r.expected(mass, field + ".mass", "a list of {body, scale} or {body, random: [min, max]}");
    for (std::size_t i = 0; i < mass.size(); ++i) {
      const std::string item = field + ".mass[" + std::to_string(i) + "]";
      const YAML::Node e = mass[i];
      r.check_keys(e, item, {"body", "scale", "random"});
      MassError error;
      if (e["body"]) {
        error.body = r.text(e["body"], item + ".body");
        if (error.body.empty())
          r.expected(e["body"], item + ".body", "a body name of the model or all");
      }
      error.origin = r.where(e["body"] ? e["body"] : e, item + ".body");
      if (e["scale"].IsDefined() == e["random"].IsDefined()) {
        r.fail(e, item, "expected exactly one of scale (a factor) or random ([min, max])");
      }
      if (e["scale"]) {
        error.scale = r.number(e["scale"], item + ".scale", Range::kPositive, "number (factor)");
      } else {
        const YAML::Node range = e["random"];
        const std::string what = "a list of 2 positive numbers [min, max], min <= max";
        if (!range.IsSequence() || range.size() != 2)
          r.expected(range, item + ".random", what);
        error.random = true;
        error.random_min = r.number(range[0], item + ".random[0]", Range::kPositive, "number");
        error.random_max = r.number(range[1], item + ".random[1]", Range::kPositive, "number");
        if (error.random_min > error.random_max)
          r.expected(range, item + ".random", what);
      }
      errors.mass.push_back(error);
    }
  }
  if (const YAML::Node shifts = node["com_shift"]) {
    if (!shifts.IsSequence())
      r.expected(shifts, field + ".com_shift", "a list of {body, offset}");
    for (std::size_t i = 0; i < shifts.size(); ++i) {
      const std::string item = field + ".com_shift[" + std::to_string(i) + "]";
      const YAML::Node e = shifts[i];
      r.check_keys(e, item, {"body", "offset"});
      if (!e["body"])
        r.fail(e, item + ".body", "missing; expected a body name of the model");
      if (!e["offset"])
        r.fail(e, item + ".offset", "missing; expected [x, y, z] in m (body frame)");
      ComShift shift;
      shift.body = r.text(e["body"], item + ".body");
      if (shift.body.empty())
        r.expected(e["body"], item + ".body", "a body name of the model");
      shift.origin = r.where(e["body"], item + ".body");
      shift.offset_body = r.vector3(e["offset"], item + ".offset", "m (body frame)");
      errors.com_shift.push_back(shift);
    }
  }
  if (const YAML::Node friction = node["friction"]) {
    errors.friction =
        r.number(friction, field + ".friction", Range::kPositive, "number (friction factor)");
    errors.friction_origin = r.where(friction, field + ".friction");
  }
  if (const YAML::Node torque = node["torque_limits"]) {
    errors.torque_limits = r.number(torque, field + ".torque_limits", Range::kPositive,
                                    "number (torque limit factor)");
    errors.torque_limits_origin = r.where(torque, field + ".torque_limits");
  }
  return errors;
}

SensorNoise read_sensor_noise(const Reader& r, const YAML::Node& node) {
  const std::string field = "simulation.sensor_noise";
  r.check_keys(node, field, {"q", "v", "base_position", "base_velocity"});
  SensorNoise noise;
  const auto sigma = [&](const char* key, double& value, const char* unit) {
    if (node[key])
      value = r.number(node[key], field + "." + key, Range::kNonNegative, unit);
  };
  sigma("q", noise.q, "number (standard deviation, rad)");
  sigma("v", noise.v, "number (standard deviation, rad/s)");
  sigma("base_position", noise.base_position, "number (standard deviation, m)");
  sigma("base_velocity", noise.base_velocity, "number (standard deviation, m/s)");
  return noise;
}

TorqueNoise read_torque_noise(const Reader& r, const YAML::Node& node) {
  const std::string field = "simulation.torque_noise";
  r.check_keys(node, field, {"absolute", "relative"});
  TorqueNoise noise;
  if (node["absolute"]) {
    noise.absolute = r.number(node["absolute"], field + ".absolute", Range::kNonNegative,
                              "number (standard deviation, N*m)");
  }
  if (node["relative"]) {
    noise.relative = r.number(node["relative"], field + ".relative", Range::kNonNegative,
                              "number (standard deviation, fraction of the torque)");
  }
  return noise;
}

constexpr int kMaxDelay = 1000;  // control ticks

// `simulation: physics | ideal`, or the map {mode, seed, model_errors, sensor_noise, delay,
// torque_noise}. Either form replaces the whole simulation setting (also a base file's).
void read_simulation(const Reader& r, const YAML::Node& node, Scenario& scenario) {
  scenario.simulation = SimulationMode::kPhysics;
  scenario.imperfections = Imperfections{};
  if (node.IsScalar()) {
    scenario.simulation = r.enumerated(node, "simulation", parse_simulation_mode);
    return;
  }
  if (!node.IsMap()) {
    r.expected(node, "simulation",
               "physics, ideal or a map with keys " + Reader::join(simulation_keys()));
  }
  r.check_keys(node, "simulation", simulation_keys());
  Imperfections& im = scenario.imperfections;
  if (node["mode"])
    scenario.simulation = r.enumerated(node["mode"], "simulation.mode", parse_simulation_mode);
  if (node["seed"])
    im.seed = r.seed(node["seed"], "simulation.seed");
  if (node["model_errors"])
    im.model_errors = read_model_errors(r, node["model_errors"]);
  if (node["sensor_noise"])
    im.sensor_noise = read_sensor_noise(r, node["sensor_noise"]);
  if (node["delay"]) {
    im.delay = r.integer(node["delay"], "simulation.delay", Range::kNonNegative);
    if (im.delay > kMaxDelay) {
      r.expected(node["delay"], "simulation.delay",
                 "a number of control ticks in 0.." + std::to_string(kMaxDelay));
    }
  }
  if (node["torque_noise"])
    im.torque_noise = read_torque_noise(r, node["torque_noise"]);
}

std::filesystem::path resolve(const std::filesystem::path& base_dir, const std::string& text) {
  const std::filesystem::path path(text);
  if (path.is_absolute() || base_dir.empty())
    return path.lexically_normal();
  return (base_dir / path).lexically_normal();
}

}  // namespace

// -----------------------------------------------------------------------------------------------

const char* to_string(SimulationMode mode) {
  return mode == SimulationMode::kPhysics ? "physics" : "ideal";
}

const char* to_string(SiteName site) {
  for (const auto& s : kSiteSpellings) {
    if (s.site == site)
      return s.text;
  }
  return "?";
}

const char* to_string(GaitMode mode) {
  return mode == GaitMode::kFixed ? "fixed" : "adaptive";
}

GaitMode parse_gait_mode(std::string_view text) {
  if (text == "fixed")
    return GaitMode::kFixed;
  if (text == "adaptive")
    return GaitMode::kAdaptive;
  throw std::invalid_argument("expected fixed or adaptive, got '" + std::string(text) + "'");
}

SimulationMode parse_simulation_mode(std::string_view text) {
  if (text == "physics")
    return SimulationMode::kPhysics;
  if (text == "ideal")
    return SimulationMode::kIdeal;
  throw std::invalid_argument("expected physics or ideal, got '" + std::string(text) + "'");
}

SiteName parse_site_name(std::string_view text) {
  std::string valid;
  for (const auto& s : kSiteSpellings) {
    if (text == s.text)
      return s.site;
    valid += (valid.empty() ? "" : ", ") + std::string(s.text);
  }
  throw std::invalid_argument("expected one of " + valid + ", got '" + std::string(text) + "'");
}

int HandTarget::active_index(double t) const {
  int index = -1;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (waypoints[i].t <= t)
      index = static_cast<int>(i);
  }
  return index;
}

bool ModelErrors::empty() const {
  return mass.empty() && com_shift.empty() && friction == 1.0 && torque_limits == 1.0;
}

bool Imperfections::any() const {
  return !model_errors.empty() || sensor_noise.any() || delay > 0 || torque_noise.any();
}

int TaskEntry::line_of(const std::string& path) const {
  for (std::string prefix = path; !prefix.empty();) {
    const auto found = lines.find(prefix);
    if (found != lines.end())
      return found->second;
    const std::size_t cut = prefix.find_last_of(".[");
    if (cut == std::string::npos)
      break;
    prefix.resize(cut);
  }
  return line;
}

const std::vector<std::string>& task_keys() {
  return kTaskKeys;
}

bool ControllerOverrides::empty() const {
  bool any = hierarchy.has_value() || !tasks.empty();
  for (const auto& spec : controller_key_specs()) {
    std::visit([&](auto member) { any = any || (this->*member).has_value(); }, spec.field);
  }
  return !any;
}

const std::vector<ControllerKey>& controller_keys() {
  static const std::vector<ControllerKey> keys = [] {
    std::vector<ControllerKey> out;
    for (const auto& spec : controller_key_specs()) {
      const char* type = std::holds_alternative<BoolField>(spec.field)   ? "bool"
                         : std::holds_alternative<IntField>(spec.field)  ? "int"
                         : std::holds_alternative<GaitField>(spec.field) ? "gait"
                                                                         : "number";
      out.push_back({spec.name, type, spec.meaning});
    }
    return out;
  }();
  return keys;
}

const std::vector<std::string>& top_level_keys() {
  static const std::vector<std::string> keys = {"base",        "name",       "description",
                                                "duration",    "simulation", "robot",
                                                "hand_target", "pushes",     "controller"};
  return keys;
}

const std::vector<std::string>& simulation_keys() {
  static const std::vector<std::string> keys = {"mode",         "seed",  "model_errors",
                                                "sensor_noise", "delay", "torque_noise"};
  return keys;
}

namespace {

Scenario load_chain(const std::filesystem::path& file, std::vector<std::filesystem::path>& chain);

// The offset of the first byte that is not part of a well-formed UTF-8 sequence (overlong forms,
// surrogates and code points beyond U+10FFFF included) or that starts a control character YAML
// does not allow (C0 other than tab, line feed and carriage return; DEL; C1 other than NEL), or
// npos; `control` tells which. YAML is printable Unicode text; yaml-cpp passes bad bytes through
// unchecked (and reads a NUL in a plain scalar as a lone 0xa0 byte), and a scenario holding them
// could not be written back (to_yaml) as YAML that parses (findings of the scenario fuzz target).
std::size_t first_invalid_character(const std::string& text, bool& control) {
  control = false;
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t size = text.size();
  std::size_t i = 0;
  while (i < size) {
    const unsigned char b = bytes[i];
    int length = 0;
    std::uint32_t min = 0, code = 0;
    if (b < 0x80) {
      if ((b < 0x20 && b != '\t' && b != '\n' && b != '\r') || b == 0x7F) {
        control = true;
        return i;
      }
      ++i;
      continue;
    } else if ((b & 0xE0) == 0xC0) {
      length = 2, min = 0x80, code = b & 0x1F;
    } else if ((b & 0xF0) == 0xE0) {
      length = 3, min = 0x800, code = b & 0x0F;
    } else if ((b & 0xF8) == 0xF0) {
      length = 4, min = 0x10000, code = b & 0x07;
    } else {
      return i;
    }
    if (i + length > size)
      return i;
    for (int k = 1; k < length; ++k) {
      const unsigned char c = bytes[i + k];
      if ((c & 0xC0) != 0x80)
        return i;
      code = (code << 6) | (c & 0x3F);
    }
    if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF))
      return i;
    if (code >= 0x80 && code <= 0x9F && code != 0x85) {
      control = true;
      return i;
    }
    i += length;
  }
  return std::string::npos;
}

Scenario parse_chain(const std::string& yaml_text, const std::filesystem::path& origin,
                     std::vector<std::filesystem::path>& chain) {
  const Reader r(origin.empty() ? std::string("<scenario>") : origin.string());
  bool control = false;
  if (const std::size_t bad = first_invalid_character(yaml_text, control);
      bad != std::string::npos) {
    const auto line = 1 + std::count(yaml_text.begin(), yaml_text.begin() + bad, '\n');
    char byte[8];
    std::snprintf(byte, sizeof(byte), "0x%02x", static_cast<unsigned char>(yaml_text[bad]));
    const std::string where =
        (origin.empty() ? std::string("<scenario>") : origin.string()) + ":" + std::to_string(line);
    throw std::invalid_argument(
        control ? where + ": control character (byte " + byte +
                      ") not allowed in YAML; expected printable text (tab, line feed and "
                      "carriage return are the only control characters allowed)"
                : where + ": not valid UTF-8 (byte " + byte + "); a scenario is UTF-8 text");
  }
  YAML::Node loaded;
  try {
    loaded = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    std::ostringstream out;
    out << (origin.empty() ? "<scenario>" : origin.string());
    if (e.mark.line >= 0)
      out << ":" << e.mark.line + 1;
    out << ": not valid YAML: " << e.msg;
    throw std::invalid_argument(out.str());
  }
  // Read through a const view: yaml-cpp's non-const operator[] would insert missing keys.
  const YAML::Node& root = loaded;
  if (!root.IsMap())
    r.expected(root, "", "a map with keys " + Reader::join(top_level_keys()));
  r.check_keys(root, "", top_level_keys());

  const std::filesystem::path base_dir = origin.parent_path();
  Scenario scenario;
  if (root["base"]) {
    const std::string text = r.text(root["base"], "base");
    if (text.empty())
      r.expected(root["base"], "base", "a scenario file path");
    const std::filesystem::path base = resolve(base_dir, text);
    if (std::find(chain.begin(), chain.end(), base) != chain.end())
      r.fail(root["base"], "base", "'" + base.string() + "' is already in this chain of bases");
    if (static_cast<int>(chain.size()) >= kMaxBaseDepth) {
      r.fail(root["base"], "base",
             "more than " + std::to_string(kMaxBaseDepth) + " bases in a chain");
    }
    try {
      scenario = load_chain(base, chain);
    } catch (const std::runtime_error& e) {
      r.fail(root["base"], "base", e.what());
    }
  }
  scenario.source = origin;
  scenario.name = origin.stem().string();

  if (root["name"])
    scenario.name = r.text(root["name"], "name");
  if (scenario.name.empty())
    r.expected(root["name"], "name", "a non-empty name");
  if (root["description"])
    scenario.description = r.text(root["description"], "description");
  if (root["duration"]) {
    scenario.duration =
        r.number(root["duration"], "duration", Range::kPositive, number_unit(" of s"));
  }
  if (root["simulation"])
    read_simulation(r, root["simulation"], scenario);
  if (root["robot"]) {
    const std::string text = r.text(root["robot"], "robot");
    if (text.empty())
      r.expected(root["robot"], "robot", "a model file path");
    scenario.robot = resolve(base_dir, text);
  }
  if (root["hand_target"])
    scenario.hand_target = read_hand_target(r, root["hand_target"]);
  if (root["pushes"])
    scenario.pushes = read_pushes(r, root["pushes"]);
  if (root["controller"])
    scenario.controller = read_controller(r, root["controller"]);
  return scenario;
}

Scenario load_chain(const std::filesystem::path& file, std::vector<std::filesystem::path>& chain) {
  std::error_code error;
  // Only regular files: a device such as /dev/zero would never end.
  if (!std::filesystem::is_regular_file(file, error))
    throw std::runtime_error("cannot read scenario file '" + file.string() + "': not a file");
  std::ifstream in(file);
  if (!in)
    throw std::runtime_error("cannot read scenario file '" + file.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  const std::filesystem::path absolute = std::filesystem::absolute(file, error);
  const std::filesystem::path origin = error ? file : absolute.lexically_normal();
  chain.push_back(origin);
  Scenario scenario = parse_chain(text.str(), origin, chain);
  chain.pop_back();
  return scenario;
}

}  // namespace

Scenario parse(const std::string& yaml_text, const std::filesystem::path& origin) {
  std::vector<std::filesystem::path> chain;
  if (!origin.empty())
    chain.push_back(origin.lexically_normal());
  return parse_chain(yaml_text, origin, chain);
}

Scenario load(const std::filesystem::path& file) {
  std::vector<std::filesystem::path> chain;
  return load_chain(file, chain);
}

namespace {

std::string yaml_number(double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof(text), value);  // shortest round-trip
  return std::string(text, result.ptr);
}

std::string yaml_vector(const Eigen::Vector3d& v) {
  return "[" + yaml_number(v.x()) + ", " + yaml_number(v.y()) + ", " + yaml_number(v.z()) + "]";
}

// A YAML double-quoted scalar.
std::string yaml_text(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escape[8];
      std::snprintf(escape, sizeof(escape), "\\x%02x", static_cast<unsigned char>(c));
      out += escape;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// A task parameter (JSON) in YAML flow style that to_json() above reads back to the same value:
// texts double-quoted (so "1" and "true" stay texts), numbers in their shortest exact form.
std::string yaml_json(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::boolean:
      return value.get<bool>() ? "true" : "false";
    case nlohmann::json::value_t::number_integer:
      return std::to_string(value.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return std::to_string(value.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return yaml_number(value.get<double>());
    case nlohmann::json::value_t::string:
      return yaml_text(value.get<std::string>());
    case nlohmann::json::value_t::array: {
      std::string out;
      for (const auto& item : value)
        out += (out.empty() ? "" : ", ") + yaml_json(item);
      return "[" + out + "]";
    }
    case nlohmann::json::value_t::object: {
      std::string out;
      for (auto it = value.begin(); it != value.end(); ++it)
        out += (out.empty() ? "" : ", ") + yaml_text(it.key()) + ": " + yaml_json(it.value());
      return "{" + out + "}";
    }
    default:
      return "null";
  }
}

// One task entry as a flow map: its name (in a hierarchy list), the task keys, the parameters.
std::string yaml_task(const TaskEntry& entry, bool in_hierarchy) {
  std::string out;
  const auto add = [&](const std::string& key, const std::string& value) {
    out += (out.empty() ? "" : ", ") + key + ": " + value;
  };
  if (in_hierarchy)
    add("name", yaml_text(entry.name));
  if (entry.type)
    add("type", yaml_text(*entry.type));
  if (entry.enabled)
    add("enabled", *entry.enabled ? "true" : "false");
  if (entry.level && !in_hierarchy)
    add("level", yaml_number(*entry.level));
  if (entry.weight)
    add("weight", yaml_number(*entry.weight));
  for (auto it = entry.params.begin(); it != entry.params.end(); ++it)
    add(yaml_text(it.key()), yaml_json(it.value()));
  return "{" + out + "}";
}

void write_simulation(std::ostream& out, const Scenario& s) {
  const Imperfections& im = s.imperfections;
  out << "simulation:\n  mode: " << to_string(s.simulation) << "\n  seed: " << im.seed << "\n";
  const ModelErrors& e = im.model_errors;
  if (!e.empty()) {
    out << "  model_errors:\n";
    if (!e.mass.empty()) {
      out << "    mass:\n";
      for (const MassError& m : e.mass) {
        out << "      - {body: " << yaml_text(m.body) << ", ";
        if (m.random) {
          out << "random: [" << yaml_number(m.random_min) << ", " << yaml_number(m.random_max)
              << "]}\n";
        } else {
          out << "scale: " << yaml_number(m.scale) << "}\n";
        }
      }
    }
    if (!e.com_shift.empty()) {
      out << "    com_shift:\n";
      for (const ComShift& c : e.com_shift) {
        out << "      - {body: " << yaml_text(c.body) << ", offset: " << yaml_vector(c.offset_body)
            << "}\n";
      }
    }
    out << "    friction: " << yaml_number(e.friction) << "\n";
    out << "    torque_limits: " << yaml_number(e.torque_limits) << "\n";
  }
  const SensorNoise& n = im.sensor_noise;
  out << "  sensor_noise: {q: " << yaml_number(n.q) << ", v: " << yaml_number(n.v)
      << ", base_position: " << yaml_number(n.base_position)
      << ", base_velocity: " << yaml_number(n.base_velocity) << "}\n";
  out << "  delay: " << im.delay << "\n";
  out << "  torque_noise: {absolute: " << yaml_number(im.torque_noise.absolute)
      << ", relative: " << yaml_number(im.torque_noise.relative) << "}\n";
}

}  // namespace

std::string to_yaml(const Scenario& s) {
  std::ostringstream out;
  out << "name: " << yaml_text(s.name) << "\n";
  if (!s.description.empty())
    out << "description: " << yaml_text(s.description) << "\n";
  out << "duration: " << yaml_number(s.duration) << "\n";
  write_simulation(out, s);
  if (!s.robot.empty())
    out << "robot: " << yaml_text(s.robot.string()) << "\n";
  if (s.hand_target) {
    out << "hand_target:\n  site: " << to_string(s.hand_target->site) << "\n  waypoints:\n";
    for (const Waypoint& w : s.hand_target->waypoints) {
      out << "    - {t: " << yaml_number(w.t) << ", position: " << yaml_vector(w.position_world)
          << "}\n";
    }
  }
  if (!s.pushes.empty()) {
    out << "pushes:\n";
    for (const Push& p : s.pushes) {
      out << "  - {t: " << yaml_number(p.t) << ", impulse: " << yaml_vector(p.impulse_world)
          << ", site: " << to_string(p.site) << "}\n";
    }
  }
  std::string controller;
  for (const auto& spec : controller_key_specs()) {
    std::visit(
        [&](auto member) {
          const auto& value = s.controller.*member;
          if (!value)
            return;
          std::string text;
          if constexpr (std::is_same_v<decltype(member), BoolField>) {
            text = *value ? "true" : "false";
          } else if constexpr (std::is_same_v<decltype(member), IntField>) {
            text = std::to_string(*value);
          } else if constexpr (std::is_same_v<decltype(member), GaitField>) {
            text = to_string(*value);
          } else {
            text = yaml_number(*value);
          }
          controller += (controller.empty() ? "" : ", ") + std::string(spec.name) + ": " + text;
        },
        spec.field);
  }
  const auto add = [&](const std::string& key, const std::string& value) {
    controller += (controller.empty() ? "" : ", ") + key + ": " + value;
  };
  if (s.controller.hierarchy) {
    std::string levels;
    for (const std::vector<TaskEntry>& level : *s.controller.hierarchy) {
      std::string tasks;
      for (const TaskEntry& entry : level)
        tasks += (tasks.empty() ? "" : ", ") + yaml_task(entry, true);
      levels += (levels.empty() ? "" : ", ") + ("[" + tasks + "]");
    }
    add("hierarchy", "[" + levels + "]");
  }
  if (!s.controller.tasks.empty()) {
    std::string tasks;
    for (const TaskEntry& entry : s.controller.tasks)
      tasks += (tasks.empty() ? "" : ", ") + yaml_text(entry.name) + ": " + yaml_task(entry, false);
    add("tasks", "{" + tasks + "}");
  }
  if (!controller.empty())
    out << "controller: {" << controller << "}\n";
  return out.str();
}

}  // namespace poise::scenario
