// contact_forces: λ, μ -> 0 for the support feet (least effort; splits the load between the feet
// in double support).
#include "poise/wbc/feet.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class ContactForces final : public Task {
 public:
  int rows(const VariableLayout&, const walk::Preview&) const override {
    return 2 * kContactVariablesPerFoot;
  }
  void fill(const TickInputs& in, Rows rows) const override {
    int r = 0;
    for (walk::Foot foot : kFeet) {
      const bool held = is_held(in.contacts, foot);
      const Block& b = in.layout->contact(foot).all;
      for (int i = 0; i < b.size; ++i, ++r) {
        if (!held)
          continue;
        rows.A(r, b.offset + i) = 1.0;
        rows.equal(r, 0.0);
      }
    }
  }
};

}  // namespace

void register_contact_forces(TaskRegistry& registry) {
  registry.add(task_type<ContactForces>(
      "contact_forces", "small contact forces and moments of the support feet", 4.0, 1.0));
}

}  // namespace poise::wbc::tasks
