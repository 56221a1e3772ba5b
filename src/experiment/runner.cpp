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

namespace {

// The task a controller key sets something of; the hierarchy must hold it.
wbc::TaskSpec& task_of_key(wbc::ControllerConfig& c, const char* key, const char* task) {
  wbc::TaskSpec* spec = c.hierarchy.find(task);
  if (spec == nullptr) {
    throw std::invalid_argument(std::string("controller.") + key + ": the hierarchy has no task '" +
                                task + "' to set");
  }
  return *spec;
}

void set_param(wbc::ControllerConfig& c, const std::optional<double>& value, const char* key,
               const char* task, const char* param) {
  if (value)
    task_of_key(c, key, task).params[param] = *value;
}

void set_weight(wbc::ControllerConfig& c, const std::optional<double>& value, const char* key,
                const char* task) {
  if (value)
    task_of_key(c, key, task).weight = *value;
}

}  // namespace

void apply_overrides(const scenario::ControllerOverrides& o, wbc::ControllerConfig& c) {
  if (o.capturability)
    task_of_key(c, "capturability", "capturability").enabled = *o.capturability;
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
  set_param(c, o.hand_kp, "hand_kp", "hand", "kp");
  set_param(c, o.posture_kp, "posture_kp", "posture", "kp");
  set_param(c, o.torso_kp, "torso_kp", "torso_orientation", "kp");
  set_param(c, o.swing_kp, "swing_kp", "swing_orientation", "kp");
  set_param(c, o.com_height_kp, "com_height_kp", "com_height", "kp");
  set_weight(c, o.hand_weight, "hand_weight", "hand");
  set_weight(c, o.posture_weight, "posture_weight", "posture");
  set_weight(c, o.swing_jerk_weight, "swing_jerk_weight", "swing_jerk");
  set_weight(c, o.cop_centering_weight, "cop_centering_weight", "cop_centering");
  set_weight(c, o.cop_velocity_weight, "cop_velocity_weight", "cop_velocity");
  assign_if(o.max_iterations, c.solver.max_iterations);
}

wbc::TaskParams hand_target_reference(const scenario::HandTarget& target) {
  wbc::TaskParams waypoints = wbc::TaskParams::array();
  for (const scenario::Waypoint& w : target.waypoints) {
    waypoints.push_back(
        {{"t", w.t},
         {"position", {w.position_world.x(), w.position_world.y(), w.position_world.z()}}});
  }
  return {{"waypoints", waypoints}, {"interpolation", "step"}};
}

wbc::ControllerConfig controller_config(const scenario::Scenario& scenario) {
  wbc::ControllerConfig config;
  // The scenario's hand target is the `hand` task's reference; without one there is no hand
  // objective at all.
  wbc::TaskSpec& hand = config.hierarchy.at("hand");
  if (scenario.hand_target) {
    hand.params["site"] = scenario::to_string(scenario.hand_target->site);
    hand.params["target"] = hand_target_reference(*scenario.hand_target);
  } else {
    hand.enabled = false;
  }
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
