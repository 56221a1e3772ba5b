// Sensor noise, command delay and torque noise between the controller and the simulated robot:
// the sample statistics of the noise against its σ, the quaternion kept on the manifold, the
// delay line against a reference queue, seeds and independent streams.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <deque>

#include "poise/robot/model.hpp"
#include "poise/sim/disturbances.hpp"
#include "poise/sim/random.hpp"

namespace poise::sim {
namespace {

const robot::Model& hrp2() {
  static const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  return model;
}

Eigen::Quaterniond quat(const Eigen::VectorXd& q) {
  return Eigen::Quaterniond(q[3], q[4], q[5], q[6]);
}

struct Moments {
  double sum = 0.0, squares = 0.0;
  int n = 0;
  void add(double x) {
    sum += x;
    squares += x * x;
    ++n;
  }
  double mean() const { return sum / n; }
  double stddev() const { return std::sqrt(squares / n - mean() * mean()); }
};

TEST(Disturbances, WithoutAnyTheyPassValuesThrough) {
  Disturbances d(hrp2(), DisturbanceConfig{}, 1);
  const Eigen::VectorXd q = hrp2().keyframe("half_sitting");
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(hrp2().nv(), -1, 1);
  d.measure(q, v);
  EXPECT_EQ(d.q(), q);
  EXPECT_EQ(d.v(), v);
  const Eigen::VectorXd tau = Eigen::VectorXd::LinSpaced(hrp2().num_actuated(), -5, 5);
  d.command(tau, v);
  EXPECT_EQ(d.tau(), tau);
  EXPECT_EQ(d.qdd(), v);
  d.command(tau, Eigen::VectorXd());
  EXPECT_TRUE(d.qdd().isZero());
}

TEST(Disturbances, SensorNoiseHasTheConfiguredDeviationsAndKeepsAUnitQuaternion) {
  DisturbanceConfig config;
  config.sensor = {1e-3, 2e-2, 3e-3, 4e-3, 5e-2, 6e-2};
  Disturbances d(hrp2(), config, 42);
  Eigen::VectorXd q = hrp2().keyframe("half_sitting");
  // A tilted, turned base: the noise must be applied in the body frame on any orientation.
  const Eigen::Quaterniond base(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  q.segment<4>(3) << base.w(), base.x(), base.y(), base.z();
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(hrp2().nv());
  Moments joint_q, joint_v, base_p, base_r, base_lin, base_ang;
  double worst_norm = 0.0;
  for (int tick = 0; tick < 4000; ++tick) {
    d.measure(q, v);
    const Eigen::VectorXd& qm = d.q();
    const Eigen::VectorXd& vm = d.v();
    for (int i = 7; i < hrp2().nq(); ++i)
      joint_q.add(qm[i] - q[i]);
    for (int i = 6; i < hrp2().nv(); ++i)
      joint_v.add(vm[i] - v[i]);
    for (int k = 0; k < 3; ++k) {
      base_p.add(qm[k] - q[k]);
      base_lin.add(vm[k] - v[k]);
      base_ang.add(vm[3 + k] - v[3 + k]);
    }
    worst_norm = std::max(worst_norm, std::abs(qm.segment<4>(3).norm() - 1.0));
    // δ = log(base⁻¹ measured), the body-frame rotation vector.
    const Eigen::AngleAxisd delta(base.conjugate() * quat(qm));
    const Eigen::Vector3d rv = delta.angle() * delta.axis();
    for (int k = 0; k < 3; ++k)
      base_r.add(rv[k]);
  }
  EXPECT_LT(worst_norm, 1e-12);
  const auto expect_sigma = [](const Moments& m, double sigma, const char* what) {
    // 12000+ samples: the standard error of σ̂ is ~σ/155, of the mean ~σ/110.
    EXPECT_NEAR(m.stddev(), sigma, 0.03 * sigma) << what;
    EXPECT_NEAR(m.mean(), 0.0, 0.04 * sigma) << what;
  };
  expect_sigma(joint_q, 1e-3, "joint position");
  expect_sigma(joint_v, 2e-2, "joint velocity");
  expect_sigma(base_p, 3e-3, "base position");
  expect_sigma(base_r, 4e-3, "base orientation (rotation vector, body frame)");
  expect_sigma(base_lin, 5e-2, "base linear velocity");
  expect_sigma(base_ang, 6e-2, "base angular velocity");
}

TEST(Disturbances, SameSeedSameNoiseOtherSeedOtherNoise) {
  DisturbanceConfig config;
  config.sensor.joint_position = 1e-3;
  config.torque.absolute = 0.5;
  Disturbances a(hrp2(), config, 5), b(hrp2(), config, 5), c(hrp2(), config, 6);
  const Eigen::VectorXd q = hrp2().keyframe("half_sitting");
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(hrp2().nv());
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(hrp2().num_actuated());
  for (int tick = 0; tick < 10; ++tick) {
    for (Disturbances* d : {&a, &b, &c}) {
      d->measure(q, v);
      d->command(tau, v);
    }
    EXPECT_EQ(a.q(), b.q());
    EXPECT_EQ(a.tau(), b.tau());
    EXPECT_NE(a.q(), c.q());
    EXPECT_NE(a.tau(), c.tau());
  }
  // reset() starts the same sequence again.
  Disturbances fresh(hrp2(), config, 5);
  fresh.measure(q, v);
  a.reset();
  a.measure(q, v);
  EXPECT_EQ(a.q(), fresh.q());
}

TEST(Disturbances, StreamsAreIndependent) {
  // Torque noise on or off does not change the sensor noise drawn with the same seed.
  DisturbanceConfig sensor_only;
  sensor_only.sensor.joint_velocity = 1e-2;
  DisturbanceConfig both = sensor_only;
  both.torque.relative = 0.1;
  Disturbances a(hrp2(), sensor_only, 9), b(hrp2(), both, 9);
  const Eigen::VectorXd q = hrp2().keyframe("half_sitting");
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(hrp2().nv());
  const Eigen::VectorXd tau = Eigen::VectorXd::Ones(hrp2().num_actuated());
  for (int tick = 0; tick < 20; ++tick) {
    a.measure(q, v);
    b.measure(q, v);
    a.command(tau, v);
    b.command(tau, v);
    ASSERT_EQ(a.v(), b.v()) << tick;
  }
  EXPECT_NE(a.tau(), b.tau());
  // The streams of one seed differ from each other.
  std::mt19937_64 s = make_generator(3, RandomStream::kSensorNoise);
  std::mt19937_64 t = make_generator(3, RandomStream::kTorqueNoise);
  EXPECT_NE(s(), t());
}

TEST(Disturbances, DelayActsLikeAQueueOfNTicks) {
  for (int delay : {1, 2, 5}) {
    DisturbanceConfig config;
    config.delay_ticks = delay;
    Disturbances d(hrp2(), config, 0);
    std::deque<Eigen::VectorXd> queue;  // reference: what was commanded, oldest first
    Eigen::VectorXd first;
    for (int tick = 0; tick < 20; ++tick) {
      const Eigen::VectorXd tau = Eigen::VectorXd::Constant(hrp2().num_actuated(), tick + 1.0);
      const Eigen::VectorXd qdd = Eigen::VectorXd::Constant(hrp2().nv(), -(tick + 1.0));
      d.command(tau, qdd);
      queue.push_back(tau);
      const Eigen::VectorXd expected = tick >= delay ? queue[tick - delay] : queue.front();
      EXPECT_EQ(d.tau(), expected) << "delay " << delay << ", tick " << tick;
      EXPECT_EQ(d.qdd(), -expected.head(1).replicate(hrp2().nv(), 1)) << tick;
    }
    // reset() empties the line: the next command acts at once until the line has filled.
    d.reset();
    const Eigen::VectorXd tau = Eigen::VectorXd::Constant(hrp2().num_actuated(), 99.0);
    d.command(tau, Eigen::VectorXd());
    EXPECT_EQ(d.tau(), tau);
  }
}

TEST(Disturbances, TorqueNoiseIsAbsolutePlusRelative) {
  const int n = hrp2().num_actuated();
  const Eigen::VectorXd tau = Eigen::VectorXd::Constant(n, 20.0);
  const auto moments = [&](double absolute, double relative) {
    DisturbanceConfig config;
    config.torque = {absolute, relative};
    Disturbances d(hrp2(), config, 11);
    Moments m;
    for (int tick = 0; tick < 1000; ++tick) {
      d.command(tau, Eigen::VectorXd());
      for (int i = 0; i < n; ++i)
        m.add(d.tau()[i] - tau[i]);
    }
    return m;
  };
  const Moments absolute = moments(0.5, 0.0);
  EXPECT_NEAR(absolute.stddev(), 0.5, 0.015);
  EXPECT_NEAR(absolute.mean(), 0.0, 0.02);
  const Moments relative = moments(0.0, 0.1);  // σ = 0.1 × 20 N·m
  EXPECT_NEAR(relative.stddev(), 2.0, 0.06);
  const Moments both = moments(0.5, 0.1);  // independent: variances add
  EXPECT_NEAR(both.stddev(), std::sqrt(0.25 + 4.0), 0.07);
}

TEST(Disturbances, BadConfigurationsAreNamed) {
  DisturbanceConfig config;
  config.sensor.joint_velocity = -1.0;
  EXPECT_THROW(
      {
        try {
          Disturbances(hrp2(), config, 0);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("sensor.joint_velocity"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  config = {};
  config.delay_ticks = -1;
  EXPECT_THROW(Disturbances(hrp2(), config, 0), std::invalid_argument);
  config = {};
  config.torque.absolute = INFINITY;
  EXPECT_THROW(Disturbances(hrp2(), config, 0), std::invalid_argument);
  Disturbances d(hrp2(), DisturbanceConfig{}, 0);
  EXPECT_THROW(d.measure(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)),
               std::invalid_argument);
  EXPECT_THROW(d.command(Eigen::VectorXd::Zero(3), Eigen::VectorXd()), std::invalid_argument);
}

}  // namespace
}  // namespace poise::sim
