// contacts_held: eq. 8, a support sole does not move: J q̈ + J̇q̇ = 0 (6 rows per foot, left then
// right; inert for a foot in the air).
#include "poise/wbc/feet.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class ContactsHeld final : public Task {
 public:
  int rows(const VariableLayout&, const walk::Preview&) const override { return 12; }
  void fill(const TickInputs& in, Rows rows) const override {
    const VariableLayout& L = *in.layout;
    for (int f = 0; f < 2; ++f) {
      if (!is_held(in.contacts, kFeet[f]))
        continue;
      const robot::Frame& sole = in.robot->frame(sole_site(kFeet[f]));
      rows.A.block(6 * f, L.qdd.offset, 6, L.qdd.size) = sole.J;
      for (int i = 0; i < 6; ++i)
        rows.equal(6 * f + i, -sole.Jdot_v[i]);
    }
  }
};

}  // namespace

void register_contacts_held(TaskRegistry& registry) {
  registry.add(task_type<ContactsHeld>(
      "contacts_held", "eq. 8: the support soles do not accelerate (6 rows per foot)", 1.0, 1.0));
}

}  // namespace poise::wbc::tasks
