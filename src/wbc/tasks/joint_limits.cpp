// joint_limits: eq. 9, the joint limits as simple bounds on q̈: ½T²q̈ + Tq̇ + q within
// [q_min, q_max] for every actuated joint (q̈ constant over the horizon T reaches the limit).
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  double horizon = 0.05;  // s, T of eq. 9
};

class JointLimits final : public Task {
 public:
  explicit JointLimits(const Params& p) : horizon_(p.horizon) {}
  RowKind kind() const override { return RowKind::kBounds; }
  int rows(const VariableLayout& l, const walk::Preview&) const override {
    return l.qdd.size - robot::kBaseDofs;
  }
  void fill_bounds(const TickInputs& in, BoundRows rows) const override {
    const robot::Model& model = in.robot->model();
    const Eigen::VectorXd& q = in.robot->q();
    const Eigen::VectorXd& v = in.robot->v();
    const double T = horizon_;
    const double scale = 2.0 / (T * T);
    for (int i = 0; i < model.num_actuated(); ++i) {
      const double drift = q[robot::kBaseCoordinates + i] + T * v[robot::kBaseDofs + i];
      rows.index[i] = in.layout->qdd.offset + robot::kBaseDofs + i;
      rows.lower[i] = scale * (model.q_min()[i] - drift);
      rows.upper[i] = scale * (model.q_max()[i] - drift);
    }
  }

 private:
  double horizon_;
};

}  // namespace

void register_joint_limits(TaskRegistry& registry) {
  registry.add(task_type<JointLimits>(
      "joint_limits", "eq. 9: joint limits as bounds on q̈ over a horizon T", 0.0, 1.0,
      ParamSet<Params>().number("horizon", &Params::horizon, Range::kPositive,
                                "T of eq. 9: q̈ held this long reaches the limit, s")));
}

}  // namespace poise::wbc::tasks
