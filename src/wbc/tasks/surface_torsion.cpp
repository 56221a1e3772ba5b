// surface_torsion: not in the paper. The torsion part of the contact wrench cone of a rectangular
// sole (Caron, Pham, Nakamura, "Stability of surface contacts for humanoid robots", ICRA 2015,
// with friction μ_f and the CoP box X, Y of eq. 7): with the force (f_x, f_y, f_z) and the
// moment (τ_x, τ_y, τ_z) about the sole origin in the sole frame,
//   τ_z ≥ −μ(X+Y) f_z + |Y f_x − μ τ_x| + |X f_y − μ τ_y|,
//   τ_z ≤  μ(X+Y) f_z − |Y f_x + μ τ_x| − |X f_y + μ τ_y|,
// each absolute value split into its two signs: 8 rows per support foot. Eq. 6 (|τ_z| ≤ γ f_z)
// allows the same torsion whatever the CoP; a sole whose CoP sits at a corner can hold none (it
// pivots about the corner: docs/wbc.md, "The soak's controller").
#include "poise/wbc/feet.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class SurfaceTorsion final : public Task {
 public:
  RowKind kind() const override { return RowKind::kInequality; }
  bool warm_start_follows_contacts() const override { return true; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 16; }
  void fill(const TickInputs& in, Rows rows) const override {
    const VariableLayout& L = *in.layout;
    const auto& G = in.contact.G;
    const double mu = G(0, 0) / G(2, 0);  // the pyramid's edges are (±μ, 0, 1), (0, ±μ, 1)
    const double X = in.contact.cop_half_size.x(), Y = in.contact.cop_half_size.y();
    for (int f = 0; f < 2; ++f) {
      const walk::Foot foot = kFeet[f];
      if (!is_held(in.contacts, foot))
        continue;
      const int lo = L.lambda(foot).offset, mo = L.mu(foot).offset;
      int r = 8 * f;
      for (const double s1 : {-1.0, 1.0}) {
        for (const double s2 : {-1.0, 1.0}) {
          // τ_z + μ(X+Y) f_z − s1 (Y f_x − μ τ_x) − s2 (X f_y − μ τ_y) ≥ 0
          rows.A.row(r).segment(lo, kGeneratorsPerFoot) =
              mu * (X + Y) * G.row(2) - s1 * Y * G.row(0) - s2 * X * G.row(1);
          rows.A(r, mo + 0) = s1 * mu;
          rows.A(r, mo + 1) = s2 * mu;
          rows.A(r, mo + 2) = 1.0;
          rows.lower[r++] = 0.0;
          // τ_z − μ(X+Y) f_z + s1 (Y f_x + μ τ_x) + s2 (X f_y + μ τ_y) ≤ 0
          rows.A.row(r).segment(lo, kGeneratorsPerFoot) =
              -mu * (X + Y) * G.row(2) + s1 * Y * G.row(0) + s2 * X * G.row(1);
          rows.A(r, mo + 0) = s1 * mu;
          rows.A(r, mo + 1) = s2 * mu;
          rows.A(r, mo + 2) = 1.0;
          rows.upper[r++] = 0.0;
        }
      }
    }
  }
};

}  // namespace

void register_surface_torsion(TaskRegistry& registry) {
  registry.add(task_type<SurfaceTorsion>(
      "surface_torsion",
      "not in the paper: the torsion of the rectangular sole's contact wrench cone, bounded by "
      "the CoP and the tangential force (8 rows per foot)",
      1.0, 1.0));
}

}  // namespace poise::wbc::tasks
