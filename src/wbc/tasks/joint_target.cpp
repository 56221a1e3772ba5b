// joint_target: one actuated joint to an angle by a PD of its own,
//   q̈ᵢ = kp (angle − qᵢ) − kd q̇ᵢ   (1 row),
// on any level: the posture task holds every joint on the weighted level, this one can sit higher.
// While it is in the hierarchy the posture task leaves the joint free. (The worked example of
// docs/extending.md.)
#include <cmath>

#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  std::string joint = "head_pitch";  // an actuated joint of the model
  double angle = 0.0;                // rad
  double kp = 30.0;                  // 1/s²
  double kd = -1.0;                  // 1/s; < 0: critically damped
};

class JointTarget final : public Task {
 public:
  JointTarget(const Params& p, const TaskContext& context)
      : joint_(context.joint(p.joint, "joint")),
        angle_(p.angle),
        kp_(p.kp),
        kd_(derivative_gain(p.kp, p.kd)) {}

  int rows(const VariableLayout&, const walk::Preview&) const override { return 1; }

  void fill(const TickInputs& in, Rows rows) const override {
    const double q = in.robot->q()[robot::kBaseCoordinates + joint_];
    const double v = in.robot->v()[robot::kBaseDofs + joint_];
    rows.A(0, in.layout->qdd.offset + robot::kBaseDofs + joint_) = 1.0;  // the row is q̈ᵢ
    rows.equal(0, kp_ * (angle_ - q) - kd_ * v);
  }

  void release_joints(const TickInputs&, JointMask& released) const override {
    released[joint_] = true;
  }

  bool has_status() const override { return true; }
  TaskStatus status(const TickInputs& in) const override {
    TaskStatus s;
    s.active = true;
    s.error = std::abs(angle_ - in.robot->q()[robot::kBaseCoordinates + joint_]);
    return s;
  }

 private:
  int joint_;
  double angle_, kp_, kd_;
};

}  // namespace

void register_joint_target(TaskRegistry& registry) {
  registry.add(task_type<JointTarget>(
      "joint_target", "one joint to an angle by its own PD, on any level", 3.0, 1.0,
      ParamSet<Params>()
          .text("joint", &Params::joint, "an actuated joint of the model (poise info)")
          .number("angle", &Params::angle, Range::kAny, "the angle to reach, rad")
          .number("kp", &Params::kp, Range::kNonNegative, "stiffness, 1/s²")
          .number("kd", &Params::kd, Range::kDampingOrAuto,
                  "damping, 1/s (negative: critically damped, 2√kp)")));
}

}  // namespace poise::wbc::tasks
