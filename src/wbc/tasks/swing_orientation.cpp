// swing_orientation: eq. 16 (rotation), the swing sole turns to the planned step's yaw, flat:
// ω̇ = kp log(R_ref Rᵀ) − kd ω (3 rows; inert in double support).
#include <Eigen/Geometry>

#include "poise/wbc/feet.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  double kp = 100.0;  // 1/s²
  double kd = -1.0;   // 1/s; < 0: critically damped
};

class SwingOrientation final : public Task {
 public:
  explicit SwingOrientation(const Params& p) : kp_(p.kp), kd_(derivative_gain(p.kp, p.kd)) {}
  int rows(const VariableLayout&, const walk::Preview&) const override { return 3; }
  void fill(const TickInputs& in, Rows rows) const override {
    const walk::Preview& p = *in.preview;
    if (!p.swing_active() || p.steps_in_horizon() == 0)
      return;
    const Eigen::Matrix3d R_ref =
        Eigen::AngleAxisd(p.planned_yaw(0), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const robot::Frame& sole = in.robot->frame(sole_site(p.phase().swing));
    const Eigen::Vector3d wanted =
        kp_ * orientation_error(R_ref, sole.R_world) - kd_ * sole.velocity.tail<3>();
    for (int i = 0; i < 3; ++i) {
      rows.A.row(i).segment(in.layout->qdd.offset, in.layout->qdd.size) = sole.J.row(3 + i);
      rows.equal(i, wanted[i] - sole.Jdot_v[3 + i]);
    }
  }

 private:
  double kp_, kd_;
};

}  // namespace

void register_swing_orientation(TaskRegistry& registry) {
  registry.add(task_type<SwingOrientation>(
      "swing_orientation", "eq. 16 (rotation): the swing sole flat, at the planned step's yaw", 3.0,
      1.0,
      ParamSet<Params>()
          .number("kp", &Params::kp, Range::kNonNegative, "stiffness, 1/s²")
          .number("kd", &Params::kd, Range::kDampingOrAuto,
                  "damping, 1/s (negative: critically damped, 2√kp)")));
}

}  // namespace poise::wbc::tasks
