// cop_bounds: eq. 11, every previewed CoP ẑ_k inside its support's CoP box (simple bounds on
// the preview block, from walk::Preview).
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class CopBounds final : public Task {
 public:
  RowKind kind() const override { return RowKind::kBounds; }
  int rows(const VariableLayout&, const walk::Preview& p) const override {
    return 2 * p.intervals();
  }
  void fill_bounds(const TickInputs& in, BoundRows rows) const override {
    const walk::Preview& p = *in.preview;
    for (int k = 0; k < p.intervals(); ++k) {
      for (int a = 0; a < 2; ++a) {
        const int w = p.cop_index(k) + a;
        rows.index[2 * k + a] = in.layout->preview.offset + w;
        rows.lower[2 * k + a] = p.lower()[w];
        rows.upper[2 * k + a] = p.upper()[w];
      }
    }
  }
  int warm_start_shift(const walk::Preview& p) const override { return p.cop_shift(); }
  bool warm_start_keeps(const walk::Preview& p, int pair) const override {
    return p.cop_support_kept(pair);
  }
};

}  // namespace

void register_cop_bounds(TaskRegistry& registry) {
  registry.add(task_type<CopBounds>(
      "cop_bounds", "eq. 11: each previewed CoP inside its support's CoP box (bounds)", 0.0, 1.0));
}

}  // namespace poise::wbc::tasks
