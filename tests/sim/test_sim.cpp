// The closed-loop substrate: pushes against momentum and an explicit KKT solve, physics standing
// under joint PD, falls, ideal integration, torque clamping and the CSV log.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "poise/robot/data.hpp"
#include "poise/robot/model.hpp"
#include "poise/sim/logger.hpp"
#include "poise/sim/simulator.hpp"

namespace poise::sim {
namespace {

using robot::Site;

const robot::Model& hrp2() {
  static const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  return model;
}

Eigen::VectorXd random_velocity(int nv, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Eigen::VectorXd::NullaryExpr(nv, [&] { return u(rng); });
}

// Joint PD around a reference pose, no gravity compensation; gains per joint group, scaled to
// the link inertias so that the 5 ms zero-order hold stays well damped.
Eigen::VectorXd joint_pd(const robot::Model& model, const Eigen::VectorXd& q_ref,
                         const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  const int n = model.num_actuated();
  Eigen::VectorXd tau(n);
  for (int i = 0; i < n; ++i) {
    const std::string& name = model.actuated_joint_names()[i];
    double kp = 200.0, kd = 4.0;  // arms
    if (name.find("hip") != std::string::npos || name.find("knee") != std::string::npos ||
        name.find("ankle") != std::string::npos) {
      kp = 1500.0, kd = 30.0;
    } else if (name.find("chest") != std::string::npos) {
      kp = 1000.0, kd = 20.0;
    } else if (name.find("head") != std::string::npos) {
      kp = 50.0, kd = 1.0;
    } else if (name.size() >= 4 && name.compare(name.size() - 4, 4, "hand") == 0) {
      kp = 10.0, kd = 0.2;
    }
    tau[i] = kp * (q_ref[7 + i] - q[7 + i]) - kd * v[6 + i];
  }
  return tau;
}

TEST(Simulator, StartsAtHalfSittingAndRejectsBadConfig) {
  const robot::Model& m = hrp2();
  Simulator sim(m);
  EXPECT_EQ(sim.substeps(), 5);
  EXPECT_LE((sim.q() - m.keyframe("half_sitting")).norm(), 1e-15);
  EXPECT_EQ(sim.v().norm(), 0.0);
  EXPECT_FALSE(sim.fall().fell);
  SimConfig bad;
  bad.control_period = 0.0025;
  EXPECT_THROW(Simulator(m, bad), std::invalid_argument);
  bad.control_period = -1.0;
  EXPECT_THROW(Simulator(m, bad), std::invalid_argument);
  SimConfig no_key;
  no_key.start_keyframe = "no_such_key";
  EXPECT_THROW(Simulator(m, no_key), std::invalid_argument);
  EXPECT_THROW(sim.step(Eigen::VectorXd::Zero(3), Eigen::VectorXd(), robot::SoleContacts{}),
               std::invalid_argument);
}

TEST(Simulator, ImpulseInFreeFlightChangesMomentumByTheImpulse) {
  const robot::Model& m = hrp2();
  SimConfig config;
  config.start_keyframe = "half_sitting";
  Simulator sim(m, config);
  std::mt19937 rng(11);
  Eigen::VectorXd q = m.keyframe("half_sitting");
  q[2] = 3.0;  // in the air
  sim.reset(q, random_velocity(m.nv(), rng));
  const robot::SoleContacts none{false, false};
  for (Site site : {Site::kRightHand, Site::kTorso, Site::kLeftSole}) {
    const Eigen::Vector3d impulse(4.0, -15.0, 2.5);
    const Eigen::Vector3d p_before = sim.total_linear_momentum();
    sim.apply_impulse(site, impulse, none);
    const Eigen::Vector3d p_after = sim.total_linear_momentum();
    EXPECT_LE((p_after - p_before - impulse).norm(), 1e-9) << robot::site_role_name(site);
  }
}

// Angular momentum about the CoM (world frame), from MuJoCo's subtree momenta.
Eigen::Vector3d angular_momentum(const robot::Model& m, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& v) {
  mjData* d = mj_makeData(m.mj());
  Eigen::Map<Eigen::VectorXd>(d->qpos, m.nq()) = q;
  Eigen::Map<Eigen::VectorXd>(d->qvel, m.nv()) = v;
  mj_forward(m.mj(), d);
  mj_subtreeVel(m.mj(), d);
  const Eigen::Vector3d L = Eigen::Map<const Eigen::Vector3d>(d->subtree_angmom);
  mj_deleteData(d);
  return L;
}

TEST(Simulator, ImpulseInFreeFlightChangesAngularMomentumByItsMoment) {
  const robot::Model& m = hrp2();
  Simulator sim(m);
  std::mt19937 rng(12);
  Eigen::VectorXd q = m.keyframe("half_sitting");
  q[2] = 3.0;
  sim.reset(q, random_velocity(m.nv(), rng));
  const Eigen::Vector3d impulse(-3.0, 15.0, 1.0);
  const Eigen::Vector3d L_before = angular_momentum(m, sim.q(), sim.v());
  const Eigen::Vector3d moment_arm = sim.site_position(Site::kRightHand) - sim.com();
  sim.apply_impulse(Site::kRightHand, impulse, robot::SoleContacts{false, false});
  const Eigen::Vector3d L_after = angular_momentum(m, sim.q(), sim.v());
  EXPECT_LE((L_after - L_before - moment_arm.cross(impulse)).norm(), 1e-9);
}

TEST(Simulator, PushWithBothSolesHeldKeepsSoleVelocitiesZero) {
  const robot::Model& m = hrp2();
  Simulator sim(m);
  const Eigen::Vector3d impulse(0.0, 15.0, 0.0);  // 15 N·s from the right
  sim.apply_impulse(Site::kTorso, impulse, robot::SoleContacts{true, true});
  robot::Data data(m);
  data.update(sim.q(), sim.v());
  EXPECT_LE(data.frame(Site::kLeftSole).velocity.norm(), 1e-9);
  EXPECT_LE(data.frame(Site::kRightSole).velocity.norm(), 1e-9);
  EXPECT_GT(data.com_velocity().y(), 0.05);  // the push did move the robot

  // Independent check: the full KKT system solved with a dense LU.
  const int nv = m.nv();
  Eigen::MatrixXd Jc(12, nv);
  robot::Data rest(m);
  rest.update(m.keyframe("half_sitting"), Eigen::VectorXd::Zero(nv));
  Jc.topRows(6) = rest.frame(Site::kLeftSole).J;
  Jc.bottomRows(6) = rest.frame(Site::kRightSole).J;
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(nv + 12, nv + 12);
  kkt.topLeftCorner(nv, nv) = rest.M();
  kkt.topRightCorner(nv, 12) = -Jc.transpose();
  kkt.bottomLeftCorner(12, nv) = Jc;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nv + 12);
  rhs.head(nv) = rest.frame(Site::kTorso).J.topRows(3).transpose() * impulse;
  const Eigen::VectorXd sol = kkt.fullPivLu().solve(rhs);
  EXPECT_LE((sim.v() - sol.head(nv)).norm(), 1e-9);
}

TEST(Simulator, PushWithOneSoleHeldKeepsThatSoleStill) {
  const robot::Model& m = hrp2();
  Simulator sim(m);
  sim.apply_impulse(Site::kRightHand, Eigen::Vector3d(10.0, 0.0, 0.0),
                    robot::SoleContacts{false, true});
  robot::Data data(m);
  data.update(sim.q(), sim.v());
  EXPECT_LE(data.frame(Site::kRightSole).velocity.norm(), 1e-9);
  EXPECT_GT(data.frame(Site::kLeftSole).velocity.norm(), 1e-3);
}

TEST(Simulator, JointPdHoldsHalfSittingForFiveSeconds) {
  const robot::Model& m = hrp2();
  Simulator sim(m);
  const Eigen::VectorXd q_ref = m.keyframe("half_sitting");
  const Eigen::Vector3d left0 = sim.site_position(Site::kLeftSole);
  const Eigen::Vector3d right0 = sim.site_position(Site::kRightSole);
  const Eigen::VectorXd no_qdd;
  double fz_sum = 0.0;
  int samples = 0;
  const double half_x = m.sole_half_size().x(), half_y = m.sole_half_size().y();
  while (sim.time() < 5.0 - 1e-9) {
    sim.step(joint_pd(m, q_ref, sim.q(), sim.v()), no_qdd, robot::SoleContacts{});
    ASSERT_FALSE(sim.fall().fell) << sim.fall().reason << " at " << sim.fall().time;
    if (sim.time() > 1.0) {
      for (Site sole : {Site::kLeftSole, Site::kRightSole}) {
        const SoleContact& c = sim.sole_contact(sole);
        ASSERT_TRUE(c.in_contact);
        fz_sum += c.force_world.z();
        const Eigen::Vector3d cop_in_sole = c.cop_world - sim.site_position(sole);
        EXPECT_LE(std::abs(cop_in_sole.x()), half_x + 1e-6);
        EXPECT_LE(std::abs(cop_in_sole.y()), half_y + 1e-6);
      }
      ++samples;
    }
  }
  EXPECT_NEAR(sim.time(), 5.0, 1e-9);
  const Eigen::Vector3d left_drift = sim.site_position(Site::kLeftSole) - left0;
  const Eigen::Vector3d right_drift = sim.site_position(Site::kRightSole) - right0;
  EXPECT_LE(left_drift.head<2>().norm(), 0.003);
  EXPECT_LE(right_drift.head<2>().norm(), 0.003);
  EXPECT_LE(std::abs(left_drift.z()), 0.003);
  // The soles carry the weight (mean over 1..5 s).
  const double weight = -m.mass() * m.gravity().z();
  EXPECT_NEAR(fz_sum / samples, weight, 0.02 * weight);
  EXPECT_GT(sim.q()[2], 0.6);
}

TEST(Simulator, ZeroTorquesCollapseAndTheFallIsReported) {
  const robot::Model& m = hrp2();
  Simulator sim(m);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.num_actuated());
  while (!sim.fall().fell && sim.time() < 5.0)
    sim.step(zero, Eigen::VectorXd(), robot::SoleContacts{});
  ASSERT_TRUE(sim.fall().fell);
  EXPECT_GT(sim.fall().time, 0.05);
  EXPECT_LT(sim.fall().time, 3.0);
  EXPECT_FALSE(sim.fall().reason.empty());
  const bool known_reason = sim.fall().reason.find("touched the floor") != std::string::npos ||
                            sim.fall().reason.find("pelvis below") != std::string::npos;
  EXPECT_TRUE(known_reason) << sim.fall().reason;
}

TEST(Simulator, IdealModeIntegratesConstantAccelerationSemiImplicitly) {
  const robot::Model& m = hrp2();
  SimConfig config;
  config.mode = Mode::kIdeal;
  Simulator sim(m, config);
  std::mt19937 rng(3);
  const int nv = m.nv();
  Eigen::VectorXd q0 = m.keyframe("half_sitting");
  q0[2] = 3.0;
  Eigen::VectorXd v0 = 0.1 * random_velocity(nv, rng);
  Eigen::VectorXd qdd = 0.2 * random_velocity(nv, rng);
  qdd.segment<3>(3).setZero();  // constant body-frame angular velocity: closed-form rotation
  sim.reset(q0, v0);
  const int steps = 40;
  const double dt = config.control_period;
  for (int k = 0; k < steps; ++k)
    sim.step(Eigen::VectorXd(), qdd, robot::SoleContacts{false, false});
  const double T = steps * dt;
  const double sum_k = 0.5 * steps * (steps + 1);  // Σ_{k=1..N} k
  EXPECT_NEAR(sim.time(), T, 1e-12);
  EXPECT_LE((sim.v() - (v0 + steps * dt * qdd)).norm(), 1e-12);
  // translation and joints: q_N = q_0 + N v_0 dt + qdd dt² Σk
  const Eigen::VectorXd expected_joints =
      q0.tail(nv - 6) + T * v0.tail(nv - 6) + dt * dt * sum_k * qdd.tail(nv - 6);
  EXPECT_LE((sim.q().tail(nv - 6) - expected_joints).norm(), 1e-12);
  const Eigen::Vector3d expected_p =
      q0.head<3>() + T * v0.head<3>() + dt * dt * sum_k * qdd.head<3>();
  EXPECT_LE((sim.q().head<3>() - expected_p).norm(), 1e-12);
  // orientation: R_N = R_0 exp([ω_body] T)
  const Eigen::Quaterniond quat0(q0[3], q0[4], q0[5], q0[6]);
  const Eigen::Vector3d omega_body = v0.segment<3>(3);
  const Eigen::Quaterniond expected_quat =
      quat0 * Eigen::Quaterniond(Eigen::AngleAxisd(omega_body.norm() * T, omega_body.normalized()));
  const Eigen::Quaterniond quat(sim.q()[3], sim.q()[4], sim.q()[5], sim.q()[6]);
  EXPECT_LE(quat.angularDistance(expected_quat), 1e-12);
  EXPECT_FALSE(sim.fall().fell);
}

TEST(Simulator, IdealModeHoldsSoles) {
  const robot::Model& m = hrp2();
  SimConfig config;
  config.mode = Mode::kIdeal;
  Simulator sim(m, config);
  std::mt19937 rng(5);
  const Eigen::VectorXd qdd = random_velocity(m.nv(), rng);  // violates the contacts on purpose
  sim.step(Eigen::VectorXd(), qdd, robot::SoleContacts{true, true});
  robot::Data data(m);
  data.update(sim.q(), sim.v());
  EXPECT_LE(data.frame(Site::kLeftSole).velocity.norm(), 1e-9);
  EXPECT_LE(data.frame(Site::kRightSole).velocity.norm(), 1e-9);
}

TEST(Simulator, IdealModeReportsPelvisFall) {
  const robot::Model& m = hrp2();
  SimConfig config;
  config.mode = Mode::kIdeal;
  config.fall_height = 0.6;
  Simulator sim(m, config);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv());
  v[2] = -0.5;  // sinking straight down through the floor, nothing holds it
  sim.reset(sim.q(), v);
  const Eigen::VectorXd qdd = Eigen::VectorXd::Zero(m.nv());
  for (int k = 0; k < 40 && !sim.fall().fell; ++k)
    sim.step(Eigen::VectorXd(), qdd, robot::SoleContacts{false, false});
  ASSERT_TRUE(sim.fall().fell);
  EXPECT_NE(sim.fall().reason.find("pelvis below 0.6 m"), std::string::npos) << sim.fall().reason;
  // the pelvis crosses 0.6 m after (0.6487 - 0.6) / 0.5 = 0.097 s, seen at the next tick (0.1 s);
  // the shanks would reach the floor only after 0.105 / 0.5 = 0.21 s
  EXPECT_NEAR(sim.fall().time, 0.1, 1e-9);
}

TEST(Simulator, TorquesAreClampedAndReported) {
  const robot::Model& m = hrp2();
  Simulator sim(m);
  Eigen::VectorXd tau = 1e4 * Eigen::VectorXd::Ones(m.num_actuated());
  tau[0] = -1e4;
  sim.step(tau, Eigen::VectorXd(), robot::SoleContacts{});
  EXPECT_EQ(sim.clamped_count(), m.num_actuated());
  EXPECT_EQ(sim.total_clamped_ticks(), 1);
  EXPECT_DOUBLE_EQ(sim.applied_torque()[0], -m.tau_max()[0]);
  EXPECT_DOUBLE_EQ(sim.applied_torque()[1], m.tau_max()[1]);
  EXPECT_NEAR(sim.max_clamp_excess(), 1e4 - m.tau_max().minCoeff(), 1e-9);
  sim.step(Eigen::VectorXd::Zero(m.num_actuated()), Eigen::VectorXd(), robot::SoleContacts{});
  EXPECT_EQ(sim.clamped_count(), 0);
  EXPECT_EQ(sim.total_clamped_ticks(), 1);
}

TEST(TickLog, WritesHeaderAndOneRowPerTick) {
  const robot::Model& m = hrp2();
  Simulator sim(m);
  const std::string path = testing::TempDir() + "poise_ticklog_test.csv";
  {
    TickLog log(path, m, {"solve_ms", "level"});
    for (int k = 0; k < 3; ++k) {
      sim.step(joint_pd(m, m.keyframe("half_sitting"), sim.q(), sim.v()), Eigen::VectorXd(),
               robot::SoleContacts{});
      log.record(sim, Eigen::Vector2d(0.5 * k, 2.0));
    }
    EXPECT_EQ(log.rows(), 3u);
    EXPECT_THROW(log.record(sim, Eigen::VectorXd::Zero(1)), std::invalid_argument);
  }
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  const std::size_t expected_columns = 1 + m.nq() + m.nv() + 3 + 3 * robot::kSiteCount + 10 + 2;
  EXPECT_EQ(static_cast<std::size_t>(std::count(header.begin(), header.end(), ',')) + 1,
            expected_columns);
  EXPECT_EQ(header.substr(0, 8), "t,q_0,q_");
  EXPECT_NE(header.find("right_hand_z"), std::string::npos);
  EXPECT_NE(header.find("left_fz"), std::string::npos);
  EXPECT_EQ(header.substr(header.size() - 15), ",solve_ms,level");
  std::string row;
  int rows = 0;
  double last_t = 0.0, last_solve = -1.0;
  while (std::getline(in, row)) {
    ++rows;
    std::stringstream ss(row);
    std::string cell;
    std::vector<double> values;
    while (std::getline(ss, cell, ','))
      values.push_back(std::stod(cell));
    ASSERT_EQ(values.size(), expected_columns);
    last_t = values.front();
    last_solve = values[values.size() - 2];
  }
  EXPECT_EQ(rows, 3);
  EXPECT_NEAR(last_t, 0.015, 1e-12);
  EXPECT_DOUBLE_EQ(last_solve, 1.0);
  std::remove(path.c_str());
  EXPECT_THROW(TickLog("/nonexistent/dir/log.csv", m), std::runtime_error);
}

}  // namespace
}  // namespace poise::sim
