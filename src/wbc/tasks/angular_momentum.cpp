// angular_momentum: not in the paper. The centroidal angular momentum decays,
//   L̇ = A_L q̈ + (A_L)˙v = −kd L   (3 rows; robot::Data's centroidal momentum matrix),
// so that the c̈₀ the preview asks for after a push is made with the legs and the CoP, not by
// swinging the arms (docs/wbc.md). `recovery_scale` scales the rows (in a weighted level: the
// weight by its square) while the step timer finds no capturable plan
// (TickInputs::capture_margin < 0): 0 leaves the momentum free during a recovery, a hip strategy;
// 1 (default) is the same task always.
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  double kd = 5.0;              // 1/s
  double recovery_scale = 1.0;  // row factor while no plan is capturable
};

class AngularMomentum final : public Task {
 public:
  explicit AngularMomentum(const Params& p) : kd_(p.kd), recovery_scale_(p.recovery_scale) {}
  int rows(const VariableLayout&, const walk::Preview&) const override { return 3; }
  void fill(const TickInputs& in, Rows rows) const override {
    const double s = recovery_factor(in, recovery_scale_);
    if (s == 0.0)
      return;  // inert
    const robot::Data& d = *in.robot;
    for (int i = 0; i < 3; ++i) {
      rows.A.row(i).segment(in.layout->qdd.offset, in.layout->qdd.size) =
          d.angular_momentum_matrix().row(i);
      rows.equal(i, -kd_ * d.angular_momentum()[i] - d.angular_momentum_bias()[i]);
    }
    if (s != 1.0)
      rows.scale(s);
  }
  bool has_status() const override { return true; }
  TaskStatus status(const TickInputs& in) const override {
    TaskStatus s;
    s.active = recovery_factor(in, recovery_scale_) != 0.0;
    s.error = in.robot->angular_momentum().norm();  // kg m²/s
    return s;
  }

 private:
  double kd_, recovery_scale_;
};

}  // namespace

void register_angular_momentum(TaskRegistry& registry) {
  registry.add(task_type<AngularMomentum>(
      "angular_momentum", "not in the paper: the centroidal angular momentum decays, L̇ = −kd L",
      4.0, 0.1,
      ParamSet<Params>()
          .number("kd", &Params::kd, Range::kNonNegative, "decay rate of the angular momentum, 1/s")
          .number("recovery_scale", &Params::recovery_scale, Range::kNonNegative,
                  "factor on the rows while the step timer finds no capturable plan (adaptive "
                  "gait; 0: the momentum is free during a recovery; 1: always the same task)")));
}

}  // namespace poise::wbc::tasks
