// The `poise` command line: each subcommand lives in its own cmd_*.cpp file and registers itself
// here, so adding a command never touches main.cpp.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace poise::app {

// A subcommand's setup: adds its options to `sub` and returns the action to run when chosen.
// The action returns the process exit code.
using CommandSetup = std::function<std::function<int()>(CLI::App& sub)>;

struct CommandSpec {
  std::string name;
  std::string description;
  CommandSetup setup;
};

std::vector<CommandSpec>& command_registry();

// Usage, at namespace scope in a cmd_*.cpp:  static const bool registered = register_command({...});
bool register_command(CommandSpec spec);

}  // namespace poise::app
