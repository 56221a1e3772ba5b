// site_in_box: a site stays inside an axis-aligned box of the world (a workspace), on the chosen
// axes: lower <= p <= upper as two-sided inequalities on p̈ with a velocity damper on each face
// (task.hpp).
#include <algorithm>
#include <array>

#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  std::string site = "right_hand";
  Eigen::Vector3d lower = Eigen::Vector3d::Constant(-1.0);
  Eigen::Vector3d upper = Eigen::Vector3d::Constant(1.0);
  std::vector<std::string> axes = {"x", "y", "z"};
  double approach_time = 0.2;   // s
  double response_time = 0.02;  // s
};

class SiteInBox final : public Task {
 public:
  SiteInBox(const Params& p, const TaskContext& context)
      : frame_(context.site(p.site, "site")), lower_(p.lower), upper_(p.upper) {
    for (const std::string& a : p.axes)
      axes_[num_axes_++] = a == "x" ? 0 : a == "y" ? 1 : 2;
    for (int k = 0; k < num_axes_; ++k) {
      if (!(lower_[axes_[k]] < upper_[axes_[k]]))
        throw TaskError("", "upper", "expected above lower on every axis");
    }
    damper_ = Damper{0.0, p.approach_time, p.response_time};
  }
  RowKind kind() const override { return RowKind::kInequality; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return num_axes_; }
  void fill(const TickInputs& in, Rows rows) const override {
    const robot::Frame& f = in.robot->frame(frame_);
    for (int k = 0; k < num_axes_; ++k) {
      const int a = axes_[k];
      const double p = f.p_world[a], v = f.velocity[a];
      rows.A.row(k).segment(in.layout->qdd.offset, in.layout->qdd.size) = f.J.row(a);
      rows.lower[k] = damper_.lower_acceleration(p - lower_[a], v) - f.Jdot_v[a];
      rows.upper[k] = -damper_.lower_acceleration(upper_[a] - p, -v) - f.Jdot_v[a];
    }
  }
  bool has_status() const override { return true; }
  TaskStatus status(const TickInputs& in) const override {
    TaskStatus s;
    s.active = true;
    const Eigen::Vector3d& p = in.robot->frame(frame_).p_world;
    for (int k = 0; k < num_axes_; ++k) {
      const int a = axes_[k];
      s.violation = std::max({s.violation, lower_[a] - p[a], p[a] - upper_[a]});
    }
    return s;
  }

 private:
  int frame_;
  Eigen::Vector3d lower_, upper_;
  std::array<int, 3> axes_{0, 1, 2};
  int num_axes_ = 0;
  Damper damper_;
};

}  // namespace

void register_site_in_box(TaskRegistry& registry) {
  registry.add(task_type<SiteInBox>(
      "site_in_box", "a site stays inside a box of the world (inequalities with velocity dampers)",
      2.5, 1.0,
      ParamSet<Params>()
          .site("site", &Params::site, "the model site kept inside")
          .vector3("lower", &Params::lower, "the box's lower corner, world, m")
          .vector3("upper", &Params::upper, "the box's upper corner, world, m")
          .names("axes", &Params::axes, {"x", "y", "z"}, "world axes bounded, one row each")
          .number("approach_time", &Params::approach_time, Range::kPositive,
                  "approach speed to a face at most (distance left)/approach_time, s")
          .number("response_time", &Params::response_time, Range::kPositive,
                  "time to brake to that speed, s")));
}

}  // namespace poise::wbc::tasks
