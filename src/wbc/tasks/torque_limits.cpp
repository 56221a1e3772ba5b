// torque_limits: |τ| <= scale τ_max for every actuated joint, with τ = M₁q̈ + h₁ − S₁[λ μ]
// (the joint rows of eq. 1).
#include "poise/wbc/feet.hpp"
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  double scale = 1.0;  // multiplies the model's torque limits
};

class TorqueLimits final : public Task {
 public:
  explicit TorqueLimits(const Params& p) : scale_(p.scale) {}
  RowKind kind() const override { return RowKind::kInequality; }
  int rows(const VariableLayout& l, const walk::Preview&) const override {
    return l.qdd.size - robot::kBaseDofs;
  }
  void fill(const TickInputs& in, Rows rows) const override {
    const VariableLayout& L = *in.layout;
    const int na = L.qdd.size - robot::kBaseDofs;
    rows.A.middleCols(L.qdd.offset, L.qdd.size) = in.robot->M().bottomRows(na);
    for (walk::Foot foot : kFeet) {
      const Eigen::MatrixXd& S = in.map(foot);
      rows.A.middleCols(L.contact(foot).all.offset, kContactVariablesPerFoot) = -S.bottomRows(na);
    }
    const Eigen::VectorXd& tau_max = in.robot->model().tau_max();
    for (int i = 0; i < na; ++i) {
      const double h = in.robot->h()[robot::kBaseDofs + i];
      rows.lower[i] = -scale_ * tau_max[i] - h;
      rows.upper[i] = scale_ * tau_max[i] - h;
    }
  }

 private:
  double scale_;
};

}  // namespace

void register_torque_limits(TaskRegistry& registry) {
  registry.add(task_type<TorqueLimits>(
      "torque_limits", "|M₁q̈ + h₁ − J₁ᵀf| <= τ_max: the joint torques within their limits", 1.0,
      1.0,
      ParamSet<Params>().number("scale", &Params::scale, Range::kPositive,
                                "multiplies the model's torque limits")));
}

}  // namespace poise::wbc::tasks
