// One 5 ms control period: physics (5 mj_step substeps with 8 sole contacts under joint PD),
// ideal integration with both soles held, and a push with both soles held.
#include <benchmark/benchmark.h>

#include "poise/robot/model.hpp"
#include "poise/sim/simulator.hpp"

namespace {

using poise::robot::Model;
using poise::robot::SoleContacts;
using poise::sim::Simulator;

Eigen::VectorXd pd(const Model& model, const Eigen::VectorXd& q_ref, const Simulator& sim) {
  return 800.0 * (q_ref.tail(model.num_actuated()) - sim.q().tail(model.num_actuated())) -
         10.0 * sim.v().tail(model.num_actuated());
}

void BM_PhysicsControlPeriod(benchmark::State& state) {
  const Model model = Model::load(POISE_HRP2LIKE_MODEL);
  Simulator sim(model);
  const Eigen::VectorXd q_ref = model.keyframe("half_sitting");
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.num_actuated());
  const Eigen::VectorXd none;
  for (int k = 0; k < 200; ++k)
    sim.step(pd(model, q_ref, sim), none, SoleContacts{});  // settle
  tau = pd(model, q_ref, sim);
  for (auto _ : state) {
    sim.step(tau, none, SoleContacts{});
    state.PauseTiming();
    if (sim.time() > 10.0)
      sim.reset(q_ref, Eigen::VectorXd::Zero(model.nv()));
    tau = pd(model, q_ref, sim);
    state.ResumeTiming();
  }
}
BENCHMARK(BM_PhysicsControlPeriod)->Unit(benchmark::kMicrosecond);

void BM_IdealControlPeriodHoldingSoles(benchmark::State& state) {
  const Model model = Model::load(POISE_HRP2LIKE_MODEL);
  poise::sim::SimConfig config;
  config.mode = poise::sim::Mode::kIdeal;
  Simulator sim(model, config);
  const Eigen::VectorXd qdd = Eigen::VectorXd::Zero(model.nv());
  const Eigen::VectorXd none;
  for (auto _ : state)
    sim.step(none, qdd, SoleContacts{true, true});
}
BENCHMARK(BM_IdealControlPeriodHoldingSoles)->Unit(benchmark::kMicrosecond);

void BM_PushBothSolesHeld(benchmark::State& state) {
  const Model model = Model::load(POISE_HRP2LIKE_MODEL);
  Simulator sim(model);
  for (auto _ : state) {
    sim.apply_impulse(poise::robot::Site::kTorso, Eigen::Vector3d(0, 15, 0), SoleContacts{});
  }
}
BENCHMARK(BM_PushBothSolesHeld)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
