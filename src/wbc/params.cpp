#include "poise/wbc/params.hpp"

#include <cmath>
#include <limits>

namespace poise::wbc {

namespace {

std::string what_what(const std::string& task, const std::string& field, const std::string& d) {
  std::string out;
  if (!task.empty())
    out += "task '" + task + "': ";
  if (!field.empty())
    out += field + ": ";
  return out + d;
}

[[noreturn]] void expected(const TaskParams& value, const std::string& field,
                           const std::string& what) {
  throw TaskError("", field, "expected " + what + ", got " + describe(value));
}

std::string range_text(Range range) {
  switch (range) {
    case Range::kNonNegative:
      return "a number >= 0";
    case Range::kPositive:
      return "a number > 0";
    case Range::kDampingOrAuto:
      return "a number >= 0 (or < 0: critically damped)";
    case Range::kAny:
      break;
  }
  return "a number";
}

}  // namespace

TaskError::TaskError(std::string task, std::string field, std::string detail)
    : std::invalid_argument(what_what(task, field, detail)),
      task_(std::move(task)),
      field_(std::move(field)),
      detail_(std::move(detail)) {}

std::string describe(const TaskParams& value) {
  if (value.is_null())
    return "nothing";
  if (value.is_string()) {
    std::string out = "'";  // appended, not concatenated: GCC 12 warns falsely (-Wrestrict)
    out += value.get_ref<const std::string&>();
    out += "'";
    return out;
  }
  if (value.is_array())
    return "a list of " + std::to_string(value.size()) + " item(s)";
  if (value.is_object())
    return "a map";
  return value.dump();
}

double read_number(const TaskParams& value, const std::string& field, Range range) {
  if (!value.is_number())
    expected(value, field, range_text(range));
  const double x = value.get<double>();
  if (!std::isfinite(x) || (range == Range::kNonNegative && !(x >= 0.0)) ||
      (range == Range::kPositive && !(x > 0.0))) {
    expected(value, field, range_text(range));
  }
  return x;
}

int read_integer(const TaskParams& value, const std::string& field, Range range) {
  const std::string what = range == Range::kPositive      ? "an integer > 0"
                           : range == Range::kNonNegative ? "an integer >= 0"
                                                          : "an integer";
  if (!value.is_number_integer())
    expected(value, field, what);
  const long long x = value.get<long long>();
  if (x > 1000000 || x < -1000000 || (range == Range::kPositive && x <= 0) ||
      (range == Range::kNonNegative && x < 0)) {
    expected(value, field, what);
  }
  return static_cast<int>(x);
}

bool read_boolean(const TaskParams& value, const std::string& field) {
  if (!value.is_boolean())
    expected(value, field, "true or false");
  return value.get<bool>();
}

std::string read_text(const TaskParams& value, const std::string& field) {
  if (!value.is_string() || value.get<std::string>().empty())
    expected(value, field, "a name");
  return value.get<std::string>();
}

Eigen::Vector3d read_vector3(const TaskParams& value, const std::string& field) {
  if (!value.is_array() || value.size() != 3)
    expected(value, field, "a list of 3 numbers [x, y, z]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i)
    v[i] = read_number(value[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]",
                       Range::kAny);
  return v;
}

TaskParams write_vector3(const Eigen::Vector3d& v) {
  return TaskParams::array({v.x(), v.y(), v.z()});
}

namespace {

void check_keys(const TaskParams& map, const std::string& field,
                const std::vector<std::string>& valid) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    bool known = false;
    for (const auto& k : valid)
      known = known || k == it.key();
    if (!known) {
      std::string list;
      for (const auto& k : valid)
        list += (list.empty() ? "" : ", ") + k;
      throw TaskError("", field + "." + it.key(),
                      "unknown key '" + it.key() + "'; valid keys: " + list);
    }
  }
}

const TaskParams& required(const TaskParams& map, const std::string& key, const std::string& field,
                           const std::string& what) {
  if (!map.contains(key))
    throw TaskError("", field + "." + key, "missing; expected " + what);
  return map[key];
}

}  // namespace

PointReference read_point(const TaskParams& value, const std::string& field) {
  const std::string forms =
      "nothing, [x, y, z], {waypoints: [{t, position}, ...], interpolation: step | linear} or "
      "{circle: {center, radius, period, phase, normal}}";
  PointReference r;
  if (value.is_null())
    return r;
  if (value.is_array()) {
    r.kind = PointReference::Kind::kFixed;
    r.point = read_vector3(value, field);
    return r;
  }
  if (!value.is_object() || value.size() == 0)
    expected(value, field, forms);
  if (value.contains("waypoints")) {
    check_keys(value, field, {"waypoints", "interpolation"});
    r.kind = PointReference::Kind::kWaypoints;
    const std::string wf = field + ".waypoints";
    const TaskParams& list = value["waypoints"];
    if (!list.is_array() || list.empty())
      expected(list, wf, "a non-empty list of {t, position}");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string item = wf + "[" + std::to_string(i) + "]";
      const TaskParams& w = list[i];
      if (!w.is_object())
        expected(w, item, "a map {t, position}");
      check_keys(w, item, {"t", "position"});
      PointReference::Waypoint waypoint;
      waypoint.t =
          read_number(required(w, "t", item, "a time in s"), item + ".t", Range::kNonNegative);
      if (!r.waypoints.empty() && !(waypoint.t > r.waypoints.back().t)) {
        throw TaskError("", item + ".t",
                        "expected a time later than the previous waypoint's " +
                            std::to_string(r.waypoints.back().t) + " s, got " + describe(w["t"]));
      }
      waypoint.p_world =
          read_vector3(required(w, "position", item, "[x, y, z] in m"), item + ".position");
      r.waypoints.push_back(waypoint);
    }
    if (value.contains("interpolation")) {
      const TaskParams& i = value["interpolation"];
      if (!i.is_string() || (i != "step" && i != "linear"))
        expected(i, field + ".interpolation", "step or linear");
      r.linear = i == "linear";
    }
    return r;
  }
  if (value.contains("circle")) {
    check_keys(value, field, {"circle"});
    const std::string cf = field + ".circle";
    const TaskParams& c = value["circle"];
    if (!c.is_object())
      expected(c, cf, "a map {center, radius, period, phase, normal}");
    check_keys(c, cf, {"center", "radius", "period", "phase", "normal"});
    r.kind = PointReference::Kind::kCircle;
    r.center = read_vector3(required(c, "center", cf, "[x, y, z] in m"), cf + ".center");
    r.radius = read_number(required(c, "radius", cf, "a radius in m"), cf + ".radius",
                           Range::kNonNegative);
    r.period =
        read_number(required(c, "period", cf, "a period in s"), cf + ".period", Range::kPositive);
    if (c.contains("phase"))
      r.phase = read_number(c["phase"], cf + ".phase", Range::kAny);
    if (c.contains("normal")) {
      r.normal = read_vector3(c["normal"], cf + ".normal");
      if (!(r.normal.norm() > 1e-9))
        expected(c["normal"], cf + ".normal", "a non-zero vector");
      r.normal.normalize();
    }
    return r;
  }
  expected(value, field, forms);
}

TaskParams write_point(const PointReference& r) {
  switch (r.kind) {
    case PointReference::Kind::kNone:
      return nullptr;
    case PointReference::Kind::kFixed:
      return write_vector3(r.point);
    case PointReference::Kind::kWaypoints: {
      TaskParams list = TaskParams::array();
      for (const auto& w : r.waypoints)
        list.push_back({{"t", w.t}, {"position", write_vector3(w.p_world)}});
      return {{"waypoints", list}, {"interpolation", r.linear ? "linear" : "step"}};
    }
    case PointReference::Kind::kCircle:
      return {{"circle",
               {{"center", write_vector3(r.center)},
                {"radius", r.radius},
                {"period", r.period},
                {"phase", r.phase},
                {"normal", write_vector3(r.normal)}}}};
  }
  return nullptr;
}

}  // namespace poise::wbc
