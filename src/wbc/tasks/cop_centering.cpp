// cop_centering: eq. 21, every previewed CoP at its support's centre, ẑ_k = 0 (2N rows).
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class CopCentering final : public Task {
 public:
  int rows(const VariableLayout&, const walk::Preview& p) const override {
    return 2 * p.intervals();
  }
  void fill(const TickInputs& in, Rows rows) const override {
    preview_equality(in, in.preview->cop_centering(), rows);
  }
};

}  // namespace

void register_cop_centering(TaskRegistry& registry) {
  registry.add(task_type<CopCentering>(
      "cop_centering", "eq. 21: each previewed CoP at the centre of its support", 4.0, 1.0));
}

}  // namespace poise::wbc::tasks
