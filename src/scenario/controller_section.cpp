// `controller:`: the controller's own keys (one table, controller_key_specs()), `tasks` and
// `hierarchy`, whose entries keep every task parameter as JSON with its line.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>
#include <variant>

#include "reader.hpp"

namespace poise::scenario {

namespace detail {

// The controller's settings that belong to no task (a task's are its entry in `tasks`).
const std::vector<ControllerKeySpec>& controller_key_specs() {
  using C = ControllerOverrides;
  static const std::vector<ControllerKeySpec> specs = {
      {"gait", &C::gait, Range::kAny,
       "adaptive (the default controller: step timing decided every tick, stepping on demand, "
       "turning) or fixed (the paper's controller: its timeline, footstep orientations and "
       "hierarchy)"},
      {"turning", &C::turning, Range::kAny,
       "footsteps turn towards a far reaching target or at a walk_velocity task's yaw rate (on "
       "by default; off: every step parallel to its stance foot, the paper)"},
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
      {"max_iterations", &C::max_iterations, Range::kPositive,
       "solver cap on active-set changes per solve attempt (a cold restart has its own)"},
      {"solve_budget", &C::solve_budget, Range::kNonNegative,
       "deadline of each tick's solve, {time_ms: ms (default 4), iterations: active-set "
       "changes (default 400), clock: cpu (the thread's CPU time, the default) or wall}, 0: "
       "none; a solve that reaches it keeps the levels it certified"},
      {"com_disturbance_gain", &C::com_disturbance_gain, Range::kNonNegative,
       "CoM disturbance observer gain, 1/s (0: off, the paper)"},
      {"com_disturbance_max_offset", &C::com_disturbance_max_offset, Range::kNonNegative,
       "largest CoM offset the disturbance estimate may explain, m"},
      {"joint_disturbance_gain", &C::joint_disturbance_gain, Range::kNonNegative,
       "joint disturbance observer gain, 1/s (0: off)"},
      {"joint_disturbance_max_acceleration", &C::joint_disturbance_max_acceleration,
       Range::kNonNegative,
       "largest joint acceleration the joint disturbance estimate may explain, rad/s²"},
      {"joint_disturbance_hold_in_contact", &C::joint_disturbance_hold_in_contact, Range::kAny,
       "the joint disturbance estimate of a held sole's chain is held, not integrated (default "
       "false)"},
      {"velocity_filter", &C::velocity_filter, Range::kPositive,
       "gain in (0, 1] of the measured-velocity filter (1: unfiltered, the paper)"},
  };
  return specs;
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

namespace {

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

// {time_ms: number >= 0, iterations: integer >= 0}, either key optional.
SolveBudgetKeys read_solve_budget(const Reader& r, const YAML::Node& node,
                                  const std::string& field) {
  const std::string what =
      "a map {time_ms: a number >= 0 (ms), iterations: an integer >= 0 (0: none), clock: cpu or "
      "wall}";
  if (!node.IsMap())
    r.expected(node, field, what);
  SolveBudgetKeys budget;
  for (const auto& entry : node) {
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : "?";
    const std::string sub = Reader::join_field(field, key);
    if (key == "time_ms") {
      budget.time_ms = r.number(entry.second, sub, Range::kNonNegative, "number (ms)");
    } else if (key == "iterations") {
      budget.iterations = r.integer(entry.second, sub, Range::kNonNegative);
    } else if (key == "clock") {
      if (!entry.second.IsScalar() ||
          (entry.second.Scalar() != "cpu" && entry.second.Scalar() != "wall")) {
        r.expected(entry.second, sub, "cpu (the thread's CPU time) or wall");
      }
      budget.wall_clock = entry.second.Scalar() == "wall";
    } else {
      r.fail(entry.first, sub, "unknown key '" + key + "'; expected " + what);
    }
  }
  return budget;
}

}  // namespace

ControllerOverrides read_controller(const Reader& r, const YAML::Node& node) {
  std::vector<std::string> valid;
  for (const auto& spec : controller_key_specs())
    valid.emplace_back(spec.name);
  valid.emplace_back("hierarchy");
  valid.emplace_back("tasks");
  if (!node.IsMap())
    r.expected(node, "controller", "a map with keys " + Reader::join(valid));
  for (const auto& entry : node) {
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : "?";
    if (std::find(valid.begin(), valid.end(), key) == valid.end()) {
      r.fail(entry.first, Reader::join_field("controller", key),
             "unknown key '" + key + "'; valid keys: " + Reader::join(valid) +
                 "; a task's settings (enabled, level, weight, its parameters such as kp) go in "
                 "its entry, controller.tasks.<task name>");
    }
  }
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
          } else if constexpr (std::is_same_v<Member, BudgetField>) {
            overrides.*member = read_solve_budget(r, value, field);
          } else {
            overrides.*member = r.number(value, field, spec.range, "number");
          }
        },
        spec.field);
  }
  return overrides;
}

}  // namespace detail

using detail::BoolField;
using detail::BudgetField;
using detail::controller_key_specs;
using detail::GaitField;
using detail::IntField;
using detail::kTaskKeys;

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
      const char* type = std::holds_alternative<BoolField>(spec.field)     ? "bool"
                         : std::holds_alternative<IntField>(spec.field)    ? "int"
                         : std::holds_alternative<GaitField>(spec.field)   ? "gait"
                         : std::holds_alternative<BudgetField>(spec.field) ? "budget"
                                                                           : "number";
      out.push_back({spec.name, type, spec.meaning});
    }
    return out;
  }();
  return keys;
}

}  // namespace poise::scenario
