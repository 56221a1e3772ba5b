// site_in_halfspace: a site stays on one side of a plane, at least min_distance from it along the
// plane's normal n (a hand above a table, out of a wall): d = n·(p − p₀) >= d_min as one
// inequality on d̈ with a velocity damper (task.hpp), so the plane is approached smoothly.
#include <algorithm>

#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  std::string site = "right_hand";
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double min_distance = 0.0;    // m
  double approach_time = 0.2;   // s
  double response_time = 0.02;  // s
};

class SiteInHalfspace final : public Task {
 public:
  SiteInHalfspace(const Params& p, const TaskContext& context)
      : frame_(context.site(p.site, "site")), point_(p.point) {
    if (!(p.normal.norm() > 1e-9))
      throw TaskError("", "normal", "expected a non-zero vector");
    normal_ = p.normal.normalized();
    damper_ = Damper{p.min_distance, p.approach_time, p.response_time};
  }
  RowKind kind() const override { return RowKind::kInequality; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 1; }
  void fill(const TickInputs& in, Rows rows) const override {
    const robot::Frame& f = in.robot->frame(frame_);
    const double d = normal_.dot(f.p_world - point_);
    const double d_dot = normal_.dot(f.velocity.head<3>());
    rows.A.row(0).segment(in.layout->qdd.offset, in.layout->qdd.size).noalias() =
        normal_.transpose() * f.J.topRows<3>();
    rows.lower[0] = damper_.lower_acceleration(d, d_dot) - normal_.dot(f.Jdot_v.head<3>());
  }
  bool has_status() const override { return true; }
  TaskStatus status(const TickInputs& in) const override {
    TaskStatus s;
    s.active = true;
    const double d = normal_.dot(in.robot->frame(frame_).p_world - point_);
    s.violation = std::max(0.0, damper_.min_distance - d);
    return s;
  }

 private:
  int frame_;
  Eigen::Vector3d normal_, point_;
  Damper damper_;
};

}  // namespace

void register_site_in_halfspace(TaskRegistry& registry) {
  registry.add(task_type<SiteInHalfspace>(
      "site_in_halfspace",
      "a site stays on the normal's side of a plane (inequality with a velocity damper)", 2.5, 1.0,
      ParamSet<Params>()
          .site("site", &Params::site, "the model site kept out")
          .vector3("normal", &Params::normal, "the plane's normal, world, towards the free side")
          .vector3("point", &Params::point, "a point of the plane, world, m")
          .number("min_distance", &Params::min_distance, Range::kAny,
                  "the site stays this far from the plane along the normal, m")
          .number("approach_time", &Params::approach_time, Range::kPositive,
                  "approach speed at most (distance left)/approach_time, s")
          .number("response_time", &Params::response_time, Range::kPositive,
                  "time to brake to that speed, s")));
}

}  // namespace poise::wbc::tasks
