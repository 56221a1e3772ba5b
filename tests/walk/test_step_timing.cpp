// Step timing adaptation on the point-mass walk (walking_loop.hpp with StepTimer): the nominal
// gait is kept when nothing happens, a push right after a lift-off is caught by landing earlier
// where the fixed gait cannot catch it, the model stands when nothing asks for steps and steps
// when a push needs it, and the swing cubic's acceleration stays within its limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "poise/walk/step_timing.hpp"
#include "walking_loop.hpp"

namespace poise::walk::testing {
namespace {

// Fell: the CoM far from the last two feet at the end, or capturability still violated then.
bool fell(const WalkingResult& r, double duration) {
  const Eigen::Vector2d mid =
      0.5 * (r.footholds.back().p_world + r.footholds[r.footholds.size() - 2].p_world);
  double late = 0.0;
  for (const WalkingSample& s : r.samples) {
    if (s.t > duration - 1.0)
      late = std::max(late, s.capture_violation);
  }
  return (r.samples.back().com - mid).norm() > 0.3 || late > 1e-3;
}

WalkingOptions walk(bool adaptive, double duration = 8.0) {
  WalkingOptions o;
  o.adaptive = adaptive;
  o.duration = duration;
  return o;
}

TEST(StepTiming, NominalGaitIsKeptWithoutPushes) {
  const WalkingResult fixed = run_walking(walk(false));
  const WalkingResult adaptive = run_walking(walk(true));
  ASSERT_EQ(adaptive.landings.size(), fixed.landings.size());
  for (std::size_t i = 0; i < fixed.landings.size(); ++i)
    EXPECT_NEAR(adaptive.landings[i], fixed.landings[i], 1e-9) << i;
  ASSERT_EQ(adaptive.footholds.size(), fixed.footholds.size());
  for (std::size_t i = 0; i < fixed.footholds.size(); ++i) {
    EXPECT_LT((adaptive.footholds[i].p_world - fixed.footholds[i].p_world).norm(), 1e-6) << i;
  }
  EXPECT_EQ(adaptive.failed_solves, 0);
}

TEST(StepTiming, AForwardPushAfterLiftOffIsCaughtByLandingEarlier) {
  // 0.3 m/s forward 0.05 s after the left foot lifts off (1.9 s; it would land at 2.6 s).
  for (const bool adaptive : {false, true}) {
    WalkingOptions o = walk(adaptive);
    o.push_time = 1.95;
    o.push = Eigen::Vector2d(0.3, 0.0);
    const WalkingResult r = run_walking(o);
    SCOPED_TRACE(adaptive ? "adaptive" : "fixed");
    EXPECT_EQ(fell(r, o.duration), !adaptive);
    if (adaptive) {
      ASSERT_GE(r.landings.size(), 3u);
      EXPECT_LT(r.landings[2], 2.6 - 0.05);  // the swinging step lands earlier
      EXPECT_LT(r.max_cop_outside, 1e-6);
    }
  }
}

TEST(StepTiming, StandsWhenNothingAsksAndStepsWhenAPushNeedsIt) {
  WalkingOptions o = walk(true, 6.0);
  o.velocity_reference = [](double) { return Eigen::Vector2d::Zero(); };
  const WalkingResult still = run_walking(o);
  EXPECT_TRUE(still.lift_offs.empty());
  EXPECT_LT(still.samples.back().com.norm(), 1e-6);
  EXPECT_LT(still.max_cop_outside, 1e-9);

  // Pushed forward while standing, beyond what the CoP can absorb (the DCM jumps 0.35 / ω =
  // 0.10 m, the CoP box ends 0.069 m ahead): it steps forward, then stands again. (Sideways,
  // the CoP box of both feet absorbs up to 0.124 m, and beyond that no step of this model can
  // help: the other foot would carry the CoP away from the DCM during the swing.)
  o.push_time = 2.0;
  o.push = Eigen::Vector2d(0.35, 0.0);
  const WalkingResult pushed = run_walking(o);
  EXPECT_FALSE(fell(pushed, o.duration));
  ASSERT_FALSE(pushed.lift_offs.empty());
  EXPECT_GE(pushed.lift_offs.front(), 2.0);
  EXPECT_LT(pushed.lift_offs.front(), 2.5);
  EXPECT_LT(pushed.lift_offs.back(), o.duration - 1.5);  // standing again well before the end
  EXPECT_GT(pushed.footholds[2].p_world.x(), 0.1);       // a real step forward
  EXPECT_LT(pushed.samples.back().com_velocity.norm(), 0.02);
  EXPECT_LT(pushed.max_cop_outside, 1e-6);
}

TEST(StepTiming, PointMassPushMapBeatsTheFixedGait) {
  // 0.26 m/s (15 N*s on 58 kg) in 8 directions at two instants of the cycle: just after the
  // left foot lifts off and just after the right one does.
  int survived[2] = {0, 0};
  for (const bool adaptive : {false, true}) {
    for (int d = 0; d < 8; ++d) {
      for (const double t : {1.95, 2.75}) {
        WalkingOptions o = walk(adaptive);
        o.push_time = t;
        const double a = d * M_PI / 4;
        o.push = 0.26 * Eigen::Vector2d(std::cos(a), std::sin(a));
        survived[adaptive] += fell(run_walking(o), o.duration) ? 0 : 1;
      }
    }
  }
  std::printf("point-mass map, 16 pushes: fixed %d, adaptive %d survive\n", survived[0],
              survived[1]);
  EXPECT_LE(survived[0], 6);
  EXPECT_GE(survived[1], 11);
}

TEST(StepTiming, MovedLandingsKeepTheSwingAccelerationWithinItsLimit) {
  GaitConfig gait;
  gait.adaptive = true;
  Preview preview(PreviewConfig{}, GaitTimeline(gait));
  // Single support of step 0 (0.3 - 1.0), at 0.45 s: the swing foot still near lift-off.
  SwingState swing;
  swing.position_world = Eigen::Vector3d(0.01, 0.095, 0.03);
  swing.velocity_world = Eigen::Vector3d(0.1, 0.0, 0.2);
  const Footholds feet;
  const double t = 0.45;
  // A push to the front: the plan would like to land early.
  preview.update(t, Eigen::Vector2d(0.0, -0.05), Eigen::Vector2d(0.6, 0.0), feet, &swing);
  StepTimingInputs in;
  in.walk = true;
  in.swing = &swing;
  in.swing_target = Eigen::Vector2d(0.4, 0.095);
  // c̈₀ with the CoP now in the stance foot's box (right foot at (0, -0.095)).
  const double w2 = preview.omega() * preview.omega();
  in.acc_lower = w2 * Eigen::Vector2d(0.0 - 0.0686, -0.05 - (-0.095 + 0.029));
  in.acc_upper = w2 * Eigen::Vector2d(0.0 + 0.0686, -0.05 - (-0.095 - 0.029));
  // Without a limit worth the name the landing moves well before the nominal 1.0 s.
  StepTimingConfig free_config;
  free_config.max_swing_acceleration = 1e6;
  StepTimer free_timer(free_config);
  {
    Preview copy = preview;
    EXPECT_TRUE(free_timer.choose(t, copy, in).changed);
    EXPECT_LT(free_timer.last().plan.next_event, 0.9);
  }
  // With 8 m/s²: 6 (0.4 - 0.01) / l² <= 8 needs l >= 0.54 s, only the nominal 1.0 s is left.
  StepTimingConfig config;
  config.max_swing_acceleration = 8.0;
  StepTimer timer(config);
  const StepTimingDecision& decision = timer.choose(t, preview, in);
  int earlier = 0;
  for (const StepTimer::Candidate& c : timer.candidates()) {
    const double l = c.plan.next_event - t;
    if (std::abs(c.plan.next_event - 1.0) < 1e-9)
      continue;
    earlier += c.plan.next_event < 1.0 ? 1 : 0;
    for (int axis = 0; axis < 2; ++axis) {
      const SwingCubic cubic = SwingCubic::through(
          swing.position_world[axis], swing.velocity_world[axis], in.swing_target[axis], l);
      EXPECT_LE(std::abs(cubic.acceleration(0.0)), config.max_swing_acceleration + 1e-9)
          << c.plan.next_event;
    }
  }
  EXPECT_EQ(earlier, 0);  // later landings remain candidates
  EXPECT_GE(decision.plan.next_event, 1.0 - 1e-9);
}

// A swing foot touching down (past mid-swing, coming down, within 2 cm of the ground) lands when
// planned or earlier: no candidate postpones it. A few cm higher, later landings are candidates.
TEST(StepTiming, AFootTouchingDownIsNotPostponed) {
  GaitConfig gait;
  gait.adaptive = true;
  // Step 0 swings 0.3 - 1.0; at 0.9 s, past mid-swing.
  const double t = 0.9;
  const Footholds feet;
  StepTimingInputs in;
  in.walk = true;
  in.swing_target = Eigen::Vector2d(0.1, 0.095);
  for (const double height : {0.005, 0.05}) {
    Preview preview(PreviewConfig{}, GaitTimeline(gait));
    SwingState swing;
    swing.position_world = Eigen::Vector3d(0.1, 0.095, height);
    swing.velocity_world = Eigen::Vector3d(0.0, 0.0, -0.05);
    in.swing = &swing;
    preview.update(t, Eigen::Vector2d(0.0, -0.05), Eigen::Vector2d(0.1, 0.0), feet, &swing);
    EXPECT_EQ(preview.touching_down(), height < 0.02);
    StepTimer timer;
    timer.choose(t, preview, in);
    int later = 0;
    for (const StepTimer::Candidate& c : timer.candidates())
      later += c.plan.next_event > 1.0 + 1e-9 ? 1 : 0;
    if (height < 0.02)
      EXPECT_EQ(later, 0) << "sole " << height << " m up";
    else
      EXPECT_GT(later, 0) << "sole " << height << " m up";
  }
}

// Stalled: standing in double support with walking asked for, where standing keeps more margin
// than any walking plan. With a margin requirement that nothing meets, the timer keeps the plan
// of most margin, standing, for ever; after stall_time a walking plan needs only to be
// capturable, and one lifts off.
TEST(StepTiming, AStallInDoubleSupportEndsWithACapturableWalkingPlan) {
  auto first_lift_off = [](double stall_time) {
    GaitConfig gait;
    gait.adaptive = true;
    Preview preview(PreviewConfig{}, GaitTimeline(gait));
    const Footholds feet;  // left (0, 0.095), right (0, -0.095)
    const Eigen::Vector2d com(0.0, -0.06), velocity = Eigen::Vector2d::Zero();
    StepTimingInputs in;
    const double w2 = preview.omega() * preview.omega();
    const Eigen::Vector2d z_lo(-0.0686, -0.124), z_hi(0.0686, 0.124);  // both soles' boxes
    in.acc_lower = w2 * (com - z_hi);
    in.acc_upper = w2 * (com - z_lo);
    StepTimingConfig config;
    config.required_margin = Eigen::Vector2d(1.0, 1.0);  // met by no plan
    config.stall_time = stall_time;
    StepTimer timer(config);
    for (int k = 0; k <= 30; ++k) {
      const double t = 0.1 * k;
      in.walk = k >= 5;  // standing first, then asked to walk from t = 0.5 s
      preview.update(t, com, velocity, feet);
      const StepTimingDecision& d = timer.choose(t, preview, in);
      if (d.changed)
        preview.update(t, com, velocity, feet);
      const StepPlan plan = preview.timeline().plan_at(t);
      if (in.walk && std::isfinite(plan.next_event) && plan.next_event < t + 0.6 + 1e-9) {
        EXPECT_GE(d.margin, 0.0);  // capturable, the requirement waived
        return t;
      }
    }
    return std::numeric_limits<double>::infinity();
  };
  EXPECT_TRUE(std::isinf(first_lift_off(0.0)));
  const double t = first_lift_off(0.5);
  EXPECT_GE(t, 0.5 + 0.5 - 1e-9);
  EXPECT_LE(t, 1.1 + 1e-9);
}

// Recovery reach: a push no plan within the nominal step bounds can catch switches to the
// recovery bounds (PreviewConfig::recovery_step_*_range) of the axis that needs them, which the
// next update() gives the footsteps; without the option the timer is left with a plan that is
// not capturable. Quiet again in double support, the nominal bounds return; in single support
// they do not (the swing may be on its way beyond them).
TEST(StepTiming, AHardPushSwitchesToTheRecoveryReachAndBack) {
  GaitConfig gait;
  gait.adaptive = true;
  const Footholds feet;
  const double t = 0.1;  // initial double support, standing
  // Pushed forward while standing: 0.42 m/s, 24 N*s on 58 kg (margins measured: -0.022 m with
  // the nominal bounds, +0.019 m with the recovery ones).
  const double v_push = 0.42;
  StepTimingInputs in;
  const Eigen::Vector2d com(0.0, 0.0);
  const auto bounds_x = [](const Preview& p) { return p.upper()[p.step_index(0)]; };
  const PreviewConfig pc;
  // c̈₀ with the CoP now between the feet (both boxes).
  const double w2 = 9.81 / pc.com_height;
  const Eigen::Vector2d z_hi(0.0686, 0.095 + 0.029);
  in.acc_lower = w2 * (com - z_hi);
  in.acc_upper = w2 * (com + z_hi);
  for (const bool option : {false, true}) {
    Preview preview(pc, GaitTimeline(gait));
    preview.update(t, com, Eigen::Vector2d(v_push, 0.0), feet);
    StepTimingConfig config;
    config.recovery_reach = option;
    StepTimer timer(config);
    const StepTimingDecision decision = timer.choose(t, preview, in);
    SCOPED_TRACE(option ? "with recovery reach" : "without");
    // Forward: only the bounds along the stance foot are extended (one axis costs less).
    EXPECT_EQ(decision.reach, (StepReach{option, false}));
    EXPECT_EQ(preview.reach(), (StepReach{option, false}));
    if (option)
      EXPECT_GE(decision.margin, 0.0);
    else
      EXPECT_LT(decision.margin, 0.0);
    preview.update(t, com, Eigen::Vector2d(v_push, 0.0), feet);
    ASSERT_GT(preview.steps_in_horizon(), 0);
    EXPECT_DOUBLE_EQ(bounds_x(preview), option ? pc.recovery_step_x_range[1] : pc.step_x_range[1]);
    const int y = preview.step_index(0) + 1;
    EXPECT_DOUBLE_EQ(std::max(std::abs(preview.lower()[y]), std::abs(preview.upper()[y])),
                     pc.step_lateral_range[1]);
  }
  // In recovery, then quiet: back to the nominal bounds in double support.
  Preview preview(pc, GaitTimeline(gait));
  preview.set_reach(StepReach{true, true});
  preview.update(t, com, Eigen::Vector2d::Zero(), feet);
  StepTimer timer;
  EXPECT_EQ(timer.choose(t, preview, in).reach, StepReach{});
  EXPECT_EQ(preview.reach(), StepReach{});
  // In single support with the recovery bounds along, only candidates that keep them.
  Preview swinging(pc, GaitTimeline(gait));
  swinging.set_reach(StepReach{true, false});
  SwingState swing;
  swing.position_world = Eigen::Vector3d(0.0, 0.095, 0.03);
  in.swing = &swing;
  in.swing_target = Eigen::Vector2d(0.0, 0.095);
  swinging.update(0.45, com, Eigen::Vector2d::Zero(), feet, &swing);
  ASSERT_TRUE(swinging.swing_active());
  timer.choose(0.45, swinging, in);
  for (const StepTimer::Candidate& c : timer.candidates())
    EXPECT_TRUE(c.reach.along);
  EXPECT_TRUE(swinging.reach().along);
}

}  // namespace
}  // namespace poise::walk::testing
