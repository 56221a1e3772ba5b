// `poise pushmap SCENARIO [grid options] [--out DIR] [--jobs N]`: the push-robustness map of a
// scenario. Every push of the grid is one `poise run` of the scenario with that push added, run
// as parallel child processes (N at a time, default: the number of cores) with a progress bar;
// then DIR/map.json, a table on the terminal and one heat map per magnitude (tools/
// plot_pushmap.py). `--emit-jobs FILE` writes the runs as shell commands instead (one per line,
// for GNU parallel or a job array) and `--collect DIR` builds the map from finished runs.
// docs/experiment.md, "Push maps".
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "poise/experiment/plots.hpp"
#include "poise/experiment/pushmap.hpp"
#include "poise/scenario/scenario.hpp"

extern char** environ;

namespace poise::app {

namespace {

namespace fs = std::filesystem;

struct PushmapArgs {
  std::string scenario;
  std::string out;
  std::vector<double> magnitudes;
  int directions = 0;            // 0: the default grid's
  std::vector<double> instants;  // empty: the default grid's (or --cycle)
  std::vector<double> cycle;     // START,DURATION,COUNT
  std::string site;
  double observe = 0.0;  // 0: the default grid's
  std::string simulation;
  int jobs = 0;  // 0: the number of cores
  std::string emit_jobs;
  std::string collect;
  bool no_plots = false;
};

// The running program, so the children are this very build.
fs::path self_executable() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error)
    throw std::runtime_error("cannot find the poise executable (/proc/self/exe): " +
                             error.message());
  return self;
}

std::string clock_text(double seconds) {
  const int s = static_cast<int>(seconds + 0.5);
  char text[32];
  std::snprintf(text, sizeof(text), "%d:%02d", s / 60, s % 60);
  return text;
}

class Progress {
 public:
  explicit Progress(int total) : total_(total), tty_(isatty(fileno(stderr)) != 0) {}
  void update(int done, int fell, int failed) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int percent = total_ > 0 ? 100 * done / total_ : 100;
    if (!tty_ && percent / 10 == last_decile_ && done != total_)
      return;
    last_decile_ = percent / 10;
    constexpr int kWidth = 30;
    char bar[kWidth + 1];
    for (int i = 0; i < kWidth; ++i)
      bar[i] = i < percent * kWidth / 100 ? '#' : '.';
    bar[kWidth] = '\0';
    const std::string left = done > 0 && done < total_
                                 ? ", ~" + clock_text(elapsed / done * (total_ - done)) + " left"
                                 : "";
    std::fprintf(stderr, "%s[%s] %d/%d runs, %d fell%s, %s elapsed%s%s", tty_ ? "\r" : "", bar,
                 done, total_, fell,
                 failed > 0 ? (", " + std::to_string(failed) + " failed").c_str() : "",
                 clock_text(elapsed).c_str(), left.c_str(), tty_ ? "   " : "\n");
    std::fflush(stderr);
  }
  void finish() {
    if (tty_)
      std::fputs("\n", stderr);
  }

 private:
  int total_;
  bool tty_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// Starts `program args...` with stdout and stderr into `log`; returns the child's pid.
pid_t spawn(const fs::path& program, const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<std::string> storage = {program.string()};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : storage)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0)
    throw std::runtime_error("cannot start '" + program.string() + "': " + std::strerror(error));
  return pid;
}

experiment::PushGrid grid_from(const PushmapArgs& args) {
  experiment::PushGrid grid = experiment::default_push_grid();
  if (!args.magnitudes.empty())
    grid.magnitudes = args.magnitudes;
  if (args.directions > 0)
    grid.directions = args.directions;
  if (!args.instants.empty() && !args.cycle.empty())
    throw std::invalid_argument("--instants and --cycle: give one of them");
  if (!args.instants.empty())
    grid.instants = args.instants;
  if (!args.cycle.empty()) {
    if (args.cycle.size() != 3 || args.cycle[2] < 1 ||
        args.cycle[2] != static_cast<int>(args.cycle[2]))
      throw std::invalid_argument("--cycle: expected START,DURATION,COUNT (s, s, an integer >= 1)");
    grid.instants =
        experiment::cycle_instants(args.cycle[0], args.cycle[1], static_cast<int>(args.cycle[2]));
  }
  if (!args.site.empty()) {
    try {
      grid.site = scenario::parse_site_name(args.site);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--site: ") + e.what());
    }
  }
  if (args.observe != 0.0)
    grid.observe = args.observe;
  grid.validate("poise pushmap");
  return grid;
}

// Prints the tables, writes map.json and the heat maps.
int finish_map(const experiment::PushMap& map, const fs::path& dir, bool plots) {
  experiment::write_map(dir, map);
  std::cout << experiment::format_tables(map) << "\nmap:     " << (dir / "map.json").string()
            << "\n";
  if (plots) {
    const experiment::PlotOutcome outcome = experiment::make_pushmap_plots(dir);
    if (outcome.ok) {
      std::cout << "plots:   " << (dir / "pushmap.png").string() << ", "
                << (dir / "pushmap_<magnitude>.png").string() << "\n";
    } else {
      std::cerr << "poise pushmap: no plots: " << outcome.message << "\n";
    }
  }
  int unfinished = 0;
  for (const auto& o : map.outcomes)
    unfinished += o.finished ? 0 : 1;
  if (unfinished > 0) {
    std::cerr << "poise pushmap: " << unfinished
              << " run(s) without a summary.json (see their run.log)\n";
    return 1;
  }
  return 0;
}

int pushmap_command(const PushmapArgs& args) {
  if (!args.collect.empty()) {
    if (!args.scenario.empty() || !args.emit_jobs.empty())
      throw std::invalid_argument("--collect DIR takes no SCENARIO and no --emit-jobs");
    return finish_map(experiment::collect(args.collect), args.collect, !args.no_plots);
  }
  if (args.scenario.empty())
    throw std::invalid_argument("a SCENARIO (or --collect DIR) is required");

  const scenario::Scenario base = scenario::load(args.scenario);
  experiment::PushMap map;
  map.scenario = base.name;
  map.scenario_file = fs::absolute(args.scenario);
  // Every run is told the mode explicitly, so the map records what was simulated.
  map.simulation =
      args.simulation.empty() ? base.simulation : scenario::parse_simulation_mode(args.simulation);
  map.grid = grid_from(args);
  const fs::path dir = fs::absolute(args.out.empty() ? fs::path("runs") / ("pushmap_" + base.name)
                                                     : fs::path(args.out));
  const std::vector<experiment::PushJob> jobs = experiment::make_jobs(map.grid);
  for (const auto& job : jobs) {
    experiment::PushOutcome outcome;
    outcome.job = job;
    map.outcomes.push_back(outcome);
  }
  experiment::write_manifest(dir, map);
  const fs::path program = self_executable();

  if (!args.emit_jobs.empty()) {
    std::ofstream out(args.emit_jobs);
    if (!out)
      throw std::runtime_error("--emit-jobs: cannot write '" + args.emit_jobs + "'");
    for (const auto& job : jobs) {
      out << experiment::shell_command(
                 program.string(),
                 experiment::run_arguments(job, map.grid.observe, map.scenario_file, dir,
                                           map.simulation))
          << "\n";
    }
    if (!out)
      throw std::runtime_error("--emit-jobs: failed writing '" + args.emit_jobs + "'");
    std::cout << jobs.size() << " commands in " << args.emit_jobs << " (each writes "
              << (dir / "jobs/NNNN/summary.json").string() << "); then: poise pushmap --collect "
              << dir.string() << "\n";
    return 0;
  }

  const int workers = args.jobs > 0
                          ? args.jobs
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::cout << "push map of " << base.name << ": " << jobs.size() << " runs, " << workers
            << " at a time, into " << dir.string() << std::endl;
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  int done = 0, fell = 0, failed = 0;
  Progress progress(static_cast<int>(jobs.size()));
  progress.update(0, 0, 0);
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && static_cast<int>(running.size()) < workers) {
      const experiment::PushJob& job = jobs[next];
      const fs::path job_dir = dir / job.dir;
      fs::create_directories(job_dir);
      fs::remove(job_dir / "summary.json");  // a stale one would be collected as this run's
      running[spawn(
          program,
          experiment::run_arguments(job, map.grid.observe, map.scenario_file, dir, map.simulation),
          job_dir / "run.log")] = next;
      ++next;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0)
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    const auto found = running.find(pid);
    if (found == running.end())
      continue;
    const experiment::PushJob& job = jobs[found->second];
    running.erase(found);
    ++done;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      ++failed;
    } else {
      std::ifstream in(dir / job.dir / "summary.json");
      const nlohmann::json summary = nlohmann::json::parse(in, nullptr, false);
      if (!summary.is_discarded() && summary.value("fell", false))
        ++fell;
    }
    progress.update(done, fell, failed);
  }
  progress.finish();
  return finish_map(experiment::collect(dir), dir, !args.no_plots);
}

const bool registered = register_command(
    {"pushmap",
     "Push-robustness map: one run per push of a grid (magnitude x direction x instant), in "
     "parallel; map.json, a table and heat maps",
     [](CLI::App& sub) -> std::function<int()> {
       auto args = std::make_shared<PushmapArgs>();
       sub.add_option("scenario", args->scenario, "Scenario YAML file (docs/scenarios.md)");
       sub.add_option("--out", args->out, "Map folder (default runs/pushmap_<scenario name>/)");
       sub.add_option("--magnitudes", args->magnitudes, "Impulses, N*s (default 10,15,20,25,30)")
           ->delimiter(',');
       sub.add_option("--directions", args->directions,
                      "Number of evenly spaced horizontal directions, 0 deg = +x (default 8)")
           ->check(CLI::PositiveNumber);
       sub.add_option("--instants", args->instants, "Push times, s (default: --cycle 1.9,1.6,8)")
           ->delimiter(',');
       sub.add_option("--cycle", args->cycle,
                      "START,DURATION,COUNT: COUNT instants spread over [START, START+DURATION)")
           ->delimiter(',');
       sub.add_option("--site", args->site, "Where the pushes act (default torso)");
       sub.add_option("--observe", args->observe,
                      "Seconds after the push without a fall to survive (default 5)")
           ->check(CLI::PositiveNumber);
       sub.add_option("--simulation", args->simulation, "Override the scenario's simulation mode")
           ->check(CLI::IsMember({"physics", "ideal"}));
       sub.add_option("--jobs,-j", args->jobs, "Parallel runs (default: the number of cores)")
           ->check(CLI::PositiveNumber);
       sub.add_option("--emit-jobs", args->emit_jobs,
                      "Write one `poise run` command per line to FILE instead of running them");
       sub.add_option("--collect", args->collect,
                      "Build the map from the finished runs in DIR (written by --emit-jobs)");
       sub.add_flag("--no-plots", args->no_plots, "Do not call tools/plot_pushmap.py");
       return [args] { return pushmap_command(*args); };
     }});

}  // namespace

}  // namespace poise::app
