// Turning: footstep yaws from a heading target, the step width a turned sole needs, and the
// chain of rotated frames the positions are expressed in.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "poise/walk/preview.hpp"
#include "preview_fixture.hpp"

namespace poise::walk {
namespace {

using testing::random_w;
using testing::some_swing;

Eigen::Matrix2d rot(double yaw) {
  return Eigen::Rotation2Dd(yaw).toRotationMatrix();
}

// Corners of a sole box at p with yaw, half sizes h.
std::array<Eigen::Vector2d, 4> corners(const Eigen::Vector2d& p, double yaw,
                                       const Eigen::Vector2d& h) {
  std::array<Eigen::Vector2d, 4> out;
  int i = 0;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0})
      out[i++] = p + rot(yaw) * Eigen::Vector2d(sx * h.x(), sy * h.y());
  return out;
}

// Two convex boxes are apart iff some edge normal of either separates them (separating axes);
// the gap is the largest separation over those axes.
double box_gap(const Eigen::Vector2d& pa, double ya, const Eigen::Vector2d& pb, double yb,
               const Eigen::Vector2d& h) {
  const auto a = corners(pa, ya, h), b = corners(pb, yb, h);
  double gap = -1e9;
  for (double yaw : {ya, yb}) {
    for (int axis = 0; axis < 2; ++axis) {
      const Eigen::Vector2d n = rot(yaw).col(axis);
      double a_lo = 1e9, a_hi = -1e9, b_lo = 1e9, b_hi = -1e9;
      for (const auto& c : a) {
        a_lo = std::min(a_lo, n.dot(c));
        a_hi = std::max(a_hi, n.dot(c));
      }
      for (const auto& c : b) {
        b_lo = std::min(b_lo, n.dot(c));
        b_hi = std::max(b_hi, n.dot(c));
      }
      gap = std::max(gap, std::max(b_lo - a_hi, a_lo - b_hi));
    }
  }
  return gap;
}

TEST(Turning, MinimumLateralStepKeepsTheTurnedSoleClear) {
  // Against a separating-axis check of the two boxes, over turns and forward offsets: at the
  // minimum width the soles are exactly the clearance apart or more, never closer.
  const Eigen::Vector2d h(0.1086, 0.069);
  const double clearance = 0.02;
  for (double turn = -0.6; turn <= 0.6; turn += 0.05) {
    const double width = min_lateral_step(turn, h, clearance);
    double closest = 1e9;
    for (double dx = -0.3; dx <= 0.3; dx += 0.01)
      closest = std::min(closest, box_gap({0, 0}, 0.0, {dx, width}, turn, h));
    EXPECT_GE(closest, clearance - 1e-12) << "turn " << turn;
    // Tight: some forward offset brings a corner to the clearance along the stance sole's y.
    EXPECT_LT(closest, clearance + 0.01) << "turn " << turn;
  }
  EXPECT_NEAR(min_lateral_step(0.0, h, clearance), 2 * h.y() + clearance, 1e-15);
}

struct Stance {
  PreviewConfig config;
  GaitConfig gait;
  Footholds feet;
};

// Single support on the right foot (step 0 swings the left one), both feet at yaw 0.1.
Stance stance() {
  Stance s;
  s.feet.right = {Eigen::Vector2d(0.3, -0.1), 0.1, Foot::kRight};
  s.feet.left = {Eigen::Vector2d(0.25, 0.1), 0.1, Foot::kLeft};
  return s;
}

TEST(Turning, StepsTurnTowardsTheHeadingByAtMostTheLimit) {
  std::mt19937 rng(5);
  Stance s = stance();
  Preview preview(s.config, GaitTimeline(s.gait));
  const SwingState swing = some_swing(rng);
  const double max_turn = s.config.max_step_turn;

  // No heading: every step parallel to its stance foot (turn_per_step = 0).
  preview.update(0.537, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), s.feet, &swing);
  ASSERT_EQ(preview.steps_in_horizon(), 2);
  EXPECT_DOUBLE_EQ(preview.planned_yaw(0), 0.1);
  EXPECT_DOUBLE_EQ(preview.planned_yaw(1), 0.1);

  // A heading beyond two steps' turn to the left: each step turns by the limit.
  preview.set_heading({true, 0.1 + 2.5 * max_turn, 0.0});
  preview.update(0.537, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), s.feet, &swing);
  EXPECT_NEAR(preview.planned_yaw(0), 0.1 + max_turn, 1e-12);
  EXPECT_NEAR(preview.planned_yaw(1), 0.1 + 2 * max_turn, 1e-12);

  // Nearly there: the last step turns by what is left.
  preview.set_heading({true, 0.1 + 1.5 * max_turn, 0.0});
  preview.update(0.537, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), s.feet, &swing);
  EXPECT_NEAR(preview.planned_yaw(0), 0.1 + max_turn, 1e-12);
  EXPECT_NEAR(preview.planned_yaw(1), 0.1 + 1.5 * max_turn, 1e-12);

  // The shorter way round: -2.9 rad is 3.0 rad to the right of 0.1 (3.28 to the left).
  preview.set_heading({true, -2.9, 0.0});
  preview.update(0.537, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), s.feet, &swing);
  EXPECT_NEAR(preview.planned_yaw(0), 0.1 - max_turn, 1e-12);

  // A yaw rate: step j aims at yaw + rate (landing_j − t), landings at 1.0 and 1.8 s.
  preview.set_heading({true, 0.1, 0.2});
  preview.update(0.537, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), s.feet, &swing);
  EXPECT_NEAR(preview.planned_yaw(0), 0.1 + 0.2 * (1.0 - 0.537), 1e-12);
  EXPECT_NEAR(preview.planned_yaw(1), 0.1 + 0.2 * (1.8 - 0.537), 1e-12);

  EXPECT_THROW(preview.set_heading({true, std::nan(""), 0.0}), std::invalid_argument);
  EXPECT_THROW(preview.set_heading({true, 0.0, INFINITY}), std::invalid_argument);
}

TEST(Turning, TurnedStepsChainRotatedFramesAndWidenTheirBounds) {
  std::mt19937 rng(9);
  Stance s = stance();
  Preview preview(s.config, GaitTimeline(s.gait));
  const SwingState swing = some_swing(rng);
  preview.set_heading({true, 2.0, 0.0});
  preview.update(0.537, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), s.feet, &swing);
  ASSERT_EQ(preview.steps_in_horizon(), 2);
  const double turn = s.config.max_step_turn;
  const double yaw0 = 0.1 + turn, yaw1 = 0.1 + 2 * turn;

  // Positions: step 0 in the right foot's frame, step 1 in step 0's (turned) frame.
  const Eigen::VectorXd w = random_w(preview, rng);
  const Eigen::Vector2d p0 = s.feet.right.p_world + rot(0.1) * w.segment<2>(preview.step_index(0));
  const Eigen::Vector2d p1 = p0 + rot(yaw0) * w.segment<2>(preview.step_index(1));
  const std::vector<Footstep> steps = preview.footsteps(w);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_LT((steps[0].p_world - p0).norm(), 1e-12);
  EXPECT_LT((steps[1].p_world - p1).norm(), 1e-12);
  EXPECT_NEAR(steps[0].yaw, yaw0, 1e-12);
  EXPECT_NEAR(steps[1].yaw, yaw1, 1e-12);

  // The CoP of the single support on footstep 0 lies in that footstep's turned box.
  const Eigen::VectorXd z = preview.cop_positions().value(w);
  const int k = 6;  // ends at 1.2 s: single support of step 1 on the left foot (footstep 0)
  ASSERT_EQ(preview.cop_support(k).footstep, 0);
  const Eigen::Vector2d expected = p0 + rot(yaw0) * w.segment<2>(preview.cop_index(k));
  EXPECT_LT((z.segment<2>(2 * k) - expected).norm(), 1e-12);

  // Lateral bounds: at least the turned sole's clearance width, both steps.
  const double width = min_lateral_step(turn, s.config.sole_half_size, s.config.foot_clearance);
  ASSERT_GT(width, s.config.step_lateral_range[0]);
  EXPECT_NEAR(preview.lower()[preview.step_index(0) + 1], width, 1e-12);   // left lands
  EXPECT_NEAR(preview.upper()[preview.step_index(1) + 1], -width, 1e-12);  // right lands
  // At every corner of the footstep box the turned sole clears the stance sole.
  for (int j = 0; j < 2; ++j) {
    for (double ax : {0.0, 1.0}) {
      for (double ay : {0.0, 1.0}) {
        const int i = preview.step_index(j);
        const Eigen::Vector2d d(
            preview.lower()[i] + ax * (preview.upper()[i] - preview.lower()[i]),
            preview.lower()[i + 1] + ay * (preview.upper()[i + 1] - preview.lower()[i + 1]));
        EXPECT_GE(box_gap({0, 0}, 0.0, d, turn, s.config.sole_half_size),
                  s.config.foot_clearance - 1e-12);
      }
    }
  }
}

TEST(Turning, RejectsALimitTheStepWidthCannotClear) {
  Stance s = stance();
  s.config.max_step_turn = 1.0;  // a step turned by 1 rad needs 0.218 m of width
  s.config.step_lateral_range = {0.19, 0.21};
  try {
    Preview preview(s.config, GaitTimeline(s.gait));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("step_lateral_range[1]"), std::string::npos) << e.what();
  }
  s = stance();
  s.config.max_step_turn = 2.0;
  EXPECT_THROW(Preview(s.config, GaitTimeline(s.gait)), std::invalid_argument);
  s = stance();
  s.config.foot_clearance = -0.01;
  EXPECT_THROW(Preview(s.config, GaitTimeline(s.gait)), std::invalid_argument);
}

}  // namespace
}  // namespace poise::walk
