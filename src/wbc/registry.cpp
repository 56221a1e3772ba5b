#include "poise/wbc/registry.hpp"

#include <algorithm>
#include <stdexcept>

namespace poise::wbc {

// Generated from the files of src/wbc/tasks/ (src/wbc/CMakeLists.txt, builtin_tasks.cpp.in).
void register_builtin_tasks(TaskRegistry& registry);

TaskRegistry& TaskRegistry::global() {
  static TaskRegistry registry = [] {
    TaskRegistry r;
    register_builtin_tasks(r);
    return r;
  }();
  return registry;
}

void TaskRegistry::add(TaskType type) {
  if (type.name.empty())
    throw std::invalid_argument("wbc::TaskRegistry::add: a task type needs a name");
  if (find(type.name) != nullptr) {
    throw std::invalid_argument("wbc::TaskRegistry::add: task type '" + type.name +
                                "' is already registered");
  }
  if (!type.complete || !type.make) {
    throw std::invalid_argument("wbc::TaskRegistry::add: task type '" + type.name +
                                "' needs complete() and make()");
  }
  types_.push_back(std::make_unique<TaskType>(std::move(type)));
}

const TaskType* TaskRegistry::find(std::string_view name) const {
  for (const auto& t : types_) {
    if (t->name == name)
      return t.get();
  }
  return nullptr;
}

const TaskType& TaskRegistry::at(std::string_view name) const {
  if (const TaskType* t = find(name))
    return *t;
  std::string list;
  for (const auto& n : names())
    list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown task type '" + std::string(name) +
                              "'; registered types: " + list);
}

std::vector<std::string> TaskRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& t : types_)
    out.push_back(t->name);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace poise::wbc
