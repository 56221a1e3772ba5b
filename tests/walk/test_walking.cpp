// The point-mass model walking on its own with the hls solver: automatic footsteps, pushes,
// stepping in place. Levels: bounds > capturability > objectives (walking_loop.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "walking_loop.hpp"

namespace poise::walk::testing {
namespace {

int landed_steps(const WalkingResult& result) {
  return static_cast<int>(result.footholds.size()) - 2;
}

TEST(Walking, TenStepsAtTwentyCentimetresPerSecond) {
  WalkingOptions options;
  options.duration = 0.3 + 10 * 0.8;
  const WalkingResult result = run_walking(options);
  ASSERT_EQ(landed_steps(result), 10);
  EXPECT_EQ(result.failed_solves, 0);
  EXPECT_LT(result.max_cop_outside, 1e-6);
  for (double error : result.landing_errors) {
    EXPECT_LT(error, 5e-3);
  }
  // Average forward speed over the last 5 steps, and the step length it implies.
  const WalkingSample& end = result.samples.back();
  const WalkingSample& middle = result.samples[result.samples.size() - 1 - 400];
  const double speed = (end.com.x() - middle.com.x()) / (end.t - middle.t);
  EXPECT_NEAR(speed, 0.2, 0.04);
  const double stride = result.footholds.back().p_world.x() -
                        result.footholds[result.footholds.size() - 3].p_world.x();
  EXPECT_NEAR(stride, 2 * 0.2 * 0.8, 0.08);
  // Feet alternate sides of the CoM path.
  for (size_t i = 2; i < result.footholds.size(); ++i) {
    const Footstep& step = result.footholds[i];
    EXPECT_EQ(step.foot == Foot::kLeft, step.p_world.y() > end.com.y() - 0.05) << i;
  }
  // Capturability holds exactly once walking is established.
  for (const WalkingSample& sample : result.samples) {
    if (sample.t > 1.0) {
      EXPECT_LT(sample.capture_violation, 1e-6) << sample.t;
    }
  }
}

TEST(Walking, SidewaysPushMovesTheFootstepsAndWalkingGoesOn) {
  WalkingOptions options;
  options.duration = 0.3 + 10 * 0.8;
  const WalkingResult nominal = run_walking(options);
  // 0.3 m/s to the left 0.1 s before the left foot (step 4) lands, like the paper's push from the
  // right at 2.5 s. Earlier in the swing the model cannot recover: the capture point's offset
  // grows by e^{ω·0.7} ≈ 11 over a single support while a step can only widen by 0.11 m and the
  // CoP box is ±0.029 m wide (docs/walk.md), so no controller of this model would stay up.
  options.push_time = 4.1;
  options.push = Eigen::Vector2d(0.0, 0.3);
  const WalkingResult pushed = run_walking(options);
  ASSERT_EQ(landed_steps(pushed), 10);
  EXPECT_EQ(pushed.failed_solves, 0);
  EXPECT_LT(pushed.max_cop_outside, 1e-6);
  // The next landings move to the left, towards where the CoM is going.
  double largest_shift = 0.0;
  for (size_t i = 2; i < pushed.footholds.size(); ++i) {
    const Eigen::Vector2d shift = pushed.footholds[i].p_world - nominal.footholds[i].p_world;
    if (i < 2 + 4) {
      EXPECT_LT(shift.norm(), 1e-9);  // before the push nothing changed
    } else {
      largest_shift = std::max(largest_shift, shift.y());
    }
  }
  EXPECT_GT(largest_shift, 0.05);
  // And it keeps walking at the reference: the lateral velocity dies out.
  const WalkingSample& end = pushed.samples.back();
  const WalkingSample& before = pushed.samples[pushed.samples.size() - 1 - 160];
  EXPECT_NEAR((end.com.x() - before.com.x()) / (end.t - before.t), 0.2, 0.05);
  EXPECT_NEAR((end.com.y() - before.com.y()) / (end.t - before.t), 0.0, 0.05);
}

TEST(Walking, ZeroReferenceStepsInPlace) {
  WalkingOptions options;
  options.duration = 0.3 + 10 * 0.8;
  options.velocity_reference = [](double) { return Eigen::Vector2d::Zero(); };
  const WalkingResult result = run_walking(options);
  ASSERT_EQ(landed_steps(result), 10);
  EXPECT_EQ(result.failed_solves, 0);
  EXPECT_LT(result.max_cop_outside, 1e-6);
  // It sways between the feet but does not drift: the CoM stays between the feet, and its mean
  // over the last two steps is back near the start.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  int count = 0;
  for (const WalkingSample& sample : result.samples) {
    EXPECT_LT(std::abs(sample.com.x()), 0.02) << sample.t;
    EXPECT_LT(std::abs(sample.com.y()), 0.095) << sample.t;
    if (sample.t > options.duration - 1.6) {
      mean += sample.com;
      ++count;
    }
  }
  mean /= count;
  EXPECT_LT(mean.norm(), 0.03) << mean.transpose();
  for (const Footstep& step : result.footholds) {
    EXPECT_LT(std::abs(step.p_world.x()), 0.02);
    EXPECT_LT(std::abs(step.p_world.y()), 0.19);
  }
  const double last_width = std::abs(result.footholds.back().p_world.y() -
                                     result.footholds[result.footholds.size() - 2].p_world.y());
  EXPECT_GE(last_width, 0.19 - 1e-9);
}

}  // namespace
}  // namespace poise::walk::testing

namespace poise::walk::testing {
namespace {

TEST(Walking, FiniteWalkStopsInFinalDoubleSupport) {
  WalkingOptions options;
  options.gait.num_steps = 4;
  options.duration = 0.3 + 4 * 0.8 + 2.0;
  const WalkingResult result = run_walking(options);
  ASSERT_EQ(landed_steps(result), 4);
  EXPECT_EQ(result.failed_solves, 0);
  EXPECT_LT(result.max_cop_outside, 1e-9);
  const WalkingSample& end = result.samples.back();
  EXPECT_EQ(end.phase.kind, Phase::Kind::kFinalDouble);
  EXPECT_LT(end.com_velocity.norm(), 0.02);
  // At rest between the last two feet.
  const std::vector<Footstep> last_two(result.footholds.end() - 2, result.footholds.end());
  EXPECT_EQ(distance_outside(end.com, last_two, options.preview.cop_half_size), 0.0);
}

}  // namespace
}  // namespace poise::walk::testing
