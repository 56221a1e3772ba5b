// capturability: eq. 14, the terminal capturability constraint of the preview, ċ_N + c̈_N/ω = 0
// (2 rows): the robot can stop at the end of the horizon.
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class Capturability final : public Task {
 public:
  int rows(const VariableLayout&, const walk::Preview&) const override { return 2; }
  void fill(const TickInputs& in, Rows rows) const override {
    preview_equality(in, in.preview->capturability(), rows);
  }
};

}  // namespace

void register_capturability(TaskRegistry& registry) {
  registry.add(task_type<Capturability>(
      "capturability", "eq. 14: ċ_N + c̈_N/ω = 0 at the end of the preview (long-term balance)", 2.0,
      1.0));
}

}  // namespace poise::wbc::tasks
