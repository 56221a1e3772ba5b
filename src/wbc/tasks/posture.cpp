// posture: eq. 19, every actuated joint to a reference posture by a PD,
//   q̈ᵢ = kpᵢ (q_refᵢ − qᵢ) − kdᵢ q̇ᵢ.
// The legs (the robot's `legs` joint group: joints above a sole unless its description says
// otherwise) and, tick by tick, the joints other tasks move on their own
// (TickInputs::released, e.g. the reaching arm) get kp = 0 and only the damping released_kd.
#include <map>

#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  std::string keyframe = "half_sitting";    // the model keyframe giving q_ref
  std::map<std::string, double> reference;  // rad, per joint, replaces the keyframe's angle
  double kp = 10.0;                         // 1/s²
  double kd = -1.0;                         // 1/s; < 0: critically damped
  std::map<std::string, double> joint_kp;   // 1/s², per joint (kd critically damped unless kd > 0)
  bool free_legs = true;
  double released_kd = 4.0;  // 1/s, damping of the free joints
};

class Posture final : public Task {
 public:
  Posture(const Params& p, const TaskContext& context) : released_kd_(p.released_kd) {
    const robot::Model& model = *context.model;
    const int na = model.num_actuated();
    Eigen::VectorXd key;
    try {
      key = model.keyframe(p.keyframe);
    } catch (const std::invalid_argument&) {
      throw TaskError("", "keyframe", "the model has no keyframe named '" + p.keyframe + "'");
    }
    q_ref_ = key.segment(robot::kBaseCoordinates, na);
    for (const auto& [joint, angle] : p.reference)
      q_ref_[context.joint(joint, "reference." + joint)] = angle;
    kp_ = Eigen::VectorXd::Constant(na, p.kp);
    kd_ = Eigen::VectorXd::Constant(na, derivative_gain(p.kp, p.kd));
    // The legs: the robot's `legs` joint group (given by its description, or the joints above
    // a sole).
    if (p.free_legs) {
      for (int i : model.joint_group("legs")) {
        kp_[i] = 0.0;
        kd_[i] = released_kd_;
      }
    }
    for (const auto& [joint, kp] : p.joint_kp) {
      const int i = context.joint(joint, "joint_kp." + joint);
      kp_[i] = kp;
      kd_[i] = derivative_gain(kp, p.kd);
    }
  }

  int rows(const VariableLayout& l, const walk::Preview&) const override {
    return l.qdd.size - robot::kBaseDofs;
  }

  void fill(const TickInputs& in, Rows rows) const override {
    const Eigen::VectorXd& q = in.robot->q();
    const Eigen::VectorXd& v = in.robot->v();
    const int na = in.layout->qdd.size - robot::kBaseDofs;
    for (int i = 0; i < na; ++i) {
      const bool free = in.released[i];
      const double kp = free ? 0.0 : kp_[i];
      const double kd = free ? released_kd_ : kd_[i];
      rows.A(i, in.layout->qdd.offset + robot::kBaseDofs + i) = 1.0;
      rows.equal(i,
                 kp * (q_ref_[i] - q[robot::kBaseCoordinates + i]) - kd * v[robot::kBaseDofs + i]);
    }
  }

 private:
  double released_kd_;
  Eigen::VectorXd q_ref_, kp_, kd_;
};

}  // namespace

void register_posture(TaskRegistry& registry) {
  registry.add(task_type<Posture>(
      "posture", "eq. 19: every joint to a reference posture (PD, per-joint gains)", 4.0, 1.0,
      ParamSet<Params>()
          .text("keyframe", &Params::keyframe, "model keyframe of the reference posture")
          .named_numbers("reference", &Params::reference, Range::kAny,
                         "per joint: reference angle replacing the keyframe's, rad")
          .number("kp", &Params::kp, Range::kNonNegative, "stiffness, 1/s²")
          .number("kd", &Params::kd, Range::kDampingOrAuto,
                  "damping, 1/s (negative: critically damped, 2√kp)")
          .named_numbers("joint_kp", &Params::joint_kp, Range::kNonNegative,
                         "per joint: stiffness replacing kp, 1/s²")
          .boolean("free_legs", &Params::free_legs,
                   "the legs have no stiffness (they carry and step)")
          .number("released_kd", &Params::released_kd, Range::kNonNegative,
                  "damping of the free joints (legs, joints other tasks move), 1/s")));
}

}  // namespace poise::wbc::tasks
