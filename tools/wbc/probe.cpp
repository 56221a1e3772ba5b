// Tuning probe (not a test): runs the controller in the closed loop (experiment::ClosedLoop, ideal
// integration by default, MuJoCo physics with mode=physics) and prints a trace.
//   wbc_probe [duration=10] [target=x,y,z|none] [push=t,x,y,z] [capture=1] [hand=1]
//             [w_hand=..] [w_posture=..] [w_cop=..] [w_copvel=..] [w_jerk=..] [hand_kp=..]
//             [hand_max=..] [every=0.1] [mode=ideal|physics] [diagnose=t]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "poise/experiment/closed_loop.hpp"
#include "poise/experiment/runner.hpp"
#include "poise/robot/data.hpp"
#include "poise/scenario/scenario.hpp"
#include "poise/wbc/controller.hpp"

using namespace poise;

namespace {
// Distance of the hand to its target (NaN without one).
double hand_error(const experiment::ClosedLoop& loop) {
  const std::optional<Eigen::Vector3d> target = loop.hand_target();
  if (!target)
    return std::nan("");
  return (*target - loop.controller().robot_data().frame(robot::Site::kRightHand).p_world).norm();
}
}  // namespace

int main(int argc, char** argv) {
  double duration = 10.0, every = 0.1;
  bool has_target = true;
  Eigen::Vector3d target(1.0, -0.3, 0.8);
  std::vector<std::pair<double, Eigen::Vector3d>> pushes;
  wbc::ControllerConfig config;
  bool physics = false;
  bool hand_objective = true;
  double diagnose = -1.0;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    const auto eq = a.find('=');
    const std::string key = a.substr(0, eq), val = eq == std::string::npos ? "" : a.substr(eq + 1);
    auto num = [&] { return std::stod(val); };
    if (key == "duration")
      duration = num();
    else if (key == "every")
      every = num();
    else if (key == "target") {
      if (val == "none")
        has_target = false;
      else
        std::sscanf(val.c_str(), "%lf,%lf,%lf", &target.x(), &target.y(), &target.z());
    } else if (key == "push") {
      double t, x, y, z;
      std::sscanf(val.c_str(), "%lf,%lf,%lf,%lf", &t, &x, &y, &z);
      pushes.push_back({t, Eigen::Vector3d(x, y, z)});
    } else if (key == "current_cop_level")
      config.hierarchy.at("current_cop").level = num();
    else if (key == "ids")
      config.gait.initial_double_support = num();
    else if (key == "current_cop")
      config.hierarchy.at("current_cop").enabled = num() != 0;
    else if (key == "diagnose")
      diagnose = num();
    else if (key == "mode")
      physics = val == "physics";
    else if (key == "capture")
      config.hierarchy.at("capturability").enabled = num() != 0;
    else if (key == "hand")
      hand_objective = num() != 0;
    else if (key == "w_hand")
      config.hierarchy.at("hand").weight = num();
    else if (key == "w_posture")
      config.hierarchy.at("posture").weight = num();
    else if (key == "w_cop")
      config.hierarchy.at("cop_centering").weight = num();
    else if (key == "w_copvel")
      config.hierarchy.at("cop_velocity").weight = num();
    else if (key == "w_jerk")
      config.hierarchy.at("swing_jerk").weight = num();
    else if (key == "w_am")
      config.hierarchy.at("angular_momentum").weight = num();
    else if (key == "am")
      config.hierarchy.at("angular_momentum").enabled = num() != 0;
    else if (key == "am_level")
      config.hierarchy.at("angular_momentum").level = num();
    else if (key == "am_kd")
      config.hierarchy.at("angular_momentum").params["kd"] = num();
    else if (key == "gait")
      config.gait.adaptive = val == "adaptive";
    else if (key == "w_force")
      config.hierarchy.at("contact_forces").weight = num();
    else if (key == "hand_kp")
      config.hierarchy.at("hand").params["kp"] = num();
    else if (key == "hand_max")
      config.hierarchy.at("hand").params["max_error"] = num();
    else if (key == "iters")
      config.solver.max_iterations = static_cast<int>(num());
    else {
      std::cerr << "unknown option " << key << "\n";
      return 2;
    }
  }
  scenario::Scenario scenario;
  scenario.name = "wbc_probe";
  scenario.duration = duration;
  scenario.simulation =
      physics ? scenario::SimulationMode::kPhysics : scenario::SimulationMode::kIdeal;
  if (has_target) {
    scenario.hand_target = scenario::HandTarget{};
    scenario.hand_target->waypoints.push_back({0.0, target});
  }
  std::sort(pushes.begin(), pushes.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [t, impulse] : pushes)
    scenario.pushes.push_back({t, impulse, scenario::SiteName::kTorso});
  wbc::TaskSpec& hand = config.hierarchy.at("hand");
  hand.enabled = has_target && hand_objective;
  if (has_target)
    hand.params["target"] = experiment::hand_target_reference(*scenario.hand_target);
  experiment::RunOptions options;
  options.controller = config;
  experiment::ClosedLoop loop(scenario, options);
  const wbc::Controller& controller = loop.controller();
  const double dt = loop.control_period();
  const int ticks = loop.num_ticks();
  const int print_every = std::max(1, static_cast<int>(every / dt + 0.5));
  double total_ms = 0, max_ms = 0;
  int total_iters = 0, fails = 0, limits = 0;
  for (int i = 0; !loop.done(); ++i) {
    const double t = loop.time();
    loop.step();
    const wbc::TickReport& r = loop.report();
    total_ms += r.solve_ms;
    max_ms = std::max(max_ms, r.solve_ms);
    total_iters += r.iterations;
    if (!r.ok)
      ++fails;
    if (r.iteration_limit)
      ++limits;
    const auto& d = controller.robot_data();
    if (i % print_every == 0 || !r.ok) {
      std::printf(
          "t=%5.2f %s ph=%d sup=%d it=%3d %6.2fms com=(%6.3f %6.3f %5.3f) cp=(%6.3f %6.3f) "
          "err=%5.3f viol=",
          t, std::string(r.status).c_str(), static_cast<int>(r.phase.kind),
          static_cast<int>(r.phase.support), r.iterations, r.solve_ms, d.com().x(), d.com().y(),
          d.com().z(), r.capture_point.x(), r.capture_point.y(), hand_error(loop));
      for (int k = 0; k < r.level_violation.size(); ++k)
        std::printf("%.1e ", r.level_violation[k]);
      std::printf("steps=");
      for (const auto& f : r.planned_footsteps)
        std::printf("(%.3f %.3f) ", f.p_world.x(), f.p_world.y());
      std::printf("n=%d eq=%d in=%d\n", r.variables, r.equalities, r.inequalities);
    }
    if (diagnose > 0 && t >= diagnose && t < diagnose + 0.2) {
      const hls::Problem& pb = controller.problem();
      const Eigen::VectorXd& x = controller.solution().x;
      for (int k = 0; k < pb.num_levels(); ++k) {
        const hls::Level& lv = pb.levels[k];
        for (int row = 0; row < lv.rows(); ++row) {
          const double val = lv.A.row(row).dot(x);
          const double viol = std::max({0.0, lv.lower[row] - val, val - lv.upper[row]});
          if (viol > 0.05) {
            std::printf("   L%d row %d %s viol %.3f\n", k, row,
                        std::string(controller.row_owner(k, row)).c_str(), viol);
          }
        }
        for (int row = 0; row < lv.bounds.size(); ++row) {
          const double val = x[lv.bounds.index[row]];
          if (lv.bounds.lower[row] < lv.bounds.upper[row] &&
              (std::abs(val - lv.bounds.lower[row]) < 1e-9 ||
               std::abs(val - lv.bounds.upper[row]) < 1e-9)) {
            std::printf("   L%d bound var %d at %s (%.3f)\n", k, lv.bounds.index[row],
                        std::abs(val - lv.bounds.lower[row]) < 1e-9 ? "lower" : "upper", val);
          }
        }
      }
    }
    if (loop.simulator().fall().fell) {
      std::printf("FELL at t=%.3f: %s\n", t, loop.simulator().fall().reason.c_str());
      break;
    }
  }
  std::printf(
      "mean solve %.3f ms, max %.2f ms, mean iters %.2f, failures %d, iteration limits %d\n",
      total_ms / ticks, max_ms, static_cast<double>(total_iters) / ticks, fails, limits);
  std::printf("landed:");
  for (const auto& f : controller.footstep_record())
    std::printf(" %c(%.3f %.3f)", f.foot == walk::Foot::kLeft ? 'L' : 'R', f.p_world.x(),
                f.p_world.y());
  std::printf("\nhand: (%.3f %.3f %.3f)\n",
              controller.robot_data().frame(robot::Site::kRightHand).p_world.x(),
              controller.robot_data().frame(robot::Site::kRightHand).p_world.y(),
              controller.robot_data().frame(robot::Site::kRightHand).p_world.z());
  return 0;
}
