// Running one scenario: its controller configuration, the whole closed loop (closed_loop.hpp) for
// its duration or until a fall, the per-tick samples and the summary (metrics.hpp), and
// optionally the run folder (summary.json, log.csv, recorded problems); docs/experiment.md.
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "poise/experiment/closed_loop.hpp"
#include "poise/experiment/metrics.hpp"
#include "poise/scenario/scenario.hpp"
#include "poise/wbc/controller.hpp"

namespace poise::experiment {

// The project's default robot model (used when a scenario has no `robot:`):
// robot::default_model_path(), found in the build or the installed tree.
std::filesystem::path default_robot_model();

// The scenario's `controller:` overrides written onto a controller configuration (one line per
// key of scenario::controller_keys()). step_duration sets the single support to
// step_duration - transitional double support; com_height disables com_height_from_state.
// Throws std::invalid_argument if step_duration is not longer than the TDS.
void apply_overrides(const scenario::ControllerOverrides& overrides, wbc::ControllerConfig& config);

// The `hand` task's reference for a scenario's hand target: its waypoints, each held until the
// next.
wbc::TaskParams hand_target_reference(const scenario::HandTarget& target);

// The controller configuration a scenario asks for: defaults, the hand target as the `hand`
// task's reference (no hand task without one), then the overrides.
wbc::ControllerConfig controller_config(const scenario::Scenario& scenario);

// Runs the scenario. Throws std::runtime_error / std::invalid_argument for a model that does not
// load, a bad configuration, or an output folder that cannot be written.
RunResult run(const scenario::Scenario& scenario, const RunOptions& options = {});

// Writes `summary` as pretty-printed JSON; throws std::runtime_error naming the path on failure.
void write_summary(const std::filesystem::path& path, const Summary& summary);

// The robot site a scenario names (scenarios do not depend on the robot module).
robot::Site to_robot_site(scenario::SiteName site);

}  // namespace poise::experiment
