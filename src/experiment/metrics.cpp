#include "poise/experiment/metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "poise/walk/gait.hpp"

namespace poise::experiment {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Corners of a sole rectangle in the world's ground plane.
void append_corners(const Eigen::Vector3d& centre_world, double yaw,
                    const Eigen::Vector2d& half_size, std::array<Eigen::Vector2d, 8>& out,
                    int& count) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      const double x_in_sole = sx * half_size.x(), y_in_sole = sy * half_size.y();
      out[count++] = Eigen::Vector2d(centre_world.x() + c * x_in_sole - s * y_in_sole,
                                     centre_world.y() + s * x_in_sole + c * y_in_sole);
    }
  }
}

TimeStats time_stats(const std::vector<double>& values) {
  TimeStats stats;
  if (values.empty())
    return stats;
  double sum = 0.0;
  for (const double v : values)
    sum += v;
  stats.mean_ms = sum / static_cast<double>(values.size());
  stats.median_ms = percentile(values, 50.0);
  stats.p99_ms = percentile(values, 99.0);
  stats.p999_ms = percentile(values, 99.9);
  stats.max_ms = *std::max_element(values.begin(), values.end());
  return stats;
}

nlohmann::json cpu_json(const TimeStats& t) {
  return {
      {"mean_ms", t.mean_ms}, {"p99_ms", t.p99_ms}, {"p999_ms", t.p999_ms}, {"max_ms", t.max_ms}};
}

nlohmann::json vec(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

template <typename T>
nlohmann::json optional_json(const std::optional<T>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

// JSON has no infinity; a waypoint the run never got to has no error to report.
nlohmann::json finite_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

}  // namespace

double percentile(std::vector<double> values, double p) {
  if (values.empty())
    throw std::invalid_argument("percentile: empty list of values");
  if (!(p >= 0.0 && p <= 100.0)) {
    throw std::invalid_argument("percentile: p must be in [0, 100], got " + std::to_string(p));
  }
  std::sort(values.begin(), values.end());
  const double rank = p / 100.0 * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(rank));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = rank - static_cast<double>(below);
  return values[below] + fraction * (values[above] - values[below]);
}

std::vector<Footstep> detect_footsteps(const std::vector<TickSample>& ticks) {
  std::vector<Footstep> steps;
  for (std::size_t i = 1; i < ticks.size(); ++i) {
    const TickSample& before = ticks[i - 1];
    const TickSample& now = ticks[i];
    if (!before.left_held && now.left_held) {
      steps.push_back({now.t, walk::Foot::kLeft, now.left_sole_world, now.left_sole_yaw});
    }
    if (!before.right_held && now.right_held) {
      steps.push_back({now.t, walk::Foot::kRight, now.right_sole_world, now.right_sole_yaw});
    }
  }
  return steps;
}

std::vector<TargetResult> target_results(const std::vector<TickSample>& ticks,
                                         const scenario::HandTarget& target) {
  std::vector<TargetResult> results(target.waypoints.size());
  for (std::size_t i = 0; i < results.size(); ++i) {
    results[i].t = target.waypoints[i].t;
    results[i].position_world = target.waypoints[i].position_world;
    results[i].min_error = kInf;
  }
  for (const TickSample& tick : ticks) {
    const int index = target.active_index(tick.t);
    if (index < 0)
      continue;
    TargetResult& result = results[static_cast<std::size_t>(index)];
    const double error = (tick.hand_world - result.position_world).norm();
    result.min_error = std::min(result.min_error, error);
    if (!result.reached_time && error <= kReachTolerance)
      result.reached_time = tick.t;
  }
  return results;
}

namespace {

// The index of the first tick at or after time t (ticks.size() if none).
std::size_t first_tick_at(const std::vector<TickSample>& ticks, double t) {
  std::size_t i = 0;
  while (i < ticks.size() && ticks[i].t < t - walk::kTimeEpsilon)
    ++i;
  return i;
}

}  // namespace

void hand_recovery(const std::vector<TickSample>& ticks, const scenario::HandTarget& target,
                   std::vector<PushRecord>& pushes) {
  for (PushRecord& push : pushes) {
    push.hand_error_at_push.reset();
    push.hand_back_time.reset();
    if (push.applied_t < 0.0)
      continue;
    const std::size_t i = first_tick_at(ticks, push.applied_t);
    if (i == ticks.size() || ticks[i].waypoint < 0)
      continue;
    const int waypoint = ticks[i].waypoint;
    const Eigen::Vector3d& goal =
        target.waypoints[static_cast<std::size_t>(waypoint)].position_world;
    push.hand_error_at_push = (ticks[i].hand_world - goal).norm();
    bool left = false;  // the hand has been further than kReachTolerance since the push
    for (std::size_t j = i; j < ticks.size() && ticks[j].waypoint == waypoint; ++j) {
      if ((ticks[j].hand_world - goal).norm() > kReachTolerance) {
        left = true;
      } else if (left) {
        push.hand_back_time = ticks[j].t;
        break;
      }
    }
    if (!left)
      push.hand_back_time = ticks[i].t;  // it never left
  }
}

void step_recovery(const std::vector<TickSample>& ticks, const std::vector<Footstep>& footsteps,
                   std::vector<PushRecord>& pushes) {
  for (PushRecord& push : pushes) {
    push.recovered_time.reset();
    push.recovery_steps = 0;
    if (push.applied_t < 0.0)
      continue;
    // The first tick of a stretch of kRecoveredHold with a nominal, capturable plan (a NaN
    // margin, no step timer, is none).
    std::optional<double> since;
    for (std::size_t j = first_tick_at(ticks, push.applied_t); j < ticks.size(); ++j) {
      const TickSample& tick = ticks[j];
      if (tick.timing_margin >= 0.0 && !tick.recovery_reach) {
        if (!since)
          since = tick.t;
        if (tick.t - *since >= kRecoveredHold - walk::kTimeEpsilon) {
          push.recovered_time = since;
          break;
        }
      } else {
        since.reset();
      }
    }
    if (!push.recovered_time)
      continue;
    for (const Footstep& f : footsteps) {
      if (f.t > push.applied_t + walk::kTimeEpsilon &&
          f.t <= *push.recovered_time + walk::kTimeEpsilon)
        ++push.recovery_steps;
    }
  }
}

TaskResult task_result(const std::vector<TickSample>& ticks, const TaskTrack& track) {
  TaskResult r;
  r.name = track.name;
  r.type = track.type;
  r.targets.resize(track.waypoint_times.size());
  for (std::size_t i = 0; i < r.targets.size(); ++i) {
    r.targets[i].t = track.waypoint_times[i];
    if (i < track.waypoint_positions.size())
      r.targets[i].position_world = track.waypoint_positions[i];
    r.targets[i].min_error = kInf;
  }
  double error_sum = 0.0;
  int error_count = 0;
  const std::size_t n = std::min(ticks.size(), track.samples.size());
  for (std::size_t k = 0; k < n; ++k) {
    const TaskSample& sample = track.samples[k];
    if (sample.violation > r.max_violation) {
      r.max_violation = sample.violation;
      r.max_violation_time = ticks[k].t;
    }
    if (!sample.active)
      continue;
    ++r.active_ticks;
    if (std::isfinite(sample.error)) {
      error_sum += sample.error;
      ++error_count;
    }
    if (sample.waypoint >= 0 && sample.waypoint < static_cast<int>(r.targets.size()) &&
        std::isfinite(sample.error)) {
      TargetResult& t = r.targets[static_cast<std::size_t>(sample.waypoint)];
      t.min_error = std::min(t.min_error, sample.error);
      if (!t.reached_time && sample.error <= track.tolerance)
        t.reached_time = ticks[k].t;
    }
  }
  if (error_count > 0)
    r.mean_error = error_sum / error_count;
  if (n > 0 && track.samples[n - 1].active && std::isfinite(track.samples[n - 1].error))
    r.final_error = track.samples[n - 1].error;
  return r;
}

namespace {

bool inside_soles_hull(const Eigen::Vector2d& point_world, const TickSample& tick,
                       const Eigen::Vector2d& sole_half_size, bool use_left, bool use_right) {
  std::array<Eigen::Vector2d, 8> corners;
  int count = 0;
  if (use_left) {
    append_corners(tick.left_sole_world, tick.left_sole_yaw, sole_half_size, corners, count);
  }
  if (use_right) {
    append_corners(tick.right_sole_world, tick.right_sole_yaw, sole_half_size, corners, count);
  }
  if (count == 0)
    return false;
  // Convex hull by Andrew's monotone chain, counter-clockwise.
  // Insertion sort by (x, y): at most 8 points.
  for (int i = 1; i < count; ++i) {
    const Eigen::Vector2d key = corners[i];
    int j = i - 1;
    while (j >= 0 &&
           (corners[j].x() > key.x() || (corners[j].x() == key.x() && corners[j].y() > key.y()))) {
      corners[j + 1] = corners[j];
      --j;
    }
    corners[j + 1] = key;
  }
  std::array<Eigen::Vector2d, 16> hull;
  int size = 0;
  for (int i = 0; i < count; ++i) {
    while (size >= 2 && cross(hull[size - 2], hull[size - 1], corners[i]) <= 0.0)
      --size;
    hull[size++] = corners[i];
  }
  for (int i = count - 2, lower = size + 1; i >= 0; --i) {
    while (size >= lower && cross(hull[size - 2], hull[size - 1], corners[i]) <= 0.0)
      --size;
    hull[size++] = corners[i];
  }
  --size;                              // the last point repeats the first
  constexpr double kBoundary = 1e-12;  // m^2: points on an edge are inside
  for (int i = 0; i < size; ++i) {
    if (cross(hull[i], hull[(i + 1) % size], point_world) < -kBoundary)
      return false;
  }
  return true;
}

}  // namespace

bool inside_support(const Eigen::Vector2d& point_world, const TickSample& tick,
                    const Eigen::Vector2d& sole_half_size) {
  return inside_soles_hull(point_world, tick, sole_half_size, tick.left_held, tick.right_held);
}

bool inside_feet(const Eigen::Vector2d& point_world, const TickSample& tick,
                 const Eigen::Vector2d& sole_half_size) {
  return inside_soles_hull(point_world, tick, sole_half_size, true, true);
}

Summary summarize(const std::vector<TickSample>& ticks, const scenario::Scenario& scenario,
                  scenario::SimulationMode simulation, const RunEnd& end,
                  const std::vector<PushRecord>& pushes, const Eigen::Vector2d& sole_half_size,
                  const std::vector<TaskTrack>& tasks) {
  Summary s;
  for (const TaskTrack& track : tasks)
    s.tasks.push_back(task_result(ticks, track));
  s.scenario = scenario.name;
  s.simulation = scenario::to_string(simulation);
  s.hand_site = scenario.hand_target ? scenario::to_string(scenario.hand_target->site) : "";
  s.duration = scenario.duration;
  s.ticks = static_cast<int>(ticks.size());
  s.sole_half_size = sole_half_size;
  s.simulated = ticks.empty() ? 0.0 : ticks.back().t;
  s.fell = end.fell;
  if (end.fell)
    s.fall_time = end.fall_time;
  s.fall_reason = end.fall_reason;
  s.pushes = pushes;
  if (scenario.hand_target)
    hand_recovery(ticks, *scenario.hand_target, s.pushes);

  s.footsteps = detect_footsteps(ticks);
  s.steps = static_cast<int>(s.footsteps.size());
  step_recovery(ticks, s.footsteps, s.pushes);

  if (scenario.hand_target) {
    s.targets = target_results(ticks, *scenario.hand_target);
    if (!ticks.empty() && ticks.back().waypoint >= 0) {
      const auto& waypoint = scenario.hand_target->waypoints[ticks.back().waypoint];
      s.final_hand_error = (ticks.back().hand_world - waypoint.position_world).norm();
    }
  }
  if (ticks.empty())
    return s;

  std::vector<double> solve_ms, tick_ms, solve_cpu_ms, tick_cpu_ms;
  solve_ms.reserve(ticks.size());
  tick_ms.reserve(ticks.size());
  solve_cpu_ms.reserve(ticks.size());
  tick_cpu_ms.reserve(ticks.size());
  long iteration_sum = 0;
  s.problem = {ticks[0].variables,  ticks[0].variables,    ticks[0].equalities,
               ticks[0].equalities, ticks[0].inequalities, ticks[0].inequalities};
  s.com_initial_world = ticks.front().com_world;
  s.com_final_world = ticks.back().com_world;
  for (const TickSample& tick : ticks) {
    solve_ms.push_back(tick.solve_ms);
    tick_ms.push_back(tick.tick_ms);
    solve_cpu_ms.push_back(tick.solve_cpu_ms);
    tick_cpu_ms.push_back(tick.tick_cpu_ms);
    iteration_sum += tick.iterations;
    s.max_iterations = std::max(s.max_iterations, tick.iterations);
    s.iteration_limit_ticks += tick.iteration_limit ? 1 : 0;
    s.budget_ticks += tick.budget ? 1 : 0;
    s.fallback_ticks += tick.controller_ok ? 0 : 1;
    ProblemSize& p = s.problem;
    p.variables_min = std::min(p.variables_min, tick.variables);
    p.variables_max = std::max(p.variables_max, tick.variables);
    p.equalities_min = std::min(p.equalities_min, tick.equalities);
    p.equalities_max = std::max(p.equalities_max, tick.equalities);
    p.inequalities_min = std::min(p.inequalities_min, tick.inequalities);
    p.inequalities_max = std::max(p.inequalities_max, tick.inequalities);
    const Eigen::Vector2d com_xy = tick.com_world.head<2>();
    s.com_max_displacement =
        std::max(s.com_max_displacement, (com_xy - s.com_initial_world.head<2>()).norm());
    if (!s.com_outside_support_time && !inside_support(com_xy, tick, sole_half_size)) {
      s.com_outside_support_time = tick.t;
    }
    if (!s.com_outside_feet_time && !inside_feet(com_xy, tick, sole_half_size)) {
      s.com_outside_feet_time = tick.t;
    }
  }
  s.solver = time_stats(solve_ms);
  s.tick = time_stats(tick_ms);
  s.solver_cpu = time_stats(solve_cpu_ms);
  s.tick_cpu = time_stats(tick_cpu_ms);
  const double period_ms = ticks.size() > 1 ? 1e3 * (ticks[1].t - ticks[0].t) : 0.0;
  if (period_ms > 0.0) {
    for (const double ms : tick_ms)
      s.tick_overruns += ms > period_ms ? 1 : 0;
  }
  s.mean_iterations = static_cast<double>(iteration_sum) / static_cast<double>(ticks.size());
  s.com_displacement = (s.com_final_world - s.com_initial_world).head<2>().norm();
  return s;
}

int targets_reached(const Summary& s) {
  int reached = 0;
  for (const TargetResult& t : s.targets)
    reached += t.reached_time ? 1 : 0;
  return reached;
}

nlohmann::json to_json(const Summary& s) {
  using nlohmann::json;
  json out;
  out["scenario"] = s.scenario;
  out["simulation"] = s.simulation;
  out["hand_site"] = s.hand_site.empty() ? json(nullptr) : json(s.hand_site);
  out["duration"] = s.duration;
  out["simulated"] = s.simulated;
  out["ticks"] = s.ticks;
  out["sole_half_size"] = {s.sole_half_size.x(), s.sole_half_size.y()};
  out["fell"] = s.fell;
  out["fall_time"] = optional_json(s.fall_time);
  out["fall_reason"] = s.fall_reason;
  out["steps"] = s.steps;
  json steps = json::array();
  for (const Footstep& f : s.footsteps) {
    steps.push_back({{"t", f.t},
                     {"foot", walk::to_string(f.foot)},
                     {"position", vec(f.position_world)},
                     {"yaw", f.yaw}});
  }
  out["footsteps"] = steps;
  out["final_hand_error"] = optional_json(s.final_hand_error);
  json targets = json::array();
  for (const TargetResult& t : s.targets) {
    targets.push_back({{"t", t.t},
                       {"position", vec(t.position_world)},
                       {"reached_time", optional_json(t.reached_time)},
                       {"min_error", finite_or_null(t.min_error)}});
  }
  out["targets"] = targets;
  out["targets_reached"] = targets_reached(s);
  out["solver"] = {
      {"mean_ms", s.solver.mean_ms},        {"median_ms", s.solver.median_ms},
      {"p99_ms", s.solver.p99_ms},          {"p999_ms", s.solver.p999_ms},
      {"max_ms", s.solver.max_ms},          {"mean_iterations", s.mean_iterations},
      {"max_iterations", s.max_iterations}, {"iteration_limit_ticks", s.iteration_limit_ticks},
      {"budget_ticks", s.budget_ticks},     {"cpu", cpu_json(s.solver_cpu)},
      {"fallback_ticks", s.fallback_ticks}};
  out["torque_clamped_ticks"] = s.torque_clamped_ticks;
  out["nonfinite_torque_ticks"] = s.nonfinite_torque_ticks;
  out["seed"] = s.seed;
  out["robot_mass"] = {{"nominal", s.nominal_mass}, {"simulated", s.simulated_mass}};
  out["tick"] = {{"mean_ms", s.tick.mean_ms},  {"median_ms", s.tick.median_ms},
                 {"p99_ms", s.tick.p99_ms},    {"p999_ms", s.tick.p999_ms},
                 {"max_ms", s.tick.max_ms},    {"overruns", s.tick_overruns},
                 {"cpu", cpu_json(s.tick_cpu)}};
  out["problem"] = {{"variables_min", s.problem.variables_min},
                    {"variables_max", s.problem.variables_max},
                    {"equalities", s.problem.equalities_max},
                    {"equalities_min", s.problem.equalities_min},
                    {"inequalities", s.problem.inequalities_max},
                    {"inequalities_min", s.problem.inequalities_min}};
  out["com"] = {{"initial", vec(s.com_initial_world)},
                {"final", vec(s.com_final_world)},
                {"displacement", s.com_displacement},
                {"max_displacement", s.com_max_displacement},
                {"outside_support_time", optional_json(s.com_outside_support_time)},
                {"outside_feet_time", optional_json(s.com_outside_feet_time)}};
  json pushes = json::array();
  for (const PushRecord& p : s.pushes) {
    pushes.push_back(
        {{"t", p.t},
         {"applied_t", p.applied_t >= 0.0 ? json(p.applied_t) : json(nullptr)},
         {"impulse", vec(p.impulse_world)},
         {"site", p.site},
         {"hand_error_at_push", optional_json(p.hand_error_at_push)},
         {"hand_back_time", optional_json(p.hand_back_time)},
         {"recovered_time", optional_json(p.recovered_time)},
         {"recovery_steps", p.recovered_time ? json(p.recovery_steps) : json(nullptr)}});
  }
  out["pushes"] = pushes;
  json tasks = json::array();
  for (const TaskResult& t : s.tasks) {
    json waypoints = json::array();
    for (const TargetResult& w : t.targets) {
      waypoints.push_back({{"t", w.t},
                           {"position", vec(w.position_world)},
                           {"reached_time", optional_json(w.reached_time)},
                           {"min_error", finite_or_null(w.min_error)}});
    }
    tasks.push_back({{"name", t.name},
                     {"type", t.type},
                     {"active_ticks", t.active_ticks},
                     {"max_violation", t.max_violation},
                     {"max_violation_time", optional_json(t.max_violation_time)},
                     {"final_error", optional_json(t.final_error)},
                     {"mean_error", optional_json(t.mean_error)},
                     {"targets", waypoints}});
  }
  out["tasks"] = tasks;
  out["hierarchy"] = s.hierarchy.is_null() ? json(nullptr) : s.hierarchy;
  return out;
}

}  // namespace poise::experiment
