// Task parameters: what configuration (a scenario's YAML, C++ code, Python) gives a task, as a
// JSON object, and the typed table a task type declares to read it (names, kinds, defaults,
// ranges, one-line docs). Reading fills the defaults and checks every value; an error names the
// field ("kp", "target.waypoints[1].t") and what was expected. docs/extending.md.
//
//   struct Params { std::string site = "right_hand"; double kp = 10.0; };
//   const ParamSet<Params> params = ParamSet<Params>()
//       .site("site", &Params::site, "the model site to move")
//       .number("kp", &Params::kp, Range::kNonNegative, "stiffness, 1/s^2");
#pragma once

#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/wbc/reference.hpp"

namespace poise::wbc {

using TaskParams = nlohmann::json;  // an object: parameter name -> value

// A bad value in one task's configuration. `task` is the instance's name ("" while a type reads
// its parameters; the controller fills it in), `field` the parameter path ("" for the task as a
// whole), `detail` what is wrong ("expected a non-negative number, got -1").
class TaskError : public std::invalid_argument {
 public:
  TaskError(std::string task, std::string field, std::string detail);
  const std::string& task() const { return task_; }
  const std::string& field() const { return field_; }
  const std::string& detail() const { return detail_; }
  TaskError with_task(const std::string& task) const { return TaskError(task, field_, detail_); }

 private:
  std::string task_, field_, detail_;
};

enum class Range {
  kAny,           // any finite number
  kNonNegative,   // >= 0
  kPositive,      // > 0
  kDampingOrAuto  // >= 0, or negative for "critically damped" (kd = 2 sqrt(kp))
};

// One parameter, for listings and docs (`poise tasks`, docs/extending.md).
struct ParamInfo {
  std::string name;
  std::string kind;  // "number", "site", "point", ...
  std::string doc;
  TaskParams default_value;
};

// Readers of single values (used by ParamSet; public for custom parameter kinds). Each throws
// TaskError("", field, "expected ..., got ...").
double read_number(const TaskParams& value, const std::string& field, Range range);
int read_integer(const TaskParams& value, const std::string& field, Range range);
bool read_boolean(const TaskParams& value, const std::string& field);
std::string read_text(const TaskParams& value, const std::string& field);
Eigen::Vector3d read_vector3(const TaskParams& value, const std::string& field);
// A point reference: null (none), [x, y, z] (fixed), {waypoints: [{t, position}, ...],
// interpolation: step | linear}, or {circle: {center, radius, period, phase, normal}}.
PointReference read_point(const TaskParams& value, const std::string& field);
TaskParams write_point(const PointReference& point);
TaskParams write_vector3(const Eigen::Vector3d& v);
std::string describe(const TaskParams& value);  // for "got ..." in messages

template <class P>
class ParamSet {
 public:
  using Reader = std::function<void(const TaskParams& value, P& out, const std::string& field)>;
  using Writer = std::function<TaskParams(const P& in)>;

  ParamSet& number(std::string name, double P::*member, Range range, std::string doc) {
    return add(
        std::move(name), "number", std::move(doc),
        [member, range](const TaskParams& v, P& p, const std::string& f) {
          p.*member = read_number(v, f, range);
        },
        [member](const P& p) { return TaskParams(p.*member); });
  }
  ParamSet& integer(std::string name, int P::*member, Range range, std::string doc) {
    return add(
        std::move(name), "integer", std::move(doc),
        [member, range](const TaskParams& v, P& p, const std::string& f) {
          p.*member = read_integer(v, f, range);
        },
        [member](const P& p) { return TaskParams(p.*member); });
  }
  ParamSet& boolean(std::string name, bool P::*member, std::string doc) {
    return add(
        std::move(name), "bool", std::move(doc),
        [member](const TaskParams& v, P& p, const std::string& f) {
          p.*member = read_boolean(v, f);
        },
        [member](const P& p) { return TaskParams(p.*member); });
  }
  ParamSet& text(std::string name, std::string P::*member, std::string doc) {
    return add(
        std::move(name), "text", std::move(doc),
        [member](const TaskParams& v, P& p, const std::string& f) { p.*member = read_text(v, f); },
        [member](const P& p) { return TaskParams(p.*member); });
  }
  // A model site by name (checked against the model when the task is built).
  ParamSet& site(std::string name, std::string P::*member, std::string doc) {
    return add(
        std::move(name), "site", std::move(doc),
        [member](const TaskParams& v, P& p, const std::string& f) { p.*member = read_text(v, f); },
        [member](const P& p) { return TaskParams(p.*member); });
  }
  ParamSet& choice(std::string name, std::string P::*member, std::vector<std::string> choices,
                   std::string doc) {
    std::string kind = "one of";
    for (const auto& c : choices)
      kind += " " + c;
    return add(
        std::move(name), kind, std::move(doc),
        [member, choices](const TaskParams& v, P& p, const std::string& f) {
          const std::string text = v.is_string() ? v.get<std::string>() : std::string();
          for (const auto& c : choices) {
            if (v.is_string() && text == c) {
              p.*member = text;
              return;
            }
          }
          throw TaskError("", f, "expected one of " + join(choices) + ", got " + describe(v));
        },
        [member](const P& p) { return TaskParams(p.*member); });
  }
  ParamSet& vector3(std::string name, Eigen::Vector3d P::*member, std::string doc) {
    return add(
        std::move(name), "[x, y, z]", std::move(doc),
        [member](const TaskParams& v, P& p, const std::string& f) {
          p.*member = read_vector3(v, f);
        },
        [member](const P& p) { return write_vector3(p.*member); });
  }
  // A non-empty list of distinct names from `alphabet` (an axis mask such as [x, y]).
  ParamSet& names(std::string name, std::vector<std::string> P::*member,
                  std::vector<std::string> alphabet, std::string doc) {
    return add(
        std::move(name), "list of " + join(alphabet), std::move(doc),
        [member, alphabet](const TaskParams& v, P& p, const std::string& f) {
          const std::string what = "a non-empty list of distinct names among " + join(alphabet);
          if (!v.is_array() || v.empty())
            throw TaskError("", f, "expected " + what + ", got " + describe(v));
          std::vector<std::string> out;
          for (std::size_t i = 0; i < v.size(); ++i) {
            const std::string item = f + "[" + std::to_string(i) + "]";
            const std::string text = read_text(v[i], item);
            bool known = false;
            for (const auto& a : alphabet)
              known = known || a == text;
            bool repeated = false;
            for (const auto& o : out)
              repeated = repeated || o == text;
            if (!known || repeated)
              throw TaskError("", item, "expected " + what + ", got " + describe(v[i]));
            out.push_back(text);
          }
          p.*member = out;
        },
        [member](const P& p) { return TaskParams(p.*member); });
  }
  ParamSet& point(std::string name, PointReference P::*member, std::string doc) {
    return add(
        std::move(name), "point", std::move(doc),
        [member](const TaskParams& v, P& p, const std::string& f) { p.*member = read_point(v, f); },
        [member](const P& p) { return write_point(p.*member); });
  }
  // {name: number, ...}: one value per named item (joints), checked by the task against the model.
  ParamSet& named_numbers(std::string name, std::map<std::string, double> P::*member, Range range,
                          std::string doc) {
    return add(
        std::move(name), "{name: number}", std::move(doc),
        [member, range](const TaskParams& v, P& p, const std::string& f) {
          if (!v.is_object())
            throw TaskError("", f, "expected a map {name: number}, got " + describe(v));
          std::map<std::string, double> out;
          for (auto it = v.begin(); it != v.end(); ++it)
            out[it.key()] = read_number(it.value(), f + "." + it.key(), range);
          p.*member = out;
        },
        [member](const P& p) { return TaskParams(p.*member); });
  }
  // Any other kind: the reader and writer are the type's own.
  ParamSet& custom(std::string name, std::string kind, Reader reader, Writer writer,
                   std::string doc) {
    return add(std::move(name), std::move(kind), std::move(doc), std::move(reader),
               std::move(writer));
  }

  // The parameters from `params` (a JSON object; absent keys keep P's defaults). Unknown keys
  // and bad values throw TaskError naming the field.
  P read(const TaskParams& params) const {
    P p{};
    if (params.is_null())
      return p;
    if (!params.is_object())
      throw TaskError("", "", "expected a map of parameters, got " + describe(params));
    for (auto it = params.begin(); it != params.end(); ++it) {
      const Spec* spec = find(it.key());
      if (spec == nullptr) {
        throw TaskError("", it.key(),
                        "unknown parameter '" + it.key() + "'; valid parameters: " + names_list());
      }
      spec->read(it.value(), p, it.key());
    }
    return p;
  }
  TaskParams write(const P& p) const {
    TaskParams out = TaskParams::object();
    for (const Spec& s : specs_)
      out[s.info.name] = s.write(p);
    return out;
  }
  std::vector<ParamInfo> info() const {
    std::vector<ParamInfo> out;
    const P defaults{};
    for (const Spec& s : specs_) {
      ParamInfo i = s.info;
      i.default_value = s.write(defaults);
      out.push_back(i);
    }
    return out;
  }

 private:
  struct Spec {
    ParamInfo info;
    Reader read;
    Writer write;
  };
  ParamSet& add(std::string name, std::string kind, std::string doc, Reader reader, Writer writer) {
    if (find(name) != nullptr)
      throw std::logic_error("task parameter '" + name + "' declared twice");
    specs_.push_back(Spec{ParamInfo{std::move(name), std::move(kind), std::move(doc), {}},
                          std::move(reader), std::move(writer)});
    return *this;
  }
  const Spec* find(const std::string& name) const {
    for (const Spec& s : specs_) {
      if (s.info.name == name)
        return &s;
    }
    return nullptr;
  }
  std::string names_list() const {
    std::vector<std::string> n;
    for (const Spec& s : specs_)
      n.push_back(s.info.name);
    return n.empty() ? std::string("none") : join(n);
  }
  static std::string join(const std::vector<std::string>& items) {
    std::string out;
    for (const auto& i : items)
      out += (out.empty() ? "" : ", ") + i;
    return out;
  }

  std::vector<Spec> specs_;
};

}  // namespace poise::wbc
