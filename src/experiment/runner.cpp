#include "poise/experiment/runner.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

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
  return POISE_HRP2LIKE_MODEL;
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
  if (o.gait)
    c.gait.adaptive = *o.gait == scenario::GaitMode::kAdaptive;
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
  // TUNING HOOK (not to be committed)
  if (const char* tune = std::getenv("POISE_TUNE")) {
    std::string all(tune);
    std::size_t pos = 0;
    while (pos < all.size()) {
      const std::size_t end = std::min(all.find(',', pos), all.size());
      const std::string item = all.substr(pos, end - pos);
      pos = end + 1;
      const std::size_t eq = item.find('=');
      const std::string key = item.substr(0, eq);
      const double val = std::stod(item.substr(eq + 1));
      if (key == "w_am") config.levels.angular_momentum.weight = val;
      else if (key == "am") config.levels.angular_momentum.enabled = val != 0;
      else if (key == "am_level") config.levels.angular_momentum.level = static_cast<int>(val);
      else if (key == "am_kd") config.gains.angular_momentum_kd = val;
      else if (key == "current_cop") config.levels.current_cop.enabled = val != 0;
      else if (key == "current_cop_level") config.levels.current_cop.level = static_cast<int>(val);
      else if (key == "req_x") config.timing.required_margin.x() = val;
      else if (key == "req_y") config.timing.required_margin.y() = val;
      else if (key == "switch") config.timing.switch_margin = val;
      else if (key == "cop_x") config.preview.cop_half_size.x() = val;
      else if (key == "cop_y") config.preview.cop_half_size.y() = val;
      else if (key == "step_x") config.preview.step_x_range = Eigen::Vector2d(-val, val);
      else if (key == "width_max") config.preview.step_lateral_range[1] = val;
      else if (key == "width_min") config.preview.step_lateral_range[0] = val;
      else if (key == "hand_w") config.levels.hand.weight = val;
      else if (key == "acc_max") config.timing.max_swing_acceleration = val;
      else throw std::invalid_argument("POISE_TUNE: unknown " + key);
    }
  }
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
