#include "poise/wbc/controller.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <string>
#include <utility>

#include "checks.hpp"
#include "poise/wbc/feet.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc {

namespace {

constexpr double kInf = hls::kInfinity;

bool all_finite(const Eigen::VectorXd& v) {
  return v.allFinite();
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

constexpr std::string_view kStatusOk = "ok";
constexpr std::string_view kStatusIterationLimit = "iteration limit";
constexpr std::string_view kStatusNonFinite = "fallback: non-finite state, previous torques kept";
constexpr std::string_view kStatusSolverError =
    "fallback: solver numerical error, previous torques kept";
constexpr std::string_view kStatusNonFiniteSolution =
    "fallback: non-finite solution, previous torques kept";
constexpr std::string_view kStatusBadInput = "fallback: bad input, previous torques kept";
constexpr std::string_view kStatusBudget = "budget: physical levels certified, the rest partial";
constexpr std::string_view kStatusBudgetFallback =
    "fallback: budget reached before the physical levels were certified, previous torques kept";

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

// The forward end of preview.step_x_range, a nominal step length on entry, times
// forward_step_scale; the recovery reach grows to contain it. Once per nominal value.
void scale_forward_steps(ControllerConfig& c) {
  c.preview.step_x_range[1] *= c.forward_step_scale;
  c.preview.recovery_step_x_range[1] =
      std::max(c.preview.recovery_step_x_range[1], c.preview.step_x_range[1]);
}

// gait.single_support for a nominal step of `step` s: step_duration_scale times it, on the
// preview's grid, minus the transitional double support; at least the shortest single support.
void scale_step_duration(ControllerConfig& c, double step) {
  const double T = c.preview.interval;
  const double scaled = std::round(step * c.step_duration_scale / T) * T;
  const double single =
      std::max(scaled - c.gait.transitional_double_support, c.gait.limits.min_single_support);
  // On a nanosecond grid, so that 0.8 − 0.1 s is the 0.7 s the timeline checks against T.
  c.gait.single_support = std::round(single * 1e9) / 1e9;
}

}  // namespace

// ---- configuration ------------------------------------------------------------------------

void SolveBudget::validate(const std::string& where) const {
  if (!(time_ms >= 0.0) || !std::isfinite(time_ms)) {
    throw std::invalid_argument(where + ".time_ms: expected a finite number >= 0 (0: none), got " +
                                std::to_string(time_ms));
  }
  if (iterations < 0) {
    throw std::invalid_argument(where + ".iterations: expected an integer >= 0 (0: none), got " +
                                std::to_string(iterations));
  }
}

ControllerConfig::ControllerConfig() {
  gait.adaptive = true;
  turning.enabled = true;
  // A joint on the chain of a held sole moves as the contact makes it, so its estimate would
  // integrate that, not a torque error (the 10 rad/s² clip after 48 s of a soak; docs/wbc.md,
  // "Joint disturbance estimate").
  joint_disturbance.hold_in_contact = true;
  // Forward steps up to twice the nominal 0.2 m, in 0.7 s instead of the nominal 0.8 s: 0.57 m/s.
  scale_forward_steps(*this);
  scale_step_duration(*this, gait.single_support + gait.transitional_double_support);
  solver.max_iterations = 200;
}

ControllerConfig ControllerConfig::paper() {
  ControllerConfig c;
  c.gait.adaptive = false;
  c.turning.enabled = false;
  c.forward_step_scale = 1.0;
  c.step_duration_scale = 1.0;
  c.gait.single_support = walk::GaitConfig{}.single_support;
  c.joint_disturbance.hold_in_contact = false;  // its results as measured before the hold
  c.preview = walk::PreviewConfig{};
  c.hierarchy = Hierarchy::paper();
  return c;
}

ControllerConfig::ControllerConfig(const robot::Model& model) : ControllerConfig() {
  apply_robot(model);
}

ControllerConfig ControllerConfig::paper(const robot::Model& model) {
  ControllerConfig c = paper();
  c.apply_robot(model);
  return c;
}

void ControllerConfig::apply_robot(const robot::Model& model) {
  const robot::Walking& w = model.walking();
  preview.step_x_range = w.step_length_range;
  preview.step_lateral_range = w.step_width_range;
  preview.recovery_step_x_range = w.recovery_step_length_range;
  preview.recovery_step_lateral_range = w.recovery_step_width_range;
  scale_forward_steps(*this);
  preview.step_height = w.step_height;
  preview.com_height = w.com_height;
  preview.cop_half_size = w.cop_half_size;
  preview.sole_half_size = model.sole_half_size();
  gait.transitional_double_support = w.double_support;
  scale_step_duration(*this, w.step_duration);
  // Reaching: the horizontal reach always granted and the distance at which a far target turns
  // the robot are fractions of the arm (0.3 m and 0.5 m of the HRP-2-like's 0.6 m).
  stepping.min_horizontal_reach = std::round(0.5 * w.arm_length * 1e9) / 1e9;
  turning.distance = std::round(w.arm_length * 5.0 / 6.0 * 1e9) / 1e9;
  // Hips that cannot turn the feet in by half a turning step: a step that closes the feet by
  // max_step_turn needs that much of each hip with the pelvis midway between the feet, and the
  // pelvis' yaw is free otherwise. Such a robot's pelvis is held to the feet's heading (the
  // TALOS-like: 0.349 rad against 0.375; its hip yaws sat at their limits while it turned).
  // Decided with the max_step_turn in force here; a scenario that changes it later does not
  // revisit this (its own pelvis_orientation settings do).
  if (TaskSpec* pelvis = hierarchy.find("pelvis_orientation");
      pelvis != nullptr && w.hip_turn_in < 0.5 * preview.max_step_turn) {
    pelvis->params["axes"] = {"roll", "pitch", "yaw"};
    pelvis->params["reference"] = "heading";
  }
  if (TaskSpec* posture = hierarchy.find("posture"); posture != nullptr &&
                                                     !model.standing_keyframe().empty() &&
                                                     posture->params.contains("keyframe"))
    posture->params["keyframe"] = model.standing_keyframe();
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
  stepping.validate("ControllerConfig.stepping");
  turning.validate("ControllerConfig.turning");
  if (!(limits.sole_margin >= 0.0)) {
    throw std::invalid_argument("ControllerConfig.limits.sole_margin: expected >= 0, got " +
                                std::to_string(limits.sole_margin));
  }
  if (solver.max_iterations < 1) {
    throw std::invalid_argument("ControllerConfig.solver.max_iterations: expected >= 1, got " +
                                std::to_string(solver.max_iterations));
  }
  solve_budget.validate("ControllerConfig.solve_budget");
  com_disturbance.validate("ControllerConfig.com_disturbance");
  joint_disturbance.validate("ControllerConfig.joint_disturbance");
  velocity_filter.validate("ControllerConfig.velocity_filter");
  if (!(step_duration_scale > 0.0) || !std::isfinite(step_duration_scale)) {
    throw std::invalid_argument(
        "ControllerConfig.step_duration_scale: expected a finite number > 0, got " +
        std::to_string(step_duration_scale));
  }
  if (!(last_level_damping >= 0.0)) {
    throw std::invalid_argument("ControllerConfig.last_level_damping: expected >= 0, got " +
                                std::to_string(last_level_damping));
  }
}

GaitDriverConfig ControllerConfig::gait_driver() const {
  GaitDriverConfig g;
  g.gait = gait;
  g.timing = timing;
  g.stepping = stepping;
  g.turning = turning;
  g.preview = preview;
  g.com_height_from_state = com_height_from_state;
  return g;
}

// ---- the controller -----------------------------------------------------------------------

struct PlacedTask {
  TaskInfo info;
  std::unique_ptr<Task> task;
};

struct Controller::Impl {
  std::vector<PlacedTask> tasks;  // enabled, in hierarchy order
  TickInputs in;
  hls::Solver solver;
  bool solver_reserved = false;
  // Warm start: our own copy of the last good solution, shifted to the current layout.
  Eigen::VectorXd x_guess;
  hls::ActiveSet active_guess;
  robot::SoleContacts guess_contacts;  // the soles held when the guess was solved
  bool have_guess = false;
  // The guess the last solve started from (warm_start()): copies, since x_guess becomes the
  // solution.
  Eigen::VectorXd x_started;
  hls::ActiveSet active_started;
  bool started_warm = false;
  Eigen::VectorXd w_scratch;
  Eigen::VectorXd cop_scratch;
  double t0 = 0.0;
  bool has_tau = false;
  // Levels [0, physical_levels) hold the rows that make τ and the wrenches physical (up to the
  // dynamics task's level): a solve stopped by its budget is used only with these certified.
  int physical_levels = 0;
  // The CoM acceleration the last solve asked the model for, c̈₀ − d̂ (the CoM observer's a_m).
  Eigen::Vector2d model_acc = Eigen::Vector2d::Zero();
  std::vector<WalkRequest> walk_requests;  // one per task, this tick's
};

Controller::Controller(const robot::Model& model, const ControllerConfig& config)
    : model_(model), config_(config), impl_(std::make_unique<Impl>()) {
  config_.validate();
  data_ = std::make_unique<robot::Data>(model_);
  // A turned step keeps its sole clear of the stance sole: the model's soles.
  config_.preview.sole_half_size = model_.sole_half_size();
  gait_ = std::make_unique<GaitDriver>(config_.gait_driver());
  estimator_ = std::make_unique<Estimators>(config_.velocity_filter, config_.joint_disturbance,
                                            config_.com_disturbance, model_.nv());
  layout_ = VariableLayout::make(model_.nv(), gait_->preview().num_variables());

  const Eigen::Vector2d cop_half =
      model_.sole_half_size() - Eigen::Vector2d::Constant(config_.limits.sole_margin);
  impl_->in.contact =
      ContactGeometry::make(config_.limits.friction, config_.limits.torsional_friction, cop_half);
  impl_->in.resize(model_.nv());
  impl_->in.layout = &layout_;
  impl_->in.robot = data_.get();
  impl_->in.preview = &gait_->preview();
  impl_->in.footholds = &gait_->footholds();

  build_tasks();
  layout_problem();

  const walk::Preview& preview = gait_->preview();
  tau_ = Eigen::VectorXd::Zero(model_.num_actuated());
  qdd_ = Eigen::VectorXd::Zero(model_.nv());
  impl_->x_guess = Eigen::VectorXd::Zero(layout_.num_variables);
  impl_->w_scratch = Eigen::VectorXd::Zero(layout_.preview.size);
  impl_->cop_scratch = Eigen::VectorXd::Zero(2 * preview.intervals());
  report_.planned_footsteps.reserve(preview.max_steps());
  report_.previewed_cop.assign(preview.intervals(), Eigen::Vector2d::Zero());
  hls::Options options = config_.solver;
  options.time_budget = 1e-3 * config_.solve_budget.time_ms;
  options.iteration_budget = config_.solve_budget.iterations;
  options.budget_clock = config_.solve_budget.wall_clock ? hls::Options::Clock::kWall
                                                         : hls::Options::Clock::kThreadCpu;
  impl_->solver.set_options(options);
}

Controller::~Controller() = default;

const hls::Solution& Controller::solution() const {
  return impl_->solver.solution();
}

hls::WarmStart Controller::warm_start() const {
  if (!impl_->started_warm)
    return {};
  return {&impl_->x_started, &impl_->active_started};
}

void Controller::set_estimator(std::unique_ptr<StateEstimator> estimator) {
  if (!estimator)
    throw std::invalid_argument("wbc::Controller::set_estimator: no estimator given");
  estimator->reset();
  estimator_ = std::move(estimator);
}

void Controller::build_tasks() {
  const TaskRegistry& registry = TaskRegistry::global();
  TaskContext context{&model_, data_.get(), &layout_, &gait_->preview()};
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
    t.info.rows = t.task->rows(layout_, gait_->preview());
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
  impl_->physical_levels = 0;
  for (const PlacedTask& t : tasks) {
    if (t.info.level >= 0 && (t.info.type == "dynamics" || t.task->is_bounds()))
      impl_->physical_levels = std::max(impl_->physical_levels, t.info.level + 1);
  }
  impl_->solver_reserved = false;
  impl_->have_guess = false;
  impl_->walk_requests.assign(tasks.size(), WalkRequest{});
  gait_->track_requests(tasks.size());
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
  if (name.empty()) {
    bool any = false;
    for (PlacedTask& t : impl_->tasks)
      any = t.task->set_velocity_command(command) || any;
    return any;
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
  TickInputs& in = impl_->in;
  gait_->reset(*data_, in);
  in.t = t;
  for (PlacedTask& task : impl_->tasks)
    task.task->reset(in);
  impl_->have_guess = false;
  impl_->has_tau = false;
  estimator_->reset();
  impl_->model_acc.setZero();
  in.com_disturbance.setZero();
  tau_.setZero();
  qdd_.setZero();
}

void Controller::collect_walk_requests() {
  const TickInputs& in = impl_->in;
  for (std::size_t i = 0; i < impl_->tasks.size(); ++i) {
    const PlacedTask& t = impl_->tasks[i];
    impl_->walk_requests[i] = t.info.level >= 0 ? t.task->walk_request(in) : WalkRequest{};
  }
}

// The first velocity command in force among the tasks (walk_velocity), nullptr if none.
const VelocityCommand* Controller::velocity_command() const {
  for (const PlacedTask& t : impl_->tasks) {
    if (t.info.level < 0)
      continue;
    if (const VelocityCommand* command = t.task->velocity_command(impl_->in))
      return command;
  }
  return nullptr;
}

void Controller::fill_problem() {
  TickInputs& in = impl_->in;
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

// Rows [first, first + rows) start inactive, but for the equalities (l == u), which are held.
void drop_states(std::vector<hls::ActiveState>& states, int first, int rows) {
  for (int r = first; r < first + rows; ++r) {
    if (states[r] != hls::ActiveState::kEquality)
      states[r] = hls::ActiveState::kInactive;
  }
}

}  // namespace

const TickReport& Controller::tick(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  TickReport& rep = report_;
  rep.iteration_limit = false;
  rep.budget = false;
  rep.certified_levels = 0;
  rep.iterations = 0;
  rep.solve_ms = 0.0;
  rep.solve_cpu_ms = 0.0;
  if (q.size() != model_.nq() || v.size() != model_.nv()) {
    fallback(kStatusBadInput);
    return rep;
  }
  if (!all_finite(q) || !all_finite(v) || !std::isfinite(t)) {
    fallback(kStatusNonFinite);
    return rep;
  }
  const double t_rel = std::max(0.0, t - impl_->t0);
  TickInputs& in = impl_->in;
  in.t = t;
  // The state the model is evaluated at, and the disturbance estimates at that state.
  EstimatorInputs measured;
  measured.t = t;
  measured.q = &q;
  measured.v = &v;
  measured.qdd = &qdd_;
  measured.com_acceleration = impl_->model_acc;
  measured.omega = gait_->preview().omega();
  data_->update(q, estimator_->velocity(measured));
  estimator_->estimate(measured, *data_, in);
  rep.com_disturbance = in.com_disturbance;
  rep.com_offset = in.com_offset;
  rep.joint_disturbance_max = in.joint_disturbance.cwiseAbs().maxCoeff();
  // The gait: footholds, contacts, the preview and (adaptive) the step timing.
  collect_walk_requests();
  gait_->update(t_rel, impl_->walk_requests, velocity_command(), rep.planned_footsteps, in);
  rep.walk_demand = gait_->walk_demand();
  rep.heading_target = gait_->heading_target();
  rep.heading = in.heading;
  rep.timing = gait_->timing();
  const walk::Phase phase = gait_->phase();
  fill_problem();

  hls::Solver& solver = impl_->solver;
  if (!impl_->solver_reserved) {
    solver.reserve(problem_);
    impl_->solver_reserved = true;
    impl_->x_started = Eigen::VectorXd::Zero(problem_.num_variables);
    impl_->active_started = solver.solution().active;  // sized for warm_start()'s copies
  }
  // Warm start: last solution, its preview block and bound states shifted with the horizon.
  if (impl_->have_guess) {
    impl_->w_scratch = impl_->x_guess.segment(layout_.preview.offset, layout_.preview.size);
    gait_->preview().shift_guess(impl_->w_scratch);
    impl_->x_guess.segment(layout_.preview.offset, layout_.preview.size) = impl_->w_scratch;
    const bool contacts_changed = impl_->guess_contacts != gait_->contacts();
    const walk::Preview& preview = gait_->preview();
    for (const PlacedTask& task : impl_->tasks) {
      const int k = task.info.level, first = task.info.first_row;
      if (k < 0 || k >= static_cast<int>(impl_->active_guess.size()))
        continue;
      if (!task.task->is_bounds()) {
        if (contacts_changed && task.task->warm_start_follows_contacts())
          drop_states(impl_->active_guess[k].general, first, task.info.rows);
        continue;
      }
      auto& states = impl_->active_guess[k].bounds;
      shift_states(states, first, task.info.rows, task.task->warm_start_shift(preview));
      for (int pair = 0; 2 * pair + 1 < task.info.rows; ++pair) {
        if (!task.task->warm_start_keeps(preview, pair))
          drop_states(states, first + 2 * pair, 2);
      }
    }
  }
  impl_->started_warm = impl_->have_guess;
  if (impl_->have_guess) {
    impl_->x_started = impl_->x_guess;  // same sizes after the first tick: no allocation
    impl_->active_started = impl_->active_guess;
  }
  const auto start = std::chrono::steady_clock::now();
  const double start_cpu = thread_cpu_ms();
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
  rep.solve_cpu_ms = thread_cpu_ms() - start_cpu;
  const hls::Solution& sol = solver.solution();
  rep.iterations = sol.iterations;
  rep.iteration_limit = status == hls::Status::kIterationLimit;
  rep.budget = status == hls::Status::kBudget;
  rep.certified_levels = sol.certified_levels;
  rep.phase = phase;
  if (status == hls::Status::kNumericalError) {
    fallback(kStatusSolverError);
    return rep;
  }
  if (!sol.x.allFinite()) {
    fallback(kStatusNonFiniteSolution);
    return rep;
  }
  if (rep.budget && sol.certified_levels < impl_->physical_levels) {
    // Without the dynamics and the contact and torque limits certified, the iterate's torques
    // need not be physical: the previous ones are kept for this tick. The warm start (already
    // shifted to this tick) is kept as well, so the next solve starts warm.
    rep.ok = false;
    rep.status = kStatusBudgetFallback;
    if (!impl_->has_tau) {
      tau_.setZero();
      qdd_.setZero();
    }
    return rep;
  }
  impl_->x_guess = sol.x;
  impl_->active_guess = sol.active;
  impl_->guess_contacts = gait_->contacts();
  impl_->have_guess = true;
  extract_solution();
  rep.ok = true;
  rep.status =
      rep.budget ? kStatusBudget : (rep.iteration_limit ? kStatusIterationLimit : kStatusOk);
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
  if (!impl_->in.joint_disturbance.isZero(0.0))
    tau_.noalias() -= data_->M().bottomRightCorner(na, na) * impl_->in.joint_disturbance;
  const ContactGeometry& geo = impl_->in.contact;
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), M_origin = Eigen::Vector3d::Zero();
  for (int f = 0; f < 2; ++f) {
    const walk::Foot foot = kFeet[f];
    const Eigen::Matrix<double, kContactVariablesPerFoot, 1> c =
        x.segment<kContactVariablesPerFoot>(layout_.contact(foot).all.offset);
    tau_.noalias() -= impl_->in.map(foot).bottomRows(na) * c;
    const robot::Frame& sole = data_->frame(sole_site(foot));
    ContactWrench& w = rep.wrenches[f];
    w.in_contact = is_held(gait_->contacts(), foot);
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
    const double h = gait_->ground_height();
    rep.cop_world =
        Eigen::Vector2d((h * F.x() - M_origin.y()) / F.z(), (M_origin.x() + h * F.y()) / F.z());
  }
  const walk::Preview& preview = gait_->preview();
  const double omega = preview.omega();
  rep.capture_point = data_->com().head<2>() + data_->com_velocity().head<2>() / omega;

  const auto w = x.segment(layout_.preview.offset, layout_.preview.size);
  impl_->w_scratch = w;
  // What com_coupling asked the model for: c̈₀ − d̂ (the observer's a_m).
  impl_->model_acc = w.segment<2>(preview.com_acc_index()) - impl_->in.com_disturbance;
  const walk::AffineRows& cop = preview.cop_positions();
  impl_->cop_scratch.noalias() = cop.A * impl_->w_scratch;
  impl_->cop_scratch += cop.b;
  for (int k = 0; k < preview.intervals(); ++k) {
    rep.previewed_cop[k] = impl_->cop_scratch.segment<2>(2 * k);
  }
  rep.planned_footsteps.clear();
  for (int j = 0; j < preview.steps_in_horizon(); ++j) {
    rep.planned_footsteps.push_back(preview.footstep(j, impl_->w_scratch));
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
