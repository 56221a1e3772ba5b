// Model errors: the simulated robot's own mjModel is changed (mass, inertia, CoM, friction,
// torque limits), the nominal model is not; checked against independent sums and against the
// physics they should change (the weight on the soles, a slide on the floor, the clamping).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <string>

#include "poise/robot/model.hpp"
#include "poise/sim/model_errors.hpp"
#include "poise/sim/simulator.hpp"

namespace poise::sim {
namespace {

using robot::Site;

const robot::Model& hrp2() {
  static const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  return model;
}

int body_id(const robot::Model& model, const char* name) {
  return mj_name2id(model.mj(), mjOBJ_BODY, name);
}

// The CoM from first principles: Σ m_b x_b / Σ m_b over the bodies' CoM positions (xipos).
Eigen::Vector3d com_by_sum(const mjModel* m, const mjData* d) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double mass = 0.0;
  for (int b = 1; b < m->nbody; ++b) {
    sum += m->body_mass[b] * Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * b);
    mass += m->body_mass[b];
  }
  return sum / mass;
}

TEST(ModelErrors, MassScaleChangesOneBodyAndLeavesTheNominalModel) {
  const robot::Model& nominal = hrp2();
  const int chest = body_id(nominal, "chest");
  const double mass0 = nominal.mj()->body_mass[chest];
  const double inertia0 = nominal.mj()->body_inertia[3 * chest + 1];
  SimConfig config;
  config.model_errors.mass.push_back({"chest", 1.1, false, 1.0, 1.0, "here"});
  Simulator sim(nominal, config);
  const mjModel* m = sim.model().mj();
  EXPECT_NE(m, nominal.mj());
  EXPECT_DOUBLE_EQ(m->body_mass[chest], 1.1 * mass0);
  EXPECT_DOUBLE_EQ(m->body_inertia[3 * chest + 1], 1.1 * inertia0);
  EXPECT_DOUBLE_EQ(nominal.mj()->body_mass[chest], mass0);  // untouched
  EXPECT_NEAR(sim.model().mass(), nominal.mass() + 0.1 * mass0, 1e-12);
  EXPECT_NEAR(sim.applied_model_errors().mass, sim.model().mass(), 1e-12);
  EXPECT_NEAR(sim.applied_model_errors().nominal_mass, nominal.mass(), 1e-12);
  // MuJoCo's derived subtree masses follow (mj_setConst), so the simulator's CoM is the true one.
  EXPECT_NEAR(m->body_subtreemass[nominal.root_body_id()], sim.model().mass(), 1e-9);
  EXPECT_LT((sim.com() - com_by_sum(m, sim.mj())).norm(), 1e-12);
  for (int b = 1; b < m->nbody; ++b) {
    if (b != chest) {
      EXPECT_EQ(m->body_mass[b], nominal.mj()->body_mass[b]) << b;
    }
  }
}

TEST(ModelErrors, WithoutErrorsTheSimulatorSharesTheNominalModel) {
  Simulator sim(hrp2());
  EXPECT_EQ(sim.model().mj(), hrp2().mj());
  EXPECT_DOUBLE_EQ(sim.applied_model_errors().mass, hrp2().mass());
}

TEST(ModelErrors, RandomFactorsPerBodyAreSeededAndInRange) {
  ModelErrors errors;
  errors.mass.push_back({kAllBodies, 1.0, true, 0.95, 1.05, "here"});
  AppliedModelErrors a, b, c;
  apply_model_errors(hrp2(), errors, 7, &a);
  apply_model_errors(hrp2(), errors, 7, &b);
  const robot::Model other = apply_model_errors(hrp2(), errors, 8, &c);
  const int nbody = hrp2().mj()->nbody;
  int differ = 0;
  double lo = 2.0, hi = 0.0;
  for (int i = 1; i < nbody; ++i) {
    EXPECT_EQ(a.mass_factor[i], b.mass_factor[i]);  // same seed, same factors
    EXPECT_GE(a.mass_factor[i], 0.95);
    EXPECT_LE(a.mass_factor[i], 1.05);
    differ += a.mass_factor[i] != c.mass_factor[i];
    lo = std::min(lo, a.mass_factor[i]);
    hi = std::max(hi, a.mass_factor[i]);
    EXPECT_DOUBLE_EQ(other.mj()->body_mass[i], c.mass_factor[i] * hrp2().mj()->body_mass[i]);
  }
  EXPECT_EQ(differ, nbody - 1);  // another seed draws other factors
  EXPECT_GT(hi - lo, 0.05);      // 31 draws spread over the range
  EXPECT_EQ(a.mass_factor[0], 1.0);
}

TEST(ModelErrors, FactorsOnOneBodyMultiply) {
  ModelErrors errors;
  errors.mass.push_back({"chest", 1.2, false, 1.0, 1.0, ""});
  errors.mass.push_back({kAllBodies, 0.5, false, 1.0, 1.0, ""});
  const robot::Model model = apply_model_errors(hrp2(), errors, 0);
  const int chest = body_id(hrp2(), "chest");
  EXPECT_DOUBLE_EQ(model.mj()->body_mass[chest], 0.6 * hrp2().mj()->body_mass[chest]);
  const int head = body_id(hrp2(), "head");
  EXPECT_DOUBLE_EQ(model.mj()->body_mass[head], 0.5 * hrp2().mj()->body_mass[head]);
}

TEST(ModelErrors, ComShiftMovesTheRobotCom) {
  const robot::Model& nominal = hrp2();
  const int chest = body_id(nominal, "chest");
  const Eigen::Vector3d offset(0.02, 0.0, 0.0);
  SimConfig config;
  config.model_errors.com_shift.push_back({"chest", offset, "here"});
  Simulator shifted(nominal, config);
  Simulator plain(nominal);
  // Δc = m_chest R_chest offset / M (the body's CoM moves by the offset in its own frame).
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(plain.mj()->xmat +
                                                                         9 * chest);
  const Eigen::Vector3d expected = nominal.mj()->body_mass[chest] * (R * offset) / nominal.mass();
  EXPECT_LT((shifted.com() - plain.com() - expected).norm(), 1e-12);
  EXPECT_GT(expected.x(), 0.005);  // ~6 mm forward: the chest is 17 of 58 kg
}

// Joint PD around half-sitting (as in test_sim.cpp), no gravity compensation.
Eigen::VectorXd hold_pose(const robot::Model& model, const Eigen::VectorXd& q,
                          const Eigen::VectorXd& v) {
  const Eigen::VectorXd q_ref = model.keyframe("half_sitting");
  const int n = model.num_actuated();
  Eigen::VectorXd tau(n);
  for (int i = 0; i < n; ++i) {
    const std::string& name = model.actuated_joint_names()[i];
    const bool leg = name.find("hip") != std::string::npos ||
                     name.find("knee") != std::string::npos ||
                     name.find("ankle") != std::string::npos;
    const double kp = leg ? 1500.0 : name.find("chest") != std::string::npos ? 1000.0 : 200.0;
    const double kd = leg ? 30.0 : name.find("chest") != std::string::npos ? 20.0 : 4.0;
    tau[i] = kp * (q_ref[7 + i] - q[7 + i]) - kd * v[6 + i];
  }
  return tau;
}

// The soles carry the changed weight: Σ f_z = M' g (mean over 1..2 s of standing).
TEST(ModelErrors, TheSolesCarryTheChangedWeight) {
  SimConfig config;
  config.model_errors.mass.push_back({kAllBodies, 1.3, false, 1.0, 1.0, ""});
  Simulator sim(hrp2(), config);
  double fz = 0.0;
  int samples = 0;
  while (sim.time() < 2.0) {
    sim.step(hold_pose(hrp2(), sim.q(), sim.v()), Eigen::VectorXd(), robot::SoleContacts{});
    ASSERT_FALSE(sim.fall().fell) << sim.fall().reason;
    if (sim.time() > 1.0) {
      fz += sim.sole_contact(Site::kLeftSole).force_world.z() +
            sim.sole_contact(Site::kRightSole).force_world.z();
      ++samples;
    }
  }
  const double weight = -1.3 * hrp2().mass() * hrp2().gravity().z();
  EXPECT_NEAR(fz / samples, weight, 0.02 * weight);
}

// Sliding: the standing robot given 0.2 m/s forward slides v²/(2 μ g) with a scaled friction,
// and hardly at all with the nominal one.
double slide_distance(double friction_scale) {
  SimConfig config;
  config.model_errors.friction_scale = friction_scale;
  Simulator sim(hrp2(), config);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(hrp2().nv());
  v[0] = 0.2;
  sim.reset(sim.q(), v);
  const Eigen::Vector3d start = sim.site_position(Site::kLeftSole);
  while (sim.time() < 1.0)
    sim.step(hold_pose(hrp2(), sim.q(), sim.v()), Eigen::VectorXd(), robot::SoleContacts{});
  return sim.site_position(Site::kLeftSole).x() - start.x();
}

TEST(ModelErrors, FrictionScaleChangesHowFarTheFeetSlide) {
  const double mu = 0.05 * 1.0;                           // the model's sliding friction is 1
  const double expected = 0.2 * 0.2 / (2.0 * mu * 9.81);  // 4.1 cm
  EXPECT_NEAR(slide_distance(0.05), expected, 0.3 * expected);
  EXPECT_LT(slide_distance(1.0), 0.005);
  ModelErrors errors;
  errors.friction_scale = 0.5;
  const robot::Model m = apply_model_errors(hrp2(), errors, 0);
  for (int i = 0; i < 3 * m.mj()->ngeom; ++i)
    EXPECT_DOUBLE_EQ(m.mj()->geom_friction[i], 0.5 * hrp2().mj()->geom_friction[i]);
}

TEST(ModelErrors, TorqueLimitScaleIsWhatTheSimulatorClampsTo) {
  SimConfig config;
  config.model_errors.torque_limit_scale = 0.5;
  Simulator sim(hrp2(), config);
  EXPECT_TRUE(sim.model().tau_max().isApprox(0.5 * hrp2().tau_max()));
  const Eigen::VectorXd tau = 10.0 * hrp2().tau_max();
  sim.step(tau, Eigen::VectorXd(), robot::SoleContacts{});
  EXPECT_TRUE(sim.applied_torque().isApprox(0.5 * hrp2().tau_max()));
  EXPECT_EQ(sim.clamped_count(), hrp2().num_actuated());
}

std::string error_of(const ModelErrors& errors) {
  try {
    apply_model_errors(hrp2(), errors, 0);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ModelErrors, BadEntriesAreNamedWithTheirOrigin) {
  ModelErrors unknown;
  unknown.mass.push_back({"torsoo", 1.1, false, 1.0, 1.0, "x.yaml:4: mass[0].body"});
  const std::string message = error_of(unknown);
  EXPECT_NE(message.find("x.yaml:4: mass[0].body: unknown body 'torsoo'"), std::string::npos)
      << message;
  EXPECT_NE(message.find("chest"), std::string::npos) << message;  // lists the bodies

  ModelErrors world;
  world.com_shift.push_back({"world", Eigen::Vector3d(0.01, 0, 0), "o"});
  EXPECT_NE(error_of(world).find("unknown body 'world'"), std::string::npos);

  ModelErrors zero;
  zero.mass.push_back({"chest", 0.0, false, 1.0, 1.0, "o"});
  EXPECT_NE(error_of(zero).find("o: expected a positive finite mass scale"), std::string::npos);

  ModelErrors range;
  range.mass.push_back({"chest", 1.0, true, 1.1, 0.9, "o"});
  EXPECT_NE(error_of(range).find("min <= max"), std::string::npos);

  ModelErrors friction;
  friction.friction_scale = -1.0;
  friction.friction_origin = "f";
  EXPECT_NE(error_of(friction).find("f: expected a positive finite friction scale"),
            std::string::npos);

  ModelErrors torque;
  torque.torque_limit_scale = std::nan("");
  EXPECT_NE(error_of(torque).find("torque limit scale"), std::string::npos);
}

}  // namespace
}  // namespace poise::sim
