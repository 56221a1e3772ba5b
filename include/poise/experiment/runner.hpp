// Running one scenario: its controller configuration, the whole closed loop (closed_loop.hpp) for
// its duration or until a fall, the per-tick samples and the summary (metrics.hpp), and
// optionally the run folder (summary.json, log.csv, recorded problems); docs/experiment.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "poise/experiment/closed_loop.hpp"
#include "poise/experiment/metrics.hpp"
#include "poise/robot/model.hpp"
#include "poise/scenario/scenario.hpp"
#include "poise/sim/disturbances.hpp"
#include "poise/sim/model_errors.hpp"
#include "poise/wbc/controller.hpp"

namespace poise::experiment {

// The project's default robot model (used when a scenario has no `robot:`):
// robot::default_model_path(), found in the build or the installed tree.
std::filesystem::path default_robot_model();

// `controller.hierarchy`: replaces config.hierarchy by the scenario's levels (a task named like
// one of the default table starts from that entry). Nothing without one. Throws wbc::TaskError
// naming the task (scenario_error() locates it in the file).
void apply_hierarchy(const scenario::ControllerOverrides& overrides, wbc::ControllerConfig& config);

// The configuration a scenario's controller starts from: `gait: fixed` names the paper's
// controller (wbc::ControllerConfig::paper(): its timeline, footstep orientations and hierarchy);
// otherwise the default controller.
wbc::ControllerConfig base_config(const scenario::ControllerOverrides& overrides);

// The scenario's `controller:` overrides written onto a controller configuration: one line per
// key of scenario::controller_keys() (gait, preview, solver and estimator fields; none is a
// task's), then `controller.tasks` by name (changed or added; naming a task switches it on unless
// it says enabled: false). `gait` sets the timeline only (base_config() picks the profile it
// names). step_duration sets the single support to
// step_duration - transitional double support; com_height disables com_height_from_state.
// Throws std::invalid_argument if step_duration is not longer than the TDS, wbc::TaskError for a
// bad task entry.
void apply_overrides(const scenario::ControllerOverrides& overrides, wbc::ControllerConfig& config);

// The reference a scenario's hand target gives its task (hand_target.task): its waypoints, each
// held until the next.
wbc::TaskParams hand_target_reference(const scenario::HandTarget& target);

// The controller configuration a scenario asks for: base_config(), the hand target as the reference
// of the task it names (`hand` unless hand_target.task says otherwise; the default table's `hand`
// is off when no hand target drives it and the file does not name it), then the overrides.
// The defaults are those of the scenario's robot (wbc::ControllerConfig(model): its walking
// geometry and standing keyframe); the one-argument form loads the robot itself.
wbc::ControllerConfig controller_config(const scenario::Scenario& scenario);
wbc::ControllerConfig controller_config(const scenario::Scenario& scenario,
                                        const robot::Model& model);

// The scenario's robot (`robot:`, a description or a model file; the shipped one when absent).
robot::Model load_robot(const scenario::Scenario& scenario);

// The scenario's imperfections as the simulator's model errors and the closed loop's sensing and
// actuation disturbances (one-to-one; docs/scenarios.md).
sim::ModelErrors model_errors(const scenario::ModelErrors& errors);
sim::DisturbanceConfig disturbance_config(const scenario::Imperfections& imperfections);

// A task's configuration error located in the scenario file:
//   "<file>:<line>: controller.tasks.<task>.<field>: <detail>"
// (the line of the field's value, or of its task's entry; "controller: task '...'" when the
// task is not in the file).
std::string scenario_error(const scenario::Scenario& scenario, const wbc::TaskError& error);

// The hierarchy the scenario's controller solves (wbc::Controller::hierarchy_description) and a
// text table of it (`poise run --print-hierarchy`).
wbc::TaskParams describe_hierarchy(const scenario::Scenario& scenario);
std::string format_hierarchy(const wbc::TaskParams& description);

// Runs the scenario. Throws std::runtime_error / std::invalid_argument for a model that does not
// load, a bad configuration (also: model errors or torque noise in the ideal simulation, which
// integrates the controller's q̈ and has neither masses nor torques to get wrong; a body a model
// error names that the model does not have), or an output folder that cannot be written.
RunResult run(const scenario::Scenario& scenario, const RunOptions& options = {});

// Writes `summary` as pretty-printed JSON; throws std::runtime_error naming the path on failure.
void write_summary(const std::filesystem::path& path, const Summary& summary);

// The robot site a scenario names: the one conversion between the mirrored site lists
// (scenario does not depend on robot, so scenario::SiteName is its own copy of robot::Site).
robot::Site to_robot_site(scenario::SiteName site);

}  // namespace poise::experiment
