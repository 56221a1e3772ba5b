// torsional_friction: eq. 6, |μ_z| <= γ f_z for each support foot (2 rows per foot).
#include "poise/wbc/feet.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class TorsionalFriction final : public Task {
 public:
  RowKind kind() const override { return RowKind::kInequality; }
  bool warm_start_follows_contacts() const override { return true; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 4; }
  void fill(const TickInputs& in, Rows rows) const override {
    const VariableLayout& L = *in.layout;
    const auto n = in.contact.normal_row();
    const double g = in.contact.torsional_friction;
    for (int f = 0; f < 2; ++f) {
      const walk::Foot foot = kFeet[f];
      if (!is_held(in.contacts, foot))
        continue;
      const int lo = L.lambda(foot).offset, mo = L.mu(foot).offset, r = 2 * f;
      rows.A(r, mo + 2) = 1.0;  // μ_z − γ f_z ≤ 0
      rows.A.row(r).segment(lo, kGeneratorsPerFoot) = -g * n;
      rows.upper[r] = 0.0;
      rows.A(r + 1, mo + 2) = 1.0;  // μ_z + γ f_z ≥ 0
      rows.A.row(r + 1).segment(lo, kGeneratorsPerFoot) = g * n;
      rows.lower[r + 1] = 0.0;
    }
  }
};

}  // namespace

void register_torsional_friction(TaskRegistry& registry) {
  registry.add(task_type<TorsionalFriction>(
      "torsional_friction", "eq. 6: |μ_z| <= γ f_z for each support foot (2 rows per foot)", 1.0,
      1.0));
}

}  // namespace poise::wbc::tasks
