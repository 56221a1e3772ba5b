// Uses an installed Poise the way a lab's own program would: solves a small hierarchy with the
// hls solver, then runs the whole-body controller on the physics simulation for 2 s. Exits
// non-zero, saying why, if either result is wrong.
#include <poise/hls/solver.hpp>
#include <poise/robot/data_dir.hpp>
#include <poise/robot/model.hpp>
#include <poise/sim/simulator.hpp>
#include <poise/wbc/controller.hpp>

#include <cmath>
#include <cstdio>
#include <exception>

namespace {

// Level 0: x0 + x1 = 1 and x0 >= 0.8 (a simple bound); level 1: x as small as possible.
// The lexicographic optimum is x = (0.8, 0.2): the bound is active, the equality holds exactly.
bool solve_hierarchy() {
  poise::hls::Problem problem;
  problem.num_variables = 2;
  problem.levels.resize(2);
  poise::hls::Level& constraints = problem.levels[0];
  constraints.resize(1, 2, 1);
  constraints.A << 1.0, 1.0;
  constraints.lower << 1.0;
  constraints.upper << 1.0;
  constraints.bounds.index << 0;
  constraints.bounds.lower << 0.8;
  constraints.bounds.upper << poise::hls::kInfinity;
  poise::hls::Level& objective = problem.levels[1];
  objective.resize(2, 2);
  objective.A.setIdentity();
  objective.lower.setZero();
  objective.upper.setZero();

  poise::hls::Solver solver;
  const poise::hls::Status status = solver.solve(problem);
  const Eigen::VectorXd& x = solver.solution().x;
  std::printf("hierarchy: status %s, x = (%.6f, %.6f), %d iterations\n",
              poise::hls::to_string(status), x[0], x[1], solver.solution().iterations);
  return status == poise::hls::Status::kOptimal && std::abs(x[0] - 0.8) < 1e-9 &&
         std::abs(x[1] - 0.2) < 1e-9;
}

// 2 s with the right hand reaching a point 0.3 m from where it starts (within reach): the
// controller in closed loop with the MuJoCo simulation, as `poise run` does it.
bool run_controller() {
  const poise::robot::Model model = poise::robot::Model::load(poise::robot::default_model_path());
  poise::sim::Simulator sim(model);
  poise::wbc::Controller controller(model, poise::wbc::ControllerConfig{});
  controller.reset(sim.time(), sim.q(), sim.v());
  // The paper's hierarchy has a "hand" task (the right hand's position, eq. 17).
  const int hand = controller.find_task("hand");
  if (hand < 0 || !controller.set_target("hand", Eigen::Vector3d(0.30, -0.30, 0.80))) {
    std::fprintf(stderr, "poise_consumer: no \"hand\" task in the default hierarchy\n");
    return false;
  }

  int ticks = 0, fallbacks = 0;
  double initial_error = 0.0;
  while (sim.time() < 2.0 - 1e-9 && !sim.fall().fell) {
    const poise::wbc::TickReport& report = controller.tick(sim.time(), sim.q(), sim.v());
    fallbacks += report.ok ? 0 : 1;
    if (ticks == 0)
      initial_error = controller.task_status(hand).error;
    sim.step(controller.tau(), controller.qdd(), controller.contacts());
    ++ticks;
  }
  const double hand_error = controller.task_status(hand).error;
  std::printf(
      "controller: %d ticks, %.3f s, fell %s, %d fallback ticks, hand error %.3f -> %.3f m\n",
      ticks, sim.time(), sim.fall().fell ? sim.fall().reason.c_str() : "no", fallbacks,
      initial_error, hand_error);
  return !sim.fall().fell && ticks == 400 && fallbacks == 0 && hand_error < 0.25 * initial_error;
}

}  // namespace

int main() {
  try {
    std::printf("data folder: %s\n", poise::robot::data_dir().c_str());
    const bool solved = solve_hierarchy();
    const bool ran = run_controller();
    if (!solved || !ran) {
      std::fprintf(stderr, "poise_consumer: %s\n",
                   !solved ? "wrong hierarchy solution" : "controller run failed");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "poise_consumer: %s\n", e.what());
    return 1;
  }
}
