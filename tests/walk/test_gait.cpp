// Gait timeline: phases, feet and step counts against the schedule written out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "poise/walk/gait.hpp"

namespace poise::walk {
namespace {

using Kind = Phase::Kind;

TEST(GaitTimeline, DefaultScheduleAlternatesFeetStartingWithRightSupport) {
  const GaitTimeline timeline{GaitConfig{}};
  // Initial DS [0, 0.3), step 0: SS [0.3, 1.0) left swings, TDS [1.0, 1.1) on the left foot,
  // step 1: SS [1.1, 1.8) right swings, TDS [1.8, 1.9) on the right foot.
  struct Expect {
    double t;
    Kind kind;
    Foot support;
    int step_index;
    double t_start, t_end;
  };
  const Expect expected[] = {
      {0.0, Kind::kInitialDouble, Foot::kRight, 0, 0.0, 0.3},
      {0.299, Kind::kInitialDouble, Foot::kRight, 0, 0.0, 0.3},
      {0.3, Kind::kSingle, Foot::kRight, 1, 0.3, 1.0},
      {0.95, Kind::kSingle, Foot::kRight, 1, 0.3, 1.0},
      {1.0, Kind::kTransitionalDouble, Foot::kLeft, 1, 1.0, 1.1},
      {1.05, Kind::kTransitionalDouble, Foot::kLeft, 1, 1.0, 1.1},
      {1.1, Kind::kSingle, Foot::kLeft, 2, 1.1, 1.8},
      {1.85, Kind::kTransitionalDouble, Foot::kRight, 2, 1.8, 1.9},
      {1.9 + 0.8 * 7 + 0.2, Kind::kSingle, Foot::kLeft, 10, 1.9 + 0.8 * 7, 1.9 + 0.8 * 7 + 0.7},
  };
  for (const Expect& e : expected) {
    const Phase phase = timeline.at(e.t);
    SCOPED_TRACE(e.t);
    EXPECT_EQ(phase.kind, e.kind);
    EXPECT_EQ(phase.double_support, e.kind != Kind::kSingle);
    EXPECT_EQ(phase.support, e.support);
    EXPECT_EQ(phase.step_index, e.step_index);
    EXPECT_NEAR(phase.t_start, e.t_start, 1e-12);
    EXPECT_NEAR(phase.t_end, e.t_end, 1e-12);
    if (e.kind == Kind::kSingle) {
      EXPECT_EQ(phase.swing, other(e.support));
      EXPECT_NEAR(phase.time_to_landing, e.t_end - e.t, 1e-12);
    } else {
      EXPECT_EQ(phase.time_to_landing, 0.0);
    }
  }
}

TEST(GaitTimeline, TimesJustBelowABoundaryCountAsPastIt) {
  const GaitTimeline timeline{GaitConfig{}};
  // A clock summing 5 ms ticks lands a few ulps away from 1.0.
  double t = 0.0;
  for (int i = 0; i < 200; ++i) {
    t += 0.005;
  }
  ASSERT_NE(t, 1.0);
  EXPECT_EQ(timeline.at(t).kind, Kind::kTransitionalDouble);
  EXPECT_EQ(timeline.at(1.0 - 1e-6).kind, Kind::kSingle);
  EXPECT_EQ(timeline.steps_landed(t), 1);
  EXPECT_EQ(timeline.steps_landed(1.0 - 1e-6), 0);
}

TEST(GaitTimeline, StepCountsAndTimes) {
  GaitConfig config;
  config.first_swing = Foot::kRight;
  const GaitTimeline timeline{config};
  for (int step = 0; step < 6; ++step) {
    EXPECT_NEAR(timeline.lift_off_time(step), 0.3 + 0.8 * step, 1e-12);
    EXPECT_NEAR(timeline.landing_time(step), 1.0 + 0.8 * step, 1e-12);
    EXPECT_EQ(timeline.swing_foot(step), step % 2 == 0 ? Foot::kRight : Foot::kLeft);
    EXPECT_EQ(timeline.steps_landed(timeline.landing_time(step)), step + 1);
    EXPECT_EQ(timeline.steps_landed(timeline.landing_time(step) - 0.01), step);
    // Landing then phase: the landed foot supports the TDS.
    EXPECT_EQ(timeline.at(timeline.landing_time(step) + 0.05).support, timeline.swing_foot(step));
  }
  EXPECT_TRUE(std::isinf(timeline.end_time()));
}

TEST(GaitTimeline, FiniteWalkEndsInFinalDoubleSupportForever) {
  GaitConfig config;
  config.num_steps = 3;
  config.final_double_support = 0.5;
  const GaitTimeline timeline{config};
  EXPECT_FALSE(timeline.has_step(3));
  EXPECT_TRUE(timeline.has_step(2));
  const double last_tds_end = 0.3 + 3 * 0.8;
  EXPECT_NEAR(timeline.end_time(), last_tds_end + 0.5, 1e-12);
  EXPECT_EQ(timeline.at(last_tds_end - 0.05).kind, Kind::kTransitionalDouble);
  for (double t : {last_tds_end, last_tds_end + 0.4, last_tds_end + 100.0}) {
    const Phase phase = timeline.at(t);
    EXPECT_EQ(phase.kind, Kind::kFinalDouble);
    EXPECT_EQ(phase.support, timeline.swing_foot(2));  // the last foot that landed
    EXPECT_EQ(phase.step_index, 3);
    EXPECT_TRUE(std::isinf(phase.t_end));
  }
  EXPECT_EQ(timeline.steps_landed(1000.0), 3);

  config.num_steps = 0;
  const GaitTimeline standing{config};
  EXPECT_EQ(standing.at(5.0).kind, Kind::kFinalDouble);
  EXPECT_EQ(standing.steps_landed(5.0), 0);
}

TEST(GaitTimeline, ConfigurableDurations) {
  GaitConfig config;
  config.initial_double_support = 0.0;
  config.single_support = 0.5;
  config.transitional_double_support = 0.0;
  const GaitTimeline timeline{config};
  EXPECT_EQ(timeline.at(0.0).kind, Kind::kSingle);
  EXPECT_EQ(timeline.at(0.5).kind, Kind::kSingle);
  EXPECT_EQ(timeline.at(0.5).support, Foot::kLeft);  // the foot that landed now supports
  EXPECT_EQ(timeline.at(0.5).step_index, 2);
}

TEST(GaitTimeline, RejectsBadInput) {
  GaitConfig config;
  config.single_support = 0.0;
  EXPECT_THROW(GaitTimeline{config}, std::invalid_argument);
  config = GaitConfig{};
  config.transitional_double_support = -0.1;
  EXPECT_THROW(GaitTimeline{config}, std::invalid_argument);
  config = GaitConfig{};
  config.num_steps = -2;
  EXPECT_THROW(GaitTimeline{config}, std::invalid_argument);
  config = GaitConfig{};
  config.initial_double_support = NAN;
  EXPECT_THROW(GaitTimeline{config}, std::invalid_argument);
  const GaitTimeline timeline{GaitConfig{}};
  EXPECT_THROW(timeline.at(-0.1), std::invalid_argument);
  EXPECT_THROW(timeline.at(INFINITY), std::invalid_argument);
  try {
    config = GaitConfig{};
    config.single_support = -1.0;
    GaitTimeline bad{config};
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("GaitConfig.single_support"), std::string::npos);
  }
}

}  // namespace
}  // namespace poise::walk

namespace poise::walk {
namespace {

GaitConfig adaptive_config() {
  GaitConfig config;
  config.adaptive = true;
  return config;
}

// A plan that was never re-timed is the fixed timeline, at any time.
TEST(GaitReplan, UntouchedPlanIsTheFixedTimeline) {
  const GaitTimeline fixed{GaitConfig{}};
  const GaitTimeline adaptive{adaptive_config()};
  for (double t = 0.0; t < 20.0; t += 0.0137) {
    const Phase a = fixed.at(t), b = adaptive.at(t);
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.support, b.support);
    EXPECT_EQ(a.step_index, b.step_index);
    EXPECT_EQ(a.t_start, b.t_start);
    EXPECT_EQ(a.t_end, b.t_end);
    EXPECT_EQ(fixed.steps_landed(t), adaptive.steps_landed(t));
  }
  EXPECT_THROW(GaitTimeline{GaitConfig{}}.replan(1.0, StepPlan{}), std::logic_error);
}

TEST(GaitReplan, LandingEarlierMovesEveryLaterStep) {
  GaitTimeline plan{adaptive_config()};
  // Step 1 (right foot) lifts off at 1.1, nominally lands at 1.8. At 1.25 land at 1.5, then
  // steps of 0.3 s single and 0.1 s double support.
  StepPlan p;
  p.next_event = 1.5;
  p.single_support = 0.3;
  p.double_support = 0.1;
  const double now = 1.25;
  plan.replan(now, p);
  EXPECT_EQ(plan.replans(), 1);
  EXPECT_NEAR(plan.lift_off_time(1), 1.1, 1e-12);  // the past is kept
  EXPECT_NEAR(plan.landing_time(1), 1.5, 1e-12);
  EXPECT_NEAR(plan.lift_off_time(2), 1.6, 1e-12);
  EXPECT_NEAR(plan.landing_time(2), 1.9, 1e-12);
  EXPECT_NEAR(plan.lift_off_time(3), 2.0, 1e-12);
  EXPECT_EQ(plan.swing_foot(1), Foot::kRight);
  EXPECT_EQ(plan.swing_foot(2), Foot::kLeft);
  EXPECT_NEAR(plan.landing_time(0), 1.0, 1e-12);  // history
  EXPECT_EQ(plan.at(1.4).kind, Phase::Kind::kSingle);
  EXPECT_NEAR(plan.at(1.4).t_end, 1.5, 1e-12);
  EXPECT_EQ(plan.at(1.55).kind, Phase::Kind::kTransitionalDouble);
  EXPECT_EQ(plan.at(1.55).support, Foot::kRight);
  EXPECT_EQ(plan.at(0.5).kind, Phase::Kind::kSingle);  // the past still reads back
  EXPECT_EQ(plan.steps_landed(1.5), 2);
  EXPECT_EQ(plan.steps_landed(2.35), 4);  // step 3: 2.0 -> 2.3
  // plan_at gives back what was asked; replanning it again changes nothing.
  const StepPlan back = plan.plan_at(now);
  EXPECT_NEAR(back.next_event, 1.5, 1e-12);
  EXPECT_NEAR(back.single_support, 0.3, 1e-12);
  EXPECT_NEAR(back.double_support, 0.1, 1e-12);
  plan.replan(now, back);
  EXPECT_EQ(plan.replans(), 1);
}

TEST(GaitReplan, StandAndStartWithEitherFoot) {
  GaitTimeline plan{adaptive_config()};
  StepPlan stand;
  stand.next_event = StepPlan::kNever;
  plan.replan(0.1, stand);
  for (double t : {0.2, 0.3, 5.0, 100.0}) {
    const Phase phase = plan.at(t);
    EXPECT_EQ(phase.kind, Phase::Kind::kInitialDouble) << t;
    EXPECT_TRUE(std::isinf(phase.t_end));
    EXPECT_EQ(plan.steps_landed(t), 0);
  }
  // Start at 5.0 with the right foot, one step, then stand again.
  StepPlan one;
  one.next_event = 5.0;
  one.next_swing = Foot::kRight;
  one.single_support = 0.4;
  one.double_support = StepPlan::kNever;
  plan.replan(4.83, one);
  EXPECT_EQ(plan.at(5.1).kind, Phase::Kind::kSingle);
  EXPECT_EQ(plan.at(5.1).swing, Foot::kRight);
  EXPECT_EQ(plan.at(5.1).support, Foot::kLeft);
  EXPECT_EQ(plan.at(5.5).kind, Phase::Kind::kTransitionalDouble);
  EXPECT_TRUE(std::isinf(plan.at(5.5).t_end));
  EXPECT_EQ(plan.steps_landed(50.0), 1);
  // From that stance, the right foot again (not alternating) at 6.0.
  one.next_event = 6.0;
  plan.replan(5.9, one);
  EXPECT_EQ(plan.swing_foot(1), Foot::kRight);
  EXPECT_EQ(plan.at(6.2).support, Foot::kLeft);
  EXPECT_EQ(plan.steps_landed(6.5), 2);
}

TEST(GaitReplan, RejectsPlansOutsideTheLimitsOrInThePast) {
  GaitTimeline plan{adaptive_config()};
  StepPlan p;
  p.next_event = 1.5;
  p.single_support = 0.2;  // < 0.3
  EXPECT_THROW(plan.replan(1.25, p), std::invalid_argument);
  p.single_support = 1.0;  // > 0.9
  EXPECT_THROW(plan.replan(1.25, p), std::invalid_argument);
  p.single_support = 0.7;
  p.double_support = 0.05;  // < 0.1
  EXPECT_THROW(plan.replan(1.25, p), std::invalid_argument);
  p.double_support = 0.1;
  p.next_event = 1.2;  // in the past
  EXPECT_THROW(plan.replan(1.25, p), std::invalid_argument);
  p.next_event = 2.1;  // a 1.0 s swing
  try {
    plan.replan(1.25, p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("StepPlan.next_event"), std::string::npos) << e.what();
  }
  // In the TDS after step 0 (lands 1.0): a lift-off sooner than 0.1 s after the landing.
  p.next_event = 1.05;
  EXPECT_THROW(plan.replan(1.02, p), std::invalid_argument);
  GaitConfig bad = adaptive_config();
  bad.limits.min_single_support = 0.8;  // excludes the nominal 0.7
  EXPECT_THROW(GaitTimeline{bad}, std::invalid_argument);
  EXPECT_EQ(plan.replans(), 0);
}

TEST(GaitReplan, HistoryIsKeptForTheLastSteps) {
  GaitTimeline plan{adaptive_config()};
  StepPlan p;
  p.single_support = 0.3;
  p.double_support = 0.1;
  // Re-time every step at its lift-off for 10 steps: 0.3 s steps from 1.1 on.
  double lift_off = 1.1;
  for (int step = 1; step < 11; ++step) {
    p.next_event = lift_off + 0.3;
    plan.replan(lift_off + 0.01, p);
    lift_off += 0.4;
  }
  EXPECT_NEAR(plan.landing_time(10), 1.1 + 9 * 0.4 + 0.3, 1e-9);
  EXPECT_NEAR(plan.landing_time(10 - GaitTimeline::kHistory), 1.1 + 5 * 0.4 + 0.3, 1e-9);
  EXPECT_THROW(plan.landing_time(10 - GaitTimeline::kHistory - 1), std::out_of_range);
  EXPECT_THROW(plan.at(0.5), std::out_of_range);
  EXPECT_EQ(plan.at(1.1 + 9 * 0.4 + 0.1).step_index, 11);
}

}  // namespace
}  // namespace poise::walk
