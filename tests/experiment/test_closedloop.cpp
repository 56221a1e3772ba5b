// Closed-loop acceptance tests: the project's scenarios (scenarios/*.yaml) run through the real
// controller and simulator, judged on their summaries with tolerances. One process per
// simulation mode (ctest entries closedloop_physics / closedloop_ideal); within a process each
// scenario runs once and every assertion reads the shared result.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <numbers>
#include <vector>

#include "poise/experiment/closed_loop.hpp"
#include "poise/experiment/runner.hpp"
#include "poise/scenario/scenario.hpp"
#include "scenario_runs.hpp"

namespace poise::experiment {
namespace {

using scenario::SimulationMode;

// How late the hand may reach a waypoint, after the waypoint's time.
constexpr double kReachDeadline = 5.0;  // s
// A footstep "moved" when it lands this far from where that foot was before.
constexpr double kStepMoved = 0.02;  // m
// Two runs' footsteps "differ" when corresponding landings are this far apart (after Test 2's
// 7 s push: 1.7 cm in physics, 2.0 cm ideal, since the hand's integral action).
constexpr double kStepsDiffer = 0.015;   // m
constexpr double kWalkInPlaceCom = 0.1;  // m, CoM travel allowed without a hand target

using testing::describe;
using testing::scenario_named;

const RunResult& result_of(const std::string& name, SimulationMode mode) {
  return testing::cached_run(name, mode);
}

const Summary& summary_of(const std::string& name, SimulationMode mode) {
  return result_of(name, mode).summary;
}

const TaskResult* task_named(const Summary& s, const std::string& name) {
  for (const TaskResult& t : s.tasks) {
    if (t.name == name)
      return &t;
  }
  return nullptr;
}

// The landing of `foot` before `index` in the run's footstep list; the initial foothold if none.
Eigen::Vector3d previous_position(const Summary& s, std::size_t index) {
  const walk::Foot foot = s.footsteps[index].foot;
  for (std::size_t j = index; j-- > 0;) {
    if (s.footsteps[j].foot == foot)
      return s.footsteps[j].position_world;
  }
  return Eigen::Vector3d(0.0, foot == walk::Foot::kLeft ? 0.095 : -0.095, 0.0);
}

// The footstep of `s` landing closest in time to t_land, or nullptr if none within 0.1 s.
const Footstep* step_at(const Summary& s, double t_land) {
  const Footstep* best = nullptr;
  for (const auto& f : s.footsteps) {
    if (std::abs(f.t - t_land) < 0.1 &&
        (!best || std::abs(f.t - t_land) < std::abs(best->t - t_land))) {
      best = &f;
    }
  }
  return best;
}

void expect_no_fall(const Summary& s) {
  EXPECT_FALSE(s.fell) << describe(s);
  EXPECT_NEAR(s.simulated, s.duration, 0.01) << describe(s);
}

void expect_every_waypoint_reached(const Summary& s) {
  ASSERT_FALSE(s.targets.empty()) << describe(s);
  for (std::size_t i = 0; i < s.targets.size(); ++i) {
    const TargetResult& t = s.targets[i];
    ASSERT_TRUE(t.reached_time.has_value())
        << "waypoint " << i << " never reached; " << describe(s);
    EXPECT_LE(*t.reached_time - t.t, kReachDeadline) << "waypoint " << i << "; " << describe(s);
  }
}

// After each target change the robot takes a step that really moves a foot (not in place).
void expect_steps_react_to_target_changes(const Summary& s) {
  for (std::size_t i = 1; i < s.targets.size(); ++i) {
    const double t_change = s.targets[i].t;
    bool moved = false;
    for (std::size_t j = 0; j < s.footsteps.size(); ++j) {
      const Footstep& f = s.footsteps[j];
      if (f.t <= t_change || f.t > t_change + kReachDeadline)
        continue;
      moved = moved || (f.position_world - previous_position(s, j)).head<2>().norm() > kStepMoved;
    }
    EXPECT_TRUE(moved) << "no footstep moved after the target change at " << t_change << " s; "
                       << describe(s);
  }
}

class ClosedLoop : public ::testing::TestWithParam<SimulationMode> {};

// ---- the paper's controller (scenarios/paper/, gait: fixed) ----

TEST_P(ClosedLoop, PaperTest1ReachWalksToEveryTarget) {
  const Summary& s = summary_of("paper/reach", GetParam());
  expect_no_fall(s);
  expect_every_waypoint_reached(s);
  EXPECT_GT(s.steps, 0) << describe(s);
  EXPECT_GT(s.com_final_world.x() - s.com_initial_world.x(), 0.3) << describe(s);
  expect_steps_react_to_target_changes(s);
  EXPECT_FALSE(s.com_outside_feet_time.has_value()) << describe(s);
}

TEST_P(ClosedLoop, PaperTest2ReachWithPushesStepsAwayAndStillReaches) {
  const Summary& s = summary_of("paper/reach_push", GetParam());
  const Summary& calm = summary_of("paper/reach", GetParam());
  expect_no_fall(s);
  expect_every_waypoint_reached(s);
  expect_steps_react_to_target_changes(s);
  ASSERT_EQ(s.pushes.size(), 2u);
  for (const auto& push : s.pushes) {
    EXPECT_GE(push.applied_t, push.t - 1e-9);
    EXPECT_LT(push.applied_t, push.t + 0.0051);
  }
  // Steps landing within two step periods after each push differ from Test 1's at the same
  // instants, in the direction of the push (+y after the push from the right, -x after the push
  // from the front). Each push is judged by the change it makes: the displacement relative to
  // Test 1 minus the displacement already there at the last landing before the push (the first
  // push's lateral offset persists and would otherwise be credited to the second).
  struct Expectation {
    double t_push;
    int axis;
    double sign;
  };
  for (const Expectation e : {Expectation{2.5, 1, +1.0}, Expectation{7.0, 0, -1.0}}) {
    Eigen::Vector3d offset_before = Eigen::Vector3d::Zero();
    for (const Footstep& f : s.footsteps) {
      const Footstep* reference = step_at(calm, f.t);
      if (f.t <= e.t_push && reference)
        offset_before = f.position_world - reference->position_world;
    }
    double largest_shift = 0.0;  // along the push direction
    int compared = 0;
    for (const Footstep& f : s.footsteps) {
      if (f.t <= e.t_push || f.t > e.t_push + 1.6)
        continue;
      const Footstep* reference = step_at(calm, f.t);
      if (!reference)
        continue;
      ++compared;
      const Eigen::Vector3d shift = f.position_world - reference->position_world - offset_before;
      largest_shift = std::max(largest_shift, e.sign * shift[e.axis]);
    }
    EXPECT_GT(compared, 0) << "no footsteps to compare after the push at " << e.t_push << " s; "
                           << describe(s);
    EXPECT_GT(largest_shift, kStepsDiffer)
        << "footsteps after the push at " << e.t_push << " s do not move with it; " << describe(s)
        << " vs " << describe(calm);
  }
}

TEST_P(ClosedLoop, PaperAblationNoHandWalksInPlace) {
  const Summary& s = summary_of("paper/ablation_no_hand", GetParam());
  expect_no_fall(s);
  EXPECT_GT(s.steps, 0) << describe(s);
  EXPECT_LT(s.com_max_displacement, kWalkInPlaceCom) << describe(s);
}

TEST_P(ClosedLoop, PaperAblationNoCapturabilityLosesBalance) {
  const Summary& s = summary_of("paper/ablation_no_capturability", GetParam());
  EXPECT_TRUE(s.fell || s.com_outside_feet_time.has_value()) << describe(s);
}

// Each hand to its own target (two site_position tasks on one level): both reached, walking.
TEST_P(ClosedLoop, TwoHandsReachTheirOwnTargets) {
  const Summary& s = summary_of("two_hands", GetParam());
  expect_no_fall(s);
  expect_every_waypoint_reached(s);  // the right hand: the scenario's hand_target
  const TaskResult* left = task_named(s, "left_hand");
  ASSERT_NE(left, nullptr) << describe(s);
  ASSERT_EQ(left->targets.size(), 2u);
  for (const TargetResult& t : left->targets) {
    ASSERT_TRUE(t.reached_time.has_value())
        << "left waypoint at " << t.t << " s; min error " << t.min_error << "; " << describe(s);
    EXPECT_LE(*t.reached_time - t.t, kReachDeadline);
  }
  // The targets start out of reach of both hands: the robot walks to them.
  EXPECT_GT(s.steps, 0) << describe(s);
  EXPECT_GT(s.com_final_world.x() - s.com_initial_world.x(), 0.3) << describe(s);
  EXPECT_FALSE(s.com_outside_feet_time.has_value()) << describe(s);
}

// The point the gaze task of scenarios/gaze.yaml looks at: a circle in the plane x = 2 (its
// `circle` reference, written out independently of wbc::PointReference).
Eigen::Vector3d gaze_point(double t) {
  const double phi = 2.0 * std::numbers::pi * t / 5.0;
  return Eigen::Vector3d(2.0, 0.4 * std::cos(phi), 1.2 + 0.4 * std::sin(phi));
}

// Reaching while the head looks at a moving point: the hand gets there, and the head's x axis
// (from MuJoCo's own kinematics of the simulated state) stays on the point.
TEST_P(ClosedLoop, GazeFollowsAMovingPointWhileReaching) {
  const scenario::Scenario scenario = scenario_named("gaze");
  RunOptions options;
  options.simulation = GetParam();
  experiment::ClosedLoop loop(scenario, options);  // (the fixture is also named ClosedLoop)
  const mjModel* m = loop.model().mj();
  mjData* d = mj_makeData(m);
  const int head = mj_name2id(m, mjOBJ_SITE, "head");
  const int gaze = loop.controller().find_task("gaze");
  ASSERT_GE(gaze, 0);
  std::vector<double> angles;
  while (!loop.done()) {
    const double t = loop.time();
    Eigen::Map<Eigen::VectorXd>(d->qpos, m->nq) = loop.simulator().q();
    mj_kinematics(m, d);
    loop.step();
    const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * head);
    const Eigen::Vector3d x_axis(d->site_xmat[9 * head + 0], d->site_xmat[9 * head + 3],
                                 d->site_xmat[9 * head + 6]);
    const Eigen::Vector3d to_point = gaze_point(t) - p;
    const double angle = std::atan2(x_axis.cross(to_point).norm(), x_axis.dot(to_point));
    // The task's own measure agrees with this one.
    EXPECT_NEAR(loop.controller().task_status(gaze).error, angle, 1e-6) << "t = " << t;
    if (t >= 1.0)
      angles.push_back(angle);
  }
  mj_deleteData(d);
  const RunResult result = loop.finish();
  const Summary& s = result.summary;
  expect_no_fall(s);
  expect_every_waypoint_reached(s);
  ASSERT_FALSE(angles.empty());
  std::sort(angles.begin(), angles.end());
  EXPECT_LT(angles[angles.size() / 2], 0.05) << "median gaze error after 1 s, rad";
  EXPECT_LT(angles.back(), 0.1) << "largest gaze error after 1 s, rad";
  // Looking straight ahead instead would be off by far more: the point circles 0.4 m around
  // (2, 0, 1.2), i.e. up to 0.2 rad away from any fixed direction.
}

constexpr double kTableTop = 0.60;             // m, scenarios/table.yaml
constexpr double kInequalityTolerance = 1e-3;  // m

// Reaching onto a table from above: the waypoints are reached, the hand never goes more than
// 1 mm below the table top (by the task's measure and by the hand's own height), and it comes down
// no faster than the damper allows. Without the constraint the same run goes below the top.
TEST_P(ClosedLoop, TableHandStaysAboveTheTopAndLandsSmoothly) {
  const RunResult& r = result_of("table", GetParam());
  const Summary& s = r.summary;
  expect_no_fall(s);
  expect_every_waypoint_reached(s);
  const TaskResult* top = task_named(s, "table_top");
  ASSERT_NE(top, nullptr);
  EXPECT_LE(top->max_violation, kInequalityTolerance) << describe(s);
  double lowest = 1e9, worst_excess = -1e9;
  for (std::size_t k = 1; k < r.ticks.size(); ++k) {
    const double z = r.ticks[k].hand_world.z();
    lowest = std::min(lowest, z);
    const double clearance = z - kTableTop;
    if (clearance >= 0.0 && clearance < 0.02) {
      // Downward speed against the damper's bound (clearance / approach_time, 0.2 s).
      const double down = (r.ticks[k - 1].hand_world.z() - z) / (r.ticks[k].t - r.ticks[k - 1].t);
      worst_excess = std::max(worst_excess, down - clearance / 0.2);
    }
  }
  EXPECT_GE(lowest, kTableTop - kInequalityTolerance) << describe(s);
  EXPECT_LT(worst_excess, 0.03) << "m/s faster than the damper's bound near the table";

  scenario::Scenario without = scenario_named("table");
  auto& tasks = without.controller.tasks;
  tasks.erase(std::remove_if(tasks.begin(), tasks.end(),
                             [](const scenario::TaskEntry& e) { return e.name == "table_top"; }),
              tasks.end());
  RunOptions options;
  options.simulation = GetParam();
  const RunResult free = run(without, options);
  double lowest_free = 1e9;
  for (const TickSample& t : free.ticks)
    lowest_free = std::min(lowest_free, t.hand_world.z());
  EXPECT_LT(lowest_free, kTableTop - 0.01) << "the constraint is what holds the hand up";
}

// ---- the default controller (wbc::ControllerConfig(): the adaptive gait, turning, the standard
// hierarchy; docs/wbc.md "The default controller") ----

// A scenario of the paper's with the default controller instead.
scenario::Scenario with_default_controller(scenario::Scenario s) {
  s.controller.gait.reset();
  return s;
}

Summary run_summary(const scenario::Scenario& s, SimulationMode mode) {
  RunOptions options;
  options.simulation = mode;
  return run(s, options).summary;
}

TEST_P(ClosedLoop, DefaultTest1ReachWalksToEveryTarget) {
  const Summary& s = summary_of("reach", GetParam());
  expect_no_fall(s);
  expect_every_waypoint_reached(s);
  EXPECT_GT(s.com_final_world.x() - s.com_initial_world.x(), 0.3) << describe(s);
  expect_steps_react_to_target_changes(s);
  EXPECT_FALSE(s.com_outside_feet_time.has_value()) << describe(s);
}

// Test 2 with the default controller: the same acceptance as the paper's Test 2 with the fixed
// gait, and after each push the hand is within 3 cm of the target in force again within 2 s (the
// arm is not flung away to catch the push).
constexpr double kHandBack = 0.03;     // m
constexpr double kHandBackTime = 2.0;  // s after a push

void expect_test2_acceptance(const std::string& name, SimulationMode mode) {
  const RunResult& r = result_of(name, mode);
  const Summary& s = r.summary;
  expect_no_fall(s);
  expect_every_waypoint_reached(s);
  expect_steps_react_to_target_changes(s);
  ASSERT_EQ(s.pushes.size(), 2u);
  EXPECT_FALSE(s.com_outside_feet_time.has_value()) << describe(s);
  const scenario::Scenario sc = scenario_named(name);
  const auto& waypoints = sc.hand_target->waypoints;
  for (const auto& push : s.pushes) {
    double back = -1.0;  // s after the push
    for (const TickSample& t : r.ticks) {
      if (t.t < push.applied_t || t.waypoint < 0)
        continue;
      const double error =
          (t.hand_world - waypoints[static_cast<std::size_t>(t.waypoint)].position_world).norm();
      if (error <= kHandBack) {
        back = t.t - push.applied_t;
        break;
      }
    }
    EXPECT_GE(back, 0.0) << "hand never back within 3 cm after the push at " << push.t << " s; "
                         << describe(s);
    EXPECT_LE(back, kHandBackTime) << "push at " << push.t << " s; " << describe(s);
  }
}

TEST_P(ClosedLoop, DefaultTest2ReachWithPushesStillReaches) {
  expect_test2_acceptance("reach_push", GetParam());
}

// Test 2 with the pushes from the other sides (towards the reaching hand's side, then from
// behind): the paper's controller falls under the first one.
TEST_P(ClosedLoop, DefaultTest2MirroredStillReaches) {
  expect_test2_acceptance("reach_push_mirrored", GetParam());
}

// Walking speed (scenarios/follow_moving.yaml, adaptive gait): a hand target moving at 0.3 m/s
// along x is followed within 0.15 m from 3 s on. The target is written out here from the
// scenario's two waypoints (linear between them), independently of wbc::PointReference.
TEST_P(ClosedLoop, DefaultFollowsATargetMovingAt0p3mps) {
  if (GetParam() != SimulationMode::kPhysics)
    GTEST_SKIP() << "physics only";
  RunOptions options;
  options.simulation = GetParam();
  const RunResult r = run(scenario_named("follow_moving"), options);
  expect_no_fall(r.summary);
  const Eigen::Vector3d start(0.45, -0.3, 0.8), velocity(0.3, 0.0, 0.0);
  double worst = 0.0;
  int samples = 0;
  for (const TickSample& t : r.ticks) {
    if (t.t < 3.0)
      continue;
    worst = std::max(worst, (t.hand_world - (start + t.t * velocity)).norm());
    ++samples;
  }
  EXPECT_GT(samples, 1000);
  EXPECT_LE(worst, 0.15) << "m, largest hand error after 3 s; " << describe(r.summary);
}

// Stepping on demand: nothing to reach, nothing pushing, the robot stands (the fixed gait steps
// in place, AblationNoHandWalksInPlace).
TEST_P(ClosedLoop, DefaultStandsWithNothingToDo) {
  const Summary s =
      run_summary(with_default_controller(scenario_named("paper/ablation_no_hand")), GetParam());
  expect_no_fall(s);
  EXPECT_EQ(s.steps, 0) << describe(s);
  EXPECT_LT(s.com_max_displacement, 0.02) << describe(s);
}

// Pushes of the paper's size (15 N·s, on the torso) that the fixed gait falls under while walking
// to a far target (the fixed gait's map, docs/wbc.md "Push recovery"): the mirror of Test 2's push
// and a push back-right, both in the middle of the left swing, and pushes to the left and
// forward-left just before the next lift-off. The adaptive gait re-times the steps and survives
// every one; the fixed gait falls under most (a fall is sensitive to the last digit of the push,
// so one of them may survive). Physics only: falls are judged against MuJoCo's contacts.
TEST_P(ClosedLoop, DefaultSurvivesPushesTheFixedGaitFallsUnder) {
  if (GetParam() != SimulationMode::kPhysics)
    GTEST_SKIP() << "physics only";
  struct Case {
    double t, direction_deg;  // 0 deg = +x (forward), 90 deg = +y, as in `poise pushmap`
  };
  int fixed_falls = 0;
  for (const Case& c : {Case{2.5, 270.0}, Case{2.5, 315.0}, Case{3.3, 90.0}, Case{3.3, 45.0}}) {
    scenario::Scenario base = scenario_named("paper/pushmap_walk");
    base.duration = c.t + 5.0;
    scenario::Push push;
    push.t = c.t;
    const double a = c.direction_deg * std::numbers::pi / 180.0;
    push.impulse_world = 15.0 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    base.pushes.push_back(push);
    const Summary fixed = run_summary(base, GetParam());
    const Summary timed = run_summary(with_default_controller(base), GetParam());
    fixed_falls += fixed.fell ? 1 : 0;
    EXPECT_FALSE(timed.fell) << "push " << c.direction_deg << " deg at " << c.t
                             << " s: " << describe(timed);
    // The step timer's recovery is reported for the adaptive gait only: back to a nominal,
    // capturable plan within the 5 s, after a few steps (what `poise pushmap` marks).
    ASSERT_EQ(timed.pushes.size(), 1u);
    ASSERT_TRUE(timed.pushes[0].recovered_time.has_value()) << describe(timed);
    EXPECT_GE(*timed.pushes[0].recovered_time, c.t - 1e-9);
    EXPECT_LE(timed.pushes[0].recovery_steps, 4);
    ASSERT_EQ(fixed.pushes.size(), 1u);
    EXPECT_FALSE(fixed.pushes[0].recovered_time.has_value());
  }
  // With the joint disturbance estimate and the hand's integral (docs/wbc.md) the fixed gait
  // falls under 2 of the 4 (3 or 4 before).
  EXPECT_GE(fixed_falls, 2) << "the fixed gait survives these pushes now: pick others";
}

INSTANTIATE_TEST_SUITE_P(Physics, ClosedLoop, ::testing::Values(SimulationMode::kPhysics));
INSTANTIATE_TEST_SUITE_P(Ideal, ClosedLoop, ::testing::Values(SimulationMode::kIdeal));

}  // namespace
}  // namespace poise::experiment
