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
