#include "poise/experiment/closed_loop.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <stdexcept>
#include <string>

#include "poise/experiment/runner.hpp"
#include "poise/hls/io.hpp"
#include "poise/sim/logger.hpp"
#include "poise/walk/gait.hpp"

namespace poise::experiment {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A push or waypoint due at t is applied at the first tick whose time is >= t; the simulation
// clock accumulates rounding, so "at" allows this much.
constexpr double kTimeSlack = walk::kTimeEpsilon;  // s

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
// order of Recorder::log_row's writes below; the tracked tasks' columns follow.
const std::vector<std::string>& extra_columns() {
  static const std::vector<std::string> columns = {
      "target_x",     "target_y",      "target_z",     "waypoint",
      "com_vx",       "com_vy",        "com_vz",       "left_held",
      "right_held",   "phase",         "support_x",    "support_y",
      "cop_x",        "cop_y",         "capture_x",    "capture_y",
      "step0_x",      "step0_y",       "step1_x",      "step1_y",
      "hand_error",   "solve_ms",      "iterations",   "iteration_limit",
      "budget",       "tick_ms",       "solve_cpu_ms", "tick_cpu_ms",
      "variables",    "equalities",    "inequalities", "controller_ok",
      "walk_demand",  "timing_margin", "margin_x",     "margin_y",
      "replanned",    "phase_end",     "reach",        "left_cmd_fx",
      "left_cmd_fy",  "left_cmd_fz",   "left_cmd_mx",  "left_cmd_my",
      "left_cmd_mz",  "right_cmd_fx",  "right_cmd_fy", "right_cmd_fz",
      "right_cmd_mx", "right_cmd_my",  "right_cmd_mz", "joint_disturbance_max"};
  return columns;
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

void prepare_dir(const std::filesystem::path& dir, const char* what) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    throw std::runtime_error(std::string("cannot create the ") + what + " folder '" + dir.string() +
                             "': " + error.message());
  }
}

sim::SimConfig sim_config_for(const scenario::Scenario& scenario, const robot::Model& model,
                              scenario::SimulationMode mode, std::uint64_t seed) {
  const scenario::Imperfections& imperfections = scenario.imperfections;
  if (mode == scenario::SimulationMode::kIdeal &&
      (!imperfections.model_errors.empty() || imperfections.torque_noise.any())) {
    throw std::invalid_argument(
        scenario.source.string() +
        ": simulation.model_errors and simulation.torque_noise need the physics simulation; the "
        "ideal one integrates the controller's accelerations (no masses or torques to get "
        "wrong); use mode: physics");
  }
  sim::SimConfig config = sim::sim_config_for(model);
  config.mode =
      mode == scenario::SimulationMode::kPhysics ? sim::Mode::kPhysics : sim::Mode::kIdeal;
  config.model_errors = model_errors(imperfections.model_errors);
  config.seed = seed;
  return config;
}

// What counts as reaching a waypoint, by the kind of error the task measures.
double reach_tolerance(const wbc::Task& task) {
  return task.error_kind() == wbc::Task::ErrorKind::kAngle ? kGazeTolerance : kReachTolerance;
}

robot::Model load_model(const scenario::Scenario& scenario) {
  return load_robot(scenario);
}

}  // namespace

// The run's files: log.csv (one row per tick, formatted into the logger's preallocated buffer)
// and, on request, one problem file per tick.
struct ClosedLoop::Recorder {
  std::unique_ptr<sim::TickLog> log;
  Eigen::VectorXd extra;
  std::filesystem::path problems_dir;

  void log_row(const sim::Simulator& sim, const wbc::Controller& controller,
               const std::optional<Eigen::Vector3d>& target, const TickSample& sample) {
    const wbc::TickReport& report = controller.report();
    const walk::Footstep& support = controller.footholds().of(report.phase.support);
    const auto& planned = report.planned_footsteps;
    int i = 0;
    for (int axis = 0; axis < 3; ++axis)
      extra[i++] = target ? (*target)[axis] : kNaN;
    extra[i++] = sample.waypoint;
    for (int axis = 0; axis < 3; ++axis)
      extra[i++] = sample.com_velocity_world[axis];
    extra[i++] = sample.left_held ? 1.0 : 0.0;
    extra[i++] = sample.right_held ? 1.0 : 0.0;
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
    extra[i++] = target ? (*target - sample.hand_world).norm() : kNaN;
    extra[i++] = report.solve_ms;
    extra[i++] = report.iterations;
    extra[i++] = report.iteration_limit ? 1.0 : 0.0;
    extra[i++] = report.budget ? 1.0 : 0.0;
    extra[i++] = sample.tick_ms;
    extra[i++] = sample.solve_cpu_ms;
    extra[i++] = sample.tick_cpu_ms;
    extra[i++] = report.variables;
    extra[i++] = report.equalities;
    extra[i++] = report.inequalities;
    extra[i++] = report.ok ? 1.0 : 0.0;
    extra[i++] = report.walk_demand ? 1.0 : 0.0;
    extra[i++] = report.timing.candidates > 0 ? report.timing.margin : kNaN;
    extra[i++] = report.timing.candidates > 0 ? report.timing.axis_margin.x() : kNaN;
    extra[i++] = report.timing.candidates > 0 ? report.timing.axis_margin.y() : kNaN;
    extra[i++] = report.timing.changed ? 1.0 : 0.0;
    extra[i++] = std::isfinite(report.phase.t_end) ? report.phase.t_end : -1.0;
    // The footstep bounds the plan was made with: 1 the recovery reach along the stance foot's
    // x, 2 across, 3 both; 0 the nominal ones.
    const walk::StepReach& reach = report.timing.reach;
    extra[i++] = report.timing.candidates > 0
                     ? (reach.along ? 1.0 : 0.0) + (reach.across ? 2.0 : 0.0)
                     : kNaN;
    for (int f = 0; f < 2; ++f) {  // the controller's contact wrenches (zero in the air)
      for (int k = 0; k < 3; ++k)
        extra[i++] = report.wrenches[f].force_world[k];
      for (int k = 0; k < 3; ++k)
        extra[i++] = report.wrenches[f].moment_world[k];
    }
    extra[i++] = report.joint_disturbance_max;
    for (const TaskTrack& track : *tracks) {
      const TaskSample& t = track.samples.back();
      extra[i++] = t.active ? t.error : kNaN;
      extra[i++] = t.violation;
    }
    log->record(sim, extra);
  }
  const std::vector<TaskTrack>* tracks = nullptr;

  void problem_file(const wbc::Controller& controller, const std::string& scenario, int tick,
                    double t) const {
    hls::io::ProblemFile file;
    file.problem = controller.problem();
    file.solution = controller.solution().x;
    const hls::WarmStart guess = controller.warm_start();
    if (guess.x != nullptr) {
      file.solution_guess = *guess.x;
      file.active_set = *guess.active;
    }
    file.description = "scenario " + scenario + ", tick " + std::to_string(tick) +
                       ", t = " + std::to_string(t) +
                       " s; solution: the controller's; guess: the controller's warm start";
    char name[32];
    std::snprintf(name, sizeof(name), "tick_%06d.json", tick);
    hls::io::write_problem_file((problems_dir / name).string(), file, hls::io::Format::kJson);
  }
};

ClosedLoop::ClosedLoop(const scenario::Scenario& scenario, const RunOptions& options)
    : ClosedLoop(scenario, load_model(scenario), options) {}

ClosedLoop::ClosedLoop(const scenario::Scenario& scenario, const robot::Model& model,
                       const RunOptions& options)
    : scenario_(scenario),
      options_(options),
      mode_(options.simulation.value_or(scenario.simulation)),
      model_(model),
      sim_config_(sim_config_for(scenario, model, mode_,
                                 options.seed.value_or(scenario.imperfections.seed))),
      controller_config_(options.controller ? *options.controller
                                            : controller_config(scenario, model)),
      recorder_(std::make_unique<Recorder>()) {
  num_ticks_ = static_cast<int>(std::lround(scenario_.duration / sim_config_.control_period));
  seed_ = sim_config_.seed;
  disturbance_config_ = disturbance_config(scenario_.imperfections);
  if (scenario_.hand_target)
    hand_site_ = to_robot_site(scenario_.hand_target->site);
  build();
  recorder_->tracks = &tracks_;
  if (!options_.out_dir.empty())
    prepare_dir(options_.out_dir, "output");
  if (!options_.out_dir.empty() && options_.write_log) {
    log_path_ = options_.out_dir / "log.csv";
    std::vector<std::string> columns = extra_columns();
    for (const TaskTrack& track : tracks_) {
      columns.push_back("task." + track.name + ".error");
      columns.push_back("task." + track.name + ".violation");
    }
    recorder_->log = std::make_unique<sim::TickLog>(log_path_.string(), model_, columns);
    recorder_->extra.resize(static_cast<Eigen::Index>(columns.size()));
  }
  if (!options_.record_problems_dir.empty()) {
    prepare_dir(options_.record_problems_dir, "problem");
    recorder_->problems_dir = options_.record_problems_dir;
  }
}

ClosedLoop::~ClosedLoop() = default;

void ClosedLoop::build() {
  sim_ = std::make_unique<sim::Simulator>(model_, sim_config_);  // its own model, with errors
  disturbances_ = std::make_unique<sim::Disturbances>(model_, disturbance_config_, seed_);
  truth_.reset();
  if (scenario_.imperfections.any())
    truth_ = std::make_unique<robot::Data>(sim_->model());
  nonfinite_torque_ticks_ = 0;
  try {
    controller_ = std::make_unique<wbc::Controller>(model_, controller_config_);
  } catch (const wbc::TaskError& e) {
    throw std::invalid_argument(scenario_error(scenario_, e));  // a site the model lacks, ...
  }
  controller_->reset(sim_->time(), sim_->q(), sim_->v());
  tracks_.clear();
  tracked_tasks_.clear();
  for (int i = 0; i < controller_->num_tasks(); ++i) {
    if (!controller_->task(i).has_status())
      continue;
    TaskTrack track;
    track.name = controller_->task_info(i).name;
    track.type = controller_->task_info(i).type;
    track.tolerance = reach_tolerance(controller_->task(i));
    if (const wbc::PointReference* ref = controller_->task(i).reference()) {
      if (ref->kind == wbc::PointReference::Kind::kWaypoints) {
        for (const auto& w : ref->waypoints) {
          track.waypoint_times.push_back(w.t);
          track.waypoint_positions.push_back(w.p_world);
        }
      }
    }
    if (options_.keep_samples)
      track.samples.reserve(static_cast<std::size_t>(num_ticks_) + 1);
    tracks_.push_back(std::move(track));
    tracked_tasks_.push_back(i);
  }
  ticks_done_ = 0;
  next_push_ = 0;
  target_override_.reset();
  held_ = robot::SoleContacts{};
  pushes_.clear();
  for (const auto& push : scenario_.pushes)
    pushes_.push_back({push.t, -1.0, push.impulse_world, scenario::to_string(push.site),
                       std::nullopt, std::nullopt});
  samples_.clear();
  if (options_.keep_samples)
    samples_.reserve(static_cast<std::size_t>(num_ticks_) + 1);
}

void ClosedLoop::reset() {
  build();
}

bool ClosedLoop::done() const {
  return ticks_done_ >= num_ticks_ || sim_->fall().fell;
}

void ClosedLoop::disturb(double t) {
  // Pushes land on the state the controller is about to see, so it reacts this very tick.
  while (next_push_ < scenario_.pushes.size() && scenario_.pushes[next_push_].t <= t + kTimeSlack) {
    const scenario::Push& push = scenario_.pushes[next_push_];
    sim_->apply_impulse(to_robot_site(push.site), push.impulse_world, held_);
    pushes_[next_push_].applied_t = t;
    ++next_push_;
  }
}

void ClosedLoop::push(const Eigen::Vector3d& impulse_world, robot::Site site) {
  sim_->apply_impulse(site, impulse_world, held_);
}

void ClosedLoop::set_hand_target(const Eigen::Vector3d& target_world) {
  if (scenario_.hand_target && controller_->set_target(scenario_.hand_target->task, target_world))
    target_override_ = target_world;
}

bool ClosedLoop::set_velocity_command(std::string_view task, const wbc::VelocityCommand& command) {
  return controller_->set_velocity_command(task, command);
}

std::optional<Eigen::Vector3d> ClosedLoop::hand_target() const {
  if (!scenario_.hand_target)
    return std::nullopt;
  if (target_override_)
    return target_override_;
  const int waypoint = scenario_.hand_target->active_index(time() + kTimeSlack);
  if (waypoint < 0)
    return std::nullopt;
  return scenario_.hand_target->waypoints[static_cast<std::size_t>(waypoint)].position_world;
}

void ClosedLoop::step() {
  const double t = sim_->time();
  disturb(t);

  // Sense: the simulated robot's state through the sensors (exact without sensor noise).
  disturbances_->measure(sim_->q(), sim_->v());
  const Eigen::VectorXd& q = disturbances_->q();
  const Eigen::VectorXd& v = disturbances_->v();

  // Control: the whole tick, the controller's robot-model update and its hierarchy solve. The
  // hand target is the reference of the controller's task it names (controller_config()).
  const auto start = std::chrono::steady_clock::now();
  const double start_cpu = thread_cpu_ms();
  const wbc::TickReport& report = controller_->tick(t, q, v);
  const auto stop = std::chrono::steady_clock::now();
  tick_cpu_ms_ = thread_cpu_ms() - start_cpu;
  held_ = controller_->contacts();
  if (!controller_->tau().allFinite())
    ++nonfinite_torque_ticks_;

  const int waypoint = scenario_.hand_target && !target_override_
                           ? scenario_.hand_target->active_index(t + kTimeSlack)
                           : -1;
  record(t, waypoint, report, std::chrono::duration<double, std::milli>(stop - start).count());
  actuate();
  ++ticks_done_;
}

void ClosedLoop::record(double t, int waypoint, const wbc::TickReport& report, double tick_ms) {
  // What the run is judged by is the robot's true state, not what the controller believes.
  if (truth_)
    truth_->update(sim_->q(), sim_->v());
  const robot::Data& data = truth_ ? *truth_ : controller_->robot_data();
  const robot::Frame& left = data.frame(robot::Site::kLeftSole);
  const robot::Frame& right = data.frame(robot::Site::kRightSole);
  TickSample sample;
  sample.t = t;
  sample.com_world = data.com();
  sample.com_velocity_world = data.com_velocity();
  sample.hand_world = data.frame(hand_site_).p_world;
  sample.waypoint = waypoint;
  sample.left_held = held_.left;
  sample.right_held = held_.right;
  sample.left_sole_world = left.p_world;
  sample.right_sole_world = right.p_world;
  sample.left_sole_yaw = yaw_of(left.R_world);
  sample.right_sole_yaw = yaw_of(right.R_world);
  sample.torso_yaw = yaw_of(data.frame(robot::Site::kTorso).R_world);
  sample.solve_ms = report.solve_ms;
  sample.tick_ms = tick_ms;
  sample.solve_cpu_ms = report.solve_cpu_ms;
  sample.tick_cpu_ms = tick_cpu_ms_;
  sample.iterations = report.iterations;
  sample.iteration_limit = report.iteration_limit;
  sample.budget = report.budget;
  sample.variables = report.variables;
  sample.equalities = report.equalities;
  sample.inequalities = report.inequalities;
  sample.controller_ok = report.ok;
  sample.joint_disturbance_max = report.joint_disturbance_max;
  if (report.timing.candidates > 0) {
    sample.timing_margin = report.timing.margin;
    sample.recovery_reach = report.timing.reach.extended() > 0;
  }
  if (options_.keep_samples)
    samples_.push_back(sample);
  for (std::size_t j = 0; j < tracks_.size(); ++j) {
    const wbc::TaskStatus status = controller_->task_status(tracked_tasks_[j]);
    TaskSample ts;
    ts.active = status.active;
    ts.error = status.error;
    ts.violation = status.violation;
    ts.waypoint = status.waypoint;
    std::vector<TaskSample>& series = tracks_[j].samples;
    if (options_.keep_samples || series.empty())
      series.push_back(ts);
    else
      series.back() = ts;  // interactive: the latest only
  }
  if (recorder_->log)
    recorder_->log_row(*sim_, *controller_, hand_target(), sample);
  if (!recorder_->problems_dir.empty())
    recorder_->problem_file(*controller_, scenario_.name, ticks_done_, t);
}

void ClosedLoop::actuate() {
  disturbances_->command(controller_->tau(), controller_->qdd());
  sim_->step(disturbances_->tau(), disturbances_->qdd(), held_);
}

Summary ClosedLoop::summary() const {
  const sim::FallState fall = sim_->fall();
  const RunEnd end{fall.fell, fall.time, fall.reason};
  Summary s = summarize(samples_, scenario_, mode_, end, pushes_, model_.sole_half_size(), tracks_);
  s.torque_clamped_ticks = sim_->total_clamped_ticks();
  s.nonfinite_torque_ticks = nonfinite_torque_ticks_;
  s.seed = seed_;
  s.nominal_mass = model_.mass();
  s.simulated_mass = sim_->model().mass();
  s.hierarchy = controller_->hierarchy_description();
  return s;
}

RunResult ClosedLoop::finish() {
  RunResult result;
  if (recorder_->log) {
    recorder_->log->flush();
    result.log_path = log_path_;
  }
  result.summary = summary();
  if (!options_.out_dir.empty()) {
    result.summary_path = options_.out_dir / "summary.json";
    write_summary(result.summary_path, result.summary);
  }
  result.ticks = std::move(samples_);
  result.tasks = std::move(tracks_);
  samples_.clear();
  tracks_.clear();
  return result;
}

}  // namespace poise::experiment
