// The gait component on its own (gait_driver.hpp): stepping on demand for a far target and not
// for a near one, with hysteresis, the stall rule and reaching; the driver's contacts, footholds,
// bounded footstep record and step timing; site_position's walk request.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "poise/robot/data.hpp"
#include "poise/robot/model.hpp"
#include "poise/wbc/feet.hpp"
#include "poise/wbc/gait_driver.hpp"
#include "poise/wbc/layout.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc {
namespace {

constexpr double kDt = 0.005;

const robot::Model& hrp2() {
  static const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  return model;
}

// A point at the top of a 1 m chain, its target `distance` away horizontally at the same height:
// with the default Stepping the horizontal reach is 0.85 m (± 0.02 m hysteresis).
WalkRequest request_at(double distance) {
  WalkRequest r;
  r.active = true;
  r.waypoint = 0;
  r.reach_origin = Eigen::Vector3d(0.0, 0.0, 1.0);
  r.reach_length = 1.0;
  r.point = r.reach_origin;
  r.target = r.reach_origin + Eigen::Vector3d(distance, 0.0, 0.0);
  return r;
}

bool demand(SteppingOnDemand& s, double t, const WalkRequest& r) {
  return s.update(t, std::span<const WalkRequest>(&r, 1));
}

TEST(SteppingOnDemand, AsksForStepsForAFarTargetAndNotForANearOne) {
  SteppingOnDemand s;
  s.resize(1);
  EXPECT_TRUE(demand(s, 0.0, request_at(1.0)));
  EXPECT_FALSE(demand(s, kDt, request_at(0.5)));
  EXPECT_TRUE(demand(s, 2 * kDt, request_at(1.0)));
  // No target in force: nothing asked, whatever was asked before.
  WalkRequest none = request_at(1.0);
  none.active = false;
  EXPECT_FALSE(demand(s, 3 * kDt, none));
  EXPECT_FALSE(s.walking());
}

TEST(SteppingOnDemand, ReachHasHysteresis) {
  SteppingOnDemand s;
  s.resize(1);
  // Standing: 0.86 m is within 0.85 + 0.02; walking: it is beyond 0.85 − 0.02.
  EXPECT_FALSE(demand(s, 0.0, request_at(0.86)));
  EXPECT_TRUE(demand(s, 1 * kDt, request_at(0.88)));
  EXPECT_TRUE(demand(s, 2 * kDt, request_at(0.86)));
  EXPECT_TRUE(demand(s, 3 * kDt, request_at(0.84)));
  EXPECT_FALSE(demand(s, 4 * kDt, request_at(0.82)));
  EXPECT_FALSE(demand(s, 5 * kDt, request_at(0.86)));
}

TEST(SteppingOnDemand, AStallStartsAWalkThatOnlyReachingStops) {
  SteppingOnDemand s;
  s.resize(1);
  // In reach, but the point does not get closer: stall_time (0.5 s) after the first update that
  // sees it not closing (the second), it asks for steps.
  const WalkRequest stuck = request_at(0.6);
  int k = 0;
  while (k < 200 && !demand(s, k * kDt, stuck))
    ++k;
  EXPECT_NEAR(k * kDt, kDt + 0.5, 1.5 * kDt);
  for (int end = k + 10; k < end; ++k)
    EXPECT_TRUE(demand(s, k * kDt, stuck)) << "t = " << k * kDt;
  // Getting closer does not stop it ...
  WalkRequest closer = request_at(0.6);
  closer.point.x() += 0.3;
  EXPECT_TRUE(demand(s, k++ * kDt, closer));
  // ... reaching does.
  WalkRequest there = request_at(0.6);
  there.point = there.target - Eigen::Vector3d(0.01, 0.0, 0.0);
  EXPECT_FALSE(demand(s, k++ * kDt, there));
  // Starting again needs twice `reached`: 0.03 m is not enough.
  WalkRequest near = request_at(1.0);
  near.point = near.target - Eigen::Vector3d(0.03, 0.0, 0.0);
  EXPECT_FALSE(demand(s, k++ * kDt, near));
}

// A point at its target has arrived (it then neither turns nor walks the robot) until it is
// twice `reached` off, or the waypoint changes.
TEST(SteppingOnDemand, APointAtItsTargetHasArrivedWithHysteresis) {
  SteppingOnDemand s;
  s.resize(1);
  auto off_by = [](double error, int waypoint = 0) {
    WalkRequest r = request_at(0.6);
    r.waypoint = waypoint;
    r.point = r.target - Eigen::Vector3d(error, 0.0, 0.0);
    return r;
  };
  int k = 0;
  demand(s, k++ * kDt, off_by(0.03));
  EXPECT_FALSE(s.arrived(0));
  demand(s, k++ * kDt, off_by(0.019));
  EXPECT_TRUE(s.arrived(0));
  demand(s, k++ * kDt, off_by(0.039));  // within 2 x 0.02: still there
  EXPECT_TRUE(s.arrived(0));
  demand(s, k++ * kDt, off_by(0.041));
  EXPECT_FALSE(s.arrived(0));
  demand(s, k++ * kDt, off_by(0.03));  // coming back: not there before `reached`
  EXPECT_FALSE(s.arrived(0));
  demand(s, k++ * kDt, off_by(0.01));
  EXPECT_TRUE(s.arrived(0));
  demand(s, k++ * kDt, off_by(0.03, 1));  // a new waypoint at the same distance
  EXPECT_FALSE(s.arrived(0));
  WalkRequest none = off_by(0.0);
  none.active = false;
  demand(s, k++ * kDt, off_by(0.0, 1));
  demand(s, k++ * kDt, none);
  EXPECT_FALSE(s.arrived(0));
  EXPECT_FALSE(s.arrived(1));  // no such slot
}

// While the robot is still stepping, an arrived point stays arrived up to `release` off (the
// sway of the steps that stop a walk), and asks for no steps; standing, twice `reached` again.
TEST(SteppingOnDemand, AnArrivedPointSwaysUpToReleaseWhileSteppingWithoutWalking) {
  SteppingOnDemand s;
  s.resize(1);
  auto off_by = [](double error) {
    WalkRequest r = request_at(0.9);  // beyond the 0.85 m reach: walks unless arrived
    r.point = r.target - Eigen::Vector3d(error, 0.0, 0.0);
    return r;
  };
  auto update = [&](double t, double error, bool stepping) {
    const WalkRequest r = off_by(error);
    return s.update(t, std::span<const WalkRequest>(&r, 1), stepping);
  };
  int k = 0;
  EXPECT_TRUE(update(k++ * kDt, 0.2, true));
  EXPECT_FALSE(update(k++ * kDt, 0.01, true));
  EXPECT_TRUE(s.arrived(0));
  EXPECT_FALSE(update(k++ * kDt, 0.09, true));  // within release (0.1 m) while stepping
  EXPECT_TRUE(s.arrived(0));
  EXPECT_FALSE(update(k++ * kDt, 0.03, false));  // standing: within 2 x reached
  EXPECT_TRUE(s.arrived(0));
  EXPECT_TRUE(update(k++ * kDt, 0.05, false));  // standing, beyond: gone, and out of reach
  EXPECT_FALSE(s.arrived(0));
  EXPECT_FALSE(update(k++ * kDt, 0.01, true));
  EXPECT_TRUE(update(k++ * kDt, 0.11, true));  // beyond release even while stepping
  EXPECT_FALSE(s.arrived(0));
}

TEST(SteppingOnDemand, AnyRequestAsksAndSlotsAreSeparate) {
  SteppingOnDemand s;
  const std::vector<WalkRequest> requests = {WalkRequest{}, request_at(0.5), request_at(1.2)};
  EXPECT_TRUE(s.update(0.0, requests));  // sized on first use
  const std::vector<WalkRequest> near = {WalkRequest{}, request_at(0.5), request_at(0.5)};
  EXPECT_FALSE(s.update(kDt, near));
  s.reset();
  EXPECT_FALSE(s.walking());
}

TEST(Stepping, BadValuesNameTheField) {
  Stepping st;
  st.stall_time = -1.0;
  try {
    st.validate("ControllerConfig.stepping");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ControllerConfig.stepping.stall_time"),
              std::string::npos);
  }
}

// A driver with the robot standing in the half-sitting keyframe.
struct Standing {
  robot::Data data{hrp2()};
  TickInputs in;
  std::unique_ptr<GaitDriver> gait;

  explicit Standing(const GaitDriverConfig& config) {
    data.update(hrp2().keyframe("half_sitting"), Eigen::VectorXd::Zero(hrp2().nv()));
    in.robot = &data;
    in.contact = ContactGeometry::make(0.7, 0.03, hrp2().sole_half_size());
    gait = std::make_unique<GaitDriver>(config);
    gait->reset(data, in);
  }
  void update(double t, const WalkRequest& r = {}) {
    gait->update(t, std::span<const WalkRequest>(&r, 1), nullptr, {}, in);
  }
};

TEST(GaitDriver, FixedGaitHoldsTheTimelinesSupports) {
  GaitDriverConfig config;
  Standing s(config);
  EXPECT_EQ(s.in.preview, &s.gait->preview());
  EXPECT_EQ(s.in.footholds, &s.gait->footholds());
  EXPECT_NEAR(s.in.com_height_ref, s.data.com().z(), 1e-12);
  ASSERT_EQ(s.gait->footstep_record().size(), 2u);
  EXPECT_LT(
      (s.gait->footholds().left.p_world - s.data.frame(robot::Site::kLeftSole).p_world.head<2>())
          .norm(),
      1e-12);
  s.update(0.0, request_at(2.0));
  EXPECT_TRUE(s.in.contacts.left && s.in.contacts.right);
  EXPECT_FALSE(s.gait->walk_demand()) << "the fixed gait walks anyway";
  EXPECT_EQ(s.in.capture_margin, std::numeric_limits<double>::infinity());
  // In the first single support (from 0.3 s) the left foot swings.
  s.update(0.5);
  EXPECT_EQ(s.gait->phase().kind, walk::Phase::Kind::kSingle);
  EXPECT_FALSE(s.in.contacts.left);
  EXPECT_TRUE(s.in.contacts.right);
  EXPECT_EQ(s.gait->contacts().right, s.in.contacts.right);
  // After the landing (1.0 s) the left sole's pose is recorded.
  s.update(1.05);
  ASSERT_EQ(s.gait->footstep_record().size(), 3u);
  EXPECT_EQ(s.gait->footstep_record().back().foot, walk::Foot::kLeft);
}

TEST(GaitDriver, TheFootstepRecordIsBoundedAndKeepsTheLatest) {
  GaitDriverConfig config;
  Standing s(config);
  const double period = config.gait.single_support + config.gait.transitional_double_support;
  const int landings = static_cast<int>(kFootstepRecordCapacity) + 10;
  for (int i = 0; i < landings; ++i)
    s.update(config.gait.initial_double_support + (i + 1) * period - 0.05);
  const walk::GaitTimeline& plan = s.gait->preview().timeline();
  const int landed =
      plan.steps_landed(config.gait.initial_double_support + landings * period - 0.05);
  ASSERT_EQ(landed, landings);
  EXPECT_EQ(s.gait->footstep_record().size(), kFootstepRecordCapacity);
  EXPECT_EQ(s.gait->footsteps_dropped(), 2u + landings - kFootstepRecordCapacity);
  EXPECT_EQ(s.gait->footstep_record().back().foot, plan.swing_foot(landed - 1));
  EXPECT_EQ(s.gait->footstep_record().front().foot,
            plan.swing_foot(landed - static_cast<int>(kFootstepRecordCapacity)));
  // reset() starts the record again.
  s.gait->reset(s.data, s.in);
  EXPECT_EQ(s.gait->footstep_record().size(), 2u);
  EXPECT_EQ(s.gait->footsteps_dropped(), 0u);
}

TEST(GaitDriver, AdaptiveGaitAsksForStepsOnlyForAFarTarget) {
  GaitDriverConfig config;
  config.gait.adaptive = true;
  const Eigen::Vector3d hand(0.3, -0.3, 0.8);
  for (const double distance : {2.0, 0.3}) {
    Standing s(config);
    WalkRequest r = request_at(distance);
    r.point = hand;
    r.reach_origin = hand;
    r.target = hand + Eigen::Vector3d(distance, 0.0, 0.0);
    s.update(0.0, r);
    EXPECT_EQ(s.gait->walk_demand(), distance > 1.0) << distance;
    EXPECT_GT(s.gait->timing().candidates, 0);
    EXPECT_EQ(s.in.capture_margin, s.gait->timing().axis_margin.minCoeff());
    EXPECT_TRUE(std::isfinite(s.in.capture_margin));
  }
}

// With turning, what is left to walk for a far target is the reach origin's way to one
// hysteresis inside where the target stops turning the robot (distance − 2 hysteresis from it,
// so that the walk crosses that point at a walking speed), along the direction from the CoM. A
// target beside the CoM on the other hand's side is far from the shoulder, but walking the CoM
// onto it would not bring the shoulder nearer: the walk asked is only what the shoulder still
// has to go (before: the whole way from the CoM, and the robot circled such a target).
TEST(GaitDriver, TheWalkToAFarTargetEndsInsideWhereTheTurningDoes) {
  GaitDriverConfig config;
  config.gait.adaptive = true;
  config.turning.enabled = true;
  const double stop = config.turning.distance - 2.0 * config.turning.hysteresis;
  Standing s(config);
  const Eigen::Vector3d com = s.data.com();
  const Eigen::Vector3d shoulder = com + Eigen::Vector3d(0.0, -0.2, 0.5);
  for (const Eigen::Vector3d& offset :
       {Eigen::Vector3d(2.0, 0.0, 0.0), Eigen::Vector3d(-1.5, 0.8, 0.0),
        Eigen::Vector3d(0.0, 0.32, 0.0)}) {
    WalkRequest r = request_at(2.0);
    r.reach_origin = shoulder;
    r.target = com + offset + Eigen::Vector3d(0.0, 0.0, 0.3);
    s.update(0.0, r);
    const double from_shoulder = (r.target - shoulder).head<2>().norm();
    ASSERT_GT(from_shoulder, config.turning.distance) << offset.transpose();
    const Eigen::Vector2d to_target = (r.target - com).head<2>();
    ASSERT_TRUE(s.in.walk_target.allFinite()) << offset.transpose();
    EXPECT_NEAR(s.in.walk_target.norm(), from_shoulder - stop, 1e-9) << offset.transpose();
    EXPECT_NEAR(s.in.walk_target.normalized().dot(to_target.normalized()), 1.0, 1e-12);
  }
  // The target 0.32 m to the left of the CoM is 0.52 m from the right shoulder: 22 cm to walk,
  // not the CoM's 0.32 m.
  EXPECT_LT(s.in.walk_target.norm(), 0.23);
  // Within the hysteresis band of a target being faced (0.45 m from the shoulder): still
  // facing, 0.15 m left to walk, so the walk goes on past the band's end (0.4 m).
  WalkRequest r = request_at(2.0);
  r.reach_origin = shoulder;
  r.target = shoulder + Eigen::Vector3d(stop + 0.15, 0.0, -0.2);
  s.update(0.0, r);
  ASSERT_TRUE(s.in.walk_target.allFinite());
  EXPECT_NEAR(s.in.walk_target.norm(), 0.15, 1e-9);
}

// A far target that the hand has reached (its shoulder still beyond distance - hysteresis, an
// arm stretched down to a low target): the walk stops (walk_arrived, no walk target, no steps
// asked) and the heading it was faced with is held; a nearer reached target asks nothing.
TEST(GaitDriver, AReachedFarTargetStopsTheWalkAndHoldsItsHeading) {
  GaitDriverConfig config;
  config.gait.adaptive = true;
  config.turning.enabled = true;
  Standing s(config);
  const Eigen::Vector3d shoulder = s.data.com() + Eigen::Vector3d(0.0, -0.2, 0.5);
  WalkRequest r = request_at(2.0);
  r.reach_origin = shoulder;
  r.target = shoulder + Eigen::Vector3d(0.5, 0.3, -0.4);  // 0.58 m from the shoulder: faced
  r.point = r.target + Eigen::Vector3d(0.2, 0.0, 0.0);
  s.update(0.0, r);
  ASSERT_TRUE(s.gait->heading_target().active);
  r.target = shoulder + Eigen::Vector3d(0.33, 0.3, -0.4);  // 0.45 m: still faced (hysteresis)
  r.point = r.target + Eigen::Vector3d(0.2, 0.0, 0.0);
  s.update(0.5 * kDt, r);
  ASSERT_TRUE(s.gait->heading_target().active) << "0.45 m is beyond the 0.4 m faced";
  ASSERT_TRUE(s.in.walk_target.allFinite());
  EXPECT_FALSE(s.in.walk_arrived);
  const double faced = s.gait->heading_target().yaw;
  EXPECT_GT(faced, 0.1) << "the target is to the left";
  r.point = r.target + Eigen::Vector3d(0.01, 0.0, 0.0);  // on it
  s.update(kDt, r);
  EXPECT_TRUE(s.in.walk_arrived);
  EXPECT_FALSE(s.in.walk_target.allFinite());
  EXPECT_FALSE(s.gait->walk_demand());
  ASSERT_TRUE(s.gait->heading_target().active);
  EXPECT_EQ(s.gait->heading_target().yaw, faced);
  // Off it by more than twice `reached`: no longer there, and 0.45 m is not beyond the 0.5 m at
  // which a target not faced is turned to (the hand reached it from here) ...
  r.point = r.target + Eigen::Vector3d(0.05, 0.0, 0.0);
  s.update(2 * kDt, r);
  EXPECT_FALSE(s.in.walk_arrived);
  EXPECT_FALSE(s.in.walk_target.allFinite());
  // ... but 0.58 m is, and is walked to again.
  r.target = shoulder + Eigen::Vector3d(0.5, 0.3, -0.4);
  s.update(2.5 * kDt, r);
  EXPECT_TRUE(s.in.walk_target.allFinite());
  // Reached within distance - hysteresis of the shoulder: nothing to stop.
  r.target = shoulder + Eigen::Vector3d(0.3, 0.0, -0.4);
  r.point = r.target;
  s.update(3 * kDt, r);
  EXPECT_FALSE(s.in.walk_arrived);
}

TEST(SitePosition, RequestsStepsFromTheTopOfItsChain) {
  const robot::Model& model = hrp2();
  robot::Data data(model);
  data.update(model.keyframe("half_sitting"), Eigen::VectorXd::Zero(model.nv()));
  const walk::Preview preview(walk::PreviewConfig{}, walk::GaitTimeline(walk::GaitConfig{}));
  const VariableLayout layout = VariableLayout::make(model.nv(), preview.num_variables());
  TaskContext context{&model, &data, &layout, &preview};
  const TaskType& type = TaskRegistry::global().at("site_position");
  TickInputs in;
  in.robot = &data;
  in.t = 1.0;
  const auto idle = type.make(type.complete({{"site", "right_hand"}}), context);
  EXPECT_FALSE(idle->walk_request(in).active) << "no target";
  const auto task =
      type.make(type.complete({{"site", "right_hand"}, {"target", {1.0, -0.3, 0.8}}}), context);
  const WalkRequest r = task->walk_request(in);
  EXPECT_TRUE(r.active);
  EXPECT_EQ(r.target, Eigen::Vector3d(1.0, -0.3, 0.8));
  EXPECT_EQ(r.point, data.frame(robot::Site::kRightHand).p_world);
  // The chain's top is the shoulder: above the hand, no further than the chain is long.
  EXPECT_GT(r.reach_origin.z(), r.point.z());
  EXPECT_GT(r.reach_length, 0.3);
  EXPECT_LE((r.point - r.reach_origin).norm(), r.reach_length);
  // Tasks that do not reach ask for nothing.
  const TaskType& posture = TaskRegistry::global().at("posture");
  EXPECT_FALSE(posture.make(posture.complete({}), context)->walk_request(in).active);
}

}  // namespace
}  // namespace poise::wbc
