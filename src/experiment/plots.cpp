#include "poise/experiment/plots.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <stdexcept>

#include "poise/robot/data_dir.hpp"

namespace poise::experiment {

namespace {

// Single-quoted for /bin/sh: the only character to escape is the quote itself.
std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (const char c : text)
    out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Debian's interpreter carries python3-matplotlib; another python3 earlier in PATH (pyenv,
// a virtualenv) usually does not, so prefer /usr/bin/python3 when it exists.
std::string python_interpreter() {
  return std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

}  // namespace

std::filesystem::path plot_script() {
  return robot::data_dir() / "tools" / "plot_run.py";
}

std::filesystem::path pushmap_plot_script() {
  return robot::data_dir() / "tools" / "plot_pushmap.py";
}

namespace {

// Exit status 127: the shell found no python3; 3: the script found no matplotlib.
PlotOutcome run_plot_script(const std::filesystem::path& script, const std::filesystem::path& dir) {
  if (!std::filesystem::exists(script)) {
    return {false, "plot script '" + script.string() + "' not found"};
  }
  const std::string command = python_interpreter() + " " + shell_quote(script.string()) + " " +
                              shell_quote(dir.string()) + " >/dev/null";
  const int status = std::system(command.c_str());
  if (status == -1 || !WIFEXITED(status))
    return {false, "could not run python3"};
  switch (WEXITSTATUS(status)) {
    case 0:
      return {true, ""};
    case 127:
      return {false, "python3 not found (install python3 and python3-matplotlib)"};
    case 3:
      return {false, "matplotlib missing (install python3-matplotlib)"};
    default:
      return {false, script.filename().string() + " failed with exit status " +
                         std::to_string(WEXITSTATUS(status))};
  }
}

}  // namespace

PlotOutcome make_plots(const std::filesystem::path& run_dir) {
  try {
    return run_plot_script(plot_script(), run_dir);
  } catch (const std::runtime_error& e) {  // no data folder
    return {false, e.what()};
  }
}

PlotOutcome make_pushmap_plots(const std::filesystem::path& map_dir) {
  try {
    return run_plot_script(pushmap_plot_script(), map_dir);
  } catch (const std::runtime_error& e) {
    return {false, e.what()};
  }
}

}  // namespace poise::experiment
