// step_bounds: eq. 12, every variable footstep Δp̂_j inside its rectangle relative to the
// previous foot (simple bounds on the preview block, from walk::Preview).
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class StepBounds final : public Task {
 public:
  RowKind kind() const override { return RowKind::kBounds; }
  int rows(const VariableLayout&, const walk::Preview& p) const override {
    return 2 * p.max_steps();
  }
  void fill_bounds(const TickInputs& in, BoundRows rows) const override {
    const walk::Preview& p = *in.preview;
    for (int j = 0; j < p.max_steps(); ++j) {
      for (int a = 0; a < 2; ++a) {
        const int w = p.step_index(j) + a;
        rows.index[2 * j + a] = in.layout->preview.offset + w;
        rows.lower[2 * j + a] = p.lower()[w];
        rows.upper[2 * j + a] = p.upper()[w];
      }
    }
  }
  int warm_start_shift(const walk::Preview& p) const override { return p.step_shift(); }
  // A re-timed plan moves every landing: the old states of the step bounds start inactive.
  bool warm_start_keeps(const walk::Preview& p, int) const override { return !p.retimed(); }
};

}  // namespace

void register_step_bounds(TaskRegistry& registry) {
  registry.add(task_type<StepBounds>(
      "step_bounds", "eq. 12: each variable footstep inside its rectangle (bounds)", 0.0, 1.0));
}

}  // namespace poise::wbc::tasks
