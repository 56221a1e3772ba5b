// The hot paths allocate nothing after sizing: robot::Data::update and sim::Simulator::step
// (physics and ideal) run with Eigen's heap allocation forbidden. This binary compiles the
// robot and sim sources itself, with the guard of no_malloc_guard.hpp force-included.
#include <gtest/gtest.h>

#include "poise/robot/data.hpp"
#include "poise/sim/disturbances.hpp"
#include "poise/sim/simulator.hpp"

namespace poise {
namespace {

struct NoMalloc {
  NoMalloc() { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMalloc() { Eigen::internal::set_is_malloc_allowed(true); }
};

TEST(NoMalloc, GuardCatchesAnAllocation) {
  NoMalloc guard;
  EXPECT_THROW(Eigen::VectorXd(100).setZero(), std::runtime_error);
}

TEST(NoMalloc, DataUpdate) {
  const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  robot::Data data(model);
  const Eigen::VectorXd q = model.keyframe("half_sitting");
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(model.nv(), -0.5, 0.5);
  NoMalloc guard;
  EXPECT_NO_THROW(data.update(q, v));
}

TEST(NoMalloc, SimulatorSteps) {
  const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  sim::Simulator physics(model);
  sim::SimConfig config;
  config.mode = sim::Mode::kIdeal;
  sim::Simulator ideal(model, config);
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.num_actuated());
  const Eigen::VectorXd qdd = Eigen::VectorXd::Zero(model.nv());
  const Eigen::VectorXd none;
  NoMalloc guard;
  EXPECT_NO_THROW(physics.step(tau, none, robot::SoleContacts{}));
  EXPECT_NO_THROW(ideal.step(none, qdd, robot::SoleContacts{true, true}));
  EXPECT_NO_THROW(ideal.step(none, qdd, robot::SoleContacts{false, true}));
  EXPECT_NO_THROW(physics.apply_impulse(robot::Site::kTorso, Eigen::Vector3d(0, 15, 0),
                                        robot::SoleContacts{true, true}));
}

TEST(NoMalloc, DisturbancesMeasureAndCommand) {
  const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  sim::DisturbanceConfig config;
  config.sensor = {1e-3, 1e-2, 1e-3, 1e-3, 1e-2, 1e-2};
  config.delay_ticks = 3;
  config.torque = {0.5, 0.05};
  sim::Disturbances d(model, config, 1);
  const Eigen::VectorXd q = model.keyframe("half_sitting");
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(model.nv());
  const Eigen::VectorXd tau = Eigen::VectorXd::Ones(model.num_actuated());
  const Eigen::VectorXd none;
  NoMalloc guard;
  for (int tick = 0; tick < 10; ++tick) {
    EXPECT_NO_THROW(d.measure(q, v));
    EXPECT_NO_THROW(d.command(tau, v));
    EXPECT_NO_THROW(d.command(tau, none));
  }
}

}  // namespace
}  // namespace poise
