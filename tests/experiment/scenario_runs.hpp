// The project's scenarios as the closed-loop tests run them (test-only, header-only): by name
// under scenarios/ (POISE_SCENARIOS_DIR), each (name, mode) run once per test process and shared
// by every assertion that reads it, and a one-line account of a run for failure messages.
#pragma once

#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <utility>

#include "poise/experiment/closed_loop.hpp"
#include "poise/experiment/runner.hpp"
#include "poise/scenario/scenario.hpp"

namespace poise::experiment::testing {

// The closed-loop tests judge what the controller computes, not how fast the test machine is: a
// stall of the machine (14 ms of thread CPU time on one tick, seen in CI) reached the default
// solve budget and its fallback. Scenarios that set a time budget of their own keep it; the
// budget has tests of its own (ShortRun.ATinySolveBudgetStopsSolvesAndTheControllerGoesOn).
inline scenario::Scenario without_time_budget(scenario::Scenario s) {
  if (!s.controller.solve_budget)
    s.controller.solve_budget.emplace();
  if (!s.controller.solve_budget->time_ms)
    s.controller.solve_budget->time_ms = 0.0;
  return s;
}

// scenarios/NAME.yaml (NAME may hold a folder: "robots/taloslike_test1"), without a time budget.
inline scenario::Scenario scenario_named(const std::string& name) {
  return without_time_budget(
      scenario::load(std::filesystem::path(POISE_SCENARIOS_DIR) / (name + ".yaml")));
}

// The run of scenarios/NAME.yaml in `mode`, the first call runs it.
inline const RunResult& cached_run(const std::string& name, scenario::SimulationMode mode) {
  static std::map<std::pair<std::string, scenario::SimulationMode>, RunResult> cache;
  const auto key = std::make_pair(name, mode);
  auto found = cache.find(key);
  if (found == cache.end()) {
    RunOptions options;
    options.simulation = mode;
    found = cache.emplace(key, run(scenario_named(name), options)).first;
  }
  return found->second;
}

inline std::string describe(const Summary& s) {
  std::ostringstream out;
  out << s.scenario << " (" << s.simulation << "): fell " << s.fell;
  if (s.fall_time)
    out << " at " << *s.fall_time << " s (" << s.fall_reason << ")";
  out << ", " << s.steps << " steps, CoM moved " << s.com_displacement << " m (max "
      << s.com_max_displacement << " m), fallback ticks " << s.fallback_ticks << "; targets:";
  for (const auto& t : s.targets) {
    out << " [t " << t.t << ": reached "
        << (t.reached_time ? std::to_string(*t.reached_time) : std::string("never"))
        << ", min error " << t.min_error << "]";
  }
  return out.str();
}

}  // namespace poise::experiment::testing
