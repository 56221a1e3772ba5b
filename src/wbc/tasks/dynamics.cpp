// dynamics: eq. 2, the Newton-Euler equations of the floating base (6 rows):
// M₂q̈ + h₂ = S₂ [λ μ], the torques eliminated.
#include "poise/wbc/feet.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class Dynamics final : public Task {
 public:
  int rows(const VariableLayout&, const walk::Preview&) const override { return robot::kBaseDofs; }
  void fill(const TickInputs& in, Rows rows) const override {
    constexpr int kBase = robot::kBaseDofs;
    const VariableLayout& L = *in.layout;
    rows.A.middleCols(L.qdd.offset, L.qdd.size) = in.robot->M().topRows(kBase);
    for (walk::Foot foot : kFeet) {
      const Eigen::MatrixXd& S = in.map(foot);
      rows.A.middleCols(L.contact(foot).all.offset, kContactVariablesPerFoot) = -S.topRows(kBase);
    }
    for (int i = 0; i < kBase; ++i)
      rows.equal(i, -in.robot->h()[i]);
  }
};

}  // namespace

void register_dynamics(TaskRegistry& registry) {
  registry.add(task_type<Dynamics>(
      "dynamics", "eq. 2: Newton-Euler equations of the floating base with the contact wrenches",
      1.0, 1.0));
}

}  // namespace poise::wbc::tasks
