// The task types the controller knows: each registers once, with its name, a one-line summary,
// its parameters (params.hpp), its default placement (level, weight) and its factory. A task
// type is one file in src/wbc/tasks/<name>.cpp defining the class and
//
//   void poise::wbc::tasks::register_<name>(TaskRegistry& registry);
//
// The build generates the list of those functions from the folder (src/wbc/CMakeLists.txt), and
// TaskRegistry::global() calls every one of them at first use: the registrations are referenced
// code, so they survive static linking (no static initialisers that a linker could drop).
// Programs may add their own types at run time with TaskRegistry::global().add().
// docs/extending.md.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "poise/wbc/params.hpp"
#include "poise/wbc/task.hpp"

namespace poise::wbc {

struct TaskType {
  std::string name;     // as written in configuration: "site_position"
  std::string summary;  // one line, with the paper's equation where there is one
  double level = 4.0;   // default placement of a new instance (docs/wbc.md, "Levels")
  double weight = 1.0;
  // Why the hierarchy must hold an enabled task of this type (the controller relies on it);
  // empty: optional.
  std::string required;
  std::vector<ParamInfo> params;
  // The parameters with every default filled in, checked; throws TaskError (field set, task "").
  std::function<TaskParams(const TaskParams& given)> complete;
  // A new instance from complete parameters; throws TaskError for what needs the model (sites).
  std::function<std::unique_ptr<Task>(const TaskParams& params, const TaskContext& context)> make;
};

// A task type whose class T is built from its parameter struct P and the context:
// T(const P&, const TaskContext&), T(const P&), T(const TaskContext&) or T().
template <class T, class P>
TaskType task_type(std::string name, std::string summary, double level, double weight,
                   ParamSet<P> params) {
  TaskType type;
  type.name = std::move(name);
  type.summary = std::move(summary);
  type.level = level;
  type.weight = weight;
  type.params = params.info();
  type.complete = [params](const TaskParams& given) { return params.write(params.read(given)); };
  type.make = [params](const TaskParams& given,
                       const TaskContext& context) -> std::unique_ptr<Task> {
    const P p = params.read(given);
    if constexpr (std::is_constructible_v<T, const P&, const TaskContext&>) {
      return std::make_unique<T>(p, context);
    } else if constexpr (std::is_constructible_v<T, const P&>) {
      return std::make_unique<T>(p);
    } else if constexpr (std::is_constructible_v<T, const TaskContext&>) {
      return std::make_unique<T>(context);
    } else {
      return std::make_unique<T>();
    }
  };
  return type;
}

struct NoParams {};

// A task type without parameters.
template <class T>
TaskType task_type(std::string name, std::string summary, double level, double weight) {
  return task_type<T, NoParams>(std::move(name), std::move(summary), level, weight,
                                ParamSet<NoParams>());
}

class TaskRegistry {
 public:
  // Every task type of src/wbc/tasks/, registered at the first call.
  static TaskRegistry& global();

  // Throws std::invalid_argument if the name is empty or taken.
  void add(TaskType type);
  const TaskType* find(std::string_view name) const;
  // Throws std::invalid_argument listing the registered types.
  const TaskType& at(std::string_view name) const;
  std::vector<std::string> names() const;  // sorted

 private:
  std::vector<std::unique_ptr<TaskType>> types_;
};

}  // namespace poise::wbc
