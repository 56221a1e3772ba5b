// The control tick allocates nothing after the first one (allocations counted by
// tests/common/allocation_counter.hpp, hence its own executable). The hls solver is another
// module: its allocations are counted apart and reported, every other one must be zero.
#include <gtest/gtest.h>

#include <cstdio>

#include "allocation_counter.hpp"
#include "poise/sim/simulator.hpp"
#include "poise/wbc/controller.hpp"

// Mangled-name part of every hls::Solver member function (the exempt caller).
constexpr const char* kSolver = "3hls6Solver";

namespace poise::wbc {
namespace {

// A profile's hierarchy with a hand target that moves, plus one instance of every
// task type that the paper does not use, with references of every kind (the left hand's target
// appears only at 0.3 s).
ControllerConfig config_with_every_task_type(bool paper) {
  ControllerConfig config = paper ? ControllerConfig::paper() : ControllerConfig{};
  if (paper)
    config.hierarchy.add("walk", "walk_velocity", {{"velocity", {0.1, 0.0}}});
  config.hierarchy.at("hand").params["target"] = {{"waypoints",
                                                   {{{"t", 0.0}, {"position", {1.0, -0.3, 0.8}}},
                                                    {{"t", 0.6}, {"position", {1.1, -0.3, 0.8}}}}}};
  config.hierarchy.at("current_cop").enabled = true;
  config.hierarchy.at("surface_torsion").enabled = true;
  config.hierarchy.add("left_hand", "site_position",
                       {{"site", "left_hand"},
                        {"target",
                         {{"waypoints",
                           {{{"t", 0.3}, {"position", {0.6, 0.3, 0.9}}},
                            {{"t", 0.9}, {"position", {0.7, 0.3, 1.0}}}}},
                          {"interpolation", "linear"}}},
                        {"axes", {"x", "z"}}});
  config.hierarchy.add(
      "gaze", "site_orientation",
      {{"site", "head"},
       {"look_at", {{"circle", {{"center", {1.5, 0.0, 1.0}}, {"radius", 0.3}, {"period", 2.0}}}}}});
  config.hierarchy.add("head_level", "site_orientation",
                       {{"site", "head"}, {"axes", {"roll", "pitch"}}}, 4.0, 0.1);
  config.hierarchy.add("above", "site_in_halfspace", {{"point", {0.0, 0.0, 0.3}}});
  config.hierarchy.add("box", "site_in_box",
                       {{"site", "left_hand"}, {"lower", {-1, -1, 0.2}}, {"upper", {2, 2, 2}}});
  config.hierarchy.add("apart", "site_distance", {{"other", "torso"}, {"min_distance", 0.15}});
  return config;
}

// Both profiles: the default controller (adaptive gait: the step timer's candidates every
// tick, turning, the walk task) and the paper's (fixed timeline).
class Allocation : public ::testing::TestWithParam<bool> {};

TEST_P(Allocation, TickIsAllocationFreeAfterTheFirst) {
  const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  Controller c(model, config_with_every_task_type(GetParam()));
  // The simulator's ideal integration of the controller's q̈ (outside the counted region).
  sim::SimConfig ideal;
  ideal.mode = sim::Mode::kIdeal;
  sim::Simulator plant(model, ideal);
  const double dt = plant.config().control_period;
  c.reset(0.0, plant.q(), plant.v());
  c.tick(0.0, plant.q(), plant.v());
  plant.step({}, c.qdd(), c.contacts());
  // 0.005 .. 1.2 s: initial DS, lift-off, single support, a landing, the next lift-off.
  long solver_total = 0;
  for (int i = 1; i < 240; ++i) {
    long others = 0;
    {
      const test::CountAllocations counted(kSolver);
      c.tick(i * dt, plant.q(), plant.v());
      others = counted.count();
      solver_total += counted.exempt();
    }
    EXPECT_EQ(others, 0) << "tick " << i << " at t = " << i * dt;
    plant.step({}, c.qdd(), c.contacts());
  }
  // The solver is another module's; its allocations are reported, not asserted here.
  std::printf("[ info ] hls::Solver allocations during 239 ticks: %ld\n", solver_total);
  EXPECT_GE(c.footstep_record().size(), 3u);
  // Every task type took part (each of its rows was in the problem).
  // The default adds angular_momentum and pelvis_orientation.
  EXPECT_EQ(c.num_tasks(), GetParam() ? 30 : 32);
}

INSTANTIATE_TEST_SUITE_P(Profiles, Allocation, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "Paper" : "Default"; });

}  // namespace
}  // namespace poise::wbc
