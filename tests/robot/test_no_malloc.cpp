// The hot paths allocate nothing after sizing: robot::Data::update, sim::Simulator::step
// (physics and ideal) and apply_impulse, sim::Disturbances::measure and command (allocations
// counted by tests/common/allocation_counter.hpp, hence its own executable).
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "poise/robot/data.hpp"
#include "poise/sim/disturbances.hpp"
#include "poise/sim/simulator.hpp"

namespace poise {
namespace {

TEST(NoMalloc, DataUpdate) {
  const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  robot::Data data(model);
  const Eigen::VectorXd q = model.keyframe("half_sitting");
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(model.nv(), -0.5, 0.5);
  EXPECT_EQ(test::allocations_in([&] { data.update(q, v); }), 0);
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
  EXPECT_EQ(test::allocations_in([&] { physics.step(tau, none, robot::SoleContacts{}); }), 0);
  EXPECT_EQ(test::allocations_in([&] {
              ideal.step(none, qdd, robot::SoleContacts{true, true});
            }),
            0);
  EXPECT_EQ(test::allocations_in([&] {
              ideal.step(none, qdd, robot::SoleContacts{false, true});
            }),
            0);
  EXPECT_EQ(test::allocations_in([&] {
              physics.apply_impulse(robot::Site::kTorso, Eigen::Vector3d(0, 15, 0),
                                    robot::SoleContacts{true, true});
            }),
            0);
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
  for (int tick = 0; tick < 10; ++tick) {
    EXPECT_EQ(test::allocations_in([&] {
                d.measure(q, v);
                d.command(tau, v);
                d.command(tau, none);
              }),
              0)
        << "tick " << tick;
  }
}

}  // namespace
}  // namespace poise
