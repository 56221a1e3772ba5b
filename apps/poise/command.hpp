// The `poise` command line: each subcommand lives in its own cmd_*.cpp file and registers itself
// here, so adding a command never touches main.cpp.
#pragma once

#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdint>
#include <functional>
#include <string>
#include <system_error>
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

// Usage, at namespace scope in a cmd_*.cpp:  static const bool registered =
// register_command({...});
bool register_command(CommandSpec spec);

// A `--seed` value: digits only and at most 2^64 - 1, so "-1" is refused instead of wrapping and
// a longer number instead of saturating (CLI11 reads unsigned integers with strtoull).
inline const CLI::Validator kSeedValidator(
    [](std::string& text) -> std::string {
      std::uint64_t value = 0;
      const char* end = text.data() + text.size();
      const auto [stop, error] = std::from_chars(text.data(), end, value);
      if (text.empty() || error != std::errc() || stop != end)
        return "expected a non-negative integer (0 to 18446744073709551615), got '" + text + "'";
      return {};
    },
    "SEED");

}  // namespace poise::app
