// cop_in_sole: eq. 7, the CoP of each support foot's wrench inside its sole box shrunk by the
// margin: x_cop = −μ_y / f_z in [−X, X], y_cop = μ_x / f_z in [−Y, Y] (4 rows per foot).
#include "poise/wbc/feet.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class CopInSole final : public Task {
 public:
  RowKind kind() const override { return RowKind::kInequality; }
  bool warm_start_follows_contacts() const override { return true; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 8; }
  void fill(const TickInputs& in, Rows rows) const override {
    const VariableLayout& L = *in.layout;
    const auto n = in.contact.normal_row();
    const double X = in.contact.cop_half_size.x(), Y = in.contact.cop_half_size.y();
    for (int f = 0; f < 2; ++f) {
      const walk::Foot foot = kFeet[f];
      if (!is_held(in.contacts, foot))
        continue;
      const int lo = L.lambda(foot).offset, mo = L.mu(foot).offset, r = 4 * f;
      rows.A(r, mo + 1) = -1.0;
      rows.A.row(r).segment(lo, kGeneratorsPerFoot) = -X * n;
      rows.upper[r] = 0.0;
      rows.A(r + 1, mo + 1) = -1.0;
      rows.A.row(r + 1).segment(lo, kGeneratorsPerFoot) = X * n;
      rows.lower[r + 1] = 0.0;
      rows.A(r + 2, mo + 0) = 1.0;
      rows.A.row(r + 2).segment(lo, kGeneratorsPerFoot) = -Y * n;
      rows.upper[r + 2] = 0.0;
      rows.A(r + 3, mo + 0) = 1.0;
      rows.A.row(r + 3).segment(lo, kGeneratorsPerFoot) = Y * n;
      rows.lower[r + 3] = 0.0;
    }
  }
};

}  // namespace

void register_cop_in_sole(TaskRegistry& registry) {
  registry.add(task_type<CopInSole>(
      "cop_in_sole", "eq. 7: each support foot's CoP inside its sole (4 rows per foot)", 1.0, 1.0));
}

}  // namespace poise::wbc::tasks
