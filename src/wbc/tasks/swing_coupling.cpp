// swing_coupling: eq. 16 (translation), the swing sole accelerates as the preview's cubic, whose
// acceleration is affine in the first variable footstep Δp̂₀ (3 rows; inert in double support).
#include "poise/wbc/feet.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class SwingCoupling final : public Task {
 public:
  int rows(const VariableLayout&, const walk::Preview&) const override { return 3; }
  void fill(const TickInputs& in, Rows rows) const override {
    const walk::Preview& p = *in.preview;
    if (!p.swing_active())
      return;
    const VariableLayout& L = *in.layout;
    const robot::Frame& sole = in.robot->frame(sole_site(p.phase().swing));
    const walk::AffineRows& acc = p.swing_acceleration();
    for (int i = 0; i < 3; ++i) {
      rows.A.row(i).segment(L.qdd.offset, L.qdd.size) = sole.J.row(i);
      rows.A.row(i).segment(L.preview.offset, L.preview.size) = -acc.A.row(i);
      rows.equal(i, acc.b[i] - sole.Jdot_v[i]);
    }
  }
};

}  // namespace

void register_swing_coupling(TaskRegistry& registry) {
  registry.add(task_type<SwingCoupling>(
      "swing_coupling",
      "eq. 16 (translation): the swing sole follows the preview's cubic towards Δp̂₀", 1.0, 1.0));
}

}  // namespace poise::wbc::tasks
