// The run folder's figures, drawn by tools/plot_run.py (matplotlib) in a child process.
#pragma once

#include <filesystem>
#include <string>

namespace poise::experiment {

// tools/plot_run.py in Poise's data folder (robot::data_dir()); throws like data_dir().
std::filesystem::path plot_script();

struct PlotOutcome {
  bool ok = false;
  std::string message;  // what went wrong (python3 or matplotlib missing, script error)
};

// Runs `python3 tools/plot_run.py run_dir` (the script falls back to Debian's /usr/bin/python3
// if the python3 on PATH lacks matplotlib). Never throws: a missing python3 or matplotlib is
// reported in the outcome so that a run still succeeds without plots.
PlotOutcome make_plots(const std::filesystem::path& run_dir);

}  // namespace poise::experiment
