// Unit tests of the constraint/objective units: each row evaluated at an independently derived
// state (finite differences of the robot's velocities, MuJoCo's inverse dynamics, wrenches
// applied with mj_applyFT).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Dense>

#include <random>

#include "poise/robot/data.hpp"
#include "poise/wbc/controller.hpp"
#include "poise/wbc/layout.hpp"
#include "poise/wbc/units.hpp"

namespace poise::wbc {
namespace {

const robot::Model& hrp2() {
  static const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  return model;
}

// q, v = a generic state: half-sitting plus small joint offsets, base velocities, joint rates.
struct State {
  Eigen::VectorXd q, v;
};

State generic_state(unsigned seed, double base_lift = 0.0) {
  const robot::Model& m = hrp2();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  s.q = m.keyframe("half_sitting");
  s.q[2] += base_lift;
  for (int i = 7; i < m.nq(); ++i)
    s.q[i] += 0.1 * u(rng);
  Eigen::Vector4d quat(1.0, 0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
  s.q.segment<4>(3) = quat.normalized();
  s.v = Eigen::VectorXd::Zero(m.nv());
  for (int i = 0; i < m.nv(); ++i)
    s.v[i] = 0.5 * u(rng);
  return s;
}

Eigen::VectorXd random_vector(int n, unsigned seed, double scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i)
    x[i] = u(rng);
  return x;
}

// Everything a unit needs, built the same way the controller does.
struct Bench {
  ControllerConfig config;
  walk::GaitTimeline timeline{config.gait};
  walk::Preview preview{config.preview, timeline};
  VariableLayout layout = VariableLayout::make(hrp2().nv(), preview.num_variables());
  robot::Data data{hrp2()};
  TickInputs in;
  walk::Footholds feet;

  explicit Bench(const State& s, double t = 0.5) {
    data.update(s.q, s.v);
    walk::SwingState swing;
    swing.position_world = data.frame(robot::Site::kLeftSole).p_world;
    swing.velocity_world = data.frame(robot::Site::kLeftSole).velocity.head<3>();
    preview.update(t, data.com().head<2>(), data.com_velocity().head<2>(), feet, &swing);
    in.robot = &data;
    in.preview = &preview;
    in.layout = &layout;
    in.config = &config;
    in.footholds = &feet;
    in.contact = ContactGeometry::make(0.7, 0.03, Eigen::Vector2d(0.09, 0.05));
    in.resize(hrp2().nv());
    in.q_ref = hrp2().keyframe("half_sitting").segment(7, hrp2().num_actuated());
    in.posture_kp.setConstant(10.0);
    in.posture_kd.setConstant(2.0);
    in.compute_contact_maps();
  }

  struct Filled {
    Eigen::MatrixXd A;
    Eigen::VectorXd lower, upper;
  };
  Filled fill(const Unit& unit) const {
    const int n = unit.rows(layout, preview);
    Filled f{Eigen::MatrixXd::Zero(n, layout.num_variables),
             Eigen::VectorXd::Constant(n, -hls::kInfinity),
             Eigen::VectorXd::Constant(n, hls::kInfinity)};
    unit.fill(in, Rows{f.A, f.lower, f.upper});
    return f;
  }
};

// Site or CoM acceleration along the trajectory q(t) = q ⊕ (t v + t²/2 q̈), v(t) = v + t q̈,
// by central differences of the velocities robot::Data reports.
template <class Velocity>
Eigen::VectorXd fd_acceleration(const State& s, const Eigen::VectorXd& qdd, Velocity velocity) {
  const robot::Model& m = hrp2();
  const double eps = 1e-6;
  robot::Data d(m);
  Eigen::VectorXd out;
  for (int sign : {1, -1}) {
    const double t = sign * eps;
    Eigen::VectorXd q = s.q;
    Eigen::VectorXd step = t * s.v + 0.5 * t * t * qdd;
    mj_integratePos(m.mj(), q.data(), step.data(), 1.0);
    d.update(q, s.v + t * qdd);
    const Eigen::VectorXd vel = velocity(d);
    out = out.size() == 0 ? Eigen::VectorXd(vel) : Eigen::VectorXd(out - vel);
  }
  return out / (2 * eps);
}

TEST(Layout, BlocksAreContiguousAndNamed) {
  const VariableLayout l = VariableLayout::make(36, 38);
  EXPECT_EQ(l.qdd.offset, 0);
  EXPECT_EQ(l.lambda_left.offset, l.qdd.end());
  EXPECT_EQ(l.mu_left.offset, l.lambda_left.end());
  EXPECT_EQ(l.lambda_right.offset, l.mu_left.end());
  EXPECT_EQ(l.mu_right.offset, l.lambda_right.end());
  EXPECT_EQ(l.preview.offset, l.mu_right.end());
  EXPECT_EQ(l.num_variables, 36 + 2 * (kGeneratorsPerFoot + kMomentsPerFoot) + 38);
  EXPECT_EQ(&l.lambda(walk::Foot::kRight), &l.lambda_right);
  EXPECT_THROW(VariableLayout::make(6, 38), std::invalid_argument);
  EXPECT_THROW(VariableLayout::make(36, 0), std::invalid_argument);
}

TEST(ContactBounds, FootInTheAirIsFixedToZero) {
  Bench b(generic_state(1));
  b.in.contacts = ContactState{true, false};
  ContactBounds unit;
  const int n = unit.rows(b.layout, b.preview);
  Eigen::VectorXi index(n);
  Eigen::VectorXd lower(n), upper(n);
  unit.fill_bounds(b.in, BoundRows{index, lower, upper});
  for (int r = 0; r < n; ++r) {
    const int j = index[r];
    const bool right = j >= b.layout.lambda_right.offset;
    const bool is_lambda = (j >= b.layout.lambda_left.offset && j < b.layout.lambda_left.end()) ||
                           (j >= b.layout.lambda_right.offset && j < b.layout.lambda_right.end());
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
  for (int j = b.layout.lambda_left.offset; j < b.layout.mu_right.end(); ++j)
    EXPECT_EQ(seen[j], 1);
}

TEST(JointLimits, UpperBoundReachesTheLimitAfterT) {
  const State s = generic_state(2);
  Bench b(s);
  JointLimitBounds unit;
  const int n = unit.rows(b.layout, b.preview);
  Eigen::VectorXi index(n);
  Eigen::VectorXd lower(n), upper(n);
  unit.fill_bounds(b.in, BoundRows{index, lower, upper});
  const double T = b.config.limits.joint_limit_horizon;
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
  b.in.contacts = ContactState{true, true};
  const auto f = b.fill(ContactsHeld{});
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

TEST(ContactsHeld, FootInTheAirLeavesItsRowsInert) {
  Bench b(generic_state(5));
  b.in.contacts = ContactState{false, true};
  const auto f = b.fill(ContactsHeld{});
  EXPECT_EQ(f.A.topRows(6).norm(), 0.0);
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(f.lower[i], -hls::kInfinity);
  EXPECT_GT(f.A.bottomRows(6).norm(), 0.0);
}

TEST(ComCoupling, RowsEqualTheComAccelerationMinusComAcc0) {
  const State s = generic_state(6);
  Bench b(s);
  const auto f = b.fill(ComCoupling{});
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 7, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::Vector2d c_acc0(0.3, -0.7);
  x.segment<2>(b.layout.preview.offset + b.preview.com_acc_index()) = c_acc0;
  const Eigen::VectorXd fd = fd_acceleration(
      s, qdd, [](const robot::Data& d) { return Eigen::VectorXd(d.com_velocity()); });
  const Eigen::VectorXd residual = f.A * x - f.lower;
  EXPECT_LT((residual - (fd.head(2) - c_acc0)).norm(), 1e-4 * (1 + fd.norm()));
}

TEST(ComHeight, RowIsTheVerticalComAccelerationAgainstThePd) {
  const State s = generic_state(8);
  Bench b(s);
  b.in.com_height_ref = b.data.com().z() + 0.01;
  const auto f = b.fill(ComHeight{});
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 9, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd fd = fd_acceleration(
      s, qdd, [](const robot::Data& d) { return Eigen::VectorXd(d.com_velocity()); });
  const double kp = b.config.gains.com_height_kp, kd = 2 * std::sqrt(kp);
  const double wanted = kp * 0.01 - kd * b.data.com_velocity().z();
  EXPECT_NEAR((f.A * x)[0] - f.lower[0], fd[2] - wanted, 1e-4 * (1 + std::abs(fd[2])));
}

TEST(HandObjective, SaturatesTheErrorAndMatchesTheHandAcceleration) {
  const State s = generic_state(10);
  Bench b(s);
  HandTarget target;
  target.p_world = b.data.frame(robot::Site::kRightHand).p_world + Eigen::Vector3d(3.0, 0, 0);
  b.in.target = &target;
  const auto f = b.fill(HandObjective{});
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 11, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd fd = fd_acceleration(s, qdd, [](const robot::Data& d) {
    return Eigen::VectorXd(d.frame(robot::Site::kRightHand).velocity.head<3>());
  });
  const Gains& g = b.config.gains;
  const Eigen::Vector3d wanted =
      g.hand_kp * Eigen::Vector3d(g.hand_max_error, 0, 0) -
      2 * std::sqrt(g.hand_kp) * b.data.frame(robot::Site::kRightHand).velocity.head<3>();
  EXPECT_LT(((f.A * x - f.lower) - (fd - wanted)).norm(), 1e-4 * (1 + fd.norm()));
  b.in.target = nullptr;
  const auto inert = b.fill(HandObjective{});
  EXPECT_EQ(inert.A.norm(), 0.0);
}

TEST(SwingCoupling, RowsTrackTheCubicAccelerationOfTheLandingPoint) {
  const State s = generic_state(12);
  Bench b(s, 0.5);  // t = 0.5: single support on the right foot, the left foot swings
  ASSERT_TRUE(b.preview.swing_active());
  ASSERT_EQ(b.preview.phase().swing, walk::Foot::kLeft);
  const auto f = b.fill(SwingCoupling{});
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 13, 2.0);
  Eigen::VectorXd x = random_vector(b.layout.num_variables, 14, 0.1);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd w = x.segment(b.layout.preview.offset, b.layout.preview.size);
  const Eigen::VectorXd fd = fd_acceleration(s, qdd, [](const robot::Data& d) {
    return Eigen::VectorXd(d.frame(robot::Site::kLeftSole).velocity.head<3>());
  });
  const Eigen::VectorXd cubic = b.preview.swing_acceleration().value(w);
  EXPECT_LT(((f.A * x - f.lower) - (fd - cubic)).norm(), 1e-4 * (1 + fd.norm()));
}

TEST(TorsoOrientation, DrivesBackToTheReference) {
  const State s = generic_state(15);
  Bench b(s);
  b.in.R_torso_ref = Eigen::Matrix3d::Identity();
  const auto f = b.fill(TorsoOrientation{});
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 16, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd fd = fd_acceleration(s, qdd, [](const robot::Data& d) {
    return Eigen::VectorXd(d.frame(robot::Site::kTorso).velocity.tail<3>());
  });
  const robot::Frame& torso = b.data.frame(robot::Site::kTorso);
  const double kp = b.config.gains.torso_kp, kd = 2 * std::sqrt(kp);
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
  const auto dyn = b.fill(Dynamics{});
  const Eigen::VectorXd base_residual = dyn.A * x - dyn.lower;
  const Eigen::VectorXd base_expected = inverse.head(6) - qfrc_contact.head(6);
  EXPECT_LT((base_residual - base_expected).norm(), 1e-8 * (1 + base_expected.norm()));
  // Torque rows: A x = τ − h₁ with τ = M₁q̈ + h₁ − J₁ᵀ f.
  const auto tq = b.fill(TorqueLimits{});
  const Eigen::VectorXd tau = tq.A * x + b.data.h().tail(model.num_actuated());
  const Eigen::VectorXd tau_expected =
      inverse.tail(model.num_actuated()) - qfrc_contact.tail(model.num_actuated());
  EXPECT_LT((tau - tau_expected).norm(), 1e-8 * (1 + tau_expected.norm()));
  // And the bounds are |τ| ≤ τ_max.
  EXPECT_NEAR(tq.upper[0] - tq.lower[0], 2 * model.tau_max()[0], 1e-9);
}

TEST(CopInSole, AcceptsInsideAndRejectsOutside) {
  Bench b(generic_state(22));
  b.in.contacts = ContactState{true, false};
  const auto f = b.fill(CopInSole{});
  const auto tf = b.fill(TorsionalFriction{});
  const Eigen::Vector2d half = b.in.contact.cop_half_size;
  auto wrench_x = [&](const Eigen::Vector2d& cop, double mz) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
    x.segment<4>(b.layout.lambda_left.offset).setConstant(100.0);
    const double fz = (b.in.contact.G * Eigen::Vector4d::Constant(100.0)).z();
    // Moment about the sole origin of a vertical force at the CoP: (y f_z, −x f_z, m_z).
    x.segment<3>(b.layout.mu_left.offset) = Eigen::Vector3d(cop.y() * fz, -cop.x() * fz, mz);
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

TEST(Pyramid, EdgesAreUnitAndInsideTheFrictionCone) {
  const ContactGeometry g = ContactGeometry::make(0.7, 0.03, Eigen::Vector2d(0.1, 0.05));
  for (int i = 0; i < kGeneratorsPerFoot; ++i) {
    EXPECT_NEAR(g.G.col(i).norm(), 1.0, 1e-12);
    EXPECT_LE(g.G.col(i).head<2>().norm(), 0.7 * g.G(2, i) + 1e-12);
  }
  EXPECT_THROW(ContactGeometry::make(-0.1, 0.03, Eigen::Vector2d(0.1, 0.05)),
               std::invalid_argument);
}

TEST(PreviewUnits, CopyTheAffineRowsOfThePreview) {
  Bench b(generic_state(23));
  const Eigen::VectorXd x = random_vector(b.layout.num_variables, 24, 0.1);
  const Eigen::VectorXd w = x.segment(b.layout.preview.offset, b.layout.preview.size);
  const auto cap = b.fill(Capturability{});
  EXPECT_LT(((cap.A * x - cap.lower) - b.preview.capturability().value(w)).norm(), 1e-12);
  const auto cen = b.fill(CopCentering{});
  EXPECT_LT(((cen.A * x - cen.lower) - b.preview.cop_centering().value(w)).norm(), 1e-12);
  const auto vel = b.fill(CopVelocity{});
  EXPECT_LT(((vel.A * x - vel.lower) - b.preview.cop_velocity_rows().value(w)).norm(), 1e-12);
  // Preview rows never touch the whole-body variables.
  EXPECT_EQ(cap.A.leftCols(b.layout.preview.offset).norm(), 0.0);
}

TEST(Config, RejectsBadValuesNamingTheField) {
  ControllerConfig c;
  c.levels.hand.weight = -1.0;
  try {
    c.validate();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("levels.hand.weight"), std::string::npos);
  }
  ControllerConfig d;
  d.gains.torso_kp = std::nan("");
  EXPECT_THROW(d.validate(), std::invalid_argument);
  ControllerConfig e;
  e.solver.max_iterations = 0;
  EXPECT_THROW(e.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace poise::wbc
