// angular_momentum: not in the paper. The centroidal angular momentum decays,
//   L̇ = A_L q̈ + (A_L)˙v = −kd L   (3 rows; robot::Data's centroidal momentum matrix),
// so that the c̈₀ the preview asks for after a push is made with the legs and the CoP, not by
// swinging the arms (docs/wbc.md).
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  double kd = 5.0;  // 1/s
};

class AngularMomentum final : public Task {
 public:
  explicit AngularMomentum(const Params& p) : kd_(p.kd) {}
  int rows(const VariableLayout&, const walk::Preview&) const override { return 3; }
  void fill(const TickInputs& in, Rows rows) const override {
    const robot::Data& d = *in.robot;
    for (int i = 0; i < 3; ++i) {
      rows.A.row(i).segment(in.layout->qdd.offset, in.layout->qdd.size) =
          d.angular_momentum_matrix().row(i);
      rows.equal(i, -kd_ * d.angular_momentum()[i] - d.angular_momentum_bias()[i]);
    }
  }
  bool has_status() const override { return true; }
  TaskStatus status(const TickInputs& in) const override {
    TaskStatus s;
    s.active = true;
    s.error = in.robot->angular_momentum().norm();  // kg m²/s
    return s;
  }

 private:
  double kd_;
};

}  // namespace

void register_angular_momentum(TaskRegistry& registry) {
  registry.add(task_type<AngularMomentum>(
      "angular_momentum", "not in the paper: the centroidal angular momentum decays, L̇ = −kd L",
      4.0, 0.1,
      ParamSet<Params>().number("kd", &Params::kd, Range::kNonNegative,
                                "decay rate of the angular momentum, 1/s")));
}

}  // namespace poise::wbc::tasks
