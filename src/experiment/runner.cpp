#include "poise/experiment/runner.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "poise/hls/io.hpp"
#include "poise/robot/data_dir.hpp"
#include "poise/robot/model.hpp"
#include "poise/sim/logger.hpp"
#include "poise/sim/simulator.hpp"

namespace poise::experiment {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A push or waypoint due at t is applied at the first tick whose time is >= t; the simulation
// clock accumulates rounding, so "at" allows this much.
constexpr double kTimeSlack = 1e-9;  // s

double yaw_of(const Eigen::Matrix3d& R_world) {
  return std::atan2(R_world(1, 0), R_world(0, 0));
}

int phase_code(walk::Phase::Kind kind) {
  switch (kind) {
    case walk::Phase::Kind::kInitialDouble:
      return 0;
    case walk::Phase::Kind::kSingle:
      return 1;
    case walk::Phase::Kind::kTransitionalDouble:
      return 2;
    case walk::Phase::Kind::kFinalDouble:
      return 3;
  }
  return -1;
}

// Extra log.csv columns after the simulator's own (docs/experiment.md). The order here is the
// order of LogRow's writes below.
const std::vector<std::string>& extra_columns() {
  static const std::vector<std::string> columns = {
      "target_x", "target_y",  "target_z",   "waypoint",     "com_vx",       "com_vy",
      "com_vz",   "left_held", "right_held", "phase",        "support_x",    "support_y",
      "cop_x",    "cop_y",     "capture_x",  "capture_y",    "step0_x",      "step0_y",
      "step1_x",  "step1_y",   "hand_error", "solve_ms",     "iterations",   "iteration_limit",
      "tick_ms",  "variables", "equalities", "inequalities", "controller_ok"};
  return columns;
}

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

std::filesystem::path prepare_dir(const std::filesystem::path& dir, const char* what) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    throw std::runtime_error(std::string("cannot create the ") + what + " folder '" + dir.string() +
                             "': " + error.message());
  }
  return dir;
}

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
  const scenario::SimulationMode mode = options.simulation.value_or(scenario.simulation);
  const std::filesystem::path model_path =
      scenario.robot.empty() ? default_robot_model() : scenario.robot;
  const robot::Model model = robot::Model::load(model_path.string());

  sim::SimConfig sim_config;
  sim_config.mode =
      mode == scenario::SimulationMode::kPhysics ? sim::Mode::kPhysics : sim::Mode::kIdeal;
  sim::Simulator sim(model, sim_config);
  const wbc::ControllerConfig config = controller_config(scenario);
  wbc::Controller controller(model, config);
  controller.reset(sim.time(), sim.q(), sim.v());

  const double dt = sim_config.control_period;
  const int num_ticks = static_cast<int>(std::lround(scenario.duration / dt));

  RunResult result;
  result.ticks.reserve(static_cast<std::size_t>(num_ticks) + 1);

  std::unique_ptr<sim::TickLog> log;
  if (!options.out_dir.empty()) {
    prepare_dir(options.out_dir, "output");
    result.log_path = options.out_dir / "log.csv";
    log = std::make_unique<sim::TickLog>(result.log_path.string(), model, extra_columns());
  }
  if (!options.record_problems_dir.empty())
    prepare_dir(options.record_problems_dir, "problem");
  Eigen::VectorXd extra(static_cast<Eigen::Index>(extra_columns().size()));

  const robot::Site hand_site =
      scenario.hand_target ? to_robot_site(scenario.hand_target->site) : robot::Site::kRightHand;
  wbc::HandTarget target;
  target.site = hand_site;

  std::vector<PushRecord> pushes;
  for (const auto& push : scenario.pushes) {
    pushes.push_back({push.t, -1.0, push.impulse_world, scenario::to_string(push.site)});
  }
  std::size_t next_push = 0;
  wbc::ContactState held;  // soles the controller held at the previous tick (both at the start)

  ProgressBar progress(options.progress, num_ticks);
  for (int k = 0; k < num_ticks; ++k) {
    const double t = sim.time();

    // Pushes land on the state the controller is about to see, so it reacts this very tick.
    while (next_push < scenario.pushes.size() && scenario.pushes[next_push].t <= t + kTimeSlack) {
      const auto& push = scenario.pushes[next_push];
      sim.apply_impulse(to_robot_site(push.site), push.impulse_world,
                        sim::ContactSet{held.left, held.right});
      pushes[next_push].applied_t = t;
      ++next_push;
    }

    const int waypoint =
        scenario.hand_target ? scenario.hand_target->active_index(t + kTimeSlack) : -1;
    if (waypoint >= 0)
      target.p_world = scenario.hand_target->waypoints[waypoint].position_world;

    // The whole control tick: the controller's robot-model update and its hierarchy solve.
    const auto start = std::chrono::steady_clock::now();
    const wbc::TickReport& report =
        controller.tick(t, sim.q(), sim.v(), waypoint >= 0 ? &target : nullptr);
    const auto stop = std::chrono::steady_clock::now();
    const double tick_ms = std::chrono::duration<double, std::milli>(stop - start).count();
    held = controller.contacts();

    const robot::Data& data = controller.robot_data();
    const robot::Frame& left = data.frame(robot::Site::kLeftSole);
    const robot::Frame& right = data.frame(robot::Site::kRightSole);
    TickSample sample;
    sample.t = t;
    sample.com_world = data.com();
    sample.com_velocity_world = data.com_velocity();
    sample.hand_world = data.frame(hand_site).p_world;
    sample.waypoint = waypoint;
    sample.left_held = held.left;
    sample.right_held = held.right;
    sample.left_sole_world = left.p_world;
    sample.right_sole_world = right.p_world;
    sample.left_sole_yaw = yaw_of(left.R_world);
    sample.right_sole_yaw = yaw_of(right.R_world);
    sample.solve_ms = report.solve_ms;
    sample.tick_ms = tick_ms;
    sample.iterations = report.iterations;
    sample.iteration_limit = report.iteration_limit;
    sample.variables = report.variables;
    sample.equalities = report.equalities;
    sample.inequalities = report.inequalities;
    sample.controller_ok = report.ok;
    result.ticks.push_back(sample);

    if (log) {
      const walk::Footstep& support = controller.footholds().of(report.phase.support);
      const auto& planned = report.planned_footsteps;
      int i = 0;
      for (int axis = 0; axis < 3; ++axis)
        extra[i++] = waypoint >= 0 ? target.p_world[axis] : kNaN;
      extra[i++] = waypoint;
      for (int axis = 0; axis < 3; ++axis)
        extra[i++] = sample.com_velocity_world[axis];
      extra[i++] = held.left ? 1.0 : 0.0;
      extra[i++] = held.right ? 1.0 : 0.0;
      extra[i++] = phase_code(report.phase.kind);
      extra[i++] = support.p_world.x();
      extra[i++] = support.p_world.y();
      extra[i++] = report.cop_world.x();
      extra[i++] = report.cop_world.y();
      extra[i++] = report.capture_point.x();
      extra[i++] = report.capture_point.y();
      for (std::size_t j = 0; j < 2; ++j) {
        extra[i++] = j < planned.size() ? planned[j].p_world.x() : kNaN;
        extra[i++] = j < planned.size() ? planned[j].p_world.y() : kNaN;
      }
      extra[i++] = waypoint >= 0 ? report.hand_error_world.norm() : kNaN;
      extra[i++] = report.solve_ms;
      extra[i++] = report.iterations;
      extra[i++] = report.iteration_limit ? 1.0 : 0.0;
      extra[i++] = tick_ms;
      extra[i++] = report.variables;
      extra[i++] = report.equalities;
      extra[i++] = report.inequalities;
      extra[i++] = report.ok ? 1.0 : 0.0;
      log->record(sim, extra);
    }

    if (!options.record_problems_dir.empty()) {
      hls::io::ProblemFile file;
      file.problem = controller.problem();
      file.solution = controller.solution().x;
      file.description = "scenario " + scenario.name + ", tick " + std::to_string(k) +
                         ", t = " + std::to_string(t) + " s; solution: the controller's";
      char name[32];
      std::snprintf(name, sizeof(name), "tick_%06d.json", k);
      hls::io::write_problem_file((options.record_problems_dir / name).string(), file,
                                  hls::io::Format::kJson);
    }

    sim.step(controller.tau(), controller.qdd(), sim::ContactSet{held.left, held.right});
    progress.update(k + 1, sim.time());
    if (sim.fall().fell)
      break;
  }
  progress.finish();
  if (log)
    log->flush();

  const sim::FallState fall = sim.fall();
  const RunEnd end{fall.fell, fall.time, fall.reason};
  result.summary = summarize(result.ticks, scenario, mode, end, pushes, model.sole_half_size());
  result.summary.torque_clamped_ticks = sim.total_clamped_ticks();
  if (!options.out_dir.empty()) {
    result.summary_path = options.out_dir / "summary.json";
    write_summary(result.summary_path, result.summary);
  }
  return result;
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
