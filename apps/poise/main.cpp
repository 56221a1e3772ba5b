#include <algorithm>
#include <exception>
#include <iostream>

#include "command.hpp"

namespace poise::app {

std::vector<CommandSpec>& command_registry() {
  static std::vector<CommandSpec> registry;
  return registry;
}

bool register_command(CommandSpec spec) {
  command_registry().push_back(std::move(spec));
  return true;
}

}  // namespace poise::app

int main(int argc, char** argv) {
  using poise::app::command_registry;
  CLI::App app{"Poise: whole-body humanoid controller with long-term balance constraints"};
  app.require_subcommand(1);

  auto& registry = command_registry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::vector<std::function<int()>> actions(registry.size());
  std::vector<CLI::App*> subs(registry.size());
  for (std::size_t i = 0; i < registry.size(); ++i) {
    subs[i] = app.add_subcommand(registry[i].name, registry[i].description);
    actions[i] = registry[i].setup(*subs[i]);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (std::size_t i = 0; i < subs.size(); ++i) {
      if (subs[i]->parsed())
        return actions[i]();
    }
  } catch (const std::exception& e) {
    std::cerr << "poise: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
