// site_orientation: a site of the model keeps an orientation, or points one of its axes at a
// point (gaze). Orientation: ω̇ = kp log(R_ref Rᵀ) − kd ω on the chosen axes, the torso task of
// eq. 18 with all three. Axes are roll and pitch about the site's heading (its x axis on the
// ground) and yaw about the vertical; without yaw only the tilt of the site's z axis counts, so
// [roll, pitch] keeps the site level whichever way it faces. Look-at: the site axis `axis`
// turns towards the point, 2 rows across it (the roll about the line of sight is free), with the
// line of sight's own rotation as velocity reference so a moving point is followed.
// `recovery_scale` scales the rows while the step timer finds no capturable plan
// (TickInputs::capture_margin < 0; 0: inert, the site free during a recovery).
#include <Eigen/Geometry>

#include <array>
#include <cmath>

#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

struct OrientationReference {
  enum class Kind { kUnset, kInitial, kInitialYaw, kHeading, kFixed };
  Kind kind = Kind::kUnset;
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  // rad: R = Rz(yaw) Ry(pitch) Rx(roll), world
};

struct Params {
  std::string site = "torso";
  OrientationReference reference;
  PointReference look_at;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  std::vector<std::string> axes = {"roll", "pitch", "yaw"};
  double kp = 30.0;             // 1/s²
  double kd = -1.0;             // 1/s; < 0: critically damped
  double recovery_scale = 1.0;  // row factor while no plan is capturable
  double tolerance = 0.0;       // rad: a dead band of the orientation error
};

void read_reference(const TaskParams& v, Params& p, const std::string& field) {
  using K = OrientationReference::Kind;
  if (v.is_null()) {
    p.reference.kind = K::kUnset;
  } else if (v == "initial") {
    p.reference.kind = K::kInitial;
  } else if (v == "initial_yaw") {
    p.reference.kind = K::kInitialYaw;
  } else if (v == "heading") {
    p.reference.kind = K::kHeading;
  } else if (v.is_array()) {
    p.reference.kind = K::kFixed;
    p.reference.rpy = read_vector3(v, field);
  } else {
    throw TaskError(
        "", field,
        "expected initial, initial_yaw, heading or [roll, pitch, yaw] in rad, got " + describe(v));
  }
}

TaskParams write_reference(const Params& p) {
  switch (p.reference.kind) {
    case OrientationReference::Kind::kInitial:
      return "initial";
    case OrientationReference::Kind::kInitialYaw:
      return "initial_yaw";
    case OrientationReference::Kind::kHeading:
      return "heading";
    case OrientationReference::Kind::kFixed:
      return write_vector3(p.reference.rpy);
    case OrientationReference::Kind::kUnset:
      break;
  }
  return nullptr;
}

double yaw_of(const Eigen::Matrix3d& R) {
  return std::atan2(R(1, 0), R(0, 0));
}

Eigen::Matrix3d yaw_rotation(double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

class SiteOrientation final : public Task {
 public:
  SiteOrientation(const Params& p, const TaskContext& context)
      : frame_(context.site(p.site, "site")),
        reference_(p.reference),
        look_at_(p.look_at),
        kp_(p.kp),
        kd_(derivative_gain(p.kp, p.kd)),
        recovery_scale_(p.recovery_scale),
        tolerance_(p.tolerance) {
    gaze_ = look_at_.kind != PointReference::Kind::kNone;
    if (gaze_) {
      if (reference_.kind != OrientationReference::Kind::kUnset)
        throw TaskError("", "reference", "not together with look_at (the gaze is the reference)");
      if (p.axes.size() != 3)
        throw TaskError("", "axes",
                        "not with look_at (a gaze has 2 rows; the roll about the line of sight "
                        "is free)");
      if (p.tolerance > 0.0)
        throw TaskError("", "tolerance", "not with look_at (the gaze has no dead band)");
      if (!(p.axis.norm() > 1e-9))
        throw TaskError("", "axis", "expected a non-zero vector in the site's frame");
      axis_ = p.axis.normalized();
      num_rows_ = 2;
      return;
    }
    for (const std::string& a : p.axes) {
      const int k = a == "roll" ? 0 : a == "pitch" ? 1 : 2;
      axes_[num_rows_++] = k;
      yaw_free_ = yaw_free_ && k != 2;
    }
    if (reference_.kind == OrientationReference::Kind::kFixed) {
      const Eigen::Vector3d& rpy = reference_.rpy;
      R_ref_ = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
    }
  }

  int rows(const VariableLayout&, const walk::Preview&) const override { return num_rows_; }

  void reset(const TickInputs& in) override {
    const Eigen::Matrix3d& R = in.robot->frame(frame_).R_world;
    if (reference_.kind == OrientationReference::Kind::kInitialYaw) {
      R_ref_ = yaw_rotation(yaw_of(R));
    } else if (reference_.kind == OrientationReference::Kind::kHeading) {
      heading_offset_ = yaw_of(R) - in.heading;
      R_ref_ = yaw_rotation(yaw_of(R));
    } else if (reference_.kind != OrientationReference::Kind::kFixed) {
      R_ref_ = R;
    }
  }

  // The heading reference turns with the feet, keeping the yaw the site had relative to them at
  // reset.
  void advance(const TickInputs& in) override {
    if (reference_.kind == OrientationReference::Kind::kHeading)
      R_ref_ = yaw_rotation(in.heading + heading_offset_);
  }

  void fill(const TickInputs& in, Rows rows) const override {
    const double s = recovery_factor(in, recovery_scale_);
    if (s == 0.0)
      return;  // inert while recovering
    fill_rows(in, rows);
    if (s != 1.0)
      rows.scale(s);
  }

  void fill_rows(const TickInputs& in, Rows rows) const {
    const robot::Frame& f = in.robot->frame(frame_);
    Eigen::Vector3d wanted;
    std::array<Eigen::Vector3d, 3> basis;
    if (gaze_) {
      if (!gaze(in, f, wanted, basis))
        return;
    } else if (num_rows_ == 3) {
      // The full orientation, in world rows (eq. 18).
      wanted = kp_ * dead_band(orientation_error(R_ref_, f.R_world)) - kd_ * f.velocity.tail<3>();
      for (int i = 0; i < 3; ++i) {
        rows.A.row(i).segment(in.layout->qdd.offset, in.layout->qdd.size) = f.J.row(3 + i);
        rows.equal(i, wanted[i] - f.Jdot_v[3 + i]);
      }
      return;
    } else {
      wanted = kp_ * dead_band(masked_error(f.R_world)) - kd_ * f.velocity.tail<3>();
      const Eigen::Matrix3d H = yaw_rotation(yaw_of(f.R_world));
      for (int k = 0; k < num_rows_; ++k)
        basis[k] = axes_[k] == 2 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d(H.col(axes_[k]));
    }
    for (int k = 0; k < num_rows_; ++k) {
      const Eigen::Vector3d& b = basis[k];
      rows.A.row(k).segment(in.layout->qdd.offset, in.layout->qdd.size).noalias() =
          b.transpose() * f.J.bottomRows<3>();
      rows.equal(k, b.dot(wanted) - b.dot(f.Jdot_v.tail<3>()));
    }
  }

  bool set_target(const Eigen::Vector3d& p_world) override {
    if (!gaze_)
      return false;
    look_at_.override_world = p_world;
    return true;
  }
  const PointReference* reference() const override { return gaze_ ? &look_at_ : nullptr; }
  bool has_status() const override { return true; }
  ErrorKind error_kind() const override { return ErrorKind::kAngle; }
  TaskStatus status(const TickInputs& in) const override {
    TaskStatus s;
    const robot::Frame& f = in.robot->frame(frame_);
    if (gaze_) {
      PointReference::Value ref;
      if (!look_at_.at(in.t, ref))
        return s;
      const Eigen::Vector3d a = f.R_world * axis_;
      const Eigen::Vector3d r = ref.p - f.p_world;
      s.active = true;
      s.target = ref.p;
      s.waypoint = ref.waypoint;
      s.error = std::atan2(a.cross(r).norm(), a.dot(r));
      return s;
    }
    s.active = true;
    s.error = masked_error(f.R_world).norm();
    if (num_rows_ < 3) {
      // Only the controlled components count.
      const Eigen::Vector3d e = masked_error(f.R_world);
      const Eigen::Matrix3d H = yaw_rotation(yaw_of(f.R_world));
      double sq = 0.0;
      for (int k = 0; k < num_rows_; ++k) {
        const Eigen::Vector3d b =
            axes_[k] == 2 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d(H.col(axes_[k]));
        sq += b.dot(e) * b.dot(e);
      }
      s.error = std::sqrt(sq);
    }
    return s;
  }

 private:
  // The orientation error. Without yaw among the axes only the tilt counts: the smallest
  // rotation that brings the site's z axis onto the reference's (a horizontal vector when the
  // reference is level), whichever way the site faces.
  Eigen::Vector3d masked_error(const Eigen::Matrix3d& R) const {
    if (!yaw_free_ || num_rows_ == 3)
      return orientation_error(R_ref_, R);
    const Eigen::Vector3d z = R.col(2), z_ref = R_ref_.col(2);
    const Eigen::Vector3d n = z.cross(z_ref);
    const double sin_angle = n.norm();
    if (sin_angle < 1e-12)
      return Eigen::Vector3d::Zero();
    return std::atan2(sin_angle, z.dot(z_ref)) / sin_angle * n;
  }

  // The error less `tolerance` along its own direction (zero within it): the stiffness acts on
  // what lies beyond the band, the damping everywhere.
  Eigen::Vector3d dead_band(const Eigen::Vector3d& e) const {
    const double n = e.norm();
    return n > tolerance_ ? Eigen::Vector3d((1.0 - tolerance_ / n) * e) : Eigen::Vector3d::Zero();
  }

  bool gaze(const TickInputs& in, const robot::Frame& f, Eigen::Vector3d& wanted,
            std::array<Eigen::Vector3d, 3>& basis) const {
    PointReference::Value ref;
    if (!look_at_.at(in.t, ref))
      return false;
    const Eigen::Vector3d r = ref.p - f.p_world;
    const double distance = r.norm();
    if (distance < 1e-6)
      return false;  // looking at itself: nothing to do
    const Eigen::Vector3d d = r / distance;
    const Eigen::Vector3d a = f.R_world * axis_;
    const Eigen::Vector3d n = a.cross(d);
    const double sin_angle = n.norm();
    const Eigen::Vector3d error =
        sin_angle > 1e-12 ? Eigen::Vector3d(std::atan2(sin_angle, a.dot(d)) / sin_angle * n)
                          : Eigen::Vector3d::Zero();
    // The line of sight turns at ω_ref = d × ḋ, ḋ = (ṙ − d (d·ṙ)) / |r|.
    const Eigen::Vector3d r_dot = ref.v - f.velocity.head<3>();
    const Eigen::Vector3d d_dot = (r_dot - d * d.dot(r_dot)) / distance;
    const Eigen::Vector3d omega_ref = d.cross(d_dot);
    wanted = kp_ * error + kd_ * (omega_ref - f.velocity.tail<3>());
    Eigen::Vector3d b1 = a.cross(Eigen::Vector3d::UnitZ());
    if (b1.norm() < 1e-6)
      b1 = a.cross(Eigen::Vector3d::UnitX());
    basis[0] = b1.normalized();
    basis[1] = a.cross(basis[0]);
    return true;
  }

  int frame_;
  OrientationReference reference_;
  PointReference look_at_;
  Eigen::Vector3d axis_ = Eigen::Vector3d::UnitX();
  double kp_, kd_, recovery_scale_, tolerance_;
  bool gaze_ = false;
  bool yaw_free_ = true;
  std::array<int, 3> axes_{0, 1, 2};
  int num_rows_ = 0;
  Eigen::Matrix3d R_ref_ = Eigen::Matrix3d::Identity();
  double heading_offset_ = 0.0;  // kHeading: the site's yaw minus the feet's at reset
};

}  // namespace

void register_site_orientation(TaskRegistry& registry) {
  registry.add(task_type<SiteOrientation>(
      "site_orientation",
      "eq. 18: a site keeps an orientation (axis mask) or looks at a point (gaze)", 3.0, 1.0,
      ParamSet<Params>()
          .site("site", &Params::site,
                "the model site that turns (root: the root body, the free joint's frame)")
          .custom("reference", "initial | initial_yaw | heading | [roll, pitch, yaw]",
                  read_reference, write_reference,
                  "the orientation to keep: the one at reset (default), its heading only "
                  "(level), level and turning with the feet (heading: their mean yaw, with "
                  "the offset at reset), or fixed angles in rad (world, R = Rz Ry Rx)")
          .point("look_at", &Params::look_at,
                 "a point to look at instead (a gaze; fixed, waypoints or moving)")
          .vector3("axis", &Params::axis, "look_at: the site's axis that points at it")
          .names("axes", &Params::axes, {"roll", "pitch", "yaw"},
                 "controlled rotations: about the heading's x, its y, the vertical")
          .number("kp", &Params::kp, Range::kNonNegative, "stiffness, 1/s²")
          .number("kd", &Params::kd, Range::kDampingOrAuto,
                  "damping, 1/s (negative: critically damped, 2√kp)")
          .number("recovery_scale", &Params::recovery_scale, Range::kNonNegative,
                  "factor on the rows while the step timer finds no capturable plan (adaptive "
                  "gait; 0: the site is free during a recovery; 1: always the same task)")
          .number("tolerance", &Params::tolerance, Range::kNonNegative,
                  "rad: the stiffness acts only on the error beyond it (a dead band; the "
                  "damping always acts); not with look_at")));
}

}  // namespace poise::wbc::tasks
