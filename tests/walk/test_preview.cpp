// Point-mass preview: discretisation, condensing, frames, bounds, capturability, warm start.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "poise/walk/preview.hpp"
#include "preview_fixture.hpp"

namespace poise::walk {
namespace {

using testing::cop_of;
using testing::random_w;
using testing::simulate;
using testing::some_swing;

// Matrix exponential by scaling and squaring of a Taylor series: an independent reference.
Eigen::Matrix4d expm(const Eigen::Matrix4d& M) {
  const int squarings = 10;
  const Eigen::Matrix4d S = M / std::pow(2.0, squarings);
  Eigen::Matrix4d result = Eigen::Matrix4d::Identity(), term = Eigen::Matrix4d::Identity();
  for (int i = 1; i < 20; ++i) {
    term = term * S / i;
    result += term;
  }
  for (int i = 0; i < squarings; ++i) {
    result = result * result;
  }
  return result;
}

// Exact simulation of one axis over `duration` with ż constant, by the matrix exponential in long
// double: the capturability test runs open loop for seconds, where the cancelled unstable mode
// amplifies any error by e^{ωt}.
using Vector3l = Eigen::Matrix<long double, 3, 1>;
Vector3l simulate_exact(const Vector3l& x, long double cop_rate, long double duration,
                        long double omega) {
  using Matrix4l = Eigen::Matrix<long double, 4, 4>;
  Matrix4l M = Matrix4l::Zero();
  M(0, 1) = 1.0L;
  M(1, 2) = 1.0L;
  M(2, 1) = omega * omega;
  M(2, 3) = -omega * omega;
  const int squarings = 8;
  const Matrix4l S = M * duration / std::pow(2.0L, squarings);
  Matrix4l E = Matrix4l::Identity(), term = Matrix4l::Identity();
  for (int i = 1; i < 25; ++i) {
    term = (term * S / static_cast<long double>(i)).eval();
    E += term;
  }
  for (int i = 0; i < squarings; ++i) {
    E = (E * E).eval();
  }
  return E.topLeftCorner<3, 3>() * x + E.topRightCorner<3, 1>() * cop_rate;
}

TEST(Discretize, MatchesReferenceCheckValues) {
  const double omega = std::sqrt(9.8 / 0.814);
  const IntervalModel model = discretize(omega, 0.1);
  Eigen::Matrix3d A_expected;
  A_expected << 1.0201867, 0.10201867, 0.0033736, 0.6080293, 1.0608029, 0.0515150, 12.282345,
      1.2282345, 0.0406163;
  const Eigen::Vector3d B_expected(-0.0201867, -0.6080293, -12.282345);
  // The reference prints 7-8 significant digits.
  EXPECT_LT((model.A - A_expected).cwiseAbs().maxCoeff(), 1e-6) << model.A;
  EXPECT_LT((model.B - B_expected).cwiseAbs().maxCoeff(), 1e-5) << model.B.transpose();
}

TEST(Discretize, EqualsMatrixExponentialAndKeepsTheCopExact) {
  for (double duration : {0.1, 0.037, 1e-3}) {
    const double omega = std::sqrt(9.81 / 0.814);
    const IntervalModel model = discretize(omega, duration);
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    M(0, 1) = 1.0;
    M(1, 2) = 1.0;
    M(2, 1) = omega * omega;
    M(2, 3) = -omega * omega;
    const Eigen::Matrix4d E = expm(M * duration);
    EXPECT_LT((model.A_zoh - E.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((model.B_zoh - E.topRightCorner<3, 1>()).cwiseAbs().maxCoeff(), 1e-12);
    // The CoP at the end of the interval is exactly the input z_end.
    const Eigen::RowVector3d D(1.0, 0.0, -1.0 / (omega * omega));
    EXPECT_LT((D * model.A).norm(), 1e-12);
    EXPECT_NEAR(D * model.B, 1.0, 1e-12);
  }
  EXPECT_THROW(discretize(0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(discretize(3.0, -0.1), std::invalid_argument);
}

struct Scenario {
  PreviewConfig config;
  GaitConfig gait;
  Footholds feet;
};

Scenario rotated_scenario() {
  Scenario s;
  s.config.turn_per_step = 0.05;
  s.feet.right.p_world = Eigen::Vector2d(0.3, -0.1);
  s.feet.right.yaw = 0.2;
  s.feet.left.p_world = Eigen::Vector2d(0.25, 0.12);
  s.feet.left.yaw = 0.1;
  return s;
}

// Every quantity against a step-by-step RK4 simulation of the continuous model, for random
// decision variables, at times in every phase and with partial first intervals.
TEST(Preview, CondensedPreviewEqualsSimulation) {
  std::mt19937 rng(7);
  Scenario s = rotated_scenario();
  Preview preview(s.config, GaitTimeline(s.gait));
  const double omega = preview.omega();
  const int n = preview.intervals();
  for (double t : {0.0, 0.1, 0.29, 0.537, 0.999, 1.0, 1.034, 1.85, 2.77}) {
    SCOPED_TRACE(t);
    const Eigen::Vector2d com(0.27, 0.01), com_velocity(0.3, -0.2);
    const SwingState swing = some_swing(rng);
    preview.update(t, com, com_velocity, s.feet, &swing);
    const double first = std::ceil((t + 1e-9) / 0.1 + 1e-12) * 0.1 - t;
    EXPECT_NEAR(preview.interval_duration(0), first < 1e-9 ? 0.1 : first, 1e-9);
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd w = random_w(preview, rng);
      const Eigen::VectorXd z = preview.cop_positions().value(w);
      const Eigen::VectorXd states = preview.com_states().value(w);
      const Eigen::VectorXd rates = preview.cop_velocities().value(w);
      const Eigen::VectorXd rate_rows = preview.cop_velocity_rows().value(w);
      const Eigen::VectorXd capture = preview.capturability().value(w);
      const Eigen::VectorXd cop_now = preview.current_cop().value(w);
      for (int axis = 0; axis < 2; ++axis) {
        Eigen::Vector3d x(com[axis], com_velocity[axis], w[preview.com_acc_index() + axis]);
        double z_previous = cop_of(x, omega);
        EXPECT_NEAR(cop_now[axis], z_previous, 1e-12);
        for (int k = 0; k < n; ++k) {
          const double duration = preview.interval_duration(k);
          const double z_end = z[2 * k + axis];
          const double rate = (z_end - z_previous) / duration;
          x = simulate(x, rate, duration, omega);
          for (int order = 0; order < 3; ++order) {
            EXPECT_NEAR(states[Preview::state_row(k, axis, order)], x[order],
                        1e-9 * std::max(1.0, std::abs(x[order])))
                << "k " << k << " axis " << axis << " order " << order;
          }
          EXPECT_NEAR(cop_of(x, omega), z_end, 1e-9);  // the CoP input lands where it should
          EXPECT_NEAR(rates[2 * k + axis], rate, 1e-9 * std::max(1.0, std::abs(rate)));
          EXPECT_NEAR(rate_rows[2 * k + axis], (z_end - z_previous) / 0.1, 1e-9);
          z_previous = z_end;
        }
        EXPECT_NEAR(capture[axis], x[1] + x[2] / omega, 1e-8);
      }
    }
  }
}

Eigen::Matrix2d rot(double yaw) {
  Eigen::Matrix2d R;
  R << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
  return R;
}

// World CoPs rebuilt by hand from the schedule (t = 0.537: single support on the right foot, step
// 0 (left) lands at 1.0, step 1 (right) at 1.8, horizon up to 2.1).
TEST(Preview, CopFramesFollowTheFootstepChain) {
  std::mt19937 rng(3);
  Scenario s = rotated_scenario();
  Preview preview(s.config, GaitTimeline(s.gait));
  const SwingState swing = some_swing(rng);
  preview.update(0.537, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), s.feet, &swing);
  ASSERT_EQ(preview.steps_in_horizon(), 2);
  ASSERT_EQ(preview.first_variable_step(), 0);
  EXPECT_NEAR(preview.interval_end_time(preview.intervals() - 1), 2.1, 1e-12);
  const Eigen::VectorXd w = random_w(preview, rng);
  const double yaw0 = s.feet.right.yaw;
  const Eigen::Vector2d p_right = s.feet.right.p_world;
  const Eigen::Vector2d p0 = p_right + rot(yaw0) * w.segment<2>(preview.step_index(0));
  const Eigen::Vector2d p1 = p0 + rot(yaw0 + 0.05) * w.segment<2>(preview.step_index(1));
  const Eigen::VectorXd z = preview.cop_positions().value(w);
  for (int k = 0; k < preview.intervals(); ++k) {
    const double t_end = 0.6 + 0.1 * k;
    Eigen::Vector2d origin;
    double yaw;
    if (t_end < 1.0 + 1e-9) {
      origin = p_right, yaw = yaw0;  // SS of step 0 on the right foot
    } else if (t_end < 1.8 + 1e-9) {
      origin = p0, yaw = yaw0 + 0.05;  // TDS and SS on the left foot of step 0
    } else {
      origin = p1, yaw = yaw0 + 0.1;  // right foot of step 1
    }
    const Eigen::Vector2d expected = origin + rot(yaw) * w.segment<2>(preview.cop_index(k));
    EXPECT_LT((z.segment<2>(2 * k) - expected).norm(), 1e-12) << "k " << k;
    EXPECT_TRUE(preview.lower().segment<2>(preview.cop_index(k)).isApprox(-s.config.cop_half_size));
    EXPECT_TRUE(preview.upper().segment<2>(preview.cop_index(k)).isApprox(s.config.cop_half_size));
  }
  const std::vector<Footstep> steps = preview.footsteps(w);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_LT((steps[0].p_world - p0).norm(), 1e-12);
  EXPECT_LT((steps[1].p_world - p1).norm(), 1e-12);
  EXPECT_EQ(steps[0].foot, Foot::kLeft);
  EXPECT_EQ(steps[1].foot, Foot::kRight);
  // Footstep bounds: the left foot lands to the left of the right one, and vice versa.
  const Eigen::VectorXd& lo = preview.lower();
  const Eigen::VectorXd& hi = preview.upper();
  EXPECT_DOUBLE_EQ(lo[preview.step_index(0)], -0.2);
  EXPECT_DOUBLE_EQ(hi[preview.step_index(0)], 0.2);
  EXPECT_DOUBLE_EQ(lo[preview.step_index(0) + 1], 0.19);
  EXPECT_DOUBLE_EQ(hi[preview.step_index(0) + 1], 0.30);
  EXPECT_DOUBLE_EQ(lo[preview.step_index(1) + 1], -0.30);
  EXPECT_DOUBLE_EQ(hi[preview.step_index(1) + 1], -0.19);
  EXPECT_TRUE(std::isinf(lo[preview.com_acc_index()]) && lo[preview.com_acc_index()] < 0);
  EXPECT_TRUE(std::isinf(hi[preview.com_acc_index() + 1]) && hi[preview.com_acc_index()] > 0);
  // Eq. 21 rows are ẑ itself.
  EXPECT_TRUE(preview.cop_centering().value(w).isApprox(
      w.segment(preview.cop_index(0), 2 * preview.intervals())));
}

// A timeline without steps: standing in double support for ever.
GaitConfig standing_gait() {
  GaitConfig gait;
  gait.num_steps = 0;
  return gait;
}

// Feet whose yaws differ a little (as measured in physics) still span one support, shrunk by
// the angle times the sole box's half diagonal; beyond aligned_yaw_tolerance, one foot's box.
// Standing, the support is sheared along the line between the centres; with a step coming, the
// box without shear.
TEST(Preview, NearlyAlignedFeetSpanAShrunkSupport) {
  PreviewConfig config;
  Footholds feet;  // (0, ±0.095)
  feet.left.yaw = 0.01;
  Preview preview(config, GaitTimeline(standing_gait()));
  preview.update(0.1, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet);
  const double shrink = 0.01 * config.cop_half_size.norm();
  // Half the offset between the feet in the left foot's frame; the support is sheared by
  // dx/dy so that both centres lie on its axis.
  const double dx = 0.095 * std::sin(0.01), dy = 0.095 * std::cos(0.01);
  const double shear = dx / dy;
  const double width = 0.0686 - dx * 0.029 / dy - shrink * std::sqrt(1.0 + shear * shear);
  const int k = 0;
  const CopSupport& support = preview.cop_support(k);
  EXPECT_TRUE(support.origin_world.isZero());
  EXPECT_TRUE(support.world_from_support.isApprox(
      yaw_rotation(0.01) * (Eigen::Matrix2d() << 1, shear, 0, 1).finished()));
  EXPECT_NEAR(preview.lower()[preview.cop_index(k)], -width, 1e-12);
  EXPECT_NEAR(preview.upper()[preview.cop_index(k)], width, 1e-12);
  EXPECT_NEAR(preview.upper()[preview.cop_index(k) + 1], dy + 0.029 - shrink, 1e-12);
  EXPECT_NEAR(preview.lower()[preview.cop_index(k) + 1], -dy - 0.029 + shrink, 1e-12);
  Preview walking(config, GaitTimeline(GaitConfig{}));
  walking.update(0.1, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet);
  ASSERT_GT(walking.steps_in_horizon(), 0);
  EXPECT_TRUE(walking.cop_support(k).world_from_support.isApprox(yaw_rotation(0.01)));
  EXPECT_NEAR(walking.upper()[walking.cop_index(k)], 0.0686 - dx - shrink, 1e-12);
  EXPECT_NEAR(walking.upper()[walking.cop_index(k) + 1], dy + 0.029 - shrink, 1e-12);
  feet.left.yaw = config.aligned_yaw_tolerance + 0.01;  // not aligned
  preview.update(0.1, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet);
  EXPECT_TRUE(preview.cop_support(k).origin_world.isApprox(feet.right.p_world));
  EXPECT_NEAR(preview.upper()[preview.cop_index(k) + 1], 0.029, 1e-12);
}

namespace {

// Whether `point` (world), in `support`'s coordinates ẑ, lies within [lo, hi].
bool within_support(const CopSupport& support, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                    const Eigen::Vector2d& point) {
  const Eigen::Vector2d z = support.world_from_support.inverse() * (point - support.origin_world);
  return (z.array() >= lo.array() - 1e-12).all() && (z.array() <= hi.array() + 1e-12).all();
}

}  // namespace

// After a turning walk the feet stand about 0.1 rad apart (the child-size robot's Test 2: 0.098
// rad). Standing there, the support must still span both feet: with one foot's box the CoP stayed
// on that foot in double support, and a push towards it put the capture point beyond it.
TEST(Preview, FeetATurnApartStillSpanOneSupport) {
  PreviewConfig config;
  Footholds feet;  // (0, ±0.095)
  feet.left.yaw = -0.1;
  feet.right.yaw = 0.0;
  Preview preview(config, GaitTimeline(standing_gait()));
  preview.update(0.1, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet);
  for (int k = 0; k < preview.intervals(); ++k) {
    const CopSupport& support = preview.cop_support(k);
    const Eigen::Vector2d lo(preview.lower()[preview.cop_index(k)],
                             preview.lower()[preview.cop_index(k) + 1]);
    const Eigen::Vector2d hi(preview.upper()[preview.cop_index(k)],
                             preview.upper()[preview.cop_index(k) + 1]);
    for (const Footstep* foot : {&feet.left, &feet.right}) {
      EXPECT_TRUE(within_support(support, lo, hi, foot->p_world))
          << "interval " << k << ": the centre of the " << (foot == &feet.left ? "left" : "right")
          << " foot is outside the support";
    }
  }
}

namespace {

// The convex hull of `points` (counter-clockwise, Andrew's monotone chain).
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0)
      --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], points[i]) <= 0)
      --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

// Signed distance of p inside the counter-clockwise convex polygon (negative: outside).
double inside_distance(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  double distance = 1e9;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d e = polygon[(i + 1) % polygon.size()] - a;
    distance = std::min(distance, (e.x() * (p - a).y() - e.y() * (p - a).x()) / e.norm());
  }
  return distance;
}

}  // namespace

// Standing stances of every kind (no step planned; staggered up to the CoP box's length, wide and
// narrow, turned, yaws up to 0.3 rad apart): the double-support region lies inside the hull of the
// two CoP boxes, contains the segment between the feet's centres, and keeps the CoP's room along
// the feet (the box without shear kept half.x − |d.x| there: nothing at a stagger of one box
// length).
TEST(Preview, DoubleSupportBetweenStaggeredFeetStaysInTheirHull) {
  PreviewConfig config;
  const Eigen::Vector2d half = config.cop_half_size;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> stagger(-0.15, 0.15), width(0.12, 0.35), yaw(-3.0, 3.0),
      mismatch(-0.3, 0.3);
  int spanned = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Footholds feet;
    const double base_yaw = yaw(rng);
    const Eigen::Matrix2d R = yaw_rotation(base_yaw);
    feet.right.yaw = base_yaw;
    feet.left.yaw = base_yaw + mismatch(rng);
    feet.right.p_world = Eigen::Vector2d(0.3, -0.2);
    feet.left.p_world = feet.right.p_world + R * Eigen::Vector2d(stagger(rng), width(rng));
    Preview preview(config, GaitTimeline(standing_gait()));
    preview.update(0.1, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet);
    const CopSupport& support = preview.cop_support(0);
    if (support.footstep != -1 || support.origin_world.isApprox(feet.right.p_world))
      continue;  // one foot's box: staggered by more than the box's length
    ++spanned;
    std::vector<Eigen::Vector2d> corners;
    for (const Footstep* foot : {&feet.left, &feet.right})
      for (const double sx : {-1.0, 1.0})
        for (const double sy : {-1.0, 1.0})
          corners.push_back(foot->p_world + yaw_rotation(foot->yaw) *
                                                Eigen::Vector2d(sx * half.x(), sy * half.y()));
    const std::vector<Eigen::Vector2d> hull = convex_hull(corners);
    const Eigen::Vector2d lo = support.lower, hi = support.upper;
    for (const Eigen::Vector2d& z :
         {Eigen::Vector2d(lo.x(), lo.y()), Eigen::Vector2d(lo.x(), hi.y()),
          Eigen::Vector2d(hi.x(), lo.y()), Eigen::Vector2d(hi.x(), hi.y())})
      EXPECT_GE(inside_distance(hull, support.origin_world + support.world_from_support * z),
                -1e-12)
          << "trial " << trial;
    // Both centres inside the support: ẑ of each within the bounds.
    for (const Footstep* foot : {&feet.left, &feet.right})
      EXPECT_TRUE(within_support(support, lo, hi, foot->p_world)) << "trial " << trial;
    // Along the feet: what the sole box leaves beside the line between the centres (half.x −
    // |d.x| half.y/|d.y|, more than the unsheared overlap half.x − |d.x|), less the shrink.
    const Eigen::Vector2d d =
        0.5 * yaw_rotation(feet.left.yaw).transpose() * (feet.left.p_world - feet.right.p_world);
    const double shrink = std::abs(feet.left.yaw - feet.right.yaw) * half.norm();
    const double slant = std::sqrt(1.0 + (d.x() / d.y()) * (d.x() / d.y()));
    EXPECT_GE(hi.x(),
              half.x() - std::abs(d.x()) * half.y() / std::abs(d.y()) - shrink * slant - 1e-12)
        << "trial " << trial;
  }
  EXPECT_GT(spanned, 180);
}

// Initial DS: aligned feet give the box spanning both, centred between them; a slot without a step
// in the horizon is fixed at zero and has no column anywhere.
TEST(Preview, InitialDoubleSupportBoxAndUnusedStepSlot) {
  PreviewConfig config;
  Footholds feet;  // (0, ±0.095), yaw 0
  Preview preview(config, GaitTimeline(GaitConfig{}));
  preview.update(0.1, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet);
  ASSERT_EQ(preview.steps_in_horizon(), 1);  // step 0 lands at 1.0, step 1 at 1.8 > 1.7
  {                                          // the interval ending at 0.2 is in the initial DS
    const int k = 0;
    const CopSupport& support = preview.cop_support(k);
    EXPECT_EQ(support.phase, Phase::Kind::kInitialDouble);
    EXPECT_TRUE(support.origin_world.isZero());
    EXPECT_NEAR(preview.lower()[preview.cop_index(k)], -0.0686, 1e-12);
    EXPECT_NEAR(preview.upper()[preview.cop_index(k) + 1], 0.095 + 0.029, 1e-12);
    EXPECT_NEAR(preview.lower()[preview.cop_index(k) + 1], -0.095 - 0.029, 1e-12);
  }
  // The DS interval ending at lift-off (0.3) already bounds the CoP by the stance foot.
  EXPECT_EQ(preview.cop_support(1).phase, Phase::Kind::kInitialDouble);
  EXPECT_TRUE(preview.cop_support(1).origin_world.isApprox(feet.right.p_world));
  EXPECT_NEAR(preview.upper()[preview.cop_index(1) + 1], 0.029, 1e-12);
  EXPECT_EQ(preview.cop_support(2).phase, Phase::Kind::kSingle);
  EXPECT_TRUE(preview.cop_support(2).origin_world.isApprox(feet.right.p_world));
  const int slot = preview.step_index(1);
  EXPECT_EQ(preview.lower().segment<2>(slot), Eigen::Vector2d::Zero());
  EXPECT_EQ(preview.upper().segment<2>(slot), Eigen::Vector2d::Zero());
  for (const AffineRows* rows :
       {&preview.com_states(), &preview.cop_positions(), &preview.cop_velocities(),
        &preview.capturability(), &preview.cop_velocity_rows(), &preview.swing_acceleration()}) {
    EXPECT_TRUE(rows->A.middleCols(slot, 2).isZero(0.0));
    EXPECT_EQ(rows->A.cols(), preview.num_variables());
  }
  EXPECT_FALSE(preview.swing_active());
  EXPECT_TRUE(preview.swing_acceleration().A.isZero(0.0));

  // Feet staggered within the CoP box's length, a step coming: the box of their overlap along x,
  // unsheared (0.0686 - 0.06).
  feet.left.p_world.x() = 0.12;
  preview.update(0.1, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet);
  EXPECT_TRUE(preview.cop_support(0).origin_world.isApprox(Eigen::Vector2d(0.06, 0.0)));
  EXPECT_NEAR(preview.upper()[preview.cop_index(0)], 0.0686 - 0.06, 1e-12);
  EXPECT_NEAR(preview.upper()[preview.cop_index(0) + 1], 0.095 + 0.029, 1e-12);
  // Staggered by more (a step apart): the next stance foot's box.
  feet.left.p_world.x() = 0.2;
  preview.update(0.1, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet);
  EXPECT_TRUE(preview.cop_support(0).origin_world.isApprox(feet.right.p_world));
  EXPECT_NEAR(preview.upper()[preview.cop_index(0) + 1], 0.029, 1e-12);
}

// A finite walk: while the last foot is still a variable footstep the final DS is bounded by that
// foot's box; once both feet are down, by the box spanning both.
TEST(Preview, FinalDoubleSupportBounds) {
  GaitConfig gait;
  gait.num_steps = 2;  // step 1 (right) lands at 1.8; final DS from 1.9
  Preview preview(PreviewConfig{}, GaitTimeline(gait));
  Footholds feet;
  SwingState swing;
  swing.position_world = Eigen::Vector3d(0.0, -0.095, 0.03);  // 3 cm up: not touching down
  swing.velocity_world = Eigen::Vector3d(0.0, 0.0, -0.1);
  preview.update(1.5, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet, &swing);
  EXPECT_FALSE(preview.touching_down());
  EXPECT_EQ(preview.steps_in_horizon(), 1);
  const int last = preview.intervals() - 1;
  EXPECT_EQ(preview.cop_support(last).phase, Phase::Kind::kFinalDouble);
  EXPECT_EQ(preview.cop_support(last).footstep, 0);
  EXPECT_NEAR(preview.lower()[preview.cop_index(last) + 1], -0.029, 1e-12);
  EXPECT_NEAR(preview.upper()[preview.cop_index(last) + 1], 0.029, 1e-12);

  // Touching down (5 mm up, coming down, past mid-swing): the box spanning both feet around
  // where the sole is, relative to the still variable footstep (right foot at y = -0.095, left
  // at +0.095: from -0.029 to 0.095 + 0.095 + 0.029 in the landing foot's frame).
  swing.position_world.z() = 0.005;
  preview.update(1.5, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet, &swing);
  EXPECT_TRUE(preview.touching_down());
  EXPECT_EQ(preview.cop_support(last).footstep, 0);
  EXPECT_NEAR(preview.lower()[preview.cop_index(last) + 1], -0.029, 1e-12);
  EXPECT_NEAR(preview.upper()[preview.cop_index(last) + 1], 0.219, 1e-12);
  EXPECT_NEAR(preview.lower()[preview.cop_index(last)], -0.0686, 1e-12);
  EXPECT_NEAR(preview.upper()[preview.cop_index(last)], 0.0686, 1e-12);
  // Once touched down, the swing stays touching down until it lands, even bounced up again.
  swing.position_world.z() = 0.04;
  swing.velocity_world.z() = 0.1;
  preview.update(1.55, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet, &swing);
  EXPECT_TRUE(preview.touching_down());
  // Still rising, or before mid-swing, the same height is no touchdown (a swing that has not
  // touched down yet: a new preview).
  Preview rising(PreviewConfig{}, GaitTimeline(gait));
  swing.position_world.z() = 0.005;
  rising.update(1.5, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet, &swing);
  EXPECT_FALSE(rising.touching_down());
  EXPECT_NEAR(rising.upper()[rising.cop_index(last) + 1], 0.029, 1e-12);

  feet.left.p_world = Eigen::Vector2d(0.2, 0.1);
  feet.right.p_world = Eigen::Vector2d(0.25, -0.1);
  preview.update(2.0, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet);
  EXPECT_EQ(preview.steps_in_horizon(), 0);
  for (int k = 0; k < preview.intervals(); ++k) {
    const CopSupport& support = preview.cop_support(k);
    EXPECT_EQ(support.footstep, -1);
    EXPECT_TRUE(support.origin_world.isApprox(Eigen::Vector2d(0.225, 0.0)));
    // Sheared by dx/dy = -0.025/0.1: the width beside the line is 0.0686 - 0.025 * 0.029/0.1.
    EXPECT_NEAR(support.lower.x(), 0.025 * 0.29 - 0.0686, 1e-12);
    EXPECT_NEAR(support.upper.x(), 0.0686 - 0.025 * 0.29, 1e-12);
    EXPECT_NEAR(support.upper.y(), 0.1 + 0.029, 1e-12);
  }
  // No variable footstep: every step slot is fixed at zero.
  EXPECT_TRUE(preview.upper().tail(2 * preview.max_steps()).isZero(0.0));
  EXPECT_TRUE(preview.lower().tail(2 * preview.max_steps()).isZero(0.0));
}

// Eq. 14 and its consequence: with ż = 0 after the horizon the CoM comes to rest over z_N.
TEST(Preview, CapturabilityBringsTheCoMToRestOverTheLastCop) {
  std::mt19937 rng(11);
  Scenario s = rotated_scenario();
  Preview preview(s.config, GaitTimeline(s.gait));
  const double omega = preview.omega();
  const Eigen::Vector2d com(0.27, 0.0), com_velocity(0.4, 0.3);
  const SwingState swing = some_swing(rng);
  preview.update(0.537, com, com_velocity, s.feet, &swing);
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::VectorXd w = random_w(preview, rng);
    const bool capturable = trial % 2 == 0;
    if (capturable) {  // least-norm correction onto capturability = 0
      const AffineRows& cap = preview.capturability();
      const Eigen::Matrix2d G = cap.A * cap.A.transpose();
      w -= cap.A.transpose() * G.ldlt().solve(cap.value(w));
      ASSERT_LT(cap.value(w).norm(), 1e-12);
    }
    const Eigen::VectorXd z = preview.cop_positions().value(w);
    const long double w_l = omega;
    for (int axis = 0; axis < 2; ++axis) {
      Vector3l x(com[axis], com_velocity[axis], w[axis]);
      long double z_previous = x[0] - x[2] / (w_l * w_l);
      for (int k = 0; k < preview.intervals(); ++k) {
        const long double z_end = z[2 * k + axis];
        const long double duration = preview.interval_duration(k);
        x = simulate_exact(x, (z_end - z_previous) / duration, duration, w_l);
        z_previous = z_end;
      }
      // Then the CoP stays at z_N for 5 s: e^{-5ω} ≈ 3e-8 of the stable mode is left. (Longer runs
      // only show the double rounding of the cancelled unstable mode, amplified by e^{ωt}.)
      Vector3l x_end = x;
      for (int i = 0; i < 50; ++i) {
        x_end = simulate_exact(x_end, 0.0L, 0.1L, w_l);
      }
      if (capturable) {
        // The rounding left in ξ grows as e^{ωt} over the 5 s: so much of the end state's error
        // is the double rounding of the preview's rows, not a missing capture.
        const double xi_tolerance = 1e-13, grown = xi_tolerance * std::exp(5.0 * omega);
        EXPECT_NEAR(static_cast<double>(x[0] + x[1] / w_l - z_previous), 0.0, xi_tolerance);
        EXPECT_NEAR(static_cast<double>(x_end[0] - z_previous), 0.0, 1e-6 + grown);
        EXPECT_NEAR(static_cast<double>(x_end[1]), 0.0, 1e-6 + omega * grown);
        EXPECT_NEAR(static_cast<double>(x_end[2]), 0.0, 1e-5 + omega * omega * grown);
      } else {
        EXPECT_GT(std::abs(static_cast<double>(x_end[0] - z_previous)), 1.0);  // it falls
      }
    }
  }
}

TEST(Preview, ShiftGuessFollowsTheGridAndTheLandings) {
  std::mt19937 rng(5);
  Scenario s;
  Preview preview(s.config, GaitTimeline(s.gait));
  const SwingState swing = some_swing(rng);
  preview.update(0.537, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), s.feet, &swing);
  EXPECT_EQ(preview.cop_shift(), 0);
  Eigen::VectorXd w = preview.lower() + 0.3 * (preview.upper() - preview.lower());
  w.head<2>() = Eigen::Vector2d(1.0, 2.0);
  for (int k = 0; k < preview.intervals(); ++k) {
    w[preview.cop_index(k)] = 0.001 * k;  // tags inside every box
  }
  const Eigen::VectorXd before = w;
  preview.update(0.64, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), s.feet, &swing);
  EXPECT_EQ(preview.cop_shift(), 1);
  EXPECT_EQ(preview.step_shift(), 0);
  preview.shift_guess(w);
  const int n = preview.intervals();
  for (int k = 0; k < n; ++k) {
    EXPECT_DOUBLE_EQ(w[preview.cop_index(k)], 0.001 * std::min(k + 1, n - 1));
  }
  EXPECT_EQ(w.tail<4>(), before.tail<4>());
  EXPECT_EQ(w.head<2>(), before.head<2>());

  // Moving inside an interval changes nothing; a landing shifts the footsteps.
  preview.update(0.66, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), s.feet, &swing);
  EXPECT_EQ(preview.cop_shift(), 0);
  const Eigen::VectorXd at_066 = w;
  preview.shift_guess(w);
  EXPECT_EQ(w, at_066);
  preview.update(1.0, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), s.feet);
  EXPECT_EQ(preview.step_shift(), 1);
  EXPECT_EQ(preview.cop_shift(), 4);
  EXPECT_EQ(preview.steps_in_horizon(), 1);  // step 1; step 2 lands at 2.6 = the horizon end
  preview.shift_guess(w);
  EXPECT_DOUBLE_EQ(w[preview.step_index(0)], at_066[preview.step_index(1)]);
  EXPECT_EQ(w.segment<2>(preview.step_index(1)), Eigen::Vector2d::Zero());
  // Step 2 (left foot) enters the horizon: its slot starts at the centre of its bounds.
  preview.update(1.1, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), s.feet, &swing);
  EXPECT_EQ(preview.steps_in_horizon(), 2);
  const Eigen::VectorXd at_1 = w;
  preview.shift_guess(w);
  EXPECT_EQ(w.segment<2>(preview.step_index(0)), at_1.segment<2>(preview.step_index(0)));
  EXPECT_NEAR(w[preview.step_index(1)], 0.0, 1e-12);
  EXPECT_NEAR(w[preview.step_index(1) + 1], 0.245, 1e-12);
}

// The warm start after the step timer re-times the plan (a second update at the same instant):
// the shift is still the one from the solved layout, and no interval's CoP bound states are
// carried over; on the ticks between, the intervals whose support stayed are.
TEST(Preview, ARetimedPlanKeepsTheHorizonShiftAndDropsTheSupportsItChanged) {
  std::mt19937 rng(7);
  Scenario s;
  s.gait.adaptive = true;
  Preview preview(s.config, GaitTimeline(s.gait));
  const SwingState swing = some_swing(rng);
  const Eigen::Vector2d com = Eigen::Vector2d::Zero();
  preview.update(1.234, com, com, s.feet, &swing);  // single support of step 1, landing at 1.8
  const int n = preview.intervals();
  for (int k = 0; k < n; ++k)
    EXPECT_FALSE(preview.cop_support_kept(k)) << "nothing to keep on the first update";
  preview.update(1.305, com, com, s.feet, &swing);  // the grid moved by one interval
  ASSERT_EQ(preview.cop_shift(), 1);
  EXPECT_FALSE(preview.retimed());
  for (int k = 0; k < n; ++k)
    EXPECT_EQ(preview.cop_support_kept(k), k < n - 1) << "interval " << k;

  StepPlan early;  // land at 1.5 instead of 1.8, then quick steps
  early.next_event = 1.5;
  early.single_support = 0.3;
  early.double_support = 0.1;
  preview.plan().replan(1.305, early);
  preview.update(1.305, com, com, s.feet, &swing);
  EXPECT_EQ(preview.cop_shift(), 1) << "measured from the layout the warm start was solved on";
  EXPECT_EQ(preview.step_shift(), 0);
  EXPECT_TRUE(preview.retimed());
  for (int k = 0; k < n; ++k)
    EXPECT_FALSE(preview.cop_support_kept(k)) << "interval " << k;

  // The next tick, inside the same interval: the re-timed layout's supports all stay.
  preview.update(1.31, com, com, s.feet, &swing);
  EXPECT_EQ(preview.cop_shift(), 0);
  EXPECT_FALSE(preview.retimed());
  for (int k = 0; k < n; ++k)
    EXPECT_TRUE(preview.cop_support_kept(k)) << "interval " << k;
  // The grid moves again, the plan unchanged: every interval but the new last one keeps its own.
  preview.update(1.405, com, com, s.feet, &swing);
  EXPECT_EQ(preview.cop_shift(), 1);
  for (int k = 0; k < n - 1; ++k)
    EXPECT_TRUE(preview.cop_support_kept(k)) << "interval " << k;
  // The step lands at 1.5: the variable footstep it was is now the foothold under the same
  // intervals.
  preview.update(1.505, com, com, s.feet);
  EXPECT_EQ(preview.cop_shift(), 1);
  EXPECT_EQ(preview.step_shift(), 1);
  for (int k = 0; k < n - 1; ++k)
    EXPECT_TRUE(preview.cop_support_kept(k)) << "interval " << k;
}

// A swing that touches down early lands where it is: the double support after its landing becomes
// the box spanning both feet around that point, another support for the warm start than the
// landing foot's own box it was.
TEST(Preview, ATouchdownMakesTheDoubleSupportAfterItANewSupport) {
  std::mt19937 rng(8);
  Scenario s;
  s.gait.adaptive = true;
  s.gait.transitional_double_support = 0.2;  // step 1: 1.2-1.9, then 1.9-2.1 on both feet
  Preview preview(s.config, GaitTimeline(s.gait));
  SwingState swing = some_swing(rng);  // the right foot, coming down beside the left one
  swing.position_world.head<2>() = s.feet.right.p_world + Eigen::Vector2d(0.05, 0.0);
  swing.velocity_world.z() = -0.1;
  const Eigen::Vector2d com = Eigen::Vector2d::Zero();
  preview.update(1.61, com, com, s.feet, &swing);  // high: not touching down
  swing.position_world.z() = swing.ground_height + 0.005;
  preview.update(1.615, com, com, s.feet, &swing);
  ASSERT_EQ(preview.cop_shift(), 0);
  const int n = preview.intervals();
  int changed = 0;
  for (int k = 0; k < n; ++k) {
    const double end = preview.interval_end_time(k);
    if (end < 1.9 + 1e-9) {
      EXPECT_TRUE(preview.cop_support_kept(k)) << "interval " << k << " ends at " << end;
    } else if (std::abs(end - 2.0) < 1e-9) {
      EXPECT_FALSE(preview.cop_support_kept(k)) << "the spanning box, ending at " << end;
    }
    changed += preview.cop_support_kept(k) ? 0 : 1;
  }
  EXPECT_EQ(changed, 1);
  preview.update(1.62, com, com, s.feet, &swing);
  for (int k = 0; k < n; ++k)
    EXPECT_TRUE(preview.cop_support_kept(k)) << "interval " << k;
}

// capture_range of a re-timed plan, O(N) from per-interval gains, against the capturability rows
// of a preview updated with that plan (condensed matrices, another code path): the range of
// A w + b over the box of the bounds, c̈₀ in the given interval. Rotated feet, both phases.
TEST(Preview, CaptureRangeOfACandidatePlanMatchesItsCapturabilityRows) {
  std::mt19937 rng(5);
  Scenario s = rotated_scenario();
  s.gait.adaptive = true;
  Preview preview(s.config, GaitTimeline(s.gait));
  const Eigen::Vector2d com(0.27, 0.01), com_velocity(0.3, -0.2);
  const Eigen::Vector2d acc_lower(-1.5, -2.0), acc_upper(0.5, 3.0);
  struct Case {
    double t;
    StepPlan plan;
  };
  StepPlan early;  // SS of step 1 (1.1 - 1.8): land at 1.5, then quick steps
  early.next_event = 1.5;
  early.single_support = 0.3;
  early.double_support = 0.1;
  StepPlan left_first;  // initial DS: lift the left foot at 0.2 s, nominal steps
  left_first.next_event = 0.2;
  left_first.next_swing = Foot::kLeft;
  StepPlan right_once = left_first;  // ... or the right one, once, then stand
  right_once.next_swing = Foot::kRight;
  right_once.double_support = StepPlan::kNever;
  StepPlan stand;
  stand.next_event = StepPlan::kNever;
  for (const Case& c : {Case{1.234, early}, Case{0.05, left_first}, Case{0.05, right_once},
                        Case{0.05, stand}, Case{1.234, GaitTimeline(s.gait).plan_at(1.234)}}) {
    const SwingState swing = some_swing(rng);
    preview.update(c.t, com, com_velocity, s.feet, &swing);
    GaitTimeline candidate(s.gait);
    candidate.replan(c.t, c.plan);
    const CaptureRange range = preview.capture_range(candidate, acc_lower, acc_upper);

    Preview reference(s.config, candidate);
    reference.update(c.t, com, com_velocity, s.feet, &swing);
    EXPECT_EQ(range.steps_in_horizon, reference.steps_in_horizon());
    const AffineRows& capture = reference.capturability();
    Eigen::VectorXd lower = reference.lower(), upper = reference.upper();
    lower.head<2>() = acc_lower;
    upper.head<2>() = acc_upper;
    for (int axis = 0; axis < 2; ++axis) {
      double lo = capture.b[axis], hi = capture.b[axis];
      for (int i = 0; i < capture.A.cols(); ++i) {
        const double a = capture.A(axis, i) * lower[i], b = capture.A(axis, i) * upper[i];
        lo += std::min(a, b);
        hi += std::max(a, b);
      }
      EXPECT_NEAR(range.lower[axis], lo, 1e-9 * (1.0 + std::abs(lo))) << c.t << " " << axis;
      EXPECT_NEAR(range.upper[axis], hi, 1e-9 * (1.0 + std::abs(hi))) << c.t << " " << axis;
    }
    // Sensitivity to the DCM now: ω ∂r/∂ċ, by a finite difference of the velocity.
    const double h = 1e-4;
    Preview shifted(s.config, candidate);
    shifted.update(c.t, com, com_velocity + Eigen::Vector2d(h, h), s.feet, &swing);
    for (int axis = 0; axis < 2; ++axis) {
      const double dr = (shifted.capturability().b[axis] - capture.b[axis]) / h;
      EXPECT_NEAR(range.sensitivity[axis], reference.omega() * dr, 1e-6 * std::abs(dr));
    }
    // The margin is the distance of 0 inside the range, in DCM metres.
    const Eigen::Vector2d margin = range.dcm_margin();
    for (int axis = 0; axis < 2; ++axis) {
      EXPECT_NEAR(margin[axis] * std::abs(range.sensitivity[axis]),
                  std::min(range.upper[axis], -range.lower[axis]), 1e-9);
    }
  }
  // A plan off the grid is refused.
  GaitTimeline off_grid(s.gait);
  StepPlan odd = early;
  odd.next_event = 1.55;
  off_grid.replan(1.234, odd);
  EXPECT_THROW(preview.capture_range(off_grid, acc_lower, acc_upper), std::invalid_argument);
}

TEST(Preview, RejectsBadConfigurationAndInput) {
  GaitConfig gait;
  PreviewConfig config;
  config.intervals = 0;
  EXPECT_THROW(Preview(config, GaitTimeline(gait)), std::invalid_argument);
  config = PreviewConfig{};
  config.interval = 0.15;  // 0.3 and 0.1 are not multiples
  EXPECT_THROW(Preview(config, GaitTimeline(gait)), std::invalid_argument);
  config = PreviewConfig{};
  config.intervals = 7;  // 0.7 s of single support would leave a 0.7 s horizon
  EXPECT_THROW(Preview(config, GaitTimeline(gait)), std::invalid_argument);
  config = PreviewConfig{};
  config.intervals = 20;  // 2.0 s: up to three landings, three footstep slots
  EXPECT_EQ(Preview(config, GaitTimeline(gait)).max_steps(), 3);
  EXPECT_EQ(Preview(PreviewConfig{}, GaitTimeline(gait)).max_steps(), 2);
  // A re-timable gait: as many slots as the shortest steps (0.3 + 0.1 s) fit in 1.6 s, and its
  // limits must be multiples of the interval and keep the landing in the horizon.
  GaitConfig adaptive = gait;
  adaptive.adaptive = true;
  EXPECT_EQ(Preview(PreviewConfig{}, GaitTimeline(adaptive)).max_steps(), 4);
  adaptive.limits.min_single_support = 0.35;
  EXPECT_THROW(Preview(PreviewConfig{}, GaitTimeline(adaptive)), std::invalid_argument);
  adaptive.limits.min_single_support = 0.3;
  adaptive.limits.max_single_support = 1.6;
  EXPECT_THROW(Preview(PreviewConfig{}, GaitTimeline(adaptive)), std::invalid_argument);
  config = PreviewConfig{};
  config.step_lateral_range = Eigen::Vector2d(0.3, 0.2);
  try {
    Preview bad(config, GaitTimeline(gait));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("PreviewConfig.step_lateral_range"), std::string::npos);
  }
  // The recovery reach must contain the nominal step bounds.
  config = PreviewConfig{};
  config.recovery_step_x_range = Eigen::Vector2d(-0.2, 0.15);
  try {
    Preview bad(config, GaitTimeline(gait));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("PreviewConfig.recovery_step_x_range"), std::string::npos);
  }
  config = PreviewConfig{};
  config.recovery_step_lateral_range = Eigen::Vector2d(0.2, 0.4);  // misses 0.19
  EXPECT_THROW(Preview(config, GaitTimeline(gait)), std::invalid_argument);
  config = PreviewConfig{};
  config.intervals = 8;  // N = 8 is also used by the authors
  Preview preview(config, GaitTimeline(gait));
  const Footholds feet;
  EXPECT_THROW(preview.update(0.5, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet),
               std::invalid_argument);  // single support without a swing state
  EXPECT_THROW(preview.update(-1.0, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet),
               std::invalid_argument);
  EXPECT_THROW(preview.update(0.1, Eigen::Vector2d(NAN, 0.0), Eigen::Vector2d::Zero(), feet),
               std::invalid_argument);
  preview.update(0.1, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet);
  EXPECT_THROW(preview.footstep(1, Eigen::VectorXd::Zero(preview.num_variables())),
               std::invalid_argument);
  Eigen::VectorXd wrong(3);
  EXPECT_THROW(preview.shift_guess(wrong), std::invalid_argument);
}

}  // namespace
}  // namespace poise::walk
