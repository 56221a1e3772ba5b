// Tests of the task types, built through the registry as the controller builds them: each row
// evaluated at an independently derived state (finite differences of the robot's velocities,
// MuJoCo's inverse dynamics, wrenches applied with mj_applyFT). The tasks on the point-mass
// preview's variables are tested in test_preview_tasks.cpp.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Dense>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>

#include "poise/robot/data.hpp"
#include "poise/wbc/controller.hpp"
#include "poise/wbc/layout.hpp"
#include "poise/wbc/registry.hpp"
#include "poise/wbc/task.hpp"
#include "task_bench.hpp"

namespace poise::wbc {
namespace {

using namespace task_bench;

TEST(Layout, BlocksAreContiguousAndNamed) {
  const VariableLayout l = VariableLayout::make(36, 38);
  EXPECT_EQ(l.qdd.offset, 0);
  EXPECT_EQ(l.left.lambda.offset, l.qdd.end());
  EXPECT_EQ(l.left.mu.offset, l.left.lambda.end());
  EXPECT_EQ(l.right.lambda.offset, l.left.mu.end());
  EXPECT_EQ(l.right.mu.offset, l.right.lambda.end());
  EXPECT_EQ(l.preview.offset, l.right.mu.end());
  for (const FootVariables* f : {&l.left, &l.right}) {
    EXPECT_EQ(f->all.offset, f->lambda.offset);
    EXPECT_EQ(f->all.end(), f->mu.end());
    EXPECT_EQ(f->all.size, kContactVariablesPerFoot);
  }
  EXPECT_EQ(l.num_variables, 36 + 2 * kContactVariablesPerFoot + 38);
  EXPECT_EQ(&l.lambda(walk::Foot::kRight), &l.right.lambda);
  EXPECT_THROW(VariableLayout::make(6, 38), std::invalid_argument);
  EXPECT_THROW(VariableLayout::make(36, 0), std::invalid_argument);
}

TEST(ContactBounds, FootInTheAirIsFixedToZero) {
  Bench b(generic_state(1));
  b.in.contacts = robot::SoleContacts{true, false};
  const auto unit = b.make("contact_bounds");
  const int n = unit->rows(b.layout, b.preview);
  Eigen::VectorXi index(n);
  Eigen::VectorXd lower(n), upper(n);
  unit->fill_bounds(b.in, BoundRows{index, lower, upper});
  for (int r = 0; r < n; ++r) {
    const int j = index[r];
    const bool right = j >= b.layout.right.lambda.offset;
    const bool is_lambda = (j >= b.layout.left.lambda.offset && j < b.layout.left.lambda.end()) ||
                           (j >= b.layout.right.lambda.offset && j < b.layout.right.lambda.end());
    if (right) {
      EXPECT_EQ(lower[r], 0.0);
      EXPECT_EQ(upper[r], 0.0);
    } else if (is_lambda) {
      EXPECT_EQ(lower[r], 0.0);
      EXPECT_EQ(upper[r], hls::kInfinity);
    } else {
      EXPECT_EQ(lower[r], -hls::kInfinity);
    }
  }
  // Every contact variable appears exactly once.
  std::vector<int> seen(b.layout.num_variables, 0);
  for (int r = 0; r < n; ++r)
    ++seen[index[r]];
  for (int j = b.layout.left.all.offset; j < b.layout.right.all.end(); ++j)
    EXPECT_EQ(seen[j], 1);
}

TEST(JointLimits, UpperBoundReachesTheLimitAfterT) {
  const State s = generic_state(2);
  Bench b(s);
  const double T = 0.07;
  const auto unit = b.make("joint_limits", {{"horizon", T}});
  const int n = unit->rows(b.layout, b.preview);
  Eigen::VectorXi index(n);
  Eigen::VectorXd lower(n), upper(n);
  unit->fill_bounds(b.in, BoundRows{index, lower, upper});
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(index[i], 6 + i);
    // Eq. 9 evaluated at the bound itself lands exactly on the limit.
    EXPECT_NEAR(s.q[7 + i] + T * s.v[6 + i] + 0.5 * T * T * upper[i], hrp2().q_max()[i], 1e-9);
    EXPECT_NEAR(s.q[7 + i] + T * s.v[6 + i] + 0.5 * T * T * lower[i], hrp2().q_min()[i], 1e-9);
  }
}

TEST(ContactsHeld, RowsEqualTheSoleAccelerationByFiniteDifferences) {
  const State s = generic_state(3);
  Bench b(s);
  b.in.contacts = robot::SoleContacts{true, true};
  const auto f = b.fill(b.make("contacts_held"));
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 4, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  // Row value minus its target = J q̈ + J̇q̇: the sole's acceleration; zero iff the sole stays still.
  const Eigen::VectorXd residual = f.A * x - f.lower;
  const Eigen::VectorXd left = fd_acceleration(
      s, qdd, [](const robot::Data& d) { return d.frame(robot::Site::kLeftSole).velocity; });
  const Eigen::VectorXd right = fd_acceleration(
      s, qdd, [](const robot::Data& d) { return d.frame(robot::Site::kRightSole).velocity; });
  EXPECT_LT((residual.head(6) - left).norm(), 1e-4 * (1 + left.norm()));
  EXPECT_LT((residual.tail(6) - right).norm(), 1e-4 * (1 + right.norm()));
}

// Row value minus its target = L̇ + kd L, with L̇ from finite differences of robot::Data's
// angular momentum along q(t) = q ⊕ (t v + t²/2 q̈): zero iff the momentum decays at the rate kd.
TEST(AngularMomentum, RowsEqualTheMomentumRatePlusItsDecay) {
  const State s = generic_state(31);
  Bench b(s);
  const double kd = 3.0;
  const auto f = b.fill(b.make("angular_momentum", {{"kd", kd}}));
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 32, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd residual = f.A * x - f.lower;
  const Eigen::VectorXd rate = fd_acceleration(
      s, qdd, [](const robot::Data& d) { return Eigen::VectorXd(d.angular_momentum()); });
  const Eigen::VectorXd expected = rate + kd * b.data.angular_momentum();
  ASSERT_GT(b.data.angular_momentum().norm(), 0.1);  // the state moves: kd L matters
  EXPECT_LT((residual - expected).norm(), 1e-4 * (1 + expected.norm()))
      << residual.transpose() << " vs " << expected.transpose();
  EXPECT_EQ(f.lower, f.upper);
}

// recovery_scale: while the step timer finds no capturable plan (capture_margin < 0) the rows
// are scaled by it (0: inert, the momentum free); while a plan is capturable, or without a timer
// (+inf), they are the task's rows whatever the scale.
TEST(AngularMomentum, RecoveryScaleActsOnlyWhileNoPlanIsCapturable) {
  const State s = generic_state(31);
  Bench b(s);
  const auto plain = b.fill(b.make("angular_momentum"));
  ASSERT_GT(plain.A.norm(), 0.0);
  ASSERT_GT(plain.lower.norm(), 0.0);
  for (const double margin : {std::numeric_limits<double>::infinity(), 0.0, 0.02}) {
    b.in.capture_margin = margin;
    for (const double scale : {0.0, 0.5}) {
      const auto f = b.fill(b.make("angular_momentum", {{"recovery_scale", scale}}));
      EXPECT_EQ(f.A, plain.A) << margin << " " << scale;
      EXPECT_EQ(f.lower, plain.lower) << margin << " " << scale;
      EXPECT_EQ(f.upper, plain.upper) << margin << " " << scale;
    }
  }
  b.in.capture_margin = -0.01;
  const auto task_off = b.make("angular_momentum", {{"recovery_scale", 0.0}});
  const auto off = b.fill(task_off);
  EXPECT_EQ(off.A.norm(), 0.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(off.lower[i], -hls::kInfinity);
    EXPECT_EQ(off.upper[i], hls::kInfinity);
  }
  EXPECT_FALSE(task_off->status(b.in).active);
  const auto half = b.fill(b.make("angular_momentum", {{"recovery_scale", 0.5}}));
  EXPECT_LT((half.A - 0.5 * plain.A).norm(), 1e-12 * plain.A.norm());
  EXPECT_LT((half.lower - 0.5 * plain.lower).norm(), 1e-12 * plain.lower.norm());
  EXPECT_EQ(half.lower, half.upper);
  // Scale 1 (the default) is the plain task while recovering too.
  const auto one = b.fill(b.make("angular_momentum"));
  EXPECT_EQ(one.A, plain.A);
  EXPECT_EQ(one.lower, plain.lower);
}

TEST(ContactsHeld, FootInTheAirLeavesItsRowsInert) {
  Bench b(generic_state(5));
  b.in.contacts = robot::SoleContacts{false, true};
  const auto f = b.fill(b.make("contacts_held"));
  EXPECT_EQ(f.A.topRows(6).norm(), 0.0);
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(f.lower[i], -hls::kInfinity);
  EXPECT_GT(f.A.bottomRows(6).norm(), 0.0);
}

TEST(ComHeight, RowIsTheVerticalComAccelerationAgainstThePd) {
  const State s = generic_state(8);
  Bench b(s);
  b.in.com_height_ref = b.data.com().z() + 0.01;
  const auto f = b.fill(b.paper("com_height"));
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 9, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd fd = fd_acceleration(
      s, qdd, [](const robot::Data& d) { return Eigen::VectorXd(d.com_velocity()); });
  const double kp = 30.0, kd = 2 * std::sqrt(kp);  // the paper's table
  const double wanted = kp * 0.01 - kd * b.data.com_velocity().z();
  EXPECT_NEAR((f.A * x)[0] - f.lower[0], fd[2] - wanted, 1e-4 * (1 + std::abs(fd[2])));
}

TEST(SitePosition, SaturatesTheErrorAndMatchesTheHandAcceleration) {
  const State s = generic_state(10);
  Bench b(s);
  const Eigen::Vector3d target =
      b.data.frame(robot::Site::kRightHand).p_world + Eigen::Vector3d(3.0, 0, 0);
  const auto hand = b.paper("hand", {{"target", {target.x(), target.y(), target.z()}}});
  const auto f = b.fill(hand);
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 11, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd fd = fd_acceleration(s, qdd, [](const robot::Data& d) {
    return Eigen::VectorXd(d.frame(robot::Site::kRightHand).velocity.head<3>());
  });
  const double kp = 10.0, max_error = 0.15;  // the paper's table
  const Eigen::Vector3d wanted =
      kp * Eigen::Vector3d(max_error, 0, 0) -
      2 * std::sqrt(kp) * b.data.frame(robot::Site::kRightHand).velocity.head<3>();
  EXPECT_LT(((f.A * x - f.lower) - (fd - wanted)).norm(), 1e-4 * (1 + fd.norm()));
  // Without a target the rows are inert.
  const auto inert = b.fill(b.paper("hand"));
  EXPECT_EQ(inert.A.norm(), 0.0);
  EXPECT_FALSE(b.paper("hand")->status(b.in).active);
}

TEST(SitePosition, AxisMaskKeepsTheChosenRowsOnly) {
  const State s = generic_state(30);
  Bench b(s);
  const Eigen::Vector3d p = b.data.frame(robot::Site::kLeftHand).p_world;
  const auto full = b.make("site_position", {{"site", "left_hand"}, {"target", {1.0, 0.5, 1.2}}});
  const auto xz = b.make(
      "site_position", {{"site", "left_hand"}, {"target", {1.0, 0.5, 1.2}}, {"axes", {"z", "x"}}});
  ASSERT_EQ(xz->rows(b.layout, b.preview), 2);
  const auto a = b.fill(full), m = b.fill(xz);
  // Row 0 of the mask is z, row 1 is x: the full task's rows 2 and 0 (no saturation by default).
  EXPECT_EQ(m.A.row(0), a.A.row(2));
  EXPECT_EQ(m.A.row(1), a.A.row(0));
  EXPECT_DOUBLE_EQ(m.lower[0], a.lower[2]);
  EXPECT_DOUBLE_EQ(m.lower[1], a.lower[0]);
  // The status error is the distance on the chosen axes.
  EXPECT_NEAR(xz->status(b.in).error, std::hypot(1.0 - p.x(), 1.2 - p.z()), 1e-12);
}

TEST(SitePosition, MovingTargetIsTrackedWithFeedForward) {
  // A circle: the rows ask p̈ = kp (p_ref − p) + kd (ṗ_ref − ṗ) + p̈_ref, with the circle's
  // velocity and acceleration by finite differences of its position.
  const State s = generic_state(31);
  Bench b(s);
  b.in.t = 0.7;
  const TaskParams circle = {
      {"circle", {{"center", {0.5, -0.2, 0.9}}, {"radius", 0.2}, {"period", 3.0}}}};
  const auto task = b.make("site_position", {{"target", circle}, {"kp", 4.0}});
  const auto f = b.fill(task);
  const PointReference& ref = *task->reference();
  PointReference::Value now, plus, minus;
  ASSERT_TRUE(ref.at(0.7, now));
  ref.at(0.7 + 1e-4, plus);
  ref.at(0.7 - 1e-4, minus);
  const Eigen::Vector3d v_ref = (plus.p - minus.p) / 2e-4;
  const Eigen::Vector3d a_ref = (plus.p - 2 * now.p + minus.p) / 1e-8;
  EXPECT_NEAR((now.p - Eigen::Vector3d(0.5, -0.2, 0.9)).norm(), 0.2, 1e-12);
  const robot::Frame& hand = b.data.frame(robot::Site::kRightHand);
  const Eigen::Vector3d wanted =
      4.0 * (now.p - hand.p_world) + 4.0 * (v_ref - hand.velocity.head<3>()) + a_ref;
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 32, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd fd = fd_acceleration(s, qdd, [](const robot::Data& d) {
    return Eigen::VectorXd(d.frame(robot::Site::kRightHand).velocity.head<3>());
  });
  EXPECT_LT(((f.A * x - f.lower) - (fd - wanted)).norm(), 1e-3 * (1 + fd.norm()));
}

TEST(SitePosition, IntegralActionWithZoneLimitAndResetOnANewWaypoint) {
  // p̈ = kp sat(e) + kd (ṗ_ref − ṗ) + ki ∫e: against the same task without the integral, the row's
  // value differs by ki ∫e, with ∫e the error summed over the ticks of this waypoint only.
  Bench b(generic_state(35));
  const Eigen::Vector3d e(0.01, -0.005, 0.0);
  const Eigen::Vector3d p = b.data.frame(robot::Site::kRightHand).p_world + e;
  const TaskParams waypoints = {{"waypoints",
                                 {{{"t", 0.0}, {"position", {p.x(), p.y(), p.z()}}},
                                  {{"t", 2.0}, {"position", {p.x(), p.y(), p.z()}}}}}};
  const double ki = 5.0, dt = 0.005;
  const auto plain = b.make("site_position", {{"target", waypoints}});
  auto integral = [&](double limit, double zone) {
    return b.make(
        "site_position",
        {{"target", waypoints}, {"ki", ki}, {"integral_limit", limit}, {"integral_zone", zone}});
  };
  const auto free = integral(1.0, 0.05), clipped = integral(0.004, 0.05),
             outside = integral(1.0, 0.005);
  auto difference = [&](const std::unique_ptr<Task>& task) {
    const auto a = b.fill(task), reference = b.fill(plain);
    return Eigen::Vector3d((a.lower - reference.lower).head<3>());
  };
  for (int k = 0; k <= 200; ++k) {  // t = 0 .. 1 s: 200 intervals of this waypoint
    b.in.t = k * dt;
    for (const auto* task : {&free, &clipped, &outside})
      (*task)->advance(b.in);
  }
  EXPECT_LT((difference(free) - ki * 1.0 * e).norm(), 1e-9);
  EXPECT_LT((difference(clipped) - ki * 0.004 * e.normalized()).norm(), 1e-9) << "clipped";
  EXPECT_EQ(difference(outside).norm(), 0.0) << "error outside the zone: nothing integrated";
  b.in.t = 2.0;  // the next waypoint (same point): the integral starts again
  free->advance(b.in);
  EXPECT_EQ(difference(free).norm(), 0.0);
  b.in.t = 2.0 + dt;
  free->advance(b.in);
  EXPECT_LT((difference(free) - ki * dt * e).norm(), 1e-9);
  free->set_target(p);  // a run-time target: again from zero
  b.in.t = 2.0 + 2 * dt;
  free->advance(b.in);
  EXPECT_EQ(difference(free).norm(), 0.0);
}

TEST(SitePosition, WaypointsStartLateAndReleaseTheArmWhileActive) {
  Bench b(generic_state(33));
  const TaskParams waypoints = {
      {"waypoints",
       {{{"t", 1.0}, {"position", {1, 0, 1}}}, {{"t", 2.0}, {"position", {1, 1, 1}}}}}};
  const auto task = b.make("site_position", {{"target", waypoints}});
  JointMask released = JointMask::Constant(hrp2().num_actuated(), false);
  b.in.t = 0.5;
  task->release_joints(b.in, released);
  EXPECT_FALSE(released.any()) << "no target yet";
  EXPECT_EQ(b.fill(task).A.norm(), 0.0);
  b.in.t = 1.5;
  task->release_joints(b.in, released);
  EXPECT_EQ(task->status(b.in).waypoint, 0);
  b.in.t = 2.0;
  EXPECT_EQ(task->status(b.in).waypoint, 1);
  // The released joints: the right arm (ancestors of the hand site's body, not of the head's),
  // nothing else; the gripper joint is below the site.
  int count = 0;
  for (int i = 0; i < hrp2().num_actuated(); ++i) {
    const std::string name = hrp2().actuated_joint_names()[i];
    const bool right_arm =
        name.find("right") != std::string::npos &&
        (name.find("shoulder") != std::string::npos || name.find("elbow") != std::string::npos ||
         name.find("wrist") != std::string::npos);
    EXPECT_EQ(released[i], right_arm) << name;
    count += released[i] ? 1 : 0;
  }
  EXPECT_EQ(count, 6);
}

TEST(TorsoOrientation, DrivesBackToTheReference) {
  const State s = generic_state(15);
  Bench b(s);
  const auto f = b.fill(b.paper("torso_orientation", {{"reference", {0.0, 0.0, 0.0}}}));
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 16, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd fd = fd_acceleration(s, qdd, [](const robot::Data& d) {
    return Eigen::VectorXd(d.frame(robot::Site::kTorso).velocity.tail<3>());
  });
  const robot::Frame& torso = b.data.frame(robot::Site::kTorso);
  const double kp = 30.0, kd = 2 * std::sqrt(kp);  // the paper's table
  const Eigen::Vector3d wanted =
      kp * orientation_error(Eigen::Matrix3d::Identity(), torso.R_world) -
      kd * torso.velocity.tail<3>();
  EXPECT_LT(((f.A * x - f.lower) - (fd - wanted)).norm(), 1e-4 * (1 + fd.norm()));
  // The error rotates the current orientation onto the target.
  const Eigen::Vector3d e = orientation_error(Eigen::Matrix3d::Identity(), torso.R_world);
  const Eigen::Matrix3d R_back =
      Eigen::AngleAxisd(e.norm(), e.normalized()).toRotationMatrix() * torso.R_world;
  EXPECT_LT((R_back - Eigen::Matrix3d::Identity()).norm(), 1e-9);
}

// Generalised force of a wrench on a sole, computed by MuJoCo (independent of contact_map).
Eigen::VectorXd applied_wrench(const robot::Data& data, robot::Site sole, const Eigen::Vector3d& f,
                               const Eigen::Vector3d& m) {
  const robot::Model& model = data.model();
  Eigen::VectorXd out = Eigen::VectorXd::Zero(model.nv());
  Eigen::Vector3d force = f, torque = m, point = data.frame(sole).p_world;
  mj_applyFT(model.mj(), const_cast<mjData*>(data.mj()), force.data(), torque.data(), point.data(),
             model.mj()->site_bodyid[model.site_id(sole)], out.data());
  return out;
}

TEST(DynamicsAndTorques, AgreeWithMujocoInverseDynamics) {
  const robot::Model& model = hrp2();
  const State s = generic_state(17, 1.0);  // lifted: mj_inverse sees no floor contact
  Bench b(s);
  Eigen::VectorXd x = random_vector(b.layout.num_variables, 18, 1.0);
  x.head(model.nv()) = random_vector(model.nv(), 19, 3.0);
  Eigen::VectorXd qfrc_contact = Eigen::VectorXd::Zero(model.nv());
  for (walk::Foot foot : {walk::Foot::kLeft, walk::Foot::kRight}) {
    const robot::Site site =
        foot == walk::Foot::kLeft ? robot::Site::kLeftSole : robot::Site::kRightSole;
    x.segment(b.layout.lambda(foot).offset, kGeneratorsPerFoot) =
        random_vector(kGeneratorsPerFoot, foot == walk::Foot::kLeft ? 20 : 21, 200.0).cwiseAbs();
    const Eigen::Vector4d lambda = x.segment<4>(b.layout.lambda(foot).offset);
    const Eigen::Vector3d mu = x.segment<3>(b.layout.mu(foot).offset);
    const Eigen::Matrix3d& R = b.data.frame(site).R_world;
    qfrc_contact += applied_wrench(b.data, site, R * (b.in.contact.G * lambda), R * mu);
  }
  mjData* d = mj_makeData(model.mj());
  Eigen::Map<Eigen::VectorXd>(d->qpos, model.nq()) = s.q;
  Eigen::Map<Eigen::VectorXd>(d->qvel, model.nv()) = s.v;
  Eigen::Map<Eigen::VectorXd>(d->qacc, model.nv()) = x.head(model.nv());
  mj_inverse(model.mj(), d);
  const Eigen::VectorXd inverse = Eigen::Map<Eigen::VectorXd>(d->qfrc_inverse, model.nv());
  mj_deleteData(d);
  // Eq. 2: the floating-base rows' residual is the unbalanced base wrench.
  const auto dyn = b.fill(b.make("dynamics"));
  const Eigen::VectorXd base_residual = dyn.A * x - dyn.lower;
  const Eigen::VectorXd base_expected = inverse.head(6) - qfrc_contact.head(6);
  EXPECT_LT((base_residual - base_expected).norm(), 1e-8 * (1 + base_expected.norm()));
  // Torque rows: A x = τ − h₁ with τ = M₁q̈ + h₁ − J₁ᵀ f.
  const auto tq = b.fill(b.make("torque_limits"));
  const Eigen::VectorXd tau = tq.A * x + b.data.h().tail(model.num_actuated());
  const Eigen::VectorXd tau_expected =
      inverse.tail(model.num_actuated()) - qfrc_contact.tail(model.num_actuated());
  EXPECT_LT((tau - tau_expected).norm(), 1e-8 * (1 + tau_expected.norm()));
  // And the bounds are |τ| ≤ τ_max.
  EXPECT_NEAR(tq.upper[0] - tq.lower[0], 2 * model.tau_max()[0], 1e-9);
}

TEST(CopInSole, AcceptsInsideAndRejectsOutside) {
  Bench b(generic_state(22));
  b.in.contacts = robot::SoleContacts{true, false};
  const auto f = b.fill(b.make("cop_in_sole"));
  const auto tf = b.fill(b.make("torsional_friction"));
  const Eigen::Vector2d half = b.in.contact.cop_half_size;
  auto wrench_x = [&](const Eigen::Vector2d& cop, double mz) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
    x.segment<4>(b.layout.left.lambda.offset).setConstant(100.0);
    const double fz = (b.in.contact.G * Eigen::Vector4d::Constant(100.0)).z();
    // Moment about the sole origin of a vertical force at the CoP: (y f_z, −x f_z, m_z).
    x.segment<3>(b.layout.left.mu.offset) = Eigen::Vector3d(cop.y() * fz, -cop.x() * fz, mz);
    return x;
  };
  auto satisfied = [](const Bench::Filled& rows, const Eigen::VectorXd& x) {
    const Eigen::VectorXd v = rows.A * x;
    return ((v - rows.lower).array() >= -1e-9).all() && ((rows.upper - v).array() >= -1e-9).all();
  };
  EXPECT_TRUE(satisfied(f, wrench_x(0.9 * half, 0.0)));
  EXPECT_TRUE(satisfied(f, wrench_x(-0.9 * half, 0.0)));
  EXPECT_FALSE(satisfied(f, wrench_x(Eigen::Vector2d(1.1 * half.x(), 0), 0.0)));
  EXPECT_FALSE(satisfied(f, wrench_x(Eigen::Vector2d(0, -1.1 * half.y()), 0.0)));
  const double fz = (b.in.contact.G * Eigen::Vector4d::Constant(100.0)).z();
  const double gamma = b.in.contact.torsional_friction;
  EXPECT_TRUE(satisfied(tf, wrench_x(Eigen::Vector2d::Zero(), 0.9 * gamma * fz)));
  EXPECT_FALSE(satisfied(tf, wrench_x(Eigen::Vector2d::Zero(), -1.1 * gamma * fz)));
  // The right foot is in the air: its rows are inert.
  EXPECT_EQ(f.A.bottomRows(4).norm(), 0.0);
}

// The rectangular sole's torsion bounds against wrenches the sole can hold (point forces inside
// the pyramid at its four corners: every one must pass) and torsions it cannot (beyond the
// closed form at the centre, any torsion at a corner).
TEST(SurfaceTorsion, AcceptsHeldWrenchesAndRejectsPivotingOnes) {
  Bench b(generic_state(25));
  b.in.contacts = robot::SoleContacts{true, false};
  const auto f = b.fill(b.make("surface_torsion"));
  const auto tf = b.fill(b.make("torsional_friction"));
  const ContactGeometry& g = b.in.contact;
  const double mu = 0.7, X = g.cop_half_size.x(), Y = g.cop_half_size.y();
  auto satisfied = [](const Bench::Filled& rows, const Eigen::VectorXd& x) {
    const Eigen::VectorXd v = rows.A * x;
    return ((v - rows.lower).array() >= -1e-9).all() && ((rows.upper - v).array() >= -1e-9).all();
  };
  // λ, μ of the left foot from corner forces G λ_c: λ = Σ λ_c, μ = Σ r_c × G λ_c (+ extra m_z).
  auto wrench_x = [&](const std::array<Eigen::Vector4d, 4>& lambdas, double extra_mz) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
    Eigen::Vector3d moment(0.0, 0.0, extra_mz);
    const double corners[4][2] = {{X, Y}, {X, -Y}, {-X, Y}, {-X, -Y}};
    for (int c = 0; c < 4; ++c) {
      x.segment<4>(b.layout.left.lambda.offset) += lambdas[c];
      moment += Eigen::Vector3d(corners[c][0], corners[c][1], 0.0).cross(g.G * lambdas[c]);
    }
    x.segment<3>(b.layout.left.mu.offset) = moment;
    return x;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  for (int k = 0; k < 200; ++k) {
    std::array<Eigen::Vector4d, 4> l;
    for (auto& v : l)
      v << u(rng), u(rng), u(rng), u(rng);
    EXPECT_TRUE(satisfied(f, wrench_x(l, 0.0))) << k;
  }
  // A vertical force at the centre: torsion up to μ (X + Y) f_z.
  const Eigen::Vector4d up = Eigen::Vector4d::Constant(25.0);
  const double fz = 4 * (g.G * up).z();
  const std::array<Eigen::Vector4d, 4> centre = {up, up, up, up};
  EXPECT_TRUE(satisfied(f, wrench_x(centre, 0.95 * mu * (X + Y) * fz)));
  EXPECT_FALSE(satisfied(f, wrench_x(centre, -1.05 * mu * (X + Y) * fz)));
  // All of it on one corner: no torsion, although eq. 6 allows γ f_z there.
  const std::array<Eigen::Vector4d, 4> corner = {4 * up, Eigen::Vector4d::Zero(),
                                                 Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero()};
  EXPECT_TRUE(satisfied(f, wrench_x(corner, 0.0)));
  const double torsion = 0.5 * g.torsional_friction * fz;
  EXPECT_FALSE(satisfied(f, wrench_x(corner, torsion)));
  EXPECT_FALSE(satisfied(f, wrench_x(corner, -torsion)));
  EXPECT_TRUE(satisfied(tf, wrench_x(corner, torsion)));
  // The right foot is in the air: its rows are inert.
  EXPECT_EQ(f.A.bottomRows(8).norm(), 0.0);
}

TEST(Pyramid, EdgesAreUnitAndInsideTheFrictionCone) {
  const ContactGeometry g = ContactGeometry::make(0.7, 0.03, Eigen::Vector2d(0.1, 0.05));
  for (int i = 0; i < kGeneratorsPerFoot; ++i) {
    EXPECT_NEAR(g.G.col(i).norm(), 1.0, 1e-12);
    EXPECT_LE(g.G.col(i).head<2>().norm(), 0.7 * g.G(2, i) + 1e-12);
  }
  EXPECT_THROW(ContactGeometry::make(-0.1, 0.03, Eigen::Vector2d(0.1, 0.05)),
               std::invalid_argument);
}

// contact_forces: one unit row per contact variable of a support foot (target 0: small forces
// and moments), inert rows for a foot in the air.
TEST(ContactForces, UnitRowsOnTheSupportFeetsContactVariables) {
  Bench b(generic_state(28));
  b.in.contacts = robot::SoleContacts{true, false};
  const auto f = b.fill(b.make("contact_forces"));
  ASSERT_EQ(f.A.rows(), 2 * kContactVariablesPerFoot);
  for (int i = 0; i < kContactVariablesPerFoot; ++i) {
    Eigen::RowVectorXd unit = Eigen::RowVectorXd::Zero(b.layout.num_variables);
    unit[b.layout.left.all.offset + i] = 1.0;
    EXPECT_EQ(f.A.row(i), unit) << i;
    EXPECT_EQ(f.lower[i], 0.0);
    EXPECT_EQ(f.upper[i], 0.0);
    const int r = kContactVariablesPerFoot + i;  // the right foot, in the air
    EXPECT_EQ(f.A.row(r).norm(), 0.0) << r;
    EXPECT_EQ(f.lower[r], -hls::kInfinity);
  }
}

// Angular acceleration of a site by finite differences, as for the positions.
Eigen::VectorXd fd_angular(const State& s, const Eigen::VectorXd& qdd, robot::Site site) {
  return fd_acceleration(s, qdd, [site](const robot::Data& d) {
    return Eigen::VectorXd(d.frame(site).velocity.tail<3>());
  });
}

double yaw_of(const Eigen::Matrix3d& R) {
  return std::atan2(R(1, 0), R(0, 0));
}

TEST(SiteOrientation, RollPitchMaskIgnoresTheHeading) {
  const State s = generic_state(40);
  Bench b(s);
  const robot::Frame& head = b.data.frame(robot::Site::kHead);
  // Reference: level, facing 90° away from the head; with [roll, pitch] only the tilt counts.
  const auto level = b.make("site_orientation", {{"site", "head"},
                                                 {"reference", {0.0, 0.0, 1.57}},
                                                 {"axes", {"roll", "pitch"}},
                                                 {"kp", 20.0}});
  ASSERT_EQ(level->rows(b.layout, b.preview), 2);
  // The tilt: the angle between the head's z axis and the vertical.
  const double tilt = std::acos(std::clamp(head.R_world(2, 2), -1.0, 1.0));
  EXPECT_NEAR(level->status(b.in).error, tilt, 1e-9);
  // Rows: the angular acceleration along the heading's x and y axes.
  const auto f = b.fill(level);
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 41, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::Vector3d alpha = fd_angular(s, qdd, robot::Site::kHead);
  const Eigen::Matrix3d H =
      Eigen::AngleAxisd(yaw_of(head.R_world), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // The wanted acceleration turns z towards the vertical: e = z_head × z_world scaled to the angle.
  const Eigen::Vector3d z = head.R_world.col(2);
  const Eigen::Vector3d axis = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d wanted = 20.0 * tilt * axis - 2 * std::sqrt(20.0) * head.velocity.tail<3>();
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d b_k = H.col(k);
    EXPECT_NEAR((f.A * x)[k] - f.lower[k], b_k.dot(alpha) - b_k.dot(wanted),
                1e-4 * (1 + alpha.norm()))
        << k;
  }
}

// `site: root`: the root body's frame (the free joint's), its angular acceleration against finite
// differences of its world angular velocity, the PD towards a fixed orientation.
TEST(SiteOrientation, TheRootBodyIsTheFreeJointsFrame) {
  const State s = generic_state(44);
  Bench b(s);
  const int root = hrp2().root_body_id();
  auto R_root = [root](const robot::Data& d) {
    return Eigen::Matrix3d(
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d.mj()->xmat + 9 * root));
  };
  auto omega_world = [&](const robot::Data& d) {
    return Eigen::VectorXd(R_root(d) * d.v().segment<3>(3));
  };
  const Eigen::Vector3d rpy(0.1, -0.2, 0.3);
  const auto task =
      b.make("site_orientation",
             {{"site", "root"}, {"reference", {rpy.x(), rpy.y(), rpy.z()}}, {"kp", 20.0}});
  ASSERT_EQ(task->rows(b.layout, b.preview), 3);
  const Eigen::Matrix3d R_ref = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  const Eigen::Vector3d error = orientation_error(R_ref, R_root(b.data));
  ASSERT_GT(error.norm(), 0.05);
  EXPECT_NEAR(task->status(b.in).error, error.norm(), 1e-9);
  const auto f = b.fill(task);
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 45, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd alpha = fd_acceleration(s, qdd, omega_world);
  const Eigen::Vector3d wanted =
      20.0 * error - 2 * std::sqrt(20.0) * Eigen::Vector3d(omega_world(b.data));
  EXPECT_LT(((f.A * x - f.lower).head<3>() - (alpha - wanted)).norm(), 1e-4 * (1 + alpha.norm()));
  // Only the free joint's angular dofs move it.
  EXPECT_EQ(f.A.leftCols(3).norm(), 0.0);
  EXPECT_EQ(f.A.middleCols(6, b.layout.num_variables - 6).norm(), 0.0);
}

// `tolerance`: the stiffness acts on the error beyond the band only (along the error), the
// damping always.
TEST(SiteOrientation, ToleranceIsADeadBandOfTheStiffness) {
  const State s = generic_state(46);
  Bench b(s);
  const robot::Frame& torso = b.data.frame(robot::Site::kTorso);
  const Eigen::Vector3d rpy(0.2, -0.1, 0.4);
  const Eigen::Matrix3d R_ref = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  const Eigen::Vector3d error = orientation_error(R_ref, torso.R_world);
  ASSERT_GT(error.norm(), 0.05);
  const Eigen::Vector3d damping = -2 * std::sqrt(20.0) * torso.velocity.tail<3>();
  auto wanted_of = [&](double tolerance) {
    const auto task = b.make("site_orientation", {{"site", "torso"},
                                                  {"reference", {rpy.x(), rpy.y(), rpy.z()}},
                                                  {"kp", 20.0},
                                                  {"tolerance", tolerance}});
    const auto f = b.fill(task);
    // Rows: ω̇ + J̇ω = wanted, so at q̈ = 0 the right-hand side is wanted − J̇ω.
    return Eigen::Vector3d(f.lower.head<3>() + torso.Jdot_v.tail<3>());
  };
  EXPECT_LT((wanted_of(0.0) - (20.0 * error + damping)).norm(), 1e-9);
  EXPECT_LT((wanted_of(0.5 * error.norm()) - (10.0 * error + damping)).norm(), 1e-9);
  EXPECT_LT((wanted_of(2.0 * error.norm()) - damping).norm(), 1e-9);
  EXPECT_THROW(b.make("site_orientation", {{"look_at", {1, 0, 1}}, {"tolerance", 0.1}}), TaskError);
}

TEST(SiteOrientation, LookAtTurnsTheAxisTowardsThePoint) {
  const State s = generic_state(42);
  Bench b(s);
  const robot::Frame& head = b.data.frame(robot::Site::kHead);
  const Eigen::Vector3d point(2.0, 0.7, 1.1);
  const auto gaze = b.make("site_orientation",
                           {{"site", "head"}, {"look_at", {point.x(), point.y(), point.z()}}});
  ASSERT_EQ(gaze->rows(b.layout, b.preview), 2);
  const Eigen::Vector3d a = head.R_world.col(0);
  const Eigen::Vector3d d = (point - head.p_world).normalized();
  EXPECT_NEAR(gaze->status(b.in).error, std::acos(a.dot(d)), 1e-9);
  // Both rows are angular accelerations across the axis (rotations about it are free).
  const auto f = b.fill(gaze);
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d row_axis = head.J.bottomRows<3>().transpose().colPivHouseholderQr().solve(
        f.A.row(k).head(hrp2().nv()).transpose());
    EXPECT_LT(std::abs(row_axis.normalized().dot(a)), 1e-6) << k;
  }
  // Already looking at the point and still: nothing to correct.
  const auto exact =
      b.make("site_orientation", {{"site", "head"},
                                  {"look_at",
                                   {head.p_world.x() + 3 * a.x(), head.p_world.y() + 3 * a.y(),
                                    head.p_world.z() + 3 * a.z()}}});
  EXPECT_NEAR(exact->status(b.in).error, 0.0, 1e-7);
  // Errors: look_at with a reference, or with an axis mask.
  EXPECT_THROW(b.make("site_orientation", {{"look_at", {1, 0, 1}}, {"reference", "initial"}}),
               TaskError);
  EXPECT_THROW(b.make("site_orientation", {{"look_at", {1, 0, 1}}, {"axes", {"roll"}}}), TaskError);
}

// recovery_scale: the rows scaled by it only while no plan is capturable (0: inert).
TEST(SiteOrientation, RecoveryScaleActsOnlyWhileNoPlanIsCapturable) {
  Bench b(generic_state(44));
  const TaskParams torso = {{"site", "torso"}, {"reference", {0.0, 0.1, 0.0}}, {"kp", 30.0}};
  auto with_scale = [&](double scale) {
    TaskParams p = torso;
    p["recovery_scale"] = scale;
    return b.make("site_orientation", p);
  };
  const auto plain = b.fill(b.make("site_orientation", torso));
  ASSERT_EQ(plain.A.rows(), 3);
  ASSERT_GT(plain.A.norm(), 0.0);
  ASSERT_GT(plain.lower.norm(), 0.0);
  for (const double margin : {std::numeric_limits<double>::infinity(), 0.0}) {
    b.in.capture_margin = margin;
    const auto f = b.fill(with_scale(0.0));
    EXPECT_EQ(f.A, plain.A) << margin;
    EXPECT_EQ(f.lower, plain.lower) << margin;
    EXPECT_EQ(f.upper, plain.upper) << margin;
  }
  b.in.capture_margin = -0.02;
  const auto off = b.fill(with_scale(0.0));
  EXPECT_EQ(off.A.norm(), 0.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(off.lower[i], -hls::kInfinity);
    EXPECT_EQ(off.upper[i], hls::kInfinity);
  }
  const auto half = b.fill(with_scale(0.5));
  EXPECT_LT((half.A - 0.5 * plain.A).norm(), 1e-12 * plain.A.norm());
  EXPECT_LT((half.lower - 0.5 * plain.lower).norm(), 1e-12 * plain.lower.norm());
  EXPECT_EQ(half.lower, half.upper);
  const auto one = b.fill(b.make("site_orientation", torso));
  EXPECT_EQ(one.A, plain.A);
  EXPECT_EQ(one.lower, plain.lower);
}

TEST(SiteInHalfspace, RowIsTheNormalAccelerationWithTheDamperBound) {
  const State s = generic_state(43);
  Bench b(s);
  const robot::Frame& hand = b.data.frame(robot::Site::kRightHand);
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, 0.0, 1.0).normalized();
  const Eigen::Vector3d p0 = hand.p_world - 0.05 * n;  // 5 cm above the plane
  const auto task = b.make("site_in_halfspace", {{"normal", {0.3, 0.0, 1.0}},
                                                 {"point", {p0.x(), p0.y(), p0.z()}},
                                                 {"min_distance", 0.01},
                                                 {"approach_time", 0.1},
                                                 {"response_time", 0.02}});
  const auto f = b.fill(task);
  ASSERT_TRUE(std::isfinite(f.lower[0]));
  EXPECT_EQ(f.upper[0], hls::kInfinity);
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 44, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd acc = fd_acceleration(s, qdd, [](const robot::Data& d) {
    return Eigen::VectorXd(d.frame(robot::Site::kRightHand).velocity.head<3>());
  });
  const double d_dot = n.dot(hand.velocity.head<3>());
  const double bound = ((-(0.05 - 0.01) / 0.1) - d_dot) / 0.02;  // d̈ >= bound
  // (A x − lower) = d̈ − bound, whatever q̈.
  EXPECT_NEAR((f.A * x)[0] - f.lower[0], n.dot(acc) - bound, 1e-4 * (1 + acc.norm()));
  EXPECT_EQ(task->status(b.in).violation, 0.0);
  const auto inside = b.make("site_in_halfspace", {{"point", {0, 0, hand.p_world.z() + 0.02}}});
  EXPECT_NEAR(inside->status(b.in).violation, 0.02, 1e-12);
  EXPECT_THROW(b.make("site_in_halfspace", {{"normal", {0, 0, 0}}}), TaskError);
}

TEST(SiteInBox, TwoSidedRowsOnEachAxis) {
  const State s = generic_state(45);
  Bench b(s);
  const Eigen::Vector3d p = b.data.frame(robot::Site::kRightHand).p_world;
  const Eigen::Vector3d v = b.data.frame(robot::Site::kRightHand).velocity.head<3>();
  const Eigen::Vector3d lo = p - Eigen::Vector3d(0.1, 0.2, 0.3),
                        hi = p + Eigen::Vector3d(0.3, 0.2, 0.1);
  const auto box = b.make("site_in_box", {{"lower", {lo.x(), lo.y(), lo.z()}},
                                          {"upper", {hi.x(), hi.y(), hi.z()}},
                                          {"approach_time", 0.5},
                                          {"response_time", 0.05}});
  const auto f = b.fill(box);
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 46, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd acc = fd_acceleration(s, qdd, [](const robot::Data& d) {
    return Eigen::VectorXd(d.frame(robot::Site::kRightHand).velocity.head<3>());
  });
  for (int a = 0; a < 3; ++a) {
    const double lower = (-(p[a] - lo[a]) / 0.5 - v[a]) / 0.05;
    const double upper = -((-(hi[a] - p[a]) / 0.5 + v[a]) / 0.05);
    EXPECT_NEAR((f.A * x)[a] - f.lower[a], acc[a] - lower, 1e-4 * (1 + acc.norm())) << a;
    EXPECT_NEAR((f.A * x)[a] - f.upper[a], acc[a] - upper, 1e-4 * (1 + acc.norm())) << a;
  }
  EXPECT_EQ(box->status(b.in).violation, 0.0);
  EXPECT_THROW(b.make("site_in_box", {{"lower", {0, 0, 1}}, {"upper", {1, 1, 0.5}}}), TaskError);
}

TEST(SiteDistance, RowIsTheDistanceAccelerationByFiniteDifferences) {
  const State s = generic_state(47);
  Bench b(s);
  const auto task =
      b.make("site_distance", {{"site", "right_hand"}, {"other", "torso"}, {"min_distance", 0.1}});
  const auto f = b.fill(task);
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 48, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  // d̈ by finite differences of ḋ = n·ṙ along the trajectory.
  const Eigen::VectorXd d_ddot = fd_acceleration(s, qdd, [](const robot::Data& d) {
    const Eigen::Vector3d r =
        d.frame(robot::Site::kRightHand).p_world - d.frame(robot::Site::kTorso).p_world;
    const Eigen::Vector3d r_dot = d.frame(robot::Site::kRightHand).velocity.head<3>() -
                                  d.frame(robot::Site::kTorso).velocity.head<3>();
    return Eigen::VectorXd::Constant(1, r.normalized().dot(r_dot));
  });
  const robot::Frame& h = b.data.frame(robot::Site::kRightHand);
  const robot::Frame& t = b.data.frame(robot::Site::kTorso);
  const double d = (h.p_world - t.p_world).norm();
  const double d_dot =
      (h.p_world - t.p_world).normalized().dot(h.velocity.head<3>() - t.velocity.head<3>());
  const double bound = (-(d - 0.1) / 0.2 - d_dot) / 0.02;  // the default damper times
  EXPECT_NEAR((f.A * x)[0] - f.lower[0], d_ddot[0] - bound, 1e-4 * (1 + std::abs(d_ddot[0])));
  const auto far = b.make("site_distance", {{"min_distance", d + 0.05}});
  EXPECT_NEAR(far->status(b.in).violation, 0.05, 1e-12);
  EXPECT_THROW(b.make("site_distance", {{"site", "torso"}, {"other", "torso"}}), TaskError);
}

TEST(Posture, PerJointGainsAndReleasedJoints) {
  const State s = generic_state(49);
  Bench b(s);
  const auto posture = b.make("posture", {{"kp", 10.0},
                                          {"joint_kp", {{"head_yaw", 50.0}}},
                                          {"reference", {{"head_pitch", 0.3}}},
                                          {"released_kd", 3.0}});
  const robot::Model& m = hrp2();
  const int yaw = m.actuated_index("head_yaw"), pitch = m.actuated_index("head_pitch");
  const int knee = m.actuated_index("right_knee"), elbow = m.actuated_index("left_elbow");
  const Eigen::VectorXd key = m.keyframe("half_sitting");
  auto wanted = [&](int i, double kp, double kd, double ref) {
    return kp * (ref - s.q[robot::kBaseCoordinates + i]) - kd * s.v[robot::kBaseDofs + i];
  };
  b.in.released.setConstant(false);
  b.in.released[elbow] = true;
  const auto f = b.fill(posture);
  EXPECT_NEAR(f.lower[yaw], wanted(yaw, 50.0, 2 * std::sqrt(50.0), key[7 + yaw]), 1e-12);
  EXPECT_NEAR(f.lower[pitch], wanted(pitch, 10.0, 2 * std::sqrt(10.0), 0.3), 1e-12);
  EXPECT_NEAR(f.lower[knee], wanted(knee, 0.0, 3.0, 0.0), 1e-12) << "legs free";
  EXPECT_NEAR(f.lower[elbow], wanted(elbow, 0.0, 3.0, 0.0), 1e-12) << "released this tick";
  EXPECT_THROW(b.make("posture", {{"joint_kp", {{"no_joint", 1.0}}}}), TaskError);
  EXPECT_THROW(b.make("posture", {{"keyframe", "no_key"}}), TaskError);
}

TEST(JointTarget, OneJointsAccelerationAgainstItsPd) {
  const State s = generic_state(51);
  Bench b(s);
  const int i = hrp2().actuated_index("head_pitch");
  const auto task = b.make("joint_target", {{"joint", "head_pitch"}, {"angle", 0.4}, {"kp", 9.0}});
  const auto f = b.fill(task);
  ASSERT_EQ(f.A.rows(), 1);
  EXPECT_EQ(f.A.norm(), 1.0);
  EXPECT_EQ(f.A(0, b.layout.qdd.offset + robot::kBaseDofs + i), 1.0);
  EXPECT_NEAR(f.lower[0], 9.0 * (0.4 - s.q[7 + i]) - 6.0 * s.v[6 + i], 1e-12);
  EXPECT_EQ(f.lower[0], f.upper[0]);
  JointMask released = JointMask::Constant(hrp2().num_actuated(), false);
  task->release_joints(b.in, released);
  EXPECT_EQ(released.count(), 1);
  EXPECT_TRUE(released[i]);
  EXPECT_NEAR(task->status(b.in).error, std::abs(0.4 - s.q[7 + i]), 1e-12);
  EXPECT_THROW(b.make("joint_target", {{"joint", "neck"}}), TaskError);
}

TEST(Sites, AnySiteOfTheModelByName) {
  Bench b(generic_state(50));
  try {
    b.make("site_position", {{"site", "right_hnd"}});
    FAIL() << "no error";
  } catch (const TaskError& e) {
    EXPECT_EQ(e.field(), "site");
    EXPECT_NE(e.detail().find("right_hnd"), std::string::npos);
    EXPECT_NE(e.detail().find("right_hand"), std::string::npos) << "lists the model's sites";
  }
}

TEST(Config, RejectsBadValuesNamingTaskAndField) {
  auto error_of = [](const ControllerConfig& c) -> std::pair<std::string, std::string> {
    try {
      c.validate();
    } catch (const TaskError& e) {
      return {e.task(), e.field()};
    }
    return {"", "(no error)"};
  };
  ControllerConfig c;
  c.hierarchy.at("hand").weight = -1.0;
  EXPECT_EQ(error_of(c), std::make_pair(std::string("hand"), std::string("weight")));
  ControllerConfig d;
  d.hierarchy.at("torso_orientation").params["kp"] = std::nan("");
  EXPECT_EQ(error_of(d), std::make_pair(std::string("torso_orientation"), std::string("kp")));
  ControllerConfig e;
  e.hierarchy.at("hand").params["max_eror"] = 0.1;
  EXPECT_EQ(error_of(e), std::make_pair(std::string("hand"), std::string("max_eror")));
  ControllerConfig f;
  f.hierarchy.at("posture").type = "postur";
  EXPECT_EQ(error_of(f), std::make_pair(std::string("posture"), std::string("type")));
  ControllerConfig g;
  g.hierarchy.at("contact_bounds").enabled = false;
  EXPECT_EQ(error_of(g), std::make_pair(std::string("contact_bounds"), std::string("enabled")));
  ControllerConfig h;
  h.hierarchy.at("capturability").level = -2.0;
  EXPECT_EQ(error_of(h), std::make_pair(std::string("capturability"), std::string("level")));
  ControllerConfig i;
  i.hierarchy.at("hand").params["target"] = {{"waypoints", {{{"t", 1.0}, {"position", {1, 0}}}}}};
  EXPECT_EQ(error_of(i),
            std::make_pair(std::string("hand"), std::string("target.waypoints[0].position")));
  ControllerConfig j;
  j.solver.max_iterations = 0;
  EXPECT_THROW(j.validate(), std::invalid_argument);
  EXPECT_THROW(j.hierarchy.add("hand", "site_position"), std::invalid_argument) << "name taken";
  EXPECT_THROW(j.hierarchy.add("x", "no_such_type"), std::invalid_argument);
}

}  // namespace
}  // namespace poise::wbc
