// com_coupling: eq. 15, the whole body's horizontal CoM acceleration is the point-mass model's:
// J_com q̈ + J̇q̇ = c̈₀ − d̂ (x, y), d̂ the CoM disturbance estimate (TickInputs::com_disturbance,
// zero when it is off): the model is asked for what, added to the disturbance, makes the real
// robot's c̈₀ (docs/wbc.md).
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class ComCoupling final : public Task {
 public:
  int rows(const VariableLayout&, const walk::Preview&) const override { return 2; }
  void fill(const TickInputs& in, Rows rows) const override {
    const VariableLayout& L = *in.layout;
    const robot::Data& d = *in.robot;
    for (int a = 0; a < 2; ++a) {
      rows.A.row(a).segment(L.qdd.offset, L.qdd.size) = d.com_jacobian().row(a);
      rows.A(a, L.preview.offset + in.preview->com_acc_index() + a) = -1.0;
      rows.equal(a, -d.com_jdot_v()[a] - in.com_disturbance[a]);
    }
  }
};

}  // namespace

void register_com_coupling(TaskRegistry& registry) {
  registry.add(task_type<ComCoupling>(
      "com_coupling", "eq. 15: the robot's horizontal CoM acceleration equals the preview's c̈₀",
      1.0, 1.0));
}

}  // namespace poise::wbc::tasks
