// current_cop: not in the paper. The point-mass CoP now, z₀ = c − c̈₀/ω², inside the support valid
// now: the stance foot's CoP box in single support, the box around both feet's boxes (in the
// stance foot's yaw frame) in double support (2 rows). docs/wbc.md says why it is off.
#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

class CurrentCop final : public Task {
 public:
  RowKind kind() const override { return RowKind::kInequality; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 2; }
  void fill(const TickInputs& in, Rows rows) const override {
    // The support NOW, not the preview's at the end of interval 0 (already the next single
    // support, possibly).
    const walk::Preview& p = *in.preview;
    const walk::Phase& phase = p.phase();
    const walk::Footstep& stance = in.footholds->of(phase.support);
    const Eigen::Matrix2d R = stance.R_world_foot();
    const Eigen::Vector2d half = p.config().cop_half_size;
    Eigen::Vector2d lower = -half, upper = half;
    if (phase.double_support) {
      const walk::Footstep& other = in.footholds->of(walk::other(phase.support));
      const Eigen::Matrix2d R_other_in_stance = R.transpose() * other.R_world_foot();
      const Eigen::Vector2d o = R.transpose() * (other.p_world - stance.p_world);
      for (double sx : {-1.0, 1.0}) {
        for (double sy : {-1.0, 1.0}) {
          const Eigen::Vector2d corner =
              o + R_other_in_stance * Eigen::Vector2d(sx, sy).cwiseProduct(half);
          lower = lower.cwiseMin(corner);
          upper = upper.cwiseMax(corner);
        }
      }
    }
    const walk::AffineRows& z0 = p.current_cop();
    const Eigen::Matrix2d Rt = R.transpose();
    const Eigen::Vector2d offset = Rt * (z0.b - stance.p_world);
    const Block& pb = in.layout->preview;
    rows.A.middleCols(pb.offset, pb.size).noalias() = Rt.lazyProduct(z0.A);  // no temporary
    rows.lower = lower - offset;
    rows.upper = upper - offset;
  }
};

}  // namespace

void register_current_cop(TaskRegistry& registry) {
  registry.add(task_type<CurrentCop>(
      "current_cop", "z₀ = c − c̈₀/ω² inside the support valid now (not in the paper)", 3.0, 1.0));
}

}  // namespace poise::wbc::tasks
