#include "poise/experiment/runner.hpp"

#include "poise/wbc/controller.hpp"
#include "poise/wbc/registry.hpp"

#include <unistd.h>
#include <algorithm>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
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

// Task settings made by the controller keys, "task.field", so that controller.tasks cannot set
// them a second time.
using SetFields = std::set<std::string>;

void set_param(wbc::ControllerConfig& c, const std::optional<double>& value, const char* key,
               const char* task, const char* param, SetFields& set) {
  if (!value)
    return;
  task_of_key(c, key, task).params[param] = *value;
  set.insert(std::string(task) + "." + param);
}

void set_weight(wbc::ControllerConfig& c, const std::optional<double>& value, const char* key,
                const char* task, SetFields& set) {
  if (!value)
    return;
  task_of_key(c, key, task).weight = *value;
  set.insert(std::string(task) + ".weight");
}

[[noreturn]] void set_twice(const std::string& task, const std::string& field) {
  throw wbc::TaskError(task, field,
                       "set twice: also by a controller key of the same scenario (give one)");
}

// A task of the hierarchy changed by an entry, or a new one from it.
void apply_entry(const scenario::TaskEntry& e, wbc::ControllerConfig& c, const SetFields& set) {
  const wbc::TaskRegistry& registry = wbc::TaskRegistry::global();
  wbc::TaskSpec* spec = c.hierarchy.find(e.name);
  if (spec == nullptr) {
    const std::string type = e.type.value_or(e.name);
    if (registry.find(type) == nullptr) {
      std::string list;
      for (const auto& n : registry.names())
        list += (list.empty() ? "" : ", ") + n;
      throw wbc::TaskError(e.name, "type",
                           e.type ? "unknown task type '" + type + "'; registered types: " + list
                                  : "missing: a new task needs a type; registered types: " + list);
    }
    spec = &c.hierarchy.add(e.name, type);
  } else if (e.type && *e.type != spec->type) {
    throw wbc::TaskError(e.name, "type",
                         "task '" + e.name + "' is a " + spec->type +
                             "; a task of another type needs a name of its own");
  }
  spec->enabled = e.enabled.value_or(true);
  if (e.level)
    spec->level = *e.level;
  if (e.weight) {
    if (set.count(e.name + ".weight"))
      set_twice(e.name, "weight");
    spec->weight = *e.weight;
  }
  for (auto it = e.params.begin(); it != e.params.end(); ++it) {
    if (set.count(e.name + "." + it.key()))
      set_twice(e.name, it.key());
    spec->params[it.key()] = it.value();
  }
}

}  // namespace

void apply_hierarchy(const scenario::ControllerOverrides& o, wbc::ControllerConfig& c) {
  if (!o.hierarchy)
    return;
  const wbc::Hierarchy defaults = c.hierarchy;
  c.hierarchy = wbc::Hierarchy{};
  for (const auto& level : *o.hierarchy) {
    for (const scenario::TaskEntry& e : level) {
      const wbc::TaskSpec* known = defaults.find(e.name);
      if (known != nullptr && (!e.type || *e.type == known->type)) {
        wbc::TaskSpec spec = *known;
        spec.level = e.level.value_or(0.0);
        c.hierarchy.add(spec);
      }
      apply_entry(e, c, {});
      c.hierarchy.at(e.name).level = e.level.value_or(0.0);
    }
  }
}

// The hand task's max_error (m): the paper's, and the adaptive gait's default. Saturated, the
// hand's PD (critical damping kd = 2 sqrt(kp)) pulls at kp max_error / kd = sqrt(kp) max_error / 2:
// 0.24 m/s at kp 10 and 0.15 m, about the fixed gait's fastest walk (0.2 m per 0.8 s step);
// 0.40 m/s at 0.25 m, within the adaptive gait's (0.2 m per 0.4 s step at its fastest cadence).
// Not more: at 0.3 m the harder pull back after a push made the mirror of Test 2 (pushes -y at
// 2.5 s, +x at 7 s) fall at 3.9 s (docs/notes/push-recovery.md).
constexpr double kPaperHandMaxError = 0.15;
constexpr double kAdaptiveHandMaxError = 0.25;

void apply_overrides(const scenario::ControllerOverrides& o, wbc::ControllerConfig& c) {
  SetFields set;
  if (o.capturability) {
    task_of_key(c, "capturability", "capturability").enabled = *o.capturability;
    set.insert("capturability.enabled");
  }
  if (o.gait)
    c.gait.adaptive = *o.gait == scenario::GaitMode::kAdaptive;
  if (o.turning)
    c.turning.enabled = *o.turning;
  // The adaptive gait can walk faster than the paper's: the hand's pull saturates at 0.25 m
  // instead of 0.15 m (docs/scenarios.md, `gait`), unless the scenario sets max_error itself.
  if (c.gait.adaptive) {
    wbc::TaskSpec* hand = c.hierarchy.find("hand");
    if (hand != nullptr && hand->type == "site_position" &&
        (!hand->params.contains("max_error") || hand->params["max_error"] == kPaperHandMaxError)) {
      hand->params["max_error"] = kAdaptiveHandMaxError;
    }
  }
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
  if (o.step_length) {
    c.preview.step_x_range[1] = *o.step_length;
    c.preview.recovery_step_x_range[1] =
        std::max(c.preview.recovery_step_x_range[1], *o.step_length);
  }
  assign_if(o.max_step_turn, c.preview.max_step_turn);
  if (o.com_height) {
    c.preview.com_height = *o.com_height;
    c.com_height_from_state = false;
  }
  set_param(c, o.hand_kp, "hand_kp", "hand", "kp", set);
  set_param(c, o.posture_kp, "posture_kp", "posture", "kp", set);
  set_param(c, o.torso_kp, "torso_kp", "torso_orientation", "kp", set);
  set_param(c, o.swing_kp, "swing_kp", "swing_orientation", "kp", set);
  set_param(c, o.com_height_kp, "com_height_kp", "com_height", "kp", set);
  set_weight(c, o.hand_weight, "hand_weight", "hand", set);
  set_weight(c, o.posture_weight, "posture_weight", "posture", set);
  set_weight(c, o.swing_jerk_weight, "swing_jerk_weight", "swing_jerk", set);
  set_weight(c, o.cop_centering_weight, "cop_centering_weight", "cop_centering", set);
  set_weight(c, o.cop_velocity_weight, "cop_velocity_weight", "cop_velocity", set);
  assign_if(o.max_iterations, c.solver.max_iterations);
  assign_if(o.com_disturbance_gain, c.com_disturbance.gain);
  assign_if(o.com_disturbance_max_offset, c.com_disturbance.max_offset);
  assign_if(o.velocity_filter, c.velocity_filter.gain);
  assign_if(o.joint_disturbance_gain, c.joint_disturbance.gain);
  for (const scenario::TaskEntry& e : o.tasks) {
    if (e.enabled == std::optional<bool>(false) || !set.count(e.name + ".enabled"))
      apply_entry(e, c, set);
    else
      set_twice(e.name, "enabled");
  }
}

sim::ModelErrors model_errors(const scenario::ModelErrors& e) {
  sim::ModelErrors out;
  for (const auto& m : e.mass)
    out.mass.push_back({m.body, m.scale, m.random, m.random_min, m.random_max, m.origin});
  for (const auto& c : e.com_shift)
    out.com_shift.push_back({c.body, c.offset_body, c.origin});
  out.friction_scale = e.friction;
  out.friction_origin = e.friction_origin;
  out.torque_limit_scale = e.torque_limits;
  out.torque_limit_origin = e.torque_limits_origin;
  return out;
}

sim::DisturbanceConfig disturbance_config(const scenario::Imperfections& im) {
  sim::DisturbanceConfig out;
  const scenario::SensorNoise& n = im.sensor_noise;
  // q's deviation (rad) covers the joint angles and the base orientation, v's (rad/s) the joint
  // velocities and the base angular velocity.
  out.sensor = {n.q, n.v, n.base_position, n.q, n.base_velocity, n.v};
  out.delay_ticks = im.delay;
  out.torque = {im.torque_noise.absolute, im.torque_noise.relative};
  return out;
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

namespace {

bool names_task(const scenario::ControllerOverrides& o, const std::string& name) {
  for (const scenario::TaskEntry& e : o.tasks) {
    if (e.name == name)
      return true;
  }
  if (o.hierarchy) {
    for (const auto& level : *o.hierarchy) {
      for (const scenario::TaskEntry& e : level) {
        if (e.name == name)
          return true;
      }
    }
  }
  return false;
}

// The entry of the file that last configures `task` (controller.tasks wins over hierarchy).
const scenario::TaskEntry* entry_of(const scenario::ControllerOverrides& o,
                                    const std::string& task) {
  const scenario::TaskEntry* found = nullptr;
  if (o.hierarchy) {
    for (const auto& level : *o.hierarchy) {
      for (const scenario::TaskEntry& e : level) {
        if (e.name == task)
          found = &e;
      }
    }
  }
  for (const scenario::TaskEntry& e : o.tasks) {
    if (e.name == task)
      found = &e;
  }
  return found;
}

}  // namespace

std::string scenario_error(const scenario::Scenario& scenario, const wbc::TaskError& error) {
  std::ostringstream out;
  out << (scenario.source.empty() ? std::string("<scenario>") : scenario.source.string());
  const scenario::TaskEntry* entry =
      error.task().empty() ? nullptr : entry_of(scenario.controller, error.task());
  if (entry == nullptr) {
    out << ": controller: " << error.what();
    return out.str();
  }
  const int line = entry->line_of(error.field());
  if (line > 0)
    out << ":" << line;
  out << ": " << entry->field << (error.field().empty() ? "" : "." + error.field()) << ": "
      << error.detail();
  return out.str();
}

wbc::ControllerConfig controller_config(const scenario::Scenario& scenario) {
  wbc::ControllerConfig config;
  try {
    apply_hierarchy(scenario.controller, config);
    // The scenario's hand target is the `hand` task's reference; without one (and without the
    // file naming the task) there is no hand objective at all.
    wbc::TaskSpec* hand = config.hierarchy.find("hand");
    if (scenario.hand_target) {
      if (hand == nullptr) {
        throw std::invalid_argument(
            scenario.source.string() +
            ": hand_target: the controller's hierarchy has no task named 'hand' to take it");
      }
      for (const scenario::TaskEntry& e : scenario.controller.tasks) {
        if (e.name == "hand" && (e.params.contains("target") || e.params.contains("site")))
          throw wbc::TaskError("hand", e.params.contains("target") ? "target" : "site",
                               "set twice: also by hand_target (give one)");
      }
      hand->params["site"] = scenario::to_string(scenario.hand_target->site);
      hand->params["target"] = hand_target_reference(*scenario.hand_target);
    } else if (hand != nullptr && !names_task(scenario.controller, "hand")) {
      hand->enabled = false;
    }
    apply_overrides(scenario.controller, config);
    config.validate();
  } catch (const wbc::TaskError& e) {
    throw std::invalid_argument(scenario_error(scenario, e));
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    if (message.rfind(scenario.source.string(), 0) == 0 && !scenario.source.empty())
      throw;
    throw std::invalid_argument(scenario.source.string() + ": controller: " + message);
  }
  return config;
}

wbc::TaskParams describe_hierarchy(const scenario::Scenario& scenario) {
  const std::filesystem::path model_path =
      scenario.robot.empty() ? default_robot_model() : scenario.robot;
  const robot::Model model = robot::Model::load(model_path.string());
  try {
    const wbc::Controller controller(model, controller_config(scenario));
    return controller.hierarchy_description();
  } catch (const wbc::TaskError& e) {
    throw std::invalid_argument(scenario_error(scenario, e));
  }
}

std::string format_hierarchy(const wbc::TaskParams& d) {
  std::ostringstream out;
  char line[256];
  for (const auto& level : d.at("levels")) {
    std::snprintf(line, sizeof line, "level %d (configured %g): %d rows, %d bounds\n",
                  level.at("level").get<int>(), level.at("configured_level").get<double>(),
                  level.at("rows").get<int>(), level.at("bounds").get<int>());
    out << line;
    for (const auto& t : level.at("tasks")) {
      std::snprintf(line, sizeof line, "  %-20s %-18s %3d %-12s weight %g",
                    t.at("name").get<std::string>().c_str(),
                    t.at("type").get<std::string>().c_str(), t.at("rows").get<int>(),
                    t.at("kind").get<std::string>().c_str(), t.at("weight").get<double>());
      out << line;
      const auto& params = t.at("params");
      if (!params.empty())
        out << "  " << params.dump();
      out << "\n";
    }
  }
  for (const auto& t : d.at("disabled"))
    out << "off: " << t.at("name").get<std::string>() << " (" << t.at("type").get<std::string>()
        << ")\n";
  out << d.at("variables").get<int>() << " variables\n";
  return out.str();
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
