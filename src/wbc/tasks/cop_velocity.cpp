// cop_velocity: eq. 22, small CoP velocities along the preview (2N rows).
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class CopVelocity final : public Task {
 public:
  int rows(const VariableLayout&, const walk::Preview& p) const override {
    return 2 * p.intervals();
  }
  void fill(const TickInputs& in, Rows rows) const override {
    preview_equality(in, in.preview->cop_velocity_rows(), rows);
  }
};

}  // namespace

void register_cop_velocity(TaskRegistry& registry) {
  registry.add(task_type<CopVelocity>("cop_velocity",
                                      "eq. 22: small CoP velocities along the preview", 4.0, 1.0));
}

}  // namespace poise::wbc::tasks
