// The estimators on their own (estimators.hpp): the velocity filter's noise reduction and its
// prediction, the disturbance observers' convergence to a constant disturbance with the time
// constant 1/gain, clipping and impulse rejection, the time-gap restart, and the default
// Estimators filling TickInputs.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <random>

#include "poise/robot/data.hpp"
#include "poise/robot/model.hpp"
#include "poise/wbc/controller.hpp"
#include "poise/wbc/estimators.hpp"

namespace poise::wbc {
namespace {

constexpr double kDt = 0.005;

TEST(VelocityFilter, ReducesWhiteNoiseToSqrtGainOverTwoMinusGain) {
  for (const double gain : {0.5, 0.2}) {
    VelocityFilter filter({gain}, 1);
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 1.0);
    const Eigen::VectorXd qdd = Eigen::VectorXd::Zero(1);
    Eigen::VectorXd v(1);
    double sum2 = 0.0;
    const int n = 200000;
    for (int k = 0; k < n + 100; ++k) {
      v[0] = noise(rng);
      const double out = filter.update(k * kDt, v, qdd)[0];
      if (k >= 100)  // past the start, where the filter begins at the measurement
        sum2 += out * out;
    }
    const double sigma = std::sqrt(sum2 / n);
    EXPECT_NEAR(sigma, std::sqrt(gain / (2.0 - gain)), 0.01) << "gain " << gain;
  }
}

TEST(VelocityFilter, FollowsAVelocityTheModelPredictsWithoutDelay) {
  VelocityFilter filter({0.3}, 2);
  const Eigen::VectorXd qdd = Eigen::Vector2d(1.5, -2.0);
  Eigen::VectorXd v = Eigen::Vector2d(0.1, 0.2);
  for (int k = 0; k < 100; ++k) {
    const Eigen::VectorXd& out = filter.update(k * kDt, v, qdd);
    EXPECT_LT((out - v).norm(), 1e-12) << "tick " << k;
    v += kDt * qdd;
  }
}

TEST(VelocityFilter, GainOneIsTheMeasurement) {
  VelocityFilter filter({1.0}, 3);
  const Eigen::VectorXd v = Eigen::Vector3d(1, 2, 3), qdd = Eigen::Vector3d::Zero();
  EXPECT_EQ(&filter.update(0.0, v, qdd), &v);
  EXPECT_EQ(&filter.update(kDt, v, qdd), &v);
}

TEST(VelocityFilter, AGapInTheClockRestartsFromTheMeasurement) {
  VelocityFilter filter({0.5}, 1);
  const Eigen::VectorXd qdd = Eigen::VectorXd::Zero(1);
  filter.update(0.0, Eigen::VectorXd::Constant(1, 0.0), qdd);
  // Within kMaxTickGap: filtered (half way), beyond it: the measurement itself.
  EXPECT_DOUBLE_EQ(filter.update(kMaxTickGap, Eigen::VectorXd::Constant(1, 1.0), qdd)[0], 0.5);
  EXPECT_DOUBLE_EQ(
      filter.update(2.0 * kMaxTickGap + 1e-6, Eigen::VectorXd::Constant(1, 3.0), qdd)[0], 3.0);
  // A clock that does not move forward restarts too.
  EXPECT_DOUBLE_EQ(filter.update(0.0, Eigen::VectorXd::Constant(1, -1.0), qdd)[0], -1.0);
  // reset(): the next update is the measurement.
  filter.update(kDt, Eigen::VectorXd::Constant(1, 0.0), qdd);
  filter.reset();
  EXPECT_DOUBLE_EQ(filter.update(2 * kDt, Eigen::VectorXd::Constant(1, 2.0), qdd)[0], 2.0);
}

TEST(EstimatorClock, ContinuesOnlyForwardAndWithinTheGap) {
  EXPECT_TRUE(continues(1.0, 1.0 + kDt));
  EXPECT_TRUE(continues(0.0, kMaxTickGap));
  EXPECT_FALSE(continues(0.0, kMaxTickGap + 1e-9));
  EXPECT_FALSE(continues(1.0, 1.0 + 2.0 * kMaxTickGap));
  EXPECT_FALSE(continues(1.0, 1.0));
  EXPECT_FALSE(continues(1.0, 0.9));
  EXPECT_FALSE(continues(1.0, std::nan("")));
}

// The joint observer's plant: the joint accelerates by the commanded q̈, plus d, minus the
// compensation d̂ (the torques of q̈ − d̂). Returns d̂ after `ticks`.
double joint_estimate_after(JointDisturbanceObserver& observer, double d, int ticks,
                            double t0 = 0.0) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(1);
  const Eigen::VectorXd qdd = Eigen::VectorXd::Constant(1, 0.3);
  for (int k = 0; k < ticks; ++k) {
    const double d_hat = observer.update(t0 + k * kDt, v, qdd)[0];
    v[0] += kDt * (qdd[0] + d - d_hat);
  }
  return observer.estimate()[0];
}

TEST(JointDisturbanceObserver, ConvergesToAConstantDisturbanceWithTimeConstantOneOverGain) {
  const double gain = 2.0, d = 0.5;
  JointDisturbanceObserver observer({gain, 10.0, 0.05}, 1);
  // One time constant (+ 1 tick: the first update only starts the observer): 1 − 1/e of d; six:
  // all of it.
  const int tau_ticks = static_cast<int>(std::lround(1.0 / gain / kDt));
  EXPECT_NEAR(joint_estimate_after(observer, d, tau_ticks + 1) / d, 1.0 - std::exp(-1.0), 0.005);
  observer.reset();
  EXPECT_NEAR(joint_estimate_after(observer, d, 6 * tau_ticks), d, 0.01);
  observer.reset();
  EXPECT_LT(std::abs(joint_estimate_after(observer, 0.0, 600)), 1e-12) << "the model is right";
}

TEST(JointDisturbanceObserver, IsClippedOffAndRejectsImpulses) {
  JointDisturbanceObserver clipped({2.0, 0.2, 0.05}, 1);
  EXPECT_NEAR(joint_estimate_after(clipped, 0.5, 600), 0.2, 1e-12);
  JointDisturbanceObserver off({0.0, 10.0, 0.05}, 1);
  EXPECT_FALSE(off.enabled());
  EXPECT_EQ(joint_estimate_after(off, 0.5, 100), 0.0);
  // A velocity jump of 0.2 rad/s in one tick (a push) is not a torque: d̂ stays 0.
  JointDisturbanceObserver observer({2.0, 10.0, 0.05}, 1);
  const Eigen::VectorXd qdd = Eigen::VectorXd::Zero(1);
  observer.update(0.0, Eigen::VectorXd::Zero(1), qdd);
  observer.update(kDt, Eigen::VectorXd::Constant(1, 0.2), qdd);
  for (int k = 2; k < 100; ++k)
    EXPECT_EQ(observer.update(k * kDt, Eigen::VectorXd::Constant(1, 0.2), qdd)[0], 0.0);
}

TEST(JointDisturbanceObserver, AGapRestartsFromTheMeasurementAndKeepsTheEstimate) {
  JointDisturbanceObserver observer({2.0, 10.0, 0.05}, 1);
  const double before = joint_estimate_after(observer, 0.5, 200);
  ASSERT_GT(before, 0.3);
  // 1 s later, at another velocity: v̂ starts from there, d̂ is what it was.
  const Eigen::VectorXd qdd = Eigen::VectorXd::Zero(1);
  EXPECT_EQ(observer.update(200 * kDt + 1.0, Eigen::VectorXd::Constant(1, 4.0), qdd)[0], before);
  observer.reset();
  EXPECT_EQ(observer.estimate()[0], 0.0);
}

// The CoM observer's plant: the CoM accelerates by what the model was asked for plus d.
Eigen::Vector2d com_estimate_after(ComDisturbanceObserver& observer, const Eigen::Vector2d& d,
                                   int ticks, double omega = 3.5) {
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  const Eigen::Vector2d a_m(0.2, -0.1);
  for (int k = 0; k < ticks; ++k) {
    observer.update(k * kDt, v, a_m, omega);
    v += kDt * (a_m + d);
  }
  return observer.estimate();
}

TEST(ComDisturbanceObserver, ConvergesToAConstantDisturbanceWithTimeConstantOneOverGain) {
  const double gain = 4.0;
  const Eigen::Vector2d d(0.3, -0.2);
  ComDisturbanceObserver observer({gain, 0.03, 0.03});
  const int tau_ticks = static_cast<int>(std::lround(1.0 / gain / kDt));
  // + 1: the first update only starts the observer.
  const Eigen::Vector2d one = com_estimate_after(observer, d, tau_ticks + 1);
  EXPECT_NEAR(one.x() / d.x(), 1.0 - std::exp(-1.0), 0.01);
  EXPECT_NEAR(one.y() / d.y(), 1.0 - std::exp(-1.0), 0.01);
  observer.reset();
  EXPECT_LT((com_estimate_after(observer, d, 8 * tau_ticks) - d).norm(), 1e-3);
}

TEST(ComDisturbanceObserver, IsClippedToTheOffsetAndOffByDefault) {
  const double omega = 3.5;
  ComDisturbanceObserver observer({4.0, 0.01, 0.03});
  const Eigen::Vector2d d_hat = com_estimate_after(observer, Eigen::Vector2d(1.0, 0.0), 400, omega);
  EXPECT_NEAR(d_hat.norm(), omega * omega * 0.01, 1e-9);
  ComDisturbanceObserver off(ComDisturbanceConfig{});
  EXPECT_FALSE(off.enabled());
  EXPECT_EQ(com_estimate_after(off, Eigen::Vector2d(1.0, 0.0), 100), Eigen::Vector2d::Zero());
}

TEST(EstimatorConfig, BadValuesNameTheField) {
  try {
    VelocityFilterConfig{1.5}.validate("ControllerConfig.velocity_filter");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ControllerConfig.velocity_filter.gain"),
              std::string::npos);
  }
  try {
    JointDisturbanceConfig{0.5, 10.0, -1.0}.validate("j");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("j.impulse"), std::string::npos);
  }
  EXPECT_THROW((ComDisturbanceConfig{0.0, std::nan(""), 0.03}.validate("c")),
               std::invalid_argument);
}

TEST(Estimators, FillTheTickInputsFromTheModelAtTheFilteredState) {
  const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  robot::Data data(model);
  const int nv = model.nv(), na = model.num_actuated();
  Estimators estimators({0.5}, {2.0, 10.0, 0.05}, {1.0, 0.03, 0.03}, nv);
  const Eigen::VectorXd q = model.keyframe("half_sitting");
  const Eigen::VectorXd qdd = Eigen::VectorXd::Zero(nv);
  TickInputs out;
  out.joint_disturbance = Eigen::VectorXd::Zero(na);
  out.contacts = {false, false};  // both soles in the air (no joint would be held anyway)
  EstimatorInputs in;
  in.q = &q;
  in.qdd = &qdd;
  in.omega = 3.0;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(nv);
  for (int k = 0; k < 3; ++k) {
    in.t = k * kDt;
    v.tail(na).setConstant(k == 0 ? 0.0 : 0.01);  // a joint velocity the model does not predict
    in.v = &v;
    const Eigen::VectorXd& used = estimators.velocity(in);
    data.update(q, used);
    estimators.estimate(in, data, out);
  }
  EXPECT_GT(out.joint_disturbance.minCoeff(), 0.0);
  EXPECT_EQ(out.joint_disturbance, estimators.joint_observer().estimate());
  EXPECT_EQ(out.com_disturbance, estimators.com_observer().estimate());
  EXPECT_EQ(out.com_offset, out.com_disturbance / 9.0);
  estimators.reset();
  EXPECT_EQ(estimators.joint_observer().estimate(), Eigen::VectorXd::Zero(na));
}

TEST(JointDisturbanceObserver, AHeldJointKeepsItsEstimate) {
  JointDisturbanceObserver observer({2.0, 10.0, 0.05}, 1);
  const double learnt = joint_estimate_after(observer, 0.5, 400);
  ASSERT_NEAR(learnt, 0.5, 0.01);
  // Held (its sole on the ground): whatever moves it, nothing integrates.
  const JointMask held = JointMask::Constant(1, true);
  const Eigen::VectorXd qdd = Eigen::VectorXd::Zero(1);
  double t = 400 * kDt;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(1);
  for (int k = 0; k < 200; ++k, t += kDt) {
    v[0] = 0.02 * std::sin(0.1 * k) + 0.001 * k;
    EXPECT_EQ(observer.update(t, v, qdd, &held)[0], learnt);
  }
  // Free again, at the same velocity: it goes on from the held value, not from what the contact
  // did to the joint meanwhile.
  const JointMask free = JointMask::Constant(1, false);
  EXPECT_NEAR(observer.update(t, v, qdd, &free)[0], learnt, 1e-12);
}

// The soles held while the last command acted hold the joints of their chains: on the
// HRP-2-like, each leg's six joints; the rest of the body is free.
TEST(Estimators, HoldTheEstimateOfTheJointsOfAHeldSolesChain) {
  const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  robot::Data data(model);
  const int nv = model.nv(), na = model.num_actuated();
  JointDisturbanceConfig holding{2.0, 10.0, 0.05};
  holding.hold_in_contact = true;
  Estimators estimators({1.0}, holding, {0.0, 0.03, 0.03}, nv);
  const Eigen::VectorXd q = model.keyframe("half_sitting");
  const Eigen::VectorXd qdd = Eigen::VectorXd::Zero(nv);
  TickInputs out;
  out.joint_disturbance = Eigen::VectorXd::Zero(na);
  EstimatorInputs in;
  in.q = &q;
  in.qdd = &qdd;
  in.omega = 3.0;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(nv);
  const auto run = [&](int first, int ticks) {
    for (int k = first; k < first + ticks; ++k) {
      in.t = k * kDt;
      v.tail(na).setConstant(0.001 * k);  // every joint accelerates, unpredicted
      in.v = &v;
      data.update(q, estimators.velocity(in));
      estimators.estimate(in, data, out);
    }
  };
  const auto leg = [&](const std::string& side) {  // its hip, knee and ankle joints
    JointMask m = JointMask::Constant(na, false);
    for (int i = 0; i < na; ++i) {
      const std::string& name = model.actuated_joint_names()[i];
      m[i] = name.rfind(side, 0) == 0 &&
             (name.find("hip") != std::string::npos || name.find("knee") != std::string::npos ||
              name.find("ankle") != std::string::npos);
    }
    return m;
  };
  const JointMask left = leg("left_"), right = leg("right_");
  ASSERT_EQ(left.count(), 6);
  ASSERT_EQ(right.count(), 6);
  out.contacts = {true, true};
  run(0, 20);
  for (int i = 0; i < na; ++i) {
    if (left[i] || right[i])
      EXPECT_EQ(out.joint_disturbance[i], 0.0) << model.actuated_joint_names()[i];
    else
      EXPECT_GT(out.joint_disturbance[i], 0.0) << model.actuated_joint_names()[i];
  }
  out.contacts = {true, false};  // the right foot lifts: its leg learns, the left holds
  run(20, 20);
  for (int i = 0; i < na; ++i) {
    if (left[i])
      EXPECT_EQ(out.joint_disturbance[i], 0.0) << model.actuated_joint_names()[i];
    else
      EXPECT_GT(out.joint_disturbance[i], 0.0) << model.actuated_joint_names()[i];
  }
  const JointDisturbanceConfig everywhere{2.0, 10.0, 0.05};  // the default: no hold
  Estimators unheld({1.0}, everywhere, {0.0, 0.03, 0.03}, nv);
  out.contacts = {true, true};
  in.t = 0.0;
  v.setZero();
  for (int k = 0; k < 20; ++k) {
    in.t = k * kDt;
    v.tail(na).setConstant(0.001 * k);
    in.v = &v;
    data.update(q, unheld.velocity(in));
    unheld.estimate(in, data, out);
  }
  EXPECT_GT(out.joint_disturbance.minCoeff(), 0.0) << "hold_in_contact off: every joint learns";
  EXPECT_FALSE(JointDisturbanceConfig{}.hold_in_contact);
}

// A user's estimation stage: the default one, plus a known joint disturbance on every joint.
class WithKnownJointDisturbance : public Estimators {
 public:
  using Estimators::Estimators;
  void estimate(const EstimatorInputs& in, const robot::Data& robot, TickInputs& out) override {
    Estimators::estimate(in, robot, out);
    out.joint_disturbance.array() += 0.25;
  }
};

TEST(Estimators, AControllerRunsTheEstimatorItIsGiven) {
  const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  ControllerConfig config;
  config.joint_disturbance.gain = 0.0;
  Controller c(model, config);
  EXPECT_THROW(c.set_estimator(nullptr), std::invalid_argument);
  const Eigen::VectorXd q = model.keyframe("half_sitting");
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(model.nv());
  c.reset(0.0, q, v);
  ASSERT_TRUE(c.tick(0.0, q, v).ok);
  EXPECT_EQ(c.report().joint_disturbance_max, 0.0);
  const Eigen::VectorXd tau_default = c.tau();
  c.set_estimator(std::make_unique<WithKnownJointDisturbance>(
      config.velocity_filter, config.joint_disturbance, config.com_disturbance, model.nv()));
  c.reset(0.0, q, v);
  ASSERT_TRUE(c.tick(0.0, q, v).ok);
  EXPECT_EQ(c.report().joint_disturbance_max, 0.25);
  // The torques are those of q̈ − d̂: M_aa d̂ less than without it (same state, same solve).
  const int na = model.num_actuated();
  const Eigen::VectorXd expected = tau_default - c.robot_data().M().bottomRightCorner(na, na) *
                                                     Eigen::VectorXd::Constant(na, 0.25);
  EXPECT_LT((c.tau() - expected).norm(), 1e-9 * (1.0 + tau_default.norm()));
}

}  // namespace
}  // namespace poise::wbc
