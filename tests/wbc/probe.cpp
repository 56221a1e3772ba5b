// Tuning probe (not a test): runs the controller in the ideal closed loop and prints a trace.
//   wbc_probe [duration=10] [target=x,y,z|none] [push=t,x,y,z] [capture=1] [hand=1]
//             [w_hand=..] [w_posture=..] [w_cop=..] [w_copvel=..] [w_jerk=..] [hand_kp=..]
//             [hand_max=..] [every=0.1]
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "poise/robot/data.hpp"
#include "poise/sim/simulator.hpp"
#include "poise/wbc/controller.hpp"

using namespace poise;

int main(int argc, char** argv) {
  double duration = 10.0, every = 0.1;
  bool has_target = true;
  Eigen::Vector3d target(1.0, -0.3, 0.8);
  std::vector<std::pair<double, Eigen::Vector3d>> pushes;
  wbc::ControllerConfig config;
  bool physics = false;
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
      config.levels.current_cop.level = static_cast<int>(num());
    else if (key == "ids")
      config.gait.initial_double_support = num();
    else if (key == "current_cop")
      config.levels.current_cop.enabled = num() != 0;
    else if (key == "diagnose")
      diagnose = num();
    else if (key == "mode")
      physics = val == "physics";
    else if (key == "capture")
      config.capturability = num() != 0;
    else if (key == "hand")
      config.hand_objective = num() != 0;
    else if (key == "w_hand")
      config.levels.hand.weight = num();
    else if (key == "w_posture")
      config.levels.posture.weight = num();
    else if (key == "w_cop")
      config.levels.cop_centering.weight = num();
    else if (key == "w_copvel")
      config.levels.cop_velocity.weight = num();
    else if (key == "w_jerk")
      config.levels.swing_jerk.weight = num();
    else if (key == "w_force")
      config.levels.contact_forces.weight = num();
    else if (key == "hand_kp")
      config.gains.hand_kp = num();
    else if (key == "hand_max")
      config.gains.hand_max_error = num();
    else if (key == "iters")
      config.solver.max_iterations = static_cast<int>(num());
    else {
      std::cerr << "unknown option " << key << "\n";
      return 2;
    }
  }
  const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  wbc::Controller controller(model, config);
  const double dt = 0.005;
  wbc::testing::IdealLoop loop(model, dt);
  sim::SimConfig sim_config;
  sim_config.mode = sim::Mode::kPhysics;
  sim::Simulator simulator(model, sim_config);
  controller.reset(0.0, loop.q(), loop.v());
  wbc::HandTarget hand;
  hand.p_world = target;
  const int ticks = static_cast<int>(duration / dt + 0.5);
  const int print_every = std::max(1, static_cast<int>(every / dt + 0.5));
  double total_ms = 0, max_ms = 0;
  int total_iters = 0, fails = 0, limits = 0;
  std::size_t next_push = 0;
  for (int i = 0; i < ticks; ++i) {
    const double t = i * dt;
    if (next_push < pushes.size() && t >= pushes[next_push].first - 1e-9) {
      if (physics) {
        simulator.apply_impulse(robot::Site::kTorso, pushes[next_push].second,
                                {controller.contacts().left, controller.contacts().right});
      } else {
        loop.push(robot::Site::kTorso, pushes[next_push].second, controller.contacts());
      }
      ++next_push;
    }
    const Eigen::VectorXd& q_now = physics ? simulator.q() : loop.q();
    const Eigen::VectorXd& v_now = physics ? simulator.v() : loop.v();
    const wbc::TickReport& r = controller.tick(t, q_now, v_now, has_target ? &hand : nullptr);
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
          d.com().z(), r.capture_point.x(), r.capture_point.y(), r.hand_error_world.norm());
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
    const double pelvis_z = physics ? simulator.q()[2] : loop.q()[2];
    if (physics && simulator.fall().fell) {
      std::printf("FELL at t=%.3f: %s\n", t, simulator.fall().reason.c_str());
      break;
    }
    if (!std::isfinite(pelvis_z) || pelvis_z < 0.4) {
      std::printf("FELL at t=%.3f (pelvis z %.3f)\n", t, pelvis_z);
      break;
    }
    if (physics) {
      simulator.step(controller.tau(), controller.qdd(),
                     {controller.contacts().left, controller.contacts().right});
    } else {
      loop.step(controller.qdd(), controller.contacts());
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
