// Tests of the task types that act on the point-mass preview's variables (its CoPs, footsteps,
// the CoM acceleration now and the swing cubic), built through the registry as the controller
// builds them: each row against the preview's own affine rows or finite differences of the
// robot's velocities.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <Eigen/Geometry>

#include <string>

#include "poise/robot/data.hpp"
#include "poise/wbc/task.hpp"
#include "task_bench.hpp"

namespace poise::wbc {
namespace {

using namespace task_bench;

TEST(ComCoupling, RowsEqualTheComAccelerationMinusComAcc0) {
  const State s = generic_state(6);
  Bench b(s);
  const auto f = b.fill(b.make("com_coupling"));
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

TEST(SwingCoupling, RowsTrackTheCubicAccelerationOfTheLandingPoint) {
  const State s = generic_state(12);
  Bench b(s, 0.5);  // t = 0.5: single support on the right foot, the left foot swings
  ASSERT_TRUE(b.preview.swing_active());
  ASSERT_EQ(b.preview.phase().swing, walk::Foot::kLeft);
  const auto f = b.fill(b.make("swing_coupling"));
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

// The point-mass CoP now, z₀ = c − c̈₀/ω², against the support valid now: the stance sole's CoP
// box in single support, the box around both feet's boxes in double support. c̈₀ is chosen to put
// z₀ on a given point (the other preview variables zero).
TEST(CurrentCop, BoundsThePointMassCopNowToTheSupport) {
  auto satisfied = [](const Bench::Filled& rows, const Eigen::VectorXd& x) {
    const Eigen::VectorXd v = rows.A * x;
    return ((v - rows.lower).array() >= -1e-9).all() && ((rows.upper - v).array() >= -1e-9).all();
  };
  for (const double t : {0.5, 0.1}) {  // single support (right stance), initial double support
    Bench b(generic_state(26), t);
    const walk::Phase& phase = b.preview.phase();
    ASSERT_EQ(phase.double_support, t < 0.3);
    const auto f = b.fill(b.make("current_cop"));
    const walk::AffineRows& z0 = b.preview.current_cop();
    auto x_with_cop_at = [&](const Eigen::Vector2d& target) {
      const Eigen::Matrix2d A = z0.A.leftCols(2);  // z₀ depends on c̈₀ only
      EXPECT_EQ(z0.A.rightCols(z0.A.cols() - 2).norm(), 0.0);
      Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
      x.segment<2>(b.layout.preview.offset) = A.inverse() * (target - z0.b);
      return x;
    };
    const walk::Footstep& stance = b.feet.of(phase.support);
    const Eigen::Matrix2d R = stance.R_world_foot();
    const Eigen::Vector2d half = b.preview.config().cop_half_size;
    auto at = [&](double sx, double sy) {  // a point of the stance sole's box, scaled
      return Eigen::Vector2d(stance.p_world + R * Eigen::Vector2d(sx * half.x(), sy * half.y()));
    };
    for (const double sx : {-1.0, 1.0}) {
      for (const double sy : {-1.0, 1.0}) {
        EXPECT_TRUE(satisfied(f, x_with_cop_at(at(0.9 * sx, 0.9 * sy)))) << t;
        EXPECT_FALSE(satisfied(f, x_with_cop_at(at(1.1 * sx, 0.0)))) << t;
      }
    }
    const walk::Footstep& other = b.feet.of(walk::other(phase.support));
    const Eigen::Vector2d middle = 0.5 * (stance.p_world + other.p_world);
    const Eigen::Vector2d beyond = other.p_world + 1.2 * (other.p_world - stance.p_world);
    // Between the feet: inside the double support's box, outside the single support's.
    EXPECT_EQ(satisfied(f, x_with_cop_at(middle)), phase.double_support) << t;
    EXPECT_FALSE(satisfied(f, x_with_cop_at(beyond))) << t;
  }
}

TEST(PreviewUnits, CopyTheAffineRowsOfThePreview) {
  Bench b(generic_state(23));
  const Eigen::VectorXd x = random_vector(b.layout.num_variables, 24, 0.1);
  const Eigen::VectorXd w = x.segment(b.layout.preview.offset, b.layout.preview.size);
  const auto cap = b.fill(b.make("capturability"));
  EXPECT_LT(((cap.A * x - cap.lower) - b.preview.capturability().value(w)).norm(), 1e-12);
  const auto cen = b.fill(b.make("cop_centering"));
  EXPECT_LT(((cen.A * x - cen.lower) - b.preview.cop_centering().value(w)).norm(), 1e-12);
  const auto vel = b.fill(b.make("cop_velocity"));
  EXPECT_LT(((vel.A * x - vel.lower) - b.preview.cop_velocity_rows().value(w)).norm(), 1e-12);
  // Preview rows never touch the whole-body variables.
  EXPECT_EQ(cap.A.leftCols(b.layout.preview.offset).norm(), 0.0);
}

// cop_bounds and step_bounds: simple bounds on the preview's CoPs (eq. 11) and footsteps
// (eq. 12), each variable once, with the preview's own box, and their warm-start shifts and
// the pairs whose states they keep.
TEST(PreviewBounds, CopAndStepBoundsAreThePreviewsBoxes) {
  Bench b(generic_state(25), 0.5);
  const walk::Preview& p = b.preview;
  const auto check = [&](const char* type, int count, auto index_of, int shift) {
    SCOPED_TRACE(type);
    const auto unit = b.make(type);
    ASSERT_EQ(unit->kind(), RowKind::kBounds);
    const int n = unit->rows(b.layout, p);
    ASSERT_EQ(n, 2 * count);
    Eigen::VectorXi index(n);
    Eigen::VectorXd lower(n), upper(n);
    unit->fill_bounds(b.in, BoundRows{index, lower, upper});
    for (int k = 0; k < count; ++k) {
      for (int a = 0; a < 2; ++a) {
        const int w = index_of(k) + a;
        EXPECT_EQ(index[2 * k + a], b.layout.preview.offset + w);
        EXPECT_EQ(lower[2 * k + a], p.lower()[w]);
        EXPECT_EQ(upper[2 * k + a], p.upper()[w]);
      }
    }
    EXPECT_EQ(unit->warm_start_shift(p), shift);
    for (int k = 0; k < count; ++k) {
      const bool kept = std::string(type) == "cop_bounds" ? p.cop_support_kept(k) : !p.retimed();
      EXPECT_EQ(unit->warm_start_keeps(p, k), kept) << "pair " << k;
    }
  };
  check(
      "cop_bounds", p.intervals(), [&](int k) { return p.cop_index(k); }, p.cop_shift());
  check(
      "step_bounds", p.max_steps(), [&](int j) { return p.step_index(j); }, p.step_shift());
  // A CoP box has a finite width: the bounds are not left open.
  EXPECT_LT(p.upper()[p.cop_index(0)] - p.lower()[p.cop_index(0)], 1.0);
}

// swing_jerk: the preview's jerk rows of the swing cubic (eq. 20) in single support, inert in
// double support.
TEST(SwingJerk, RowsAreThePreviewsJerkInASwingAndInertOtherwise) {
  Bench swing(generic_state(26), 0.5);
  ASSERT_TRUE(swing.preview.swing_active());
  const Eigen::VectorXd x = random_vector(swing.layout.num_variables, 27, 0.1);
  const Eigen::VectorXd w = x.segment(swing.layout.preview.offset, swing.layout.preview.size);
  const auto f = swing.fill(swing.make("swing_jerk"));
  ASSERT_EQ(f.A.rows(), 3);
  EXPECT_LT(((f.A * x - f.lower) - swing.preview.swing_jerk().value(w)).norm(), 1e-12);
  EXPECT_EQ(f.A.leftCols(swing.layout.preview.offset).norm(), 0.0);

  Bench standing(generic_state(26), 0.0);
  ASSERT_FALSE(standing.preview.swing_active());
  const auto g = standing.fill(standing.make("swing_jerk"));
  EXPECT_EQ(g.A.norm(), 0.0);
  EXPECT_TRUE((g.lower.array() == -hls::kInfinity).all());
}

// swing_orientation: the swing sole's angular acceleration (finite differences) against a PD to
// the planned step's yaw, flat (eq. 16, rotation); inert in double support.
TEST(SwingOrientation, DrivesTheSwingSoleFlatAtThePlannedYaw) {
  const State s = generic_state(29);
  Bench b(s, 0.5);
  ASSERT_TRUE(b.preview.swing_active());
  ASSERT_EQ(b.preview.phase().swing, walk::Foot::kLeft);
  ASSERT_GT(b.preview.steps_in_horizon(), 0);
  const double kp = 40.0, kd = 5.0;
  const auto f = b.fill(b.make("swing_orientation", {{"kp", kp}, {"kd", kd}}));
  const Eigen::VectorXd qdd = random_vector(hrp2().nv(), 30, 2.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.layout.num_variables);
  x.head(hrp2().nv()) = qdd;
  const Eigen::VectorXd fd = fd_acceleration(s, qdd, [](const robot::Data& d) {
    return Eigen::VectorXd(d.frame(robot::Site::kLeftSole).velocity.tail<3>());
  });
  const robot::Frame& sole = b.data.frame(robot::Site::kLeftSole);
  const Eigen::Matrix3d R_ref =
      Eigen::AngleAxisd(b.preview.planned_yaw(0), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d wanted =
      kp * orientation_error(R_ref, sole.R_world) - kd * sole.velocity.tail<3>();
  EXPECT_LT(((f.A * x - f.lower) - (fd - wanted)).norm(), 1e-4 * (1 + fd.norm()));

  Bench standing(s, 0.0);
  ASSERT_FALSE(standing.preview.swing_active());
  EXPECT_EQ(standing.fill(standing.make("swing_orientation")).A.norm(), 0.0);
}

}  // namespace
}  // namespace poise::wbc
