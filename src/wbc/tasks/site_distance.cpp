// site_distance: two sites stay at least min_distance apart (a hand off the torso): the distance
// d = |p_a − p_b| as one inequality on d̈ with a velocity damper (task.hpp), where
//   d̈ = n·(J_a − J_b) q̈ + n·(J̇v_a − J̇v_b) + (|ṙ|² − ḋ²)/d,  n = (p_a − p_b)/d.
#include <algorithm>

#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  std::string site = "right_hand";
  std::string other = "torso";
  double min_distance = 0.2;    // m
  double approach_time = 0.2;   // s
  double response_time = 0.02;  // s
};

class SiteDistance final : public Task {
 public:
  SiteDistance(const Params& p, const TaskContext& context)
      : a_(context.site(p.site, "site")), b_(context.site(p.other, "other")) {
    if (a_ == b_)
      throw TaskError("", "other", "expected a site other than '" + p.site + "'");
    damper_ = Damper{p.min_distance, p.approach_time, p.response_time};
  }
  RowKind kind() const override { return RowKind::kInequality; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 1; }
  void fill(const TickInputs& in, Rows rows) const override {
    const robot::Frame& fa = in.robot->frame(a_);
    const robot::Frame& fb = in.robot->frame(b_);
    const Eigen::Vector3d r = fa.p_world - fb.p_world;
    const double d = r.norm();
    if (d < 1e-9)
      return;  // the direction is undefined: leave the row inert this tick
    const Eigen::Vector3d n = r / d;
    const Eigen::Vector3d r_dot = fa.velocity.head<3>() - fb.velocity.head<3>();
    const double d_dot = n.dot(r_dot);
    auto row = rows.A.row(0).segment(in.layout->qdd.offset, in.layout->qdd.size);
    row.noalias() = n.transpose() * fa.J.topRows<3>();
    row.noalias() -= n.transpose() * fb.J.topRows<3>();
    const double drift = n.dot(fa.Jdot_v.head<3>() - fb.Jdot_v.head<3>()) +
                         (r_dot.squaredNorm() - d_dot * d_dot) / d;
    rows.lower[0] = damper_.lower_acceleration(d, d_dot) - drift;
  }
  bool has_status() const override { return true; }
  TaskStatus status(const TickInputs& in) const override {
    TaskStatus s;
    s.active = true;
    const double d = (in.robot->frame(a_).p_world - in.robot->frame(b_).p_world).norm();
    s.violation = std::max(0.0, damper_.min_distance - d);
    return s;
  }

 private:
  int a_, b_;
  Damper damper_;
};

}  // namespace

void register_site_distance(TaskRegistry& registry) {
  registry.add(task_type<SiteDistance>(
      "site_distance", "two sites at least a distance apart (inequality with a velocity damper)",
      2.5, 1.0,
      ParamSet<Params>()
          .site("site", &Params::site, "one model site")
          .site("other", &Params::other, "the other model site")
          .number("min_distance", &Params::min_distance, Range::kNonNegative,
                  "the sites stay at least this far apart, m")
          .number("approach_time", &Params::approach_time, Range::kPositive,
                  "approach speed at most (distance left)/approach_time, s")
          .number("response_time", &Params::response_time, Range::kPositive,
                  "time to brake to that speed, s")));
}

}  // namespace poise::wbc::tasks
