#include "poise/wbc/controller.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "poise/wbc/feet.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc {

namespace {

constexpr double kInf = hls::kInfinity;

double yaw_of(const Eigen::Matrix3d& R) {
  return std::atan2(R(1, 0), R(0, 0));
}

// The way the feet face: the mean of the two soles' yaws (the bisector, continuous while the
// swing foot turns).
double feet_heading(const robot::Data& data) {
  const double left = yaw_of(data.frame(sole_site(walk::Foot::kLeft)).R_world);
  const double right = yaw_of(data.frame(sole_site(walk::Foot::kRight)).R_world);
  return std::atan2(std::sin(left) + std::sin(right), std::cos(left) + std::cos(right));
}

double wrap_angle(double angle) {
  return std::atan2(std::sin(angle), std::cos(angle));
}

bool all_finite(const Eigen::VectorXd& v) {
  return v.allFinite();
}

constexpr std::string_view kStatusOk = "ok";
constexpr std::string_view kStatusIterationLimit = "iteration limit";
constexpr std::string_view kStatusNonFinite = "fallback: non-finite state, previous torques kept";
constexpr std::string_view kStatusSolverError =
    "fallback: solver numerical error, previous torques kept";
constexpr std::string_view kStatusNonFiniteSolution =
    "fallback: non-finite solution, previous torques kept";
constexpr std::string_view kStatusBadInput = "fallback: bad input, previous torques kept";

void check_placement(const std::string& task, double level, double weight) {
  if (!(level >= 0.0) || !std::isfinite(level)) {
    throw TaskError(task, "level", "expected a finite number >= 0, got " + std::to_string(level));
  }
  if (!(weight >= 0.0) || !std::isfinite(weight)) {
    throw TaskError(task, "weight", "expected a finite number >= 0, got " + std::to_string(weight));
  }
}

// Runs f, naming `task` in any TaskError it throws.
template <class F>
auto for_task(const std::string& task, F&& f) {
  try {
    return f();
  } catch (const TaskError& e) {
    throw e.with_task(task);
  }
}

// Every (value, field) of ControllerConfig.<group> must be finite and >= 0.
void require_finite_non_negative(const char* group,
                                 std::initializer_list<std::pair<double, const char*>> fields) {
  for (const auto& [value, field] : fields) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      throw std::invalid_argument(std::string("ControllerConfig.") + group + "." + field +
                                  ": expected a finite value >= 0, got " + std::to_string(value));
    }
  }
}

}  // namespace

// ---- configuration ------------------------------------------------------------------------

ControllerConfig::ControllerConfig() {
  solver.max_iterations = 200;
}

void ControllerConfig::validate() const {
  const TaskRegistry& registry = TaskRegistry::global();
  const auto& tasks = hierarchy.tasks();
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const TaskSpec& spec = tasks[i];
    if (spec.name.empty())
      throw TaskError("", "name", "task " + std::to_string(i) + " of the hierarchy has no name");
    for (std::size_t j = 0; j < i; ++j) {
      if (tasks[j].name == spec.name)
        throw TaskError(spec.name, "name", "two tasks of the hierarchy have this name");
    }
    const TaskType* type = registry.find(spec.type);
    if (type == nullptr) {
      std::string list;
      for (const auto& n : registry.names())
        list += (list.empty() ? "" : ", ") + n;
      throw TaskError(spec.name, "type",
                      "unknown task type '" + spec.type + "'; registered types: " + list);
    }
    check_placement(spec.name, spec.level, spec.weight);
    for_task(spec.name, [&] { return type->complete(spec.params); });
  }
  for (const std::string& name : registry.names()) {
    const TaskType& type = registry.at(name);
    if (type.required.empty())
      continue;
    bool present = false;
    for (const TaskSpec& spec : tasks)
      present = present || (spec.enabled && spec.type == name);
    if (!present) {
      const TaskSpec* off = hierarchy.find(name);
      if (off != nullptr && off->type == name)
        throw TaskError(name, "enabled", "expected true (" + type.required + ")");
      throw TaskError(
          "", "",
          "the hierarchy needs an enabled task of type " + name + " (" + type.required + ")");
    }
  }
  const Stepping& st = stepping;
  require_finite_non_negative("stepping", {{st.reach_fraction, "reach_fraction"},
                                           {st.min_horizontal_reach, "min_horizontal_reach"},
                                           {st.hysteresis, "hysteresis"},
                                           {st.reached, "reached"},
                                           {st.stall_speed, "stall_speed"},
                                           {st.stall_time, "stall_time"}});
  require_finite_non_negative("turning", {{turning.distance, "distance"},
                                          {turning.hysteresis, "hysteresis"},
                                          {turning.behind, "behind"}});
  if (turning.hysteresis > turning.distance) {
    throw std::invalid_argument(
        "ControllerConfig.turning.hysteresis = " + std::to_string(turning.hysteresis) +
        " m: expected at most turning.distance = " + std::to_string(turning.distance) + " m");
  }
  if (turning.behind >= 1.0) {
    throw std::invalid_argument(
        "ControllerConfig.turning.behind = " + std::to_string(turning.behind) +
        " rad: expected an angle in [0, 1) rad");
  }
  if (!(limits.sole_margin >= 0.0)) {
    throw std::invalid_argument("ControllerConfig.limits.sole_margin: expected >= 0, got " +
                                std::to_string(limits.sole_margin));
  }
  if (solver.max_iterations < 1) {
    throw std::invalid_argument("ControllerConfig.solver.max_iterations: expected >= 1, got " +
                                std::to_string(solver.max_iterations));
  }
  require_finite_non_negative("com_disturbance", {{com_disturbance.gain, "gain"},
                                                  {com_disturbance.max_offset, "max_offset"},
                                                  {com_disturbance.impulse, "impulse"}});
  require_finite_non_negative("joint_disturbance",
                              {{joint_disturbance.gain, "gain"},
                               {joint_disturbance.max_acceleration, "max_acceleration"},
                               {joint_disturbance.impulse, "impulse"}});
  if (!(velocity_filter.gain > 0.0 && velocity_filter.gain <= 1.0)) {
    throw std::invalid_argument(
        "ControllerConfig.velocity_filter.gain: expected a value in (0, 1], got " +
        std::to_string(velocity_filter.gain));
  }
  if (!(last_level_damping >= 0.0)) {
    throw std::invalid_argument("ControllerConfig.last_level_damping: expected >= 0, got " +
                                std::to_string(last_level_damping));
  }
}

// ---- the controller -----------------------------------------------------------------------

struct PlacedTask {
  TaskInfo info;
  std::unique_ptr<Task> task;
};

// A site_position task that may ask for steps (stepping on demand): the top of its site's chain
// (the shoulder of a hand) and the chain's length.
struct Reacher {
  int task = -1;
  int frame = -1;
  int top_body = 0;
  double length = 0.0;
  double last_error = -1.0, last_t = -1.0, stalled_since = -1.0;
  bool latched = false;  // stalled once: walks until the target is reached (or changes)
  int waypoint = -1;
};

struct Controller::Impl {
  std::vector<PlacedTask> tasks;  // enabled, in hierarchy order
  TickInputs in;
  hls::Solver solver;
  bool solver_reserved = false;
  // Warm start: our own copy of the last good solution, shifted to the current layout.
  Eigen::VectorXd x_guess;
  hls::ActiveSet active_guess;
  bool have_guess = false;
  Eigen::VectorXd w_scratch;
  Eigen::VectorXd cop_scratch;
  double t0 = 0.0;
  int steps_landed = 0;
  double ground_height = 0.0;
  bool has_tau = false;
  std::vector<Reacher> reachers;
  bool walking = false;  // stepping on demand: a reaching task needs the robot to walk
  // Turning: facing a far reaching target (with hysteresis), and the way round chosen for a
  // target behind (+1 left, -1 right, 0 none yet).
  bool facing_target = false;
  int turn_sign = 0;
  // CoM disturbance observer (ControllerConfig::com_disturbance): v̂, the last measured ċ and
  // its time, the estimate d̂ and the model CoM acceleration the last solve asked for.
  bool observer_ready = false;
  double observer_t = 0.0;
  Eigen::Vector2d v_hat = Eigen::Vector2d::Zero(), v_last = Eigen::Vector2d::Zero();
  Eigen::Vector2d d_hat = Eigen::Vector2d::Zero(), model_acc = Eigen::Vector2d::Zero();
  // Velocity filter (ControllerConfig::velocity_filter): its estimate and time.
  bool filter_ready = false;
  double filter_t = 0.0;
  Eigen::VectorXd v_filtered;
  // Joint disturbance observer (ControllerConfig::joint_disturbance), actuated joints.
  bool joint_observer_ready = false;
  double joint_observer_t = 0.0;
  Eigen::VectorXd joint_v_hat, joint_v_last, joint_d_hat;
};

Controller::Controller(const robot::Model& model, const ControllerConfig& config)
    : model_(model), config_(config), impl_(std::make_unique<Impl>()) {
  config_.validate();
  // A turned step keeps its sole clear of the stance sole: the model's soles.
  config_.preview.sole_half_size = model_.sole_half_size();
  data_ = std::make_unique<robot::Data>(model_);
  preview_ = std::make_unique<walk::Preview>(config_.preview, walk::GaitTimeline(config_.gait));
  if (config_.gait.adaptive)
    timer_ = std::make_unique<walk::StepTimer>(config_.timing);
  layout_ = VariableLayout::make(model_.nv(), preview_->num_variables());

  const Eigen::Vector2d cop_half =
      model_.sole_half_size() - Eigen::Vector2d::Constant(config_.limits.sole_margin);
  impl_->in.contact =
      ContactGeometry::make(config_.limits.friction, config_.limits.torsional_friction, cop_half);
  impl_->in.resize(model_.nv());
  impl_->in.layout = &layout_;
  impl_->in.robot = data_.get();
  impl_->in.preview = preview_.get();
  impl_->in.footholds = &footholds_;

  build_tasks();
  layout_problem();
  find_reachers();

  tau_ = Eigen::VectorXd::Zero(model_.num_actuated());
  qdd_ = Eigen::VectorXd::Zero(model_.nv());
  impl_->x_guess = Eigen::VectorXd::Zero(layout_.num_variables);
  impl_->v_filtered = Eigen::VectorXd::Zero(model_.nv());
  impl_->joint_v_hat = Eigen::VectorXd::Zero(model_.num_actuated());
  impl_->joint_v_last = Eigen::VectorXd::Zero(model_.num_actuated());
  impl_->joint_d_hat = Eigen::VectorXd::Zero(model_.num_actuated());
  impl_->w_scratch = Eigen::VectorXd::Zero(layout_.preview.size);
  impl_->cop_scratch = Eigen::VectorXd::Zero(2 * preview_->intervals());
  report_.planned_footsteps.reserve(preview_->max_steps());
  report_.previewed_cop.assign(preview_->intervals(), Eigen::Vector2d::Zero());
  footstep_record_.reserve(4096);
  impl_->solver.set_options(config_.solver);
}

Controller::~Controller() = default;

const hls::Solution& Controller::solution() const {
  return impl_->solver.solution();
}

void Controller::build_tasks() {
  const TaskRegistry& registry = TaskRegistry::global();
  TaskContext context{&model_, data_.get(), &layout_, preview_.get()};
  for (const TaskSpec& spec : config_.hierarchy.tasks()) {
    if (!spec.enabled)
      continue;
    const TaskType& type = registry.at(spec.type);
    PlacedTask placed;
    placed.info.name = spec.name;
    placed.info.type = spec.type;
    placed.info.configured_level = spec.level;
    placed.info.weight = spec.weight;
    placed.info.params = for_task(spec.name, [&] { return type.complete(spec.params); });
    placed.task = for_task(spec.name, [&] { return type.make(placed.info.params, context); });
    placed.info.kind = placed.task->kind();
    impl_->tasks.push_back(std::move(placed));
  }
}

void Controller::layout_problem() {
  auto& tasks = impl_->tasks;
  // The distinct configured levels, in increasing order; those without rows are dropped.
  std::vector<double> keys;
  for (PlacedTask& t : tasks) {
    t.info.rows = t.task->rows(layout_, *preview_);
    if (t.info.rows > 0)
      keys.push_back(t.info.configured_level);
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<int> general(keys.size(), 0), bounds(keys.size(), 0);
  for (PlacedTask& t : tasks) {
    const auto at = std::lower_bound(keys.begin(), keys.end(), t.info.configured_level);
    if (t.info.rows == 0 || at == keys.end() || *at != t.info.configured_level) {
      t.info.level = -1;
      continue;
    }
    const int k = static_cast<int>(at - keys.begin());
    auto& count = t.task->is_bounds() ? bounds : general;
    t.info.level = k;
    t.info.first_row = count[k];
    count[k] += t.info.rows;
  }
  problem_.num_variables = layout_.num_variables;
  problem_.levels.assign(keys.size(), hls::Level{});
  for (std::size_t k = 0; k < keys.size(); ++k)
    problem_.levels[k].resize(general[k], layout_.num_variables, bounds[k]);
  if (!problem_.levels.empty())
    problem_.levels.back().damping = config_.last_level_damping;
  report_.level_violation = Eigen::VectorXd::Zero(problem_.num_levels());
  impl_->solver_reserved = false;
  impl_->have_guess = false;
}

void Controller::add_task(std::string name, std::unique_ptr<Task> task, double level, double weight,
                          std::string type) {
  if (!task)
    throw std::invalid_argument("wbc::Controller::add_task: '" + name + "': no task given");
  if (name.empty() || find_task(name) >= 0 || config_.hierarchy.find(name) != nullptr) {
    throw std::invalid_argument("wbc::Controller::add_task: the name '" + name +
                                "' is empty or taken");
  }
  check_placement(name, level, weight);
  PlacedTask placed;
  placed.info.name = std::move(name);
  placed.info.type = std::move(type);
  placed.info.configured_level = level;
  placed.info.weight = weight;
  placed.info.params = TaskParams::object();
  placed.info.kind = task->kind();
  placed.task = std::move(task);
  impl_->tasks.push_back(std::move(placed));
  layout_problem();
}

int Controller::num_tasks() const {
  return static_cast<int>(impl_->tasks.size());
}

const TaskInfo& Controller::task_info(int i) const {
  return impl_->tasks.at(static_cast<std::size_t>(i)).info;
}

int Controller::find_task(std::string_view name) const {
  for (std::size_t i = 0; i < impl_->tasks.size(); ++i) {
    if (impl_->tasks[i].info.name == name)
      return static_cast<int>(i);
  }
  return -1;
}

Task& Controller::task(int i) {
  return *impl_->tasks.at(static_cast<std::size_t>(i)).task;
}

const Task& Controller::task(int i) const {
  return *impl_->tasks.at(static_cast<std::size_t>(i)).task;
}

TaskStatus Controller::task_status(int i) const {
  return task(i).status(impl_->in);
}

bool Controller::set_target(std::string_view name, const Eigen::Vector3d& p_world) {
  const int i = find_task(name);
  return i >= 0 && p_world.allFinite() && task(i).set_target(p_world);
}

bool Controller::set_velocity_command(std::string_view name, const VelocityCommand& command) {
  if (!command.velocity.allFinite() || !std::isfinite(command.yaw_rate)) {
    throw std::invalid_argument("wbc::Controller::set_velocity_command: task '" +
                                std::string(name) +
                                "': expected a finite velocity (m/s) and yaw rate (rad/s)");
  }
  const int i = find_task(name);
  return i >= 0 && task(i).set_velocity_command(command);
}

TaskParams Controller::hierarchy_description() const {
  TaskParams levels = TaskParams::array();
  for (int k = 0; k < problem_.num_levels(); ++k) {
    TaskParams tasks = TaskParams::array();
    double configured = 0.0;
    for (const PlacedTask& t : impl_->tasks) {
      if (t.info.level != k)
        continue;
      configured = t.info.configured_level;
      tasks.push_back({{"name", t.info.name},
                       {"type", t.info.type},
                       {"kind", to_string(t.info.kind)},
                       {"rows", t.info.rows},
                       {"first_row", t.info.first_row},
                       {"weight", t.info.weight},
                       {"params", t.info.params}});
    }
    levels.push_back({{"level", k},
                      {"configured_level", configured},
                      {"rows", problem_.levels[k].rows()},
                      {"bounds", problem_.levels[k].bounds.size()},
                      {"tasks", tasks}});
  }
  TaskParams disabled = TaskParams::array();
  for (const TaskSpec& spec : config_.hierarchy.tasks()) {
    if (!spec.enabled)
      disabled.push_back({{"name", spec.name}, {"type", spec.type}, {"level", spec.level}});
  }
  for (const PlacedTask& t : impl_->tasks) {
    if (t.info.level < 0)
      disabled.push_back({{"name", t.info.name}, {"type", t.info.type}, {"reason", "no rows"}});
  }
  return {{"variables", layout_.num_variables}, {"levels", levels}, {"disabled", disabled}};
}

std::string_view Controller::row_owner(int level, int row) const {
  for (const PlacedTask& t : impl_->tasks) {
    if (t.info.level != level || t.task->is_bounds())
      continue;
    if (row >= t.info.first_row && row < t.info.first_row + t.info.rows)
      return t.info.name;
  }
  return "";
}

void Controller::reset(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  if (q.size() != model_.nq() || v.size() != model_.nv() || !all_finite(q) || !all_finite(v) ||
      !std::isfinite(t)) {
    throw std::invalid_argument("wbc::Controller::reset: q (size " + std::to_string(model_.nq()) +
                                ") and v (size " + std::to_string(model_.nv()) +
                                ") must be finite and of the model's sizes");
  }
  data_->update(q, v);
  impl_->t0 = t;
  impl_->steps_landed = 0;
  footstep_record_.clear();
  double ground = 0.0;
  for (walk::Foot foot : kFeet) {
    const robot::Frame& sole = data_->frame(sole_site(foot));
    walk::Footstep& f = footholds_.of(foot);
    f.p_world = sole.p_world.head<2>();
    f.yaw = yaw_of(sole.R_world);
    f.foot = foot;
    footstep_record_.push_back(f);
    ground += 0.5 * sole.p_world.z();
  }
  impl_->ground_height = ground;
  const double com_height = data_->com().z() - ground;
  impl_->in.com_height_ref =
      config_.com_height_from_state ? data_->com().z() : ground + config_.preview.com_height;
  // A new preview: the gait plan starts again from the configuration.
  walk::PreviewConfig pc = config_.preview;
  if (config_.com_height_from_state)
    pc.com_height = com_height;
  preview_ = std::make_unique<walk::Preview>(pc, walk::GaitTimeline(config_.gait));
  impl_->in.preview = preview_.get();
  impl_->walking = false;
  impl_->facing_target = false;
  impl_->turn_sign = 0;
  for (Reacher& r : impl_->reachers) {
    r.last_error = r.last_t = r.stalled_since = -1.0;
    r.latched = false;
    r.waypoint = -1;
  }
  impl_->in.t = t;
  impl_->in.heading = feet_heading(*data_);
  for (PlacedTask& task : impl_->tasks)
    task.task->reset(impl_->in);
  impl_->have_guess = false;
  impl_->has_tau = false;
  impl_->observer_ready = false;
  impl_->filter_ready = false;
  impl_->joint_observer_ready = false;
  impl_->joint_d_hat.setZero();
  impl_->d_hat.setZero();
  impl_->model_acc.setZero();
  impl_->in.com_disturbance.setZero();
  tau_.setZero();
  qdd_.setZero();
  contacts_ = ContactState{};
}

void Controller::update_contacts_and_footholds(double t_rel) {
  const walk::GaitTimeline& plan = preview_->timeline();
  const int landed = plan.steps_landed(t_rel);
  while (impl_->steps_landed < landed) {
    // A step just landed: its actual sole pose becomes the foothold (and the next reference).
    const walk::Foot foot = plan.swing_foot(impl_->steps_landed);
    const robot::Frame& sole = data_->frame(sole_site(foot));
    walk::Footstep& f = footholds_.of(foot);
    f.p_world = sole.p_world.head<2>();
    f.yaw = yaw_of(sole.R_world);
    f.foot = foot;
    if (footstep_record_.size() < footstep_record_.capacity())
      footstep_record_.push_back(f);
    ++impl_->steps_landed;
  }
}

const Eigen::VectorXd& Controller::filter_velocity(double t, const Eigen::VectorXd& v) {
  const double gain = config_.velocity_filter.gain;
  if (gain >= 1.0)
    return v;
  Impl& m = *impl_;
  const double dt = t - m.filter_t;
  if (!m.filter_ready || !(dt > 0.0) || dt > 0.1) {
    m.v_filtered = v;  // first tick or a gap in the clock: start from the measurement
    m.filter_ready = true;
  } else {
    m.v_filtered += dt * qdd_;  // predicted with the last solved (or kept) q̈
    m.v_filtered += gain * (v - m.v_filtered);
  }
  m.filter_t = t;
  return m.v_filtered;
}

void Controller::estimate_joint_disturbance(double t, const Eigen::VectorXd& v) {
  const JointDisturbance& cfg = config_.joint_disturbance;
  Impl& m = *impl_;
  if (!(cfg.gain > 0.0)) {
    report_.joint_disturbance_max = 0.0;
    return;
  }
  const int na = model_.num_actuated();
  const auto vj = v.tail(na);
  const auto qdd = qdd_.tail(na);  // the last solved (or kept) q̈
  const double dt = t - m.joint_observer_t;
  if (!m.joint_observer_ready || !(dt > 0.0) || dt > 0.1) {
    m.joint_v_hat = vj - m.joint_d_hat / cfg.gain;  // start from the measurement
    m.joint_observer_ready = true;
  } else {
    for (int j = 0; j < na; ++j) {
      // v̂' = q̈: the torques were those of q̈ − d̂, so q̈ is what the model predicts.
      m.joint_v_hat[j] += dt * qdd[j];
      const double jump = vj[j] - (m.joint_v_last[j] + dt * (qdd[j] + m.joint_d_hat[j]));
      if (std::abs(jump) > cfg.impulse)
        m.joint_v_hat[j] += jump;  // a velocity jump (push, impact), not a torque
      double d = cfg.gain * (vj[j] - m.joint_v_hat[j]);
      if (std::abs(d) > cfg.max_acceleration) {  // anti-windup
        d = std::copysign(cfg.max_acceleration, d);
        m.joint_v_hat[j] = vj[j] - d / cfg.gain;
      }
      m.joint_d_hat[j] = d;
    }
  }
  m.joint_v_last = vj;
  m.joint_observer_t = t;
  report_.joint_disturbance_max = m.joint_d_hat.cwiseAbs().maxCoeff();
}

void Controller::estimate_com_disturbance(double t) {
  const ComDisturbance& cfg = config_.com_disturbance;
  Impl& m = *impl_;
  const Eigen::Vector2d v = data_->com_velocity().head<2>();
  if (cfg.gain > 0.0) {
    const double dt = t - m.observer_t;
    if (!m.observer_ready || !(dt > 0.0) || dt > 0.1) {
      // First tick, or a gap in the clock: start from the measurement, keep the estimate.
      m.v_hat = v - m.d_hat / cfg.gain;
      m.observer_ready = true;
    } else {
      // v̂' = a_m + d̂; a velocity change the model does not explain by more than `impulse` in
      // one tick (a push, an impact) is not a constant force: v̂ moves with it.
      const Eigen::Vector2d predicted = m.v_last + dt * (m.model_acc + m.d_hat);
      m.v_hat += dt * (m.model_acc + m.d_hat);
      const Eigen::Vector2d jump = v - predicted;
      if (jump.norm() > cfg.impulse)
        m.v_hat += jump;
      m.d_hat = cfg.gain * (v - m.v_hat);
      const double omega = preview_->omega();
      const double max_d = omega * omega * cfg.max_offset;
      const double norm = m.d_hat.norm();
      if (norm > max_d) {  // anti-windup: the observer's state follows the clipped estimate
        m.d_hat *= max_d / norm;
        m.v_hat = v - m.d_hat / cfg.gain;
      }
    }
    m.v_last = v;
    m.observer_t = t;
  } else {
    m.d_hat.setZero();
  }
  m.in.com_disturbance = m.d_hat;
  const double omega = preview_->omega();
  report_.com_disturbance = m.d_hat;
  report_.com_offset = m.d_hat / (omega * omega);
}

void Controller::fill_problem(double t) {
  TickInputs& in = impl_->in;
  in.t = t;
  in.contacts = contacts_;
  in.compute_contact_maps();
  in.released.setConstant(false);
  for (const PlacedTask& task : impl_->tasks) {
    if (task.info.level >= 0)
      task.task->advance(in);
  }
  for (const PlacedTask& task : impl_->tasks) {
    if (task.info.level >= 0)
      task.task->release_joints(in, in.released);
  }

  for (hls::Level& level : problem_.levels) {
    level.A.setZero();
    level.lower.setConstant(-kInf);
    level.upper.setConstant(kInf);
    level.bounds.index.setZero();
    level.bounds.lower.setConstant(-kInf);
    level.bounds.upper.setConstant(kInf);
  }
  for (const PlacedTask& task : impl_->tasks) {
    const TaskInfo& u = task.info;
    if (u.level < 0)
      continue;
    hls::Level& level = problem_.levels[u.level];
    if (task.task->is_bounds()) {
      task.task->fill_bounds(in, BoundRows{level.bounds.index.segment(u.first_row, u.rows),
                                           level.bounds.lower.segment(u.first_row, u.rows),
                                           level.bounds.upper.segment(u.first_row, u.rows)});
      continue;
    }
    task.task->fill(
        in, Rows{level.A.middleRows(u.first_row, u.rows), level.lower.segment(u.first_row, u.rows),
                 level.upper.segment(u.first_row, u.rows)});
    if (u.weight != 1.0) {
      const double s = std::sqrt(u.weight);
      level.A.middleRows(u.first_row, u.rows) *= s;
      for (int r = u.first_row; r < u.first_row + u.rows; ++r) {
        if (std::isfinite(level.lower[r]))
          level.lower[r] *= s;
        if (std::isfinite(level.upper[r]))
          level.upper[r] *= s;
      }
    }
  }
}

namespace {

// Shifts the active states of a block of bound rows by `shift` pairs (x, y), the tail inactive.
void shift_states(std::vector<hls::ActiveState>& states, int first, int rows, int shift) {
  if (shift <= 0)
    return;
  for (int r = 0; r < rows; ++r) {
    const int from = r + 2 * shift;
    states[first + r] = from < rows ? states[first + from] : hls::ActiveState::kInactive;
  }
}

}  // namespace

const TickReport& Controller::tick(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  TickReport& rep = report_;
  rep.iteration_limit = false;
  rep.iterations = 0;
  rep.solve_ms = 0.0;
  if (q.size() != model_.nq() || v.size() != model_.nv()) {
    fallback(kStatusBadInput);
    return rep;
  }
  if (!all_finite(q) || !all_finite(v) || !std::isfinite(t)) {
    fallback(kStatusNonFinite);
    return rep;
  }
  const double t_rel = std::max(0.0, t - impl_->t0);
  const Eigen::VectorXd& v_used = filter_velocity(t, v);
  data_->update(q, v_used);
  estimate_joint_disturbance(t, v_used);
  estimate_com_disturbance(t);
  // The preview runs on the CoM shifted by the estimated offset d̂/ω² (zero when off).
  const Eigen::Vector2d com_preview = data_->com().head<2>() + report_.com_offset;
  update_contacts_and_footholds(t_rel);
  const walk::Phase phase = preview_->timeline().at(t_rel);
  contacts_.left = phase.double_support || phase.support == walk::Foot::kLeft;
  contacts_.right = phase.double_support || phase.support == walk::Foot::kRight;

  walk::SwingState swing;
  const bool single = phase.kind == walk::Phase::Kind::kSingle;
  if (single) {
    const robot::Frame& sole = data_->frame(sole_site(phase.swing));
    swing.position_world = sole.p_world;
    swing.velocity_world = sole.velocity.head<3>();
    swing.ground_height = impl_->ground_height;
  }
  impl_->in.t = t;
  impl_->in.heading = feet_heading(*data_);
  rep.heading = impl_->in.heading;
  decide_heading(t_rel);
  preview_->update(t_rel, com_preview, data_->com_velocity().head<2>(), footholds_,
                   single ? &swing : nullptr);
  rep.timing = walk::StepTimingDecision{};
  rep.walk_demand = false;
  if (timer_) {
    impl_->in.t = t;
    choose_step_timing(t_rel, single ? &swing : nullptr);
    if (rep.timing.changed) {
      preview_->update(t_rel, com_preview, data_->com_velocity().head<2>(), footholds_,
                       single ? &swing : nullptr);
    }
  }
  impl_->in.capture_margin = timer_ ? rep.timing.axis_margin.minCoeff() : kInf;
  fill_problem(t);

  hls::Solver& solver = impl_->solver;
  if (!impl_->solver_reserved) {
    solver.reserve(problem_);
    impl_->solver_reserved = true;
  }
  // Warm start: last solution, its preview block and bound states shifted with the horizon.
  if (impl_->have_guess) {
    impl_->w_scratch = impl_->x_guess.segment(layout_.preview.offset, layout_.preview.size);
    preview_->shift_guess(impl_->w_scratch);
    impl_->x_guess.segment(layout_.preview.offset, layout_.preview.size) = impl_->w_scratch;
    for (const PlacedTask& task : impl_->tasks) {
      const int k = task.info.level;
      if (k < 0 || !task.task->is_bounds() || k >= static_cast<int>(impl_->active_guess.size()))
        continue;
      shift_states(impl_->active_guess[k].bounds, task.info.first_row, task.info.rows,
                   task.task->warm_start_shift(*preview_));
    }
  }
  const auto start = std::chrono::steady_clock::now();
  hls::Status status;
  try {
    if (impl_->have_guess) {
      hls::WarmStart guess;
      guess.x = &impl_->x_guess;
      guess.active = &impl_->active_guess;
      status = solver.solve(problem_, guess);
    } else {
      status = solver.solve(problem_);
    }
  } catch (const std::invalid_argument&) {
    fallback(kStatusBadInput);
    return rep;
  }
  rep.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const hls::Solution& sol = solver.solution();
  rep.iterations = sol.iterations;
  rep.iteration_limit = status == hls::Status::kIterationLimit;
  rep.phase = phase;
  if (status == hls::Status::kNumericalError) {
    fallback(kStatusSolverError);
    return rep;
  }
  if (!sol.x.allFinite()) {
    fallback(kStatusNonFiniteSolution);
    return rep;
  }
  impl_->x_guess = sol.x;
  impl_->active_guess = sol.active;
  impl_->have_guess = true;
  extract_solution();
  rep.ok = true;
  rep.status = rep.iteration_limit ? kStatusIterationLimit : kStatusOk;
  return rep;
}

void Controller::extract_solution() {
  const hls::Solution& sol = impl_->solver.solution();
  const Eigen::VectorXd& x = sol.x;
  TickReport& rep = report_;
  const int nv = model_.nv(), na = model_.num_actuated();
  qdd_ = x.segment(layout_.qdd.offset, nv);

  // τ = M₁q̈ + h₁ − Σ S₁ [λ μ] (first rows of eq. 1).
  tau_.noalias() = data_->M().bottomRows(na) * qdd_;
  tau_ += data_->h().tail(na);
  // The joint disturbance estimate: the torques of q̈ − d̂ on the actuated joints.
  if (config_.joint_disturbance.gain > 0.0)
    tau_.noalias() -= data_->M().bottomRightCorner(na, na) * impl_->joint_d_hat;
  const ContactGeometry& geo = impl_->in.contact;
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), M_origin = Eigen::Vector3d::Zero();
  for (int f = 0; f < 2; ++f) {
    const walk::Foot foot = kFeet[f];
    const Eigen::Matrix<double, kContactVariablesPerFoot, 1> c =
        x.segment<kContactVariablesPerFoot>(layout_.contact(foot).all.offset);
    tau_.noalias() -= impl_->in.map(foot).bottomRows(na) * c;
    const robot::Frame& sole = data_->frame(sole_site(foot));
    ContactWrench& w = rep.wrenches[f];
    w.in_contact = contacts_.of(foot);
    w.force_world = sole.R_world * (geo.G * c.head<kGeneratorsPerFoot>());
    w.moment_world = sole.R_world * c.tail<kMomentsPerFoot>();
    const Eigen::Vector3d f_sole = geo.G * c.head<kGeneratorsPerFoot>();
    if (f_sole.z() > 1e-9) {
      const Eigen::Vector3d cop_sole(-c[kGeneratorsPerFoot + 1] / f_sole.z(),
                                     c[kGeneratorsPerFoot + 0] / f_sole.z(), 0.0);
      w.cop_world = (sole.p_world + sole.R_world * cop_sole).head<2>();
    } else {
      w.cop_world = sole.p_world.head<2>();
    }
    F += w.force_world;
    M_origin += sole.p_world.cross(w.force_world) + w.moment_world;
  }
  if (F.z() > 1e-9) {
    const double h = impl_->ground_height;
    rep.cop_world =
        Eigen::Vector2d((h * F.x() - M_origin.y()) / F.z(), (M_origin.x() + h * F.y()) / F.z());
  }
  const double omega = preview_->omega();
  rep.capture_point = data_->com().head<2>() + data_->com_velocity().head<2>() / omega;

  const auto w = x.segment(layout_.preview.offset, layout_.preview.size);
  impl_->w_scratch = w;
  // What com_coupling asked the model for: c̈₀ − d̂ (the observer's a_m).
  impl_->model_acc = w.segment<2>(preview_->com_acc_index()) - impl_->in.com_disturbance;
  const walk::AffineRows& cop = preview_->cop_positions();
  impl_->cop_scratch.noalias() = cop.A * impl_->w_scratch;
  impl_->cop_scratch += cop.b;
  for (int k = 0; k < preview_->intervals(); ++k) {
    rep.previewed_cop[k] = impl_->cop_scratch.segment<2>(2 * k);
  }
  rep.planned_footsteps.clear();
  for (int j = 0; j < preview_->steps_in_horizon(); ++j) {
    rep.planned_footsteps.push_back(preview_->footstep(j, impl_->w_scratch));
  }
  if (rep.level_violation.size() != sol.level_violation.size()) {
    rep.level_violation.resize(sol.level_violation.size());
  }
  rep.level_violation = sol.level_violation;

  // Problem size, as documented in the header.
  int fixed = 0, equalities = 0, inequalities = 0;
  for (const hls::Level& level : problem_.levels) {
    for (int r = 0; r < level.rows(); ++r) {
      const double l = level.lower[r], u = level.upper[r];
      if (l == u) {
        ++equalities;
      } else if (std::isfinite(l) || std::isfinite(u)) {
        ++inequalities;
      }
    }
    for (int r = 0; r < level.bounds.size(); ++r) {
      const double l = level.bounds.lower[r], u = level.bounds.upper[r];
      if (l == u) {
        ++fixed;
      } else if (std::isfinite(l) || std::isfinite(u)) {
        ++inequalities;
      }
    }
  }
  rep.variables = layout_.num_variables - fixed;
  rep.equalities = equalities;
  rep.inequalities = inequalities;
  impl_->has_tau = true;
}

void Controller::find_reachers() {
  const mjModel* m = model_.mj();
  const int head_body = m->site_bodyid[model_.site_id(robot::Site::kHead)];
  const auto is_ancestor_or_self = [m](int ancestor, int body) {
    for (int b = body; b > 0; b = m->body_parentid[b]) {
      if (b == ancestor)
        return true;
    }
    return ancestor == 0;
  };
  TaskContext context{&model_, data_.get(), &layout_, preview_.get()};
  impl_->reachers.clear();
  for (int i = 0; i < num_tasks(); ++i) {
    const TaskInfo& info = task_info(i);
    if (info.type != "site_position" || info.level < 0 || !info.params.contains("site"))
      continue;
    Reacher r;
    r.task = i;
    r.frame = context.site(info.params["site"].get<std::string>(), "site");
    const int site_id = data_->frame_site_id(r.frame);
    // Up from the site's body to the first body below one that carries the head: the shoulder.
    r.length = Eigen::Map<const Eigen::Vector3d>(m->site_pos + 3 * site_id).norm();
    int body = m->site_bodyid[site_id];
    while (body > 0 && !is_ancestor_or_self(m->body_parentid[body], head_body)) {
      r.length += Eigen::Map<const Eigen::Vector3d>(m->body_pos + 3 * body).norm();
      body = m->body_parentid[body];
    }
    r.top_body = body;
    impl_->reachers.push_back(r);
  }
}

bool Controller::walk_demand(double t_rel) {
  const Stepping& st = config_.stepping;
  bool any = false;
  for (Reacher& r : impl_->reachers) {
    const TaskStatus s = task(r.task).status(impl_->in);
    if (!s.active || !s.target.allFinite()) {
      r.last_error = r.last_t = r.stalled_since = -1.0;
      r.latched = false;
      continue;
    }
    if (s.waypoint != r.waypoint) {
      r.waypoint = s.waypoint;
      r.latched = false;
    }
    const Eigen::Vector3d top =
        Eigen::Map<const Eigen::Vector3d>(data_->mj()->xpos + 3 * r.top_body);
    const Eigen::Vector3d d = s.target - top;
    const double reach = st.reach_fraction * r.length;
    const double horizontal_reach =
        std::max(st.min_horizontal_reach, std::sqrt(std::max(0.0, reach * reach - d.z() * d.z())));
    const double hysteresis = impl_->walking ? -st.hysteresis : st.hysteresis;
    const bool out_of_reach = d.head<2>().norm() > horizontal_reach + hysteresis;
    const double error = (s.target - data_->frame(r.frame).p_world).norm();
    // Stall: the error shrinks slower than stall_speed.
    if (r.last_error >= 0.0 && t_rel > r.last_t) {
      const double closing = (r.last_error - error) / (t_rel - r.last_t);
      if (closing < st.stall_speed && error > st.reached) {
        if (r.stalled_since < 0.0)
          r.stalled_since = t_rel;
      } else {
        r.stalled_since = -1.0;
      }
    }
    r.last_error = error;
    r.last_t = t_rel;
    // A stall starts the walk; once walking, getting closer does not stop it, only reaching.
    const bool stalled = r.stalled_since >= 0.0 && t_rel - r.stalled_since >= st.stall_time;
    // Stops once the site is within `reached`; starts again only twice as far.
    const bool far = error > (impl_->walking ? st.reached : 2.0 * st.reached);
    r.latched = far && (r.latched || stalled);
    any = any || (far && (out_of_reach || r.latched));
  }
  impl_->walking = any;
  return any;
}

void Controller::choose_step_timing(double t_rel, const walk::SwingState* swing) {
  TickReport& rep = report_;
  rep.walk_demand = walk_demand(t_rel);
  for (const PlacedTask& task : impl_->tasks) {
    const VelocityCommand* command = task.task->velocity_command(impl_->in);
    rep.walk_demand = rep.walk_demand || (command != nullptr && command->moving());
  }
  walk::StepTimingInputs in;
  in.walk = rep.walk_demand;
  const walk::Phase& phase = preview_->phase();
  in.heading = footholds_.of(phase.support).yaw;
  // c̈₀ such that the point-mass CoP now, c − c̈₀/ω², is in the current support: the sole boxes
  // of the whole-body CoP constraint (eq. 7), their bounding box in the world.
  const Eigen::Vector2d half = impl_->in.contact.cop_half_size;
  Eigen::Vector2d z_lo = Eigen::Vector2d::Constant(kInf), z_hi = Eigen::Vector2d::Constant(-kInf);
  for (const walk::Foot foot : kFeet) {
    if (!phase.double_support && foot != phase.support)
      continue;
    const walk::Footstep& f = footholds_.of(foot);
    for (const double sx : {-1.0, 1.0}) {
      for (const double sy : {-1.0, 1.0}) {
        const Eigen::Vector2d corner =
            f.p_world + f.R_world_foot() * Eigen::Vector2d(sx * half.x(), sy * half.y());
        z_lo = z_lo.cwiseMin(corner);
        z_hi = z_hi.cwiseMax(corner);
      }
    }
  }
  const double w2 = preview_->omega() * preview_->omega();
  const Eigen::Vector2d c = data_->com().head<2>() + rep.com_offset;  // as the preview's
  in.acc_lower = w2 * (c - z_hi);
  in.acc_upper = w2 * (c - z_lo);
  // The swing foot and where the last solve planned it to land.
  if (swing != nullptr && !rep.planned_footsteps.empty() &&
      rep.planned_footsteps.front().foot == phase.swing) {
    in.swing = swing;
    in.swing_target = rep.planned_footsteps.front().p_world;
  }
  rep.timing = timer_->choose(t_rel, *preview_, in);
}

void Controller::find_walk_target() {
  // The reaching target farthest beyond `distance` from the top of its chain (hysteresis).
  const Turning& turning = config_.turning;
  double farthest = 0.0;
  Eigen::Vector2d offset = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  for (const Reacher& r : impl_->reachers) {
    const TaskStatus s = task(r.task).status(impl_->in);
    if (!s.active || !s.target.allFinite())
      continue;
    const Eigen::Vector3d top =
        Eigen::Map<const Eigen::Vector3d>(data_->mj()->xpos + 3 * r.top_body);
    const Eigen::Vector2d d = (s.target - top).head<2>();
    const double threshold =
        impl_->facing_target ? turning.distance - turning.hysteresis : turning.distance;
    if (d.norm() > threshold && d.norm() > farthest) {
      farthest = d.norm();
      // Faced from the CoM: the reaching arm comes forward to a target the body faces.
      offset = (s.target - data_->com()).head<2>();
    }
  }
  impl_->facing_target = farthest > 0.0;
  impl_->in.walk_target = offset;
}

void Controller::decide_heading(double t_rel) {
  TickReport& rep = report_;
  rep.heading_target = walk::HeadingTarget{};
  const Turning& turning = config_.turning;
  impl_->in.walk_target.setConstant(std::numeric_limits<double>::quiet_NaN());
  if (!turning.enabled) {
    preview_->set_heading(rep.heading_target);
    return;
  }
  const double heading = impl_->in.heading;
  find_walk_target();
  if (impl_->facing_target) {
    const Eigen::Vector2d& d = impl_->in.walk_target;
    double relative = wrap_angle(std::atan2(d.y(), d.x()) - heading);
    const double limit = std::numbers::pi - turning.behind;
    if (std::abs(relative) > limit) {
      // Behind: keep turning the way chosen first, never more than `limit` at once.
      if (impl_->turn_sign == 0)
        impl_->turn_sign = relative >= 0.0 ? 1 : -1;
      relative = impl_->turn_sign * limit;
    } else {
      impl_->turn_sign = 0;
    }
    rep.heading_target = {true, heading + relative, 0.0};
    preview_->set_heading(rep.heading_target);
    return;
  }
  impl_->turn_sign = 0;
  // A velocity command: the latest landed foot's yaw carried on at the commanded rate (for at
  // most one nominal step, so that a command given after standing starts from the feet).
  for (const PlacedTask& task : impl_->tasks) {
    const VelocityCommand* command = task.task->velocity_command(impl_->in);
    if (command == nullptr)
      continue;
    const walk::GaitTimeline& plan = preview_->timeline();
    const int landed = plan.steps_landed(t_rel);
    double base = heading, since = 0.0;
    if (landed > 0) {
      base = footholds_.of(plan.swing_foot(landed - 1)).yaw;
      since = std::clamp(t_rel - plan.landing_time(landed - 1), 0.0, plan.step_period());
    }
    rep.heading_target = {true, base + command->yaw_rate * since, command->yaw_rate};
    break;
  }
  preview_->set_heading(rep.heading_target);
}

void Controller::fallback(std::string_view status) {
  TickReport& rep = report_;
  rep.ok = false;
  rep.status = status;
  if (!impl_->has_tau) {
    // No previous command: a pure damping acceleration, gravity compensation unknown.
    tau_.setZero();
    qdd_.setZero();
  }
  // Otherwise tau_ and qdd_ keep the previous tick's (finite) values. The next solve starts cold.
  impl_->have_guess = false;
}

}  // namespace poise::wbc
