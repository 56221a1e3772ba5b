#include "poise/experiment/runner.hpp"

#include "poise/wbc/controller.hpp"
#include "poise/wbc/registry.hpp"

#include <unistd.h>
#include <algorithm>

#include <cstdio>
#include <fstream>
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

// A task of the hierarchy changed by an entry, or a new one from it.
void apply_entry(const scenario::TaskEntry& e, wbc::ControllerConfig& c) {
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
  if (e.weight)
    spec->weight = *e.weight;
  for (auto it = e.params.begin(); it != e.params.end(); ++it)
    spec->params[it.key()] = it.value();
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
      apply_entry(e, c);
      c.hierarchy.at(e.name).level = e.level.value_or(0.0);
    }
  }
}

void apply_overrides(const scenario::ControllerOverrides& o, wbc::ControllerConfig& c) {
  if (o.gait)
    c.gait.adaptive = *o.gait == scenario::GaitMode::kAdaptive;
  if (o.turning)
    c.turning.enabled = *o.turning;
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
  assign_if(o.max_iterations, c.solver.max_iterations);
  if (o.solve_budget) {
    assign_if(o.solve_budget->time_ms, c.solve_budget.time_ms);
    assign_if(o.solve_budget->iterations, c.solve_budget.iterations);
    assign_if(o.solve_budget->wall_clock, c.solve_budget.wall_clock);
  }
  assign_if(o.com_disturbance_gain, c.com_disturbance.gain);
  assign_if(o.com_disturbance_max_offset, c.com_disturbance.max_offset);
  assign_if(o.velocity_filter, c.velocity_filter.gain);
  assign_if(o.joint_disturbance_gain, c.joint_disturbance.gain);
  assign_if(o.joint_disturbance_max_acceleration, c.joint_disturbance.max_acceleration);
  if (o.joint_disturbance_hold_in_contact)
    c.joint_disturbance.hold_in_contact = *o.joint_disturbance_hold_in_contact;
  for (const scenario::TaskEntry& e : o.tasks)
    apply_entry(e, c);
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

wbc::ControllerConfig base_config(const scenario::ControllerOverrides& overrides) {
  const bool paper = overrides.gait && *overrides.gait == scenario::GaitMode::kFixed;
  return paper ? wbc::ControllerConfig::paper() : wbc::ControllerConfig{};
}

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

robot::Model load_robot(const scenario::Scenario& scenario) {
  const std::filesystem::path path =
      scenario.robot.empty() ? default_robot_model() : scenario.robot;
  try {
    return robot::Model::load(path.string());
  } catch (const std::invalid_argument& e) {
    // A bad robot description: its own file and line, reached through this scenario.
    throw std::invalid_argument(
        std::string(e.what()) + " (robot of " +
        (scenario.source.empty() ? std::string("the scenario") : scenario.source.string()) + ")");
  }
}

wbc::ControllerConfig controller_config(const scenario::Scenario& scenario) {
  return controller_config(scenario, load_robot(scenario));
}

wbc::ControllerConfig controller_config(const scenario::Scenario& scenario,
                                        const robot::Model& model) {
  wbc::ControllerConfig config = base_config(scenario.controller);
  config.apply_robot(model);
  try {
    apply_hierarchy(scenario.controller, config);
    apply_overrides(scenario.controller, config);
    // The scenario's hand target is the reference of the task it names (hand_target.task; a task
    // of the default table or one the file adds).
    if (const auto& target = scenario.hand_target) {
      wbc::TaskSpec* task = config.hierarchy.find(target->task);
      if (task == nullptr) {
        throw std::invalid_argument(scenario.source.string() +
                                    ": hand_target.task: the controller's hierarchy has no task "
                                    "named '" +
                                    target->task + "' to take the hand target");
      }
      for (const scenario::TaskEntry& e : scenario.controller.tasks) {
        if (e.name == target->task && (e.params.contains("target") || e.params.contains("site")))
          throw wbc::TaskError(e.name, e.params.contains("target") ? "target" : "site",
                               "set twice: also by hand_target (give one)");
      }
      task->params["site"] = scenario::to_string(target->site);
      task->params["target"] = hand_target_reference(*target);
    }
    // The default table's hand task has no reference of its own: without a hand target driving
    // it (and without the file naming it) there is no hand objective at all.
    const std::string hand = scenario::kDefaultTargetTask;
    wbc::TaskSpec* default_hand = config.hierarchy.find(hand);
    const bool driven = scenario.hand_target && scenario.hand_target->task == hand;
    if (default_hand != nullptr && !driven && !names_task(scenario.controller, hand))
      default_hand->enabled = false;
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
  const robot::Model model = load_robot(scenario);
  try {
    const wbc::Controller controller(model, controller_config(scenario, model));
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
