// Swing-foot cubic: boundary conditions, rows against finite differences, touchdown clamp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "poise/walk/preview.hpp"
#include "preview_fixture.hpp"

namespace poise::walk {
namespace {

TEST(SwingCubic, ReachesTheTargetAtRestFromAnyState) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const double s0 = u(rng), v0 = 3.0 * u(rng), target = u(rng), l = 0.01 + std::abs(u(rng));
    const SwingCubic cubic = SwingCubic::through(s0, v0, target, l);
    EXPECT_NEAR(cubic.position(0.0), s0, 1e-12);
    EXPECT_NEAR(cubic.velocity(0.0), v0, 1e-12);
    EXPECT_NEAR(cubic.position(l), target, 1e-9);
    EXPECT_NEAR(cubic.velocity(l), 0.0, 1e-9);
    // The closed forms of docs/walk.md, "Swing foot" (the jerk's ṡ₀ coefficient is 6/l²).
    EXPECT_NEAR(cubic.acceleration(0.0), 6 * (target - s0) / (l * l) - 4 * v0 / l, 1e-9);
    EXPECT_NEAR(cubic.jerk(), -12 * (target - s0) / (l * l * l) + 6 * v0 / (l * l), 1e-6);
  }
  EXPECT_THROW(SwingCubic::through(0.0, 0.0, 1.0, 0.0), std::invalid_argument);
}

// Second and third central differences of a trajectory given by position samples.
double second_difference(const SwingCubic& c, double h) {
  return (c.position(h) - 2 * c.position(0) + c.position(-h)) / (h * h);
}
double third_difference(const SwingCubic& c, double h) {
  return (c.position(2 * h) - 2 * c.position(h) + 2 * c.position(-h) - c.position(-2 * h)) /
         (2 * h * h * h);
}

struct SwingCase {
  double t;
  bool rising;
};

TEST(PreviewSwing, RowsEqualFiniteDifferencesOfTheTrajectory) {
  std::mt19937 rng(2);
  PreviewConfig config;
  config.turn_per_step = 0.1;
  Footholds feet;
  feet.right.yaw = 0.3;
  Preview preview(config, GaitTimeline(GaitConfig{}));
  const double landing = 1.0, mid = 0.65;
  for (const SwingCase c : {SwingCase{0.3, true}, SwingCase{0.41, true}, SwingCase{0.7, false},
                            SwingCase{0.93, false}}) {
    SCOPED_TRACE(c.t);
    SwingState swing = testing::some_swing(rng);
    swing.ground_height = 0.105;
    preview.update(c.t, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet, &swing);
    ASSERT_TRUE(preview.swing_active());
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd w = testing::random_w(preview, rng);
      const Eigen::Vector3d acc = preview.swing_acceleration().value(w);
      const Eigen::Vector3d jerk = preview.swing_jerk().value(w);
      // Target: the planned landing point (x, y); the apex or the ground (z).
      const Eigen::Vector2d target_xy =
          feet.right.p_world + feet.right.R_world_foot() * w.segment<2>(preview.step_index(0));
      EXPECT_LT((preview.footstep(0, w).p_world - target_xy).norm(), 1e-12);
      for (int axis = 0; axis < 3; ++axis) {
        const double target =
            axis < 2 ? target_xy[axis] : 0.105 + (c.rising ? config.step_height : 0.0);
        const double l = axis < 2 || !c.rising ? landing - c.t : mid - c.t;
        const SwingCubic cubic =
            SwingCubic::through(swing.position_world[axis], swing.velocity_world[axis], target, l);
        EXPECT_NEAR(acc[axis], second_difference(cubic, 1e-3), 1e-6 * (1 + std::abs(acc[axis])));
        EXPECT_NEAR(jerk[axis], third_difference(cubic, 1e-2), 1e-6 * (1 + std::abs(jerk[axis])));
      }
    }
    // Affine in Δp̂₀ only.
    for (const AffineRows* rows : {&preview.swing_acceleration(), &preview.swing_jerk()}) {
      EXPECT_TRUE(rows->A.row(2).isZero(0.0));
      EXPECT_DOUBLE_EQ(rows->A.norm(), rows->A.middleCols(preview.step_index(0), 2).norm());
    }
  }
}

TEST(PreviewSwing, RemainingTimeIsClampedNearTouchdown) {
  PreviewConfig config;
  Footholds feet;
  Preview preview(config, GaitTimeline(GaitConfig{}));
  SwingState swing;
  swing.position_world = Eigen::Vector3d(0.1, 0.1, 0.01);
  swing.velocity_world = Eigen::Vector3d(0.2, 0.0, -0.1);
  preview.update(1.0 - 0.005, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet, &swing);
  const Eigen::VectorXd w = Eigen::VectorXd::Zero(preview.num_variables());
  const double l = config.swing_min_time;
  const Eigen::Vector2d target = preview.footstep(0, w).p_world;
  const Eigen::Vector3d acc = preview.swing_acceleration().value(w);
  EXPECT_NEAR(acc.x(), SwingCubic::through(0.1, 0.2, target.x(), l).acceleration(0), 1e-9);
  EXPECT_NEAR(acc.z(), SwingCubic::through(0.01, -0.1, 0.0, l).acceleration(0), 1e-9);
}

// Closed loop: replanning the cubic every millisecond from the state it produced brings the foot
// to the landing point, from an arbitrary state in mid-swing.
TEST(PreviewSwing, ReplannedSwingLandsOnTarget) {
  std::mt19937 rng(4);
  PreviewConfig config;
  Footholds feet;
  Preview preview(config, GaitTimeline(GaitConfig{}));
  for (int trial = 0; trial < 5; ++trial) {
    SwingState swing = testing::some_swing(rng);
    Eigen::VectorXd w = testing::random_w(preview, rng);
    const double dt = 1e-3;
    double t = 0.5;
    Eigen::Vector2d target = Eigen::Vector2d::Zero();
    for (; t < 1.0 - 1e-9; t += dt) {
      preview.update(t, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet, &swing);
      target = preview.footstep(0, w).p_world;
      const Eigen::Vector3d acc = preview.swing_acceleration().value(w);
      swing.position_world += dt * swing.velocity_world + 0.5 * dt * dt * acc;
      swing.velocity_world += dt * acc;
    }
    EXPECT_LT((swing.position_world.head<2>() - target).norm(), 2e-3);
    EXPECT_LT(std::abs(swing.position_world.z()), 2e-3);
    EXPECT_LT(swing.velocity_world.norm(), 0.1);
  }
}

TEST(PreviewSwing, NoSwingInDoubleSupport) {
  Preview preview(PreviewConfig{}, GaitTimeline(GaitConfig{}));
  SwingState swing;
  swing.velocity_world.setOnes();
  preview.update(1.05, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Footholds{}, &swing);
  EXPECT_FALSE(preview.swing_active());
  EXPECT_TRUE(preview.swing_acceleration().A.isZero(0.0));
  EXPECT_TRUE(preview.swing_acceleration().b.isZero(0.0));
  EXPECT_TRUE(preview.swing_jerk().b.isZero(0.0));
}

}  // namespace
}  // namespace poise::walk
