// current_cop: not in the paper. The point-mass CoP now, z₀ = c − c̈₀/ω², inside the support valid
// now (docs/wbc.md): with `support: hull` (default) the sole box of eq. 7 (the whole-body CoP
// box, the same one the step timer scores c̈₀ with) in single support and the convex hull of both
// sole boxes in double support, one row per edge (8 rows, the unused ones inert); with
// `support: box` the box around both feet's sole boxes in the stance foot's frame (2 rows).
// `margin` shrinks the support (negative: z₀ may lie that far outside it, which the whole body
// can only realise with angular momentum). `when: not_capturable` keeps the rows inert unless
// the step timer found no plan capturable with the CoP now in the support (TickInputs::
// capture_margin < 0).
#include <algorithm>
#include <array>

#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  std::string support = "hull";
  double margin = 0.0;  // m
  std::string when = "always";
};

constexpr int kMaxCorners = 8;

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

class CurrentCop final : public Task {
 public:
  explicit CurrentCop(const Params& p)
      : hull_(p.support == "hull"), margin_(p.margin), gated_(p.when == "not_capturable") {}
  RowKind kind() const override { return RowKind::kInequality; }
  int rows(const VariableLayout&, const walk::Preview&) const override {
    return hull_ ? kMaxCorners : 2;
  }
  void fill(const TickInputs& in, Rows rows) const override {
    if (gated_ && !(in.capture_margin < 0.0))
      return;  // inert
    if (hull_)
      fill_hull(in, rows);
    else
      fill_box(in, rows);
  }

 private:
  // The support NOW, not the preview's at the end of interval 0 (already the next single
  // support, possibly).
  void fill_hull(const TickInputs& in, Rows& rows) const {
    const walk::Preview& p = *in.preview;
    const walk::Phase& phase = p.phase();
    const Eigen::Vector2d half = in.contact.cop_half_size;
    std::array<Eigen::Vector2d, kMaxCorners> pts;
    int n = 0;
    for (const walk::Foot foot : {walk::Foot::kLeft, walk::Foot::kRight}) {
      if (!phase.double_support && foot != phase.support)
        continue;
      const walk::Footstep& f = in.footholds->of(foot);
      const Eigen::Matrix2d R = f.R_world_foot();
      for (const double sx : {-1.0, 1.0}) {
        for (const double sy : {-1.0, 1.0})
          pts[n++] = f.p_world + R * Eigen::Vector2d(sx * half.x(), sy * half.y());
      }
    }
    // Andrew's monotone chain, counter-clockwise, no allocation.
    std::sort(pts.begin(), pts.begin() + n, [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
    });
    std::array<Eigen::Vector2d, 2 * kMaxCorners> hull;
    int k = 0;
    for (int i = 0; i < n; ++i) {
      while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 1e-12)
        --k;
      hull[k++] = pts[i];
    }
    for (int i = n - 2, lower = k + 1; i >= 0; --i) {
      while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 1e-12)
        --k;
      hull[k++] = pts[i];
    }
    const int edges = std::min(k - 1, kMaxCorners);  // the last point repeats the first
    const walk::AffineRows& z0 = p.current_cop();
    const Block& pb = in.layout->preview;
    for (int e = 0; e < edges; ++e) {
      const Eigen::Vector2d d = hull[e + 1] - hull[e];
      const Eigen::Vector2d normal = Eigen::Vector2d(d.y(), -d.x()).normalized();  // outward
      rows.A.row(e).segment(pb.offset, pb.size).noalias() = normal.transpose() * z0.A;
      rows.upper[e] = normal.dot(hull[e] - z0.b) - margin_;
    }
  }

  void fill_box(const TickInputs& in, Rows& rows) const {
    const walk::Preview& p = *in.preview;
    const walk::Phase& phase = p.phase();
    const walk::Footstep& stance = in.footholds->of(phase.support);
    const Eigen::Matrix2d R = stance.R_world_foot();
    const Eigen::Vector2d half = in.contact.cop_half_size;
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
    rows.lower = lower - offset + Eigen::Vector2d::Constant(margin_);
    rows.upper = upper - offset - Eigen::Vector2d::Constant(margin_);
  }

  bool hull_;
  double margin_;
  bool gated_;
};

}  // namespace

void register_current_cop(TaskRegistry& registry) {
  registry.add(task_type<CurrentCop>(
      "current_cop", "z₀ = c − c̈₀/ω² inside the support valid now (not in the paper)", 3.0, 1.0,
      ParamSet<Params>()
          .choice("support", &Params::support, {"hull", "box"},
                  "hull: the sole box (single support) or the convex hull of both sole boxes "
                  "(double support); box: the box around both sole boxes in the stance foot's "
                  "frame")
          .number("margin", &Params::margin, Range::kAny,
                  "m the support is shrunk by (negative: z₀ may lie that far outside it)")
          .choice("when", &Params::when, {"always", "not_capturable"},
                  "always, or only while the step timer finds no plan capturable with the CoP "
                  "now in the support (adaptive gait; without it: never)")));
}

}  // namespace poise::wbc::tasks
