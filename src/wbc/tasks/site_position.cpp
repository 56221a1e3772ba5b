// site_position: a site of the model goes to a point (eq. 17 for the hand): a saturated PD
//   p̈ = kp sat(p_ref − p) + kd (ṗ_ref − ṗ) + p̈_ref
// on the chosen world axes (one row each). The reference is a fixed point, waypoints or a moving
// point (params.hpp); before it exists the rows are inert. While the target is in force the
// posture task leaves the site's chain free (the paper's kp = 0 for the reaching arm).
#include <array>

#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct Params {
  std::string site = "right_hand";
  PointReference target;
  double kp = 10.0;        // 1/s²
  double kd = -1.0;        // 1/s; < 0: critically damped
  double max_error = 0.0;  // m; the PD sees the error clipped to this norm (0: no clipping)
  std::vector<std::string> axes = {"x", "y", "z"};
  bool release_posture = true;
};

class SitePosition final : public Task {
 public:
  SitePosition(const Params& p, const TaskContext& context)
      : frame_(context.site(p.site, "site")),
        reference_(p.target),
        kp_(p.kp),
        kd_(derivative_gain(p.kp, p.kd)),
        max_error_(p.max_error),
        release_(p.release_posture) {
    for (const std::string& a : p.axes)
      axes_[num_axes_++] = a == "x" ? 0 : a == "y" ? 1 : 2;
    chain_ = context.chain_below_head(frame_);
  }

  int rows(const VariableLayout&, const walk::Preview&) const override { return num_axes_; }

  void release_joints(const TickInputs& in, JointMask& released) const override {
    PointReference::Value ref;
    if (release_ && reference_.at(in.t, ref))
      released = released || chain_;
  }

  void fill(const TickInputs& in, Rows rows) const override {
    PointReference::Value ref;
    if (!reference_.at(in.t, ref))
      return;
    const robot::Frame& f = in.robot->frame(frame_);
    Eigen::Vector3d error = masked(ref.p - f.p_world);
    const double norm = error.norm();
    if (max_error_ > 0.0 && norm > max_error_)
      error *= max_error_ / norm;
    Eigen::Vector3d wanted = kp_ * error - kd_ * f.velocity.head<3>();
    if (ref.moving)
      wanted += kd_ * ref.v + ref.a;
    for (int k = 0; k < num_axes_; ++k) {
      const int a = axes_[k];
      rows.A.row(k).segment(in.layout->qdd.offset, in.layout->qdd.size) = f.J.row(a);
      rows.equal(k, wanted[a] - f.Jdot_v[a]);
    }
  }

  bool set_target(const Eigen::Vector3d& p_world) override {
    reference_.override_world = p_world;
    return true;
  }
  const PointReference* reference() const override { return &reference_; }
  bool has_status() const override { return true; }
  TaskStatus status(const TickInputs& in) const override {
    TaskStatus s;
    PointReference::Value ref;
    if (!reference_.at(in.t, ref))
      return s;
    s.active = true;
    s.target = ref.p;
    s.waypoint = ref.waypoint;
    s.error = masked(ref.p - in.robot->frame(frame_).p_world).norm();
    return s;
  }

 private:
  Eigen::Vector3d masked(Eigen::Vector3d e) const {
    if (num_axes_ == 3)
      return e;
    Eigen::Vector3d out = Eigen::Vector3d::Zero();
    for (int k = 0; k < num_axes_; ++k)
      out[axes_[k]] = e[axes_[k]];
    return out;
  }

  int frame_;
  PointReference reference_;
  double kp_, kd_, max_error_;
  bool release_;
  std::array<int, 3> axes_{-1, -1, -1};
  int num_axes_ = 0;
  JointMask chain_;
};

}  // namespace

void register_site_position(TaskRegistry& registry) {
  registry.add(task_type<SitePosition>(
      "site_position", "eq. 17: a site to a point (fixed, waypoints or moving), saturated PD", 4.0,
      1.0,
      ParamSet<Params>()
          .site("site", &Params::site, "the model site that moves")
          .point("target", &Params::target, "where it goes (none: the rows are inert)")
          .number("kp", &Params::kp, Range::kNonNegative, "stiffness, 1/s²")
          .number("kd", &Params::kd, Range::kDampingOrAuto,
                  "damping, 1/s (negative: critically damped, 2√kp)")
          .number("max_error", &Params::max_error, Range::kNonNegative,
                  "the PD sees the error clipped to this norm, m (0: not clipped)")
          .names("axes", &Params::axes, {"x", "y", "z"}, "world axes controlled, one row each")
          .boolean("release_posture", &Params::release_posture,
                   "while the target is in force, the posture task leaves the joints between the "
                   "site and the head's chain free")));
}

}  // namespace poise::wbc::tasks
