#include "poise/experiment/runner.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "poise/robot/data_dir.hpp"

namespace poise::experiment {

namespace {

class ProgressBar {
 public:
  ProgressBar(bool wanted, int total) : enabled_(wanted && isatty(fileno(stderr))), total_(total) {}
  void update(int done, double t) {
    if (!enabled_ || total_ <= 0)
      return;
    const int percent = static_cast<int>(100.0 * done / total_);
    if (percent == last_percent_)
      return;
    last_percent_ = percent;
    constexpr int kWidth = 40;
    char bar[kWidth + 1];
    const int filled = percent * kWidth / 100;
    for (int i = 0; i < kWidth; ++i)
      bar[i] = i < filled ? '#' : '.';
    bar[kWidth] = '\0';
    std::fprintf(stderr, "\r[%s] %3d%%  t = %6.2f s", bar, percent, t);
    std::fflush(stderr);
  }
  void finish() {
    if (enabled_)
      std::fputs("\n", stderr);
  }

 private:
  bool enabled_;
  int total_;
  int last_percent_ = -1;
};

}  // namespace

std::filesystem::path default_robot_model() {
  return robot::default_model_path();
}

namespace {

// An override that the scenario sets replaces the default; an absent one leaves it.
template <class T, class U>
void assign_if(const std::optional<T>& value, U& field) {
  if (value)
    field = *value;
}

}  // namespace

void apply_overrides(const scenario::ControllerOverrides& o, wbc::ControllerConfig& c) {
  assign_if(o.capturability, c.capturability);
  assign_if(o.preview_intervals, c.preview.intervals);
  assign_if(o.preview_interval, c.preview.interval);
  assign_if(o.tds_duration, c.gait.transitional_double_support);
  if (o.step_duration) {
    const double single = *o.step_duration - c.gait.transitional_double_support;
    if (!(single > 0.0)) {
      throw std::invalid_argument(
          "controller.step_duration: expected a value longer than the transitional double "
          "support (" +
          std::to_string(c.gait.transitional_double_support) + " s), got " +
          std::to_string(*o.step_duration));
    }
    c.gait.single_support = single;
  }
  assign_if(o.initial_double_support, c.gait.initial_double_support);
  assign_if(o.step_height, c.preview.step_height);
  if (o.com_height) {
    c.preview.com_height = *o.com_height;
    c.com_height_from_state = false;
  }
  assign_if(o.hand_kp, c.gains.hand_kp);
  assign_if(o.posture_kp, c.gains.posture_kp);
  assign_if(o.torso_kp, c.gains.torso_kp);
  assign_if(o.swing_kp, c.gains.swing_kp);
  assign_if(o.com_height_kp, c.gains.com_height_kp);
  assign_if(o.hand_weight, c.levels.hand.weight);
  assign_if(o.posture_weight, c.levels.posture.weight);
  assign_if(o.swing_jerk_weight, c.levels.swing_jerk.weight);
  assign_if(o.cop_centering_weight, c.levels.cop_centering.weight);
  assign_if(o.cop_velocity_weight, c.levels.cop_velocity.weight);
  assign_if(o.max_iterations, c.solver.max_iterations);
}

wbc::ControllerConfig controller_config(const scenario::Scenario& scenario) {
  wbc::ControllerConfig config;
  config.hand_objective = scenario.hand_target.has_value();
  apply_overrides(scenario.controller, config);
  try {
    config.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(scenario.source.string() + ": controller: " + e.what());
  }
  return config;
}

void write_summary(const std::filesystem::path& path, const Summary& summary) {
  std::ofstream out(path);
  if (!out)
    throw std::runtime_error("cannot write '" + path.string() + "'");
  out << to_json(summary).dump(2) << "\n";
  if (!out)
    throw std::runtime_error("failed writing '" + path.string() + "'");
}

RunResult run(const scenario::Scenario& scenario, const RunOptions& options) {
  ClosedLoop loop(scenario, options);
  ProgressBar progress(options.progress, loop.num_ticks());
  while (!loop.done()) {
    loop.step();
    progress.update(loop.ticks_done(), loop.time());
  }
  progress.finish();
  return loop.finish();
}

robot::Site to_robot_site(scenario::SiteName site) {
  switch (site) {
    case scenario::SiteName::kLeftSole:
      return robot::Site::kLeftSole;
    case scenario::SiteName::kRightSole:
      return robot::Site::kRightSole;
    case scenario::SiteName::kRightHand:
      return robot::Site::kRightHand;
    case scenario::SiteName::kLeftHand:
      return robot::Site::kLeftHand;
    case scenario::SiteName::kTorso:
      return robot::Site::kTorso;
    case scenario::SiteName::kHead:
      return robot::Site::kHead;
  }
  throw std::invalid_argument("unknown scenario site");
}

}  // namespace poise::experiment
