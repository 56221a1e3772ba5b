// Rigid-body quantities of robot::Data cross-checked against finite differences and against
// MuJoCo's own inverse dynamics, on random configurations of the HRP-2-like model.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "poise/robot/data.hpp"
#include "poise/robot/model.hpp"

namespace poise::robot {
namespace {

const std::string kModelPath = POISE_HRP2LIKE_MODEL;

const Model& hrp2() {
  static const Model model = Model::load(kModelPath);
  return model;
}

// A random state: joints uniform inside their limits, base anywhere above the floor with a random
// orientation, velocities of order 1.
struct State {
  Eigen::VectorXd q, v;
};

State random_state(const Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  s.q = model.keyframe("half_sitting");
  s.q.head<3>() = Eigen::Vector3d(u(rng), u(rng), 2.0 + u(rng));
  const Eigen::Quaterniond quat = Eigen::Quaterniond::UnitRandom();
  s.q.segment<4>(3) << quat.w(), quat.x(), quat.y(), quat.z();
  for (int i = 0; i < model.num_actuated(); ++i) {
    const double lo = model.q_min()[i], hi = model.q_max()[i];
    s.q[7 + i] = lo + (hi - lo) * 0.5 * (1.0 + u(rng));
  }
  s.v = Eigen::VectorXd::NullaryExpr(model.nv(), [&] { return u(rng); });
  return s;
}

// q ⊕ v·t (MuJoCo's exponential map: the flow of a constant qvel).
Eigen::VectorXd integrate(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                          double t) {
  Eigen::VectorXd out = q;
  mj_integratePos(model.mj(), out.data(), v.data(), t);
  return out;
}

// Angle-axis vector w such that R_plus = exp([w]) R_minus (world-frame rotation increment).
Eigen::Vector3d rotation_difference(const Eigen::Matrix3d& R_plus, const Eigen::Matrix3d& R_minus) {
  const Eigen::AngleAxisd aa(R_plus * R_minus.transpose());
  return aa.angle() * aa.axis();
}

constexpr double kEps = 1e-6;
constexpr double kTol = 1e-6;

TEST(RobotModel, LoadsHrp2LikeWithExpectedSizes) {
  const Model& m = hrp2();
  EXPECT_EQ(m.nq(), 37);
  EXPECT_EQ(m.nv(), 36);
  EXPECT_EQ(m.num_actuated(), 30);
  EXPECT_EQ(m.mj()->nu, 30);
  EXPECT_NEAR(m.mass(), 58.0, 1.0);
  EXPECT_EQ(m.q_min().size(), 30);
  EXPECT_EQ(m.tau_max().size(), 30);
  EXPECT_EQ(m.actuated_joint_names().size(), 30u);
  EXPECT_NEAR(m.sole_half_size().x(), 0.2172 / 2, 1e-12);
  EXPECT_NEAR(m.sole_half_size().y(), 0.138 / 2, 1e-12);
  for (int i = 0; i < 30; ++i) {
    EXPECT_LT(m.q_min()[i], m.q_max()[i]);
    EXPECT_GT(m.tau_max()[i], 0.0);
    // actuator i drives dof 6 + i
    const int joint = m.mj()->actuator_trnid[2 * i];
    EXPECT_EQ(m.mj()->jnt_dofadr[joint], 6 + i);
  }
  EXPECT_EQ(m.actuated_index("left_knee"),
            m.mj()->jnt_dofadr[mj_name2id(m.mj(), mjOBJ_JOINT, "left_knee")] - 6);
}

TEST(RobotModel, HalfSittingStandsOnTheFloorWithinJointLimits) {
  const Model& m = hrp2();
  Data data(m);
  const Eigen::VectorXd q = m.keyframe("half_sitting");
  data.update(q, Eigen::VectorXd::Zero(m.nv()));
  for (Site sole : {Site::kLeftSole, Site::kRightSole}) {
    const Frame& f = data.frame(sole);
    EXPECT_NEAR(f.p_world.z(), 0.0, 1e-9);
    EXPECT_NEAR(std::abs(f.p_world.y()), 0.095, 1e-9);
    EXPECT_TRUE(f.R_world.isApprox(Eigen::Matrix3d::Identity(), 1e-9));
  }
  EXPECT_GT(data.frame(Site::kLeftSole).p_world.y(), 0.0);
  EXPECT_NEAR(data.com().z(), 0.8, 0.03);
  EXPECT_NEAR(data.com().y(), 0.0, 1e-9);
  // CoM above the support polygon
  const double half_x = m.sole_half_size().x();
  EXPECT_LT(std::abs(data.com().x() - data.frame(Site::kLeftSole).p_world.x()), half_x);
  for (int i = 0; i < m.num_actuated(); ++i) {
    EXPECT_GE(q[7 + i], m.q_min()[i]) << m.actuated_joint_names()[i];
    EXPECT_LE(q[7 + i], m.q_max()[i]) << m.actuated_joint_names()[i];
  }
}

TEST(RobotModel, MissingSiteErrorNamesTheSite) {
  SiteMap sites;
  sites.right_hand = "no_such_hand_site";
  try {
    Model::load(kModelPath, sites);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_hand_site"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(kModelPath), std::string::npos) << e.what();
  }
  EXPECT_THROW(hrp2().site_id("nope"), std::invalid_argument);
  EXPECT_THROW(hrp2().keyframe("nope"), std::invalid_argument);
  EXPECT_THROW(hrp2().actuated_index("nope"), std::invalid_argument);
}

TEST(RobotModel, BadFileErrorNamesTheFile) {
  const std::string missing = "/nonexistent/dir/robot.xml";
  try {
    Model::load(missing);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string garbage = testing::TempDir() + "poise_garbage_model.xml";
  {
    std::ofstream out(garbage);
    out << "<mujoco><worldbody><body name='a'><geom type='box'/></body>";  // truncated
  }
  try {
    Model::load(garbage);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(garbage), std::string::npos) << e.what();
  }
  std::remove(garbage.c_str());
}

TEST(RobotModel, ActuatorOrderDifferentFromDofOrderIsRejected) {
  const std::string path = testing::TempDir() + "poise_swapped_actuators.xml";
  {
    std::ofstream out(path);
    out << R"(<mujoco><compiler autolimits="true"/><worldbody><body name="base" pos="0 0 1"><freejoint/>
      <geom type="box" size=".1 .1 .1" mass="1"/>
      <body name="a"><joint name="j1" axis="0 1 0"/><geom type="sphere" size=".05" mass="1"/>
      <body name="b"><joint name="j2" axis="0 1 0"/><geom type="sphere" size=".05" mass="1"/>
      </body></body></body></worldbody>
      <actuator><motor joint="j2" ctrlrange="-1 1"/><motor joint="j1" ctrlrange="-1 1"/></actuator>
      </mujoco>)";
  }
  try {
    Model::load(path);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("actuator order"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(RobotData, FreeJointVelocityConvention) {
  // v[0:3] = base linear velocity in the world frame, v[3:6] = angular velocity in the base frame:
  // the base columns of any site's angular Jacobian are the base rotation R_base_world.
  const Model& m = hrp2();
  Data data(m);
  std::mt19937 rng(7);
  const State s = random_state(m, rng);
  data.update(s.q, s.v);
  const Eigen::Quaterniond quat(s.q[3], s.q[4], s.q[5], s.q[6]);
  const Eigen::Matrix3d R_base_world = quat.toRotationMatrix();
  for (Site site : kAllSites) {
    const auto& J = data.frame(site).J;
    EXPECT_TRUE((J.block(3, 3, 3, 3)).isApprox(R_base_world, 1e-12)) << site_role_name(site);
    EXPECT_TRUE((J.block(3, 0, 3, 3)).isZero(1e-12));
    EXPECT_TRUE((J.block(0, 0, 3, 3)).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  }
  EXPECT_TRUE(data.com_jacobian().leftCols<3>().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(RobotData, SiteJacobiansMatchFiniteDifferences) {
  const Model& m = hrp2();
  Data data(m), probe(m);
  std::mt19937 rng(1);
  for (int trial = 0; trial < 5; ++trial) {
    const State s = random_state(m, rng);
    data.update(s.q, s.v);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.nv());
    for (Site site : kAllSites) {
      probe.update(integrate(m, s.q, s.v, kEps), zero);
      const Frame plus = probe.frame(site);
      probe.update(integrate(m, s.q, s.v, -kEps), zero);
      const Frame minus = probe.frame(site);
      const Eigen::Vector3d p_dot = (plus.p_world - minus.p_world) / (2 * kEps);
      const Eigen::Vector3d omega = rotation_difference(plus.R_world, minus.R_world) / (2 * kEps);
      const Frame& f = data.frame(site);
      EXPECT_LE((f.J.topRows<3>() * s.v - p_dot).norm(), kTol) << site_role_name(site);
      EXPECT_LE((f.J.bottomRows<3>() * s.v - omega).norm(), kTol) << site_role_name(site);
      EXPECT_LE((f.velocity - f.J * s.v).norm(), 1e-12);
    }
  }
}

TEST(RobotData, SiteJdotVMatchesFiniteDifferencesOfJv) {
  // Along q(t) = q ⊕ v t (v̇ = 0), d/dt (J(q(t)) v) = J̇ v: the classical acceleration of the site
  // origin and the angular acceleration.
  const Model& m = hrp2();
  Data data(m), probe(m);
  std::mt19937 rng(2);
  for (int trial = 0; trial < 5; ++trial) {
    const State s = random_state(m, rng);
    data.update(s.q, s.v);
    for (Site site : kAllSites) {
      probe.update(integrate(m, s.q, s.v, kEps), s.v);
      const Eigen::Matrix<double, 6, 1> vel_plus = probe.frame(site).velocity;
      probe.update(integrate(m, s.q, s.v, -kEps), s.v);
      const Eigen::Matrix<double, 6, 1> vel_minus = probe.frame(site).velocity;
      const Eigen::Matrix<double, 6, 1> fd = (vel_plus - vel_minus) / (2 * kEps);
      const auto& jdv = data.frame(site).Jdot_v;
      EXPECT_LE((jdv.head<3>() - fd.head<3>()).norm(), kTol)
          << site_role_name(site) << " linear " << jdv.head<3>().transpose() << " vs "
          << fd.head<3>().transpose();
      EXPECT_LE((jdv.tail<3>() - fd.tail<3>()).norm(), kTol) << site_role_name(site);
    }
  }
}

// The model with one more site on the right forearm (not a role): any site of a model can be
// tracked by robot::Data.
std::string model_with_extra_site() {
  std::ifstream in(kModelPath);
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string anchor = "<site name=\"right_hand\"";
  const std::size_t at = xml.find(anchor);
  EXPECT_NE(at, std::string::npos);
  xml.insert(at, "<site name=\"probe_site\" pos=\"0.03 -0.02 -0.05\" euler=\"10 20 30\"/>");
  const std::string path = testing::TempDir() + "poise_extra_site.xml";
  std::ofstream(path) << xml;
  return path;
}

TEST(RobotData, TrackedSiteMatchesFiniteDifferencesAndMujoco) {
  const std::string path = model_with_extra_site();
  const Model m = Model::load(path);
  std::remove(path.c_str());
  Data data(m), probe(m);
  const int id = m.site_id("probe_site");
  const int index = data.track_site(id);
  EXPECT_EQ(index, kSiteCount);
  EXPECT_EQ(probe.track_site(id), index);
  EXPECT_EQ(data.track_site(id), index) << "tracked twice: the same frame";
  EXPECT_EQ(data.track_site(m.site_id(Site::kHead)), static_cast<int>(Site::kHead));
  EXPECT_THROW(data.track_site(m.mj()->nsite), std::invalid_argument);
  std::mt19937 rng(4);
  for (int trial = 0; trial < 3; ++trial) {
    const State s = random_state(m, rng);
    data.update(s.q, s.v);
    const Frame& f = data.frame(index);
    // Position and orientation: MuJoCo's own site pose.
    mjData* d = mj_makeData(m.mj());
    Eigen::Map<Eigen::VectorXd>(d->qpos, m.nq()) = s.q;
    mj_kinematics(m.mj(), d);
    EXPECT_LE((f.p_world - Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * id)).norm(), 1e-12);
    mj_deleteData(d);
    // Jacobian and J̇v against finite differences, as for the roles.
    probe.update(integrate(m, s.q, s.v, kEps), s.v);
    const Frame plus = probe.frame(index);
    probe.update(integrate(m, s.q, s.v, -kEps), s.v);
    const Frame minus = probe.frame(index);
    EXPECT_LE((f.J.topRows<3>() * s.v - (plus.p_world - minus.p_world) / (2 * kEps)).norm(), kTol);
    EXPECT_LE(
        (f.J.bottomRows<3>() * s.v - rotation_difference(plus.R_world, minus.R_world) / (2 * kEps))
            .norm(),
        kTol);
    EXPECT_LE((f.Jdot_v - (plus.velocity - minus.velocity) / (2 * kEps)).norm(), kTol);
  }
}

TEST(RobotData, ComJacobianAndJdotVMatchFiniteDifferences) {
  const Model& m = hrp2();
  Data data(m), probe(m);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const State s = random_state(m, rng);
    data.update(s.q, s.v);
    probe.update(integrate(m, s.q, s.v, kEps), s.v);
    const Eigen::Vector3d c_plus = probe.com(), cd_plus = probe.com_velocity();
    probe.update(integrate(m, s.q, s.v, -kEps), s.v);
    const Eigen::Vector3d c_minus = probe.com(), cd_minus = probe.com_velocity();
    EXPECT_LE((data.com_jacobian() * s.v - (c_plus - c_minus) / (2 * kEps)).norm(), kTol);
    EXPECT_LE((data.com_velocity() - data.com_jacobian() * s.v).norm(), 1e-12);
    EXPECT_LE((data.com_jdot_v() - (cd_plus - cd_minus) / (2 * kEps)).norm(), kTol);
  }
}

TEST(RobotData, ComMatchesMassWeightedBodyPositions) {
  // Independent reference: Σ m_i x_i / Σ m_i from the body CoM positions (xipos).
  const Model& m = hrp2();
  Data data(m);
  std::mt19937 rng(4);
  const State s = random_state(m, rng);
  data.update(s.q, s.v);
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  for (int b = 1; b < m.mj()->nbody; ++b) {
    weighted += m.mj()->body_mass[b] * Eigen::Map<const Eigen::Vector3d>(data.mj()->xipos + 3 * b);
  }
  EXPECT_LE((data.com() - weighted / m.mass()).norm(), 1e-12);
}

// Centroidal angular momentum. Reference: body by body, Σ I_b ω_b + m_b (x_b − c) × ẋ_b from each
// body's CoM Jacobian (mj_jacBodyCom), independent of the composite-inertia formula.
Eigen::Vector3d angular_momentum_by_bodies(const Model& m, const Data& d) {
  const mjModel* mm = m.mj();
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jp(3, mm->nv), jr(3, mm->nv);
  Eigen::Vector3d L = Eigen::Vector3d::Zero();
  for (int b = 1; b < mm->nbody; ++b) {
    mj_jacBodyCom(mm, d.mj(), jp.data(), jr.data(), b);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d.mj()->ximat + 9 * b);
    const Eigen::Matrix3d I =
        R * Eigen::Map<const Eigen::Vector3d>(mm->body_inertia + 3 * b).asDiagonal() *
        R.transpose();
    const Eigen::Vector3d x = Eigen::Map<const Eigen::Vector3d>(d.mj()->xipos + 3 * b);
    L += I * (jr * d.v()) + mm->body_mass[b] * (x - d.com()).cross(jp * d.v());
  }
  return L;
}

TEST(RobotData, AngularMomentumMatrixMatchesBodySumsAndItsRateFiniteDifferences) {
  const Model& m = hrp2();
  Data data(m), probe(m);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    const State s = random_state(m, rng);
    data.update(s.q, s.v);
    const Eigen::Vector3d reference = angular_momentum_by_bodies(m, data);
    EXPECT_LE((data.angular_momentum() - reference).norm(), 1e-9 * (1.0 + reference.norm()))
        << data.angular_momentum().transpose() << " vs " << reference.transpose();
    EXPECT_LE((data.angular_momentum_matrix() * s.v - data.angular_momentum()).norm(), 1e-12);
    // L̇ = A_L v̇ + bias along q(t) = q ⊕ (v t + ½ a t²), v(t) = v + a t: a central difference of
    // the body-sum reference.
    const Eigen::VectorXd a = Eigen::VectorXd::NullaryExpr(m.nv(), [&] { return 3.0 * u(rng); });
    const double h = 1e-5;
    Eigen::Vector3d L_at[2];
    for (int side = 0; side < 2; ++side) {
      const double t = side == 0 ? h : -h;
      // The flow of v + a τ over [0, t]: integrate the average velocity (exact to O(t³)).
      probe.update(integrate(m, s.q, s.v + 0.5 * a * t, t), s.v + a * t);
      L_at[side] = angular_momentum_by_bodies(m, probe);
    }
    const Eigen::Vector3d rate = (L_at[0] - L_at[1]) / (2 * h);
    const Eigen::Vector3d predicted =
        data.angular_momentum_matrix() * a + data.angular_momentum_bias();
    EXPECT_LE((predicted - rate).norm(), 1e-4 * (1.0 + rate.norm()))
        << predicted.transpose() << " vs " << rate.transpose();
  }
}

TEST(RobotData, MassMatrixAndBiasMatchInverseDynamics) {
  const Model& m = hrp2();
  Data data(m);
  mjData* reference = mj_makeData(m.mj());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 5; ++trial) {
    State s = random_state(m, rng);
    s.q[2] = 5.0;  // far above the floor: no contact force enters mj_inverse
    const Eigen::VectorXd qdd = Eigen::VectorXd::NullaryExpr(m.nv(), [&] { return u(rng); });
    data.update(s.q, s.v);
    Eigen::Map<Eigen::VectorXd>(reference->qpos, m.nq()) = s.q;
    Eigen::Map<Eigen::VectorXd>(reference->qvel, m.nv()) = s.v;
    Eigen::Map<Eigen::VectorXd>(reference->qacc, m.nv()) = qdd;
    mj_inverse(m.mj(), reference);
    ASSERT_EQ(reference->ncon, 0);
    const Eigen::VectorXd tau_ref =
        Eigen::Map<const Eigen::VectorXd>(reference->qfrc_inverse, m.nv());
    const Eigen::VectorXd tau = data.M() * qdd + data.h();
    EXPECT_LE((tau - tau_ref).norm(), 1e-8 * (1.0 + tau_ref.norm()));

    const Eigen::MatrixXd& M = data.M();
    EXPECT_LE((M - M.transpose()).norm(), 1e-12 * M.norm());
    const Eigen::LLT<Eigen::MatrixXd> llt(M);  // succeeds iff M is positive definite
    EXPECT_EQ(llt.info(), Eigen::Success);
    EXPECT_GT(Eigen::VectorXd(llt.matrixL().toDenseMatrix().diagonal()).minCoeff(), 0.0);
    // Total mass appears in the base translational block.
    EXPECT_TRUE(M.topLeftCorner(3, 3).isApprox(m.mass() * Eigen::Matrix3d::Identity(), 1e-9));
  }
  mj_deleteData(reference);
}

TEST(RobotData, GravityOnlyBiasAtRestIsWeight) {
  // At rest, h's base force rows are the weight (−m g, expressed with v's world-frame linear part).
  const Model& m = hrp2();
  Data data(m);
  data.update(m.keyframe("half_sitting"), Eigen::VectorXd::Zero(m.nv()));
  EXPECT_LE((data.h().head<3>() + m.mass() * m.gravity()).norm(), 1e-9);
  for (Site site : kAllSites)
    EXPECT_LE(data.frame(site).Jdot_v.norm(), 1e-12);
  EXPECT_LE(data.com_jdot_v().norm(), 1e-12);
}

TEST(RobotData, RejectsWrongSizes) {
  const Model& m = hrp2();
  Data data(m);
  EXPECT_THROW(data.update(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(m.nv())),
               std::invalid_argument);
  EXPECT_THROW(data.update(m.keyframe("half_sitting"), Eigen::VectorXd::Zero(5)),
               std::invalid_argument);
}

}  // namespace
}  // namespace poise::robot
