// com_height: the CoM height held by a PD, c̈_z = kp (h_ref − c_z) − kd ċ_z (1 row); h_ref is
// the controller's CoM height (ControllerConfig::com_height_from_state, docs/wbc.md).
#include <cmath>

#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  double kp = 30.0;  // 1/s²
  double kd = -1.0;  // 1/s; < 0: critically damped
};

class ComHeight final : public Task {
 public:
  explicit ComHeight(const Params& p) : kp_(p.kp), kd_(derivative_gain(p.kp, p.kd)) {}
  int rows(const VariableLayout&, const walk::Preview&) const override { return 1; }
  void fill(const TickInputs& in, Rows rows) const override {
    const robot::Data& d = *in.robot;
    rows.A.row(0).segment(in.layout->qdd.offset, in.layout->qdd.size) = d.com_jacobian().row(2);
    const double wanted = kp_ * (in.com_height_ref - d.com().z()) - kd_ * d.com_velocity().z();
    rows.equal(0, wanted - d.com_jdot_v().z());
  }
  bool has_status() const override { return true; }
  TaskStatus status(const TickInputs& in) const override {
    TaskStatus s;
    s.active = true;
    s.error = std::abs(in.com_height_ref - in.robot->com().z());
    return s;
  }

 private:
  double kp_, kd_;
};

}  // namespace

void register_com_height(TaskRegistry& registry) {
  registry.add(
      task_type<ComHeight>("com_height", "the CoM height held by a PD (1 row)", 1.0, 1.0,
                           ParamSet<Params>()
                               .number("kp", &Params::kp, Range::kNonNegative, "stiffness, 1/s²")
                               .number("kd", &Params::kd, Range::kDampingOrAuto,
                                       "damping, 1/s (negative: critically damped, 2√kp)")));
}

}  // namespace poise::wbc::tasks
