// `poise tasks [TYPE] [--json]`: the task types the controller knows (wbc::TaskRegistry): name,
// default placement, summary and every parameter with its kind, default and meaning; the paper's
// hierarchy with --paper. docs/wbc.md, docs/extending.md.
#include <cstdio>
#include <iostream>
#include <string>

#include "command.hpp"
#include "poise/wbc/hierarchy.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::app {

namespace {

struct TasksArgs {
  std::string type;
  bool json = false;
  bool paper = false;
};

wbc::TaskParams describe_type(const wbc::TaskType& type) {
  wbc::TaskParams params = wbc::TaskParams::array();
  for (const wbc::ParamInfo& p : type.params) {
    params.push_back(
        {{"name", p.name}, {"kind", p.kind}, {"default", p.default_value}, {"doc", p.doc}});
  }
  return {{"name", type.name},
          {"summary", type.summary},
          {"level", type.level},
          {"weight", type.weight},
          {"required", !type.required.empty()},
          {"params", params}};
}

void print_type(const wbc::TaskType& type, std::ostream& out) {
  char placement[64];
  std::snprintf(placement, sizeof placement, "level %g, weight %g", type.level, type.weight);
  out << type.name << "  (" << placement << (type.required.empty() ? "" : ", required") << ")\n"
      << "  " << type.summary << "\n";
  for (const wbc::ParamInfo& p : type.params) {
    out << "    " << p.name << " (" << p.kind << ", default " << p.default_value.dump()
        << "): " << p.doc << "\n";
  }
}

int run_tasks(const TasksArgs& args) {
  const wbc::TaskRegistry& registry = wbc::TaskRegistry::global();
  if (args.paper) {
    wbc::TaskParams table = wbc::TaskParams::array();
    const wbc::Hierarchy paper = wbc::Hierarchy::paper();
    for (const wbc::TaskSpec& spec : paper.tasks()) {
      table.push_back({{"name", spec.name},
                       {"type", spec.type},
                       {"enabled", spec.enabled},
                       {"level", spec.level},
                       {"weight", spec.weight},
                       {"params", spec.params}});
    }
    std::cout << table.dump(args.json ? -1 : 2) << "\n";
    return 0;
  }
  if (!args.type.empty()) {
    const wbc::TaskType& type = registry.at(args.type);  // throws listing the types
    if (args.json)
      std::cout << describe_type(type).dump() << "\n";
    else
      print_type(type, std::cout);
    return 0;
  }
  wbc::TaskParams all = wbc::TaskParams::array();
  for (const std::string& name : registry.names()) {
    if (args.json)
      all.push_back(describe_type(registry.at(name)));
    else
      print_type(registry.at(name), std::cout);
  }
  if (args.json)
    std::cout << all.dump() << "\n";
  return 0;
}

const bool registered = register_command(
    {"tasks", "List the controller's task types and their parameters (or --paper: the hierarchy)",
     [](CLI::App& sub) -> std::function<int()> {
       auto args = std::make_shared<TasksArgs>();
       sub.add_option("type", args->type, "Only this task type");
       sub.add_flag("--json", args->json, "One JSON document");
       sub.add_flag("--paper", args->paper, "The paper's hierarchy (the default table)");
       return [args] { return run_tasks(*args); };
     }});

}  // namespace

}  // namespace poise::app
