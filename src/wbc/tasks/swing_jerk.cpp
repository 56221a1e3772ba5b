// swing_jerk: eq. 20, the swing foot's cubic with small jerk (3 rows; inert in double support).
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class SwingJerk final : public Task {
 public:
  int rows(const VariableLayout&, const walk::Preview&) const override { return 3; }
  void fill(const TickInputs& in, Rows rows) const override {
    if (!in.preview->swing_active())
      return;
    preview_equality(in, in.preview->swing_jerk(), rows);
  }
};

}  // namespace

void register_swing_jerk(TaskRegistry& registry) {
  registry.add(
      task_type<SwingJerk>("swing_jerk", "eq. 20: small jerk of the swing foot's cubic", 4.0, 1.0));
}

}  // namespace poise::wbc::tasks
