// Preview::update, shift_guess and the accessors never allocate after construction
// (allocations counted by tests/common/allocation_counter.hpp, hence its own executable).
#include <gtest/gtest.h>

#include <cmath>

#include "allocation_counter.hpp"
#include "poise/walk/preview.hpp"

namespace poise::walk {
namespace {

TEST(PreviewAllocation, UpdateAndShiftNeverAllocate) {
  Preview preview(PreviewConfig{}, GaitTimeline(GaitConfig{}));
  Footholds feet;
  SwingState swing;
  swing.position_world = Eigen::Vector3d(0.05, 0.1, 0.03);
  swing.velocity_world = Eigen::Vector3d(0.2, 0.0, 0.1);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(preview.num_variables());
  preview.update(0.0, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet, &swing);

  double checksum = 0.0;
  const test::CountAllocations counted;
  for (int tick = 0; tick < 1200; ++tick) {  // 6 s at 5 ms: every phase, several landings
    const double t = tick * 0.005;
    preview.update(t, Eigen::Vector2d(0.01 * t, 0.0), Eigen::Vector2d(0.1, 0.0), feet, &swing);
    preview.shift_guess(w);
    checksum += preview.com_states().b[0] + preview.capturability().A(0, 2) +
                preview.swing_acceleration().b[2] + preview.lower()[2] +
                preview.cop_velocity_rows().b[3] + preview.footstep(0, w).p_world.x();
  }
  EXPECT_EQ(counted.count(), 0);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace poise::walk
