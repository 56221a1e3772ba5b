// The closed loop of one scenario: simulator state -> controller tick -> simulator step, with
// the scenario's hand target and pushes, for its duration or until a fall. Produces the
// per-tick samples and the summary (metrics.hpp), and optionally the run folder
// (summary.json, log.csv, recorded problems); docs/experiment.md.
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "poise/experiment/metrics.hpp"
#include "poise/scenario/scenario.hpp"
#include "poise/wbc/controller.hpp"

namespace poise::experiment {

struct RunOptions {
  // Folder for summary.json and log.csv (created if missing); empty: write nothing.
  std::filesystem::path out_dir;
  // Overrides the scenario's `simulation:`.
  std::optional<scenario::SimulationMode> simulation;
  // Folder for one hls JSON problem file per tick (tick_000123.json); empty: off. Recording
  // copies each tick's problem (allocates): meant for replay and debugging, not for timing.
  std::filesystem::path record_problems_dir;
  // A progress bar on stderr, drawn only if stderr is a terminal.
  bool progress = false;
};

struct RunResult {
  Summary summary;
  std::vector<TickSample> ticks;                 // one per control tick
  std::filesystem::path summary_path, log_path;  // empty when nothing was written
};

// The project's default robot model (used when a scenario has no `robot:`):
// robot::default_model_path(), found in the build or the installed tree.
std::filesystem::path default_robot_model();

// The scenario's `controller:` overrides written onto a controller configuration (one line per
// key of scenario::controller_keys()). step_duration sets the single support to
// step_duration - transitional double support; com_height disables com_height_from_state.
// Throws std::invalid_argument if step_duration is not longer than the TDS.
void apply_overrides(const scenario::ControllerOverrides& overrides, wbc::ControllerConfig& config);

// The controller configuration a scenario asks for: defaults, hand objective only with a hand
// target, then the overrides.
wbc::ControllerConfig controller_config(const scenario::Scenario& scenario);

// Runs the scenario. Throws std::runtime_error / std::invalid_argument for a model that does not
// load, a bad configuration, or an output folder that cannot be written.
RunResult run(const scenario::Scenario& scenario, const RunOptions& options = {});

// Writes `summary` as pretty-printed JSON; throws std::runtime_error naming the path on failure.
void write_summary(const std::filesystem::path& path, const Summary& summary);

// The robot site a scenario names (scenarios do not depend on the robot module).
robot::Site to_robot_site(scenario::SiteName site);

}  // namespace poise::experiment
