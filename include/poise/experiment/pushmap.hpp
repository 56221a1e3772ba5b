// Push-robustness maps: one scenario pushed once per run, over a grid of impulse magnitudes,
// horizontal directions and instants (one site), each run judged on whether the robot falls
// within `observe` seconds after its push (docs/experiment.md, "Push maps").
//
// The grid expands into jobs; each job is one `poise run` of the scenario with the push added on
// the command line (`--push`, `--duration`), so the same job list runs locally in parallel
// (`poise pushmap`) or elsewhere (`--emit-jobs`: one command per line), and the map is built from
// the finished runs' summary.json files (`--collect`). Everything here is plain data and files;
// the processes are started by the `poise` command.
#pragma once

#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "poise/scenario/scenario.hpp"

namespace poise::experiment {

struct PushGrid {
  std::vector<double> magnitudes;  // N*s, > 0
  int directions = 8;              // evenly spaced horizontal directions, 0 deg = +x, CCW
  std::vector<double> instants;    // s, scenario time of the push, >= 0
  scenario::SiteName site = scenario::SiteName::kTorso;
  double observe = 5.0;  // s after the push: "survives" = no fall in this window

  // The d-th direction, deg (0 .. directions - 1).
  double direction_deg(int d) const { return 360.0 * d / directions; }
  // Throws std::invalid_argument naming the field (`what` prefixes the message).
  void validate(const std::string& what = "push grid") const;
};

// `count` instants spread evenly over [start, start + cycle): start + i cycle / count.
std::vector<double> cycle_instants(double start, double cycle, int count);

// The default grid: 10, 15, 20, 25, 30 N*s; 8 directions; 8 instants over one nominal gait cycle
// (two steps of 0.8 s) from the lift-off of the third step, 1.9 s (1.9, 2.1, ..., 3.3 s, the
// paper's push instant 2.5 s among them); the torso; 5 s.
PushGrid default_push_grid();

struct PushJob {
  int index = 0;
  double magnitude = 0.0;      // N*s
  double direction_deg = 0.0;  // 0 = +x, counter-clockwise
  double instant = 0.0;        // s
  scenario::Push push;         // the push itself (world-frame impulse)
  std::string dir;             // run folder relative to the map folder, "jobs/0007"
};

// Magnitude-major, then direction, then instant.
std::vector<PushJob> make_jobs(const PushGrid& grid);

// `--push` values of `poise run`: "T:X,Y,Z" or "T:X,Y,Z:SITE" (s, N*s world, site name).
std::string format_push_option(const scenario::Push& push);
// Throws std::invalid_argument naming the option and the expected form.
scenario::Push parse_push_option(std::string_view text);

// The job applied to a scenario: its push added, the duration cut to instant + observe.
void apply_job(const PushJob& job, double observe, scenario::Scenario& scenario);

// `poise run` arguments (after the program) that run one job into map_dir/job.dir.
std::vector<std::string> run_arguments(const PushJob& job, double observe,
                                       const std::filesystem::path& scenario_file,
                                       const std::filesystem::path& map_dir,
                                       const std::optional<scenario::SimulationMode>& simulation);
// One shell command line (arguments single-quoted where needed).
std::string shell_command(const std::string& program, const std::vector<std::string>& arguments);

struct PushOutcome {
  PushJob job;
  bool finished = false;                     // its summary.json exists and reads
  bool survived = false;                     // finished and no fall before instant + observe
  std::optional<double> fall_after;          // s after the push (negative: fell before it)
  std::string fall_reason;                   // as the simulator said
  std::optional<double> hand_error_at_push;  // m, no value without a hand target
  std::optional<double> hand_back_after;     // s after the push, see PushRecord::hand_back_time
  int steps = 0;                             // touchdowns in the whole run
  // The step timer's recovery (adaptive gait; see PushRecord::recovered_time): the touchdowns
  // from the push until its plan is capturable within the nominal step bounds again, and when
  // (s after the push). Empty with the fixed gait or when it never recovered.
  std::optional<int> recovery_steps;
  std::optional<double> recovered_after;
  // A survival that took at least two recovery steps (kMultiStepRecovery).
  bool multi_step() const;
};

// Recovery steps from which a survival is a multi-step (two-step or more) recovery.
inline constexpr int kMultiStepRecovery = 2;

struct PushMap {
  std::string scenario;                                // name
  std::filesystem::path scenario_file;                 // as given
  std::optional<scenario::SimulationMode> simulation;  // forced mode; empty: the scenario's
  PushGrid grid;
  std::vector<PushOutcome> outcomes;  // in job order

  int survived(double magnitude) const;    // of the finished jobs at that magnitude
  int multi_step(double magnitude) const;  // survivals with >= kMultiStepRecovery recovery steps
  int finished(double magnitude) const;
  // The same for one push direction (deg, as PushJob::direction_deg) at that magnitude.
  int survived(double magnitude, double direction_deg) const;
  int finished(double magnitude, double direction_deg) const;
};

// The outcome of one job from its run's summary.json content.
PushOutcome outcome_from_summary(const PushJob& job, double observe, const nlohmann::json& summary);

// The manifest written before any job runs (map_dir/jobs.json): scenario, simulation, grid, jobs.
void write_manifest(const std::filesystem::path& map_dir, const PushMap& map);
// Reads map_dir/jobs.json and every job's summary.json (missing ones: not finished). Throws
// std::runtime_error naming the file for a missing or unreadable manifest.
PushMap collect(const std::filesystem::path& map_dir);

nlohmann::json to_json(const PushMap& map);
// Writes map_dir/map.json; throws std::runtime_error naming the path on failure.
void write_map(const std::filesystem::path& map_dir, const PushMap& map);

// The terminal table: survivals (and multi-step recoveries) per magnitude, then per magnitude a
// direction x instant table of "ok" ("okN": survived with N >= 2 recovery steps) or the fall
// time after the push (s), "-" for an unfinished job, each direction's row ending with its
// survivals over the instants.
std::string format_tables(const PushMap& map);

}  // namespace poise::experiment
