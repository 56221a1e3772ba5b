// The figures of a run folder (tools/plot_run.py) and of a push map (tools/plot_pushmap.py),
// drawn by matplotlib in a child process.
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

// tools/plot_pushmap.py in Poise's data folder; throws like data_dir().
std::filesystem::path pushmap_plot_script();

// Runs `python3 tools/plot_pushmap.py map_dir`: one heat map per magnitude
// (map_dir/pushmap_<magnitude>.png) and all of them in one figure (map_dir/pushmap.png), from
// map_dir/map.json. Never throws, like make_plots.
PlotOutcome make_pushmap_plots(const std::filesystem::path& map_dir);

}  // namespace poise::experiment
