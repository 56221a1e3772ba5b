// contact_bounds: eq. 5, λ >= 0 (the friction-pyramid generators push); λ = μ = 0 for a foot in
// the air. Required: it is what fixes the contact variables of a swinging foot.
#include "poise/wbc/feet.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

constexpr double kInf = hls::kInfinity;

class ContactBounds final : public Task {
 public:
  RowKind kind() const override { return RowKind::kBounds; }
  int rows(const VariableLayout&, const walk::Preview&) const override {
    return 2 * kContactVariablesPerFoot;
  }
  void fill_bounds(const TickInputs& in, BoundRows rows) const override {
    int r = 0;
    for (walk::Foot foot : kFeet) {
      const bool held = is_held(in.contacts, foot);
      const Block& lb = in.layout->lambda(foot);
      for (int i = 0; i < lb.size; ++i, ++r) {
        rows.index[r] = lb.offset + i;
        rows.lower[r] = 0.0;
        rows.upper[r] = held ? kInf : 0.0;
      }
      const Block& mb = in.layout->mu(foot);
      for (int i = 0; i < mb.size; ++i, ++r) {
        rows.index[r] = mb.offset + i;
        rows.lower[r] = held ? -kInf : 0.0;
        rows.upper[r] = held ? kInf : 0.0;
      }
    }
  }
};

}  // namespace

void register_contact_bounds(TaskRegistry& registry) {
  TaskType type = task_type<ContactBounds>(
      "contact_bounds", "eq. 5: λ >= 0; λ = μ = 0 for a foot in the air (bounds)", 0.0, 1.0);
  type.required = "it fixes the contact variables of a foot in the air";
  registry.add(std::move(type));
}

}  // namespace poise::wbc::tasks
