#include "poise/wbc/units.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>
#include <string>

#include "poise/wbc/feet.hpp"

namespace poise::wbc {

namespace {

constexpr double kInf = hls::kInfinity;

// Writes the rows value = A w + b (preview block) as the equality A w = -b, with an optional
// whole-body part added by the caller.
void preview_equality(const TickInputs& in, const walk::AffineRows& affine, Rows& rows) {
  const Block& pb = in.layout->preview;
  for (int i = 0; i < affine.rows(); ++i) {
    rows.A.row(i).segment(pb.offset, pb.size) = affine.A.row(i);
    rows.equal(i, -affine.b[i]);
  }
}

}  // namespace

ContactGeometry ContactGeometry::make(double friction, double torsional_friction,
                                      const Eigen::Vector2d& cop_half_size) {
  if (!(friction > 0.0) || !std::isfinite(friction)) {
    throw std::invalid_argument("ControllerConfig.limits.friction: expected > 0, got " +
                                std::to_string(friction));
  }
  if (!(torsional_friction >= 0.0) || !std::isfinite(torsional_friction)) {
    throw std::invalid_argument("ControllerConfig.limits.torsional_friction: expected >= 0, got " +
                                std::to_string(torsional_friction));
  }
  if (!(cop_half_size.minCoeff() > 0.0)) {
    throw std::invalid_argument(
        "ControllerConfig.limits.sole_margin: the sole box minus the margin must stay positive");
  }
  ContactGeometry g;
  const double n = std::sqrt(1.0 + friction * friction);
  g.G << friction, -friction, 0.0, 0.0,  //
      0.0, 0.0, friction, -friction,     //
      1.0, 1.0, 1.0, 1.0;
  g.G /= n;
  g.cop_half_size = cop_half_size;
  g.torsional_friction = torsional_friction;
  return g;
}

void TickInputs::resize(int nv) {
  const int na = nv - 6;
  q_ref = Eigen::VectorXd::Zero(na);
  posture_kp = Eigen::VectorXd::Zero(na);
  posture_kd = Eigen::VectorXd::Zero(na);
  for (auto& m : contact_map)
    m = Eigen::MatrixXd::Zero(nv, kGeneratorsPerFoot + kMomentsPerFoot);
}

void TickInputs::compute_contact_maps() {
  for (int f = 0; f < 2; ++f) {
    const robot::Frame& sole = robot->frame(sole_site(kFeet[f]));
    Eigen::MatrixXd& S = contact_map[f];
    const Eigen::Matrix<double, 3, kGeneratorsPerFoot> G_world = sole.R_world * contact.G;
    S.leftCols(kGeneratorsPerFoot).noalias() = sole.J.topRows(3).transpose() * G_world;
    S.rightCols(kMomentsPerFoot).noalias() = sole.J.bottomRows(3).transpose() * sole.R_world;
  }
}

void Unit::fill(const TickInputs&, Rows) const {
  throw std::logic_error(std::string("wbc unit '") + std::string(name()) + "' has no general rows");
}

void Unit::fill_bounds(const TickInputs&, BoundRows) const {
  throw std::logic_error(std::string("wbc unit '") + std::string(name()) + "' has no bounds");
}

double derivative_gain(double kp, double kd) {
  return kd < 0.0 ? 2.0 * std::sqrt(kp) : kd;
}

Eigen::Vector3d orientation_error(const Eigen::Matrix3d& R_target,
                                  const Eigen::Matrix3d& R_current) {
  const Eigen::AngleAxisd aa(R_target * R_current.transpose());
  return aa.angle() * aa.axis();
}

// ---- simple bounds -------------------------------------------------------------------------

void JointLimitBounds::fill_bounds(const TickInputs& in, BoundRows rows) const {
  const robot::Model& model = in.robot->model();
  const Eigen::VectorXd& q = in.robot->q();
  const Eigen::VectorXd& v = in.robot->v();
  const double T = in.config->limits.joint_limit_horizon;
  const double scale = 2.0 / (T * T);
  for (int i = 0; i < model.num_actuated(); ++i) {
    const double drift = q[7 + i] + T * v[6 + i];
    rows.index[i] = in.layout->qdd.offset + 6 + i;
    rows.lower[i] = scale * (model.q_min()[i] - drift);
    rows.upper[i] = scale * (model.q_max()[i] - drift);
  }
}

void ContactBounds::fill_bounds(const TickInputs& in, BoundRows rows) const {
  int r = 0;
  for (walk::Foot foot : kFeet) {
    const bool held = in.contacts.of(foot);
    const Block& lb = in.layout->lambda(foot);
    for (int i = 0; i < lb.size; ++i, ++r) {
      rows.index[r] = lb.offset + i;
      rows.lower[r] = 0.0;
      rows.upper[r] = held ? kInf : 0.0;
    }
    const Block& mb = in.layout->mu(foot);
    for (int i = 0; i < mb.size; ++i, ++r) {
      rows.index[r] = mb.offset + i;
      rows.lower[r] = held ? -kInf : 0.0;
      rows.upper[r] = held ? kInf : 0.0;
    }
  }
}

void CopBounds::fill_bounds(const TickInputs& in, BoundRows rows) const {
  const walk::Preview& p = *in.preview;
  for (int k = 0; k < p.intervals(); ++k) {
    for (int a = 0; a < 2; ++a) {
      const int w = p.cop_index(k) + a;
      rows.index[2 * k + a] = in.layout->preview.offset + w;
      rows.lower[2 * k + a] = p.lower()[w];
      rows.upper[2 * k + a] = p.upper()[w];
    }
  }
}

void StepBounds::fill_bounds(const TickInputs& in, BoundRows rows) const {
  const walk::Preview& p = *in.preview;
  for (int j = 0; j < p.max_steps(); ++j) {
    for (int a = 0; a < 2; ++a) {
      const int w = p.step_index(j) + a;
      rows.index[2 * j + a] = in.layout->preview.offset + w;
      rows.lower[2 * j + a] = p.lower()[w];
      rows.upper[2 * j + a] = p.upper()[w];
    }
  }
}

// ---- whole-body constraints --------------------------------------------------------------

void Dynamics::fill(const TickInputs& in, Rows rows) const {
  const VariableLayout& L = *in.layout;
  rows.A.middleCols(L.qdd.offset, L.qdd.size) = in.robot->M().topRows(6);
  for (walk::Foot foot : kFeet) {
    const Eigen::MatrixXd& S = in.map(foot);
    rows.A.middleCols(L.lambda(foot).offset, kGeneratorsPerFoot) =
        -S.topRows(6).leftCols(kGeneratorsPerFoot);
    rows.A.middleCols(L.mu(foot).offset, kMomentsPerFoot) =
        -S.topRows(6).rightCols(kMomentsPerFoot);
  }
  for (int i = 0; i < 6; ++i)
    rows.equal(i, -in.robot->h()[i]);
}

void TorqueLimits::fill(const TickInputs& in, Rows rows) const {
  const VariableLayout& L = *in.layout;
  const int na = L.qdd.size - 6;
  rows.A.middleCols(L.qdd.offset, L.qdd.size) = in.robot->M().bottomRows(na);
  for (walk::Foot foot : kFeet) {
    const Eigen::MatrixXd& S = in.map(foot);
    rows.A.middleCols(L.lambda(foot).offset, kGeneratorsPerFoot) =
        -S.bottomRows(na).leftCols(kGeneratorsPerFoot);
    rows.A.middleCols(L.mu(foot).offset, kMomentsPerFoot) =
        -S.bottomRows(na).rightCols(kMomentsPerFoot);
  }
  const Eigen::VectorXd& tau_max = in.robot->model().tau_max();
  const double scale = in.config->limits.torque_scale;
  for (int i = 0; i < na; ++i) {
    const double h = in.robot->h()[6 + i];
    rows.lower[i] = -scale * tau_max[i] - h;
    rows.upper[i] = scale * tau_max[i] - h;
  }
}

void ContactsHeld::fill(const TickInputs& in, Rows rows) const {
  const VariableLayout& L = *in.layout;
  for (int f = 0; f < 2; ++f) {
    if (!in.contacts.of(kFeet[f]))
      continue;
    const robot::Frame& sole = in.robot->frame(sole_site(kFeet[f]));
    rows.A.block(6 * f, L.qdd.offset, 6, L.qdd.size) = sole.J;
    for (int i = 0; i < 6; ++i)
      rows.equal(6 * f + i, -sole.Jdot_v[i]);
  }
}

void CopInSole::fill(const TickInputs& in, Rows rows) const {
  const VariableLayout& L = *in.layout;
  const auto n = in.contact.normal_row();
  const double X = in.contact.cop_half_size.x(), Y = in.contact.cop_half_size.y();
  for (int f = 0; f < 2; ++f) {
    const walk::Foot foot = kFeet[f];
    if (!in.contacts.of(foot))
      continue;
    const int lo = L.lambda(foot).offset, mo = L.mu(foot).offset, r = 4 * f;
    // x_cop = -μ_y / f_z in [-X, X]; y_cop = μ_x / f_z in [-Y, Y].
    rows.A(r, mo + 1) = -1.0;
    rows.A.row(r).segment(lo, kGeneratorsPerFoot) = -X * n;
    rows.upper[r] = 0.0;
    rows.A(r + 1, mo + 1) = -1.0;
    rows.A.row(r + 1).segment(lo, kGeneratorsPerFoot) = X * n;
    rows.lower[r + 1] = 0.0;
    rows.A(r + 2, mo + 0) = 1.0;
    rows.A.row(r + 2).segment(lo, kGeneratorsPerFoot) = -Y * n;
    rows.upper[r + 2] = 0.0;
    rows.A(r + 3, mo + 0) = 1.0;
    rows.A.row(r + 3).segment(lo, kGeneratorsPerFoot) = Y * n;
    rows.lower[r + 3] = 0.0;
  }
}

void TorsionalFriction::fill(const TickInputs& in, Rows rows) const {
  const VariableLayout& L = *in.layout;
  const auto n = in.contact.normal_row();
  const double g = in.contact.torsional_friction;
  for (int f = 0; f < 2; ++f) {
    const walk::Foot foot = kFeet[f];
    if (!in.contacts.of(foot))
      continue;
    const int lo = L.lambda(foot).offset, mo = L.mu(foot).offset, r = 2 * f;
    rows.A(r, mo + 2) = 1.0;  // μ_z − γ f_z ≤ 0
    rows.A.row(r).segment(lo, kGeneratorsPerFoot) = -g * n;
    rows.upper[r] = 0.0;
    rows.A(r + 1, mo + 2) = 1.0;  // μ_z + γ f_z ≥ 0
    rows.A.row(r + 1).segment(lo, kGeneratorsPerFoot) = g * n;
    rows.lower[r + 1] = 0.0;
  }
}

void ComHeight::fill(const TickInputs& in, Rows rows) const {
  const Gains& g = in.config->gains;
  const double kd = derivative_gain(g.com_height_kp, g.com_height_kd);
  const robot::Data& d = *in.robot;
  rows.A.row(0).segment(in.layout->qdd.offset, in.layout->qdd.size) = d.com_jacobian().row(2);
  const double wanted =
      g.com_height_kp * (in.com_height_ref - d.com().z()) - kd * d.com_velocity().z();
  rows.equal(0, wanted - d.com_jdot_v().z());
}

void ComCoupling::fill(const TickInputs& in, Rows rows) const {
  const VariableLayout& L = *in.layout;
  const robot::Data& d = *in.robot;
  for (int a = 0; a < 2; ++a) {
    rows.A.row(a).segment(L.qdd.offset, L.qdd.size) = d.com_jacobian().row(a);
    rows.A(a, L.preview.offset + in.preview->com_acc_index() + a) = -1.0;
    rows.equal(a, -d.com_jdot_v()[a]);
  }
}

void SwingCoupling::fill(const TickInputs& in, Rows rows) const {
  const walk::Preview& p = *in.preview;
  if (!p.swing_active())
    return;
  const VariableLayout& L = *in.layout;
  const robot::Frame& sole = in.robot->frame(sole_site(p.phase().swing));
  const walk::AffineRows& acc = p.swing_acceleration();
  for (int i = 0; i < 3; ++i) {
    rows.A.row(i).segment(L.qdd.offset, L.qdd.size) = sole.J.row(i);
    rows.A.row(i).segment(L.preview.offset, L.preview.size) = -acc.A.row(i);
    rows.equal(i, acc.b[i] - sole.Jdot_v[i]);
  }
}

void CurrentCop::fill(const TickInputs& in, Rows rows) const {
  // The support NOW (not the preview's support at the end of interval 0, which may already be
  // the next single support): the stance foot's CoP box in single support, the box around both
  // feet's CoP boxes (in the stance foot's yaw frame) in double support.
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

// ---- long-term balance --------------------------------------------------------------------

void Capturability::fill(const TickInputs& in, Rows rows) const {
  preview_equality(in, in.preview->capturability(), rows);
}

// ---- orientations ---------------------------------------------------------------------------

namespace {
void orientation_rows(const TickInputs& in, const robot::Frame& frame, const Eigen::Matrix3d& R_ref,
                      double kp, double kd_in, Rows& rows) {
  const double kd = derivative_gain(kp, kd_in);
  const Eigen::Vector3d wanted =
      kp * orientation_error(R_ref, frame.R_world) - kd * frame.velocity.tail<3>();
  for (int i = 0; i < 3; ++i) {
    rows.A.row(i).segment(in.layout->qdd.offset, in.layout->qdd.size) = frame.J.row(3 + i);
    rows.equal(i, wanted[i] - frame.Jdot_v[3 + i]);
  }
}
}  // namespace

void TorsoOrientation::fill(const TickInputs& in, Rows rows) const {
  const Gains& g = in.config->gains;
  orientation_rows(in, in.robot->frame(robot::Site::kTorso), in.R_torso_ref, g.torso_kp, g.torso_kd,
                   rows);
}

void SwingOrientation::fill(const TickInputs& in, Rows rows) const {
  if (!in.preview->swing_active())
    return;
  const Gains& g = in.config->gains;
  orientation_rows(in, in.robot->frame(sole_site(in.preview->phase().swing)), in.R_swing_ref,
                   g.swing_kp, g.swing_kd, rows);
}

// ---- weighted objectives --------------------------------------------------------------------

void HandObjective::fill(const TickInputs& in, Rows rows) const {
  if (in.target == nullptr)
    return;
  const Gains& g = in.config->gains;
  const robot::Frame& hand = in.robot->frame(in.target->site);
  Eigen::Vector3d error = in.target->p_world - hand.p_world;
  const double norm = error.norm();
  if (norm > g.hand_max_error)
    error *= g.hand_max_error / norm;
  const Eigen::Vector3d wanted =
      g.hand_kp * error - derivative_gain(g.hand_kp, g.hand_kd) * hand.velocity.head<3>();
  for (int i = 0; i < 3; ++i) {
    rows.A.row(i).segment(in.layout->qdd.offset, in.layout->qdd.size) = hand.J.row(i);
    rows.equal(i, wanted[i] - hand.Jdot_v[i]);
  }
}

void AngularMomentum::fill(const TickInputs& in, Rows rows) const {
  // The centroidal angular momentum decays: A_L q̈ + bias = −kd L (robot::Data).
  const robot::Data& d = *in.robot;
  const double kd = in.config->gains.angular_momentum_kd;
  for (int i = 0; i < 3; ++i) {
    rows.A.row(i).segment(in.layout->qdd.offset, in.layout->qdd.size) =
        d.angular_momentum_matrix().row(i);
    rows.equal(i, -kd * d.angular_momentum()[i] - d.angular_momentum_bias()[i]);
  }
}

void PostureObjective::fill(const TickInputs& in, Rows rows) const {
  const Eigen::VectorXd& q = in.robot->q();
  const Eigen::VectorXd& v = in.robot->v();
  const int na = in.layout->qdd.size - 6;
  for (int i = 0; i < na; ++i) {
    rows.A(i, in.layout->qdd.offset + 6 + i) = 1.0;
    rows.equal(i, in.posture_kp[i] * (in.q_ref[i] - q[7 + i]) - in.posture_kd[i] * v[6 + i]);
  }
}

void SwingJerk::fill(const TickInputs& in, Rows rows) const {
  if (!in.preview->swing_active())
    return;
  preview_equality(in, in.preview->swing_jerk(), rows);
}

void CopCentering::fill(const TickInputs& in, Rows rows) const {
  preview_equality(in, in.preview->cop_centering(), rows);
}

void CopVelocity::fill(const TickInputs& in, Rows rows) const {
  preview_equality(in, in.preview->cop_velocity_rows(), rows);
}

void ContactForces::fill(const TickInputs& in, Rows rows) const {
  int r = 0;
  for (walk::Foot foot : kFeet) {
    const bool held = in.contacts.of(foot);
    for (const Block* b : {&in.layout->lambda(foot), &in.layout->mu(foot)}) {
      for (int i = 0; i < b->size; ++i, ++r) {
        if (!held)
          continue;
        rows.A(r, b->offset + i) = 1.0;
        rows.equal(r, 0.0);
      }
    }
  }
}

// ---- the configured set ----------------------------------------------------------------------

std::vector<PlacedUnit> make_units(const ControllerConfig& config) {
  const LevelMap& m = config.levels;
  std::vector<PlacedUnit> units;
  auto add = [&](std::unique_ptr<Unit> unit, Placement placement) {
    units.push_back(PlacedUnit{std::move(unit), placement, 0, 0});
  };
  add(std::make_unique<JointLimitBounds>(), m.joint_limits);
  add(std::make_unique<ContactBounds>(), m.contact_bounds);
  add(std::make_unique<CopBounds>(), m.cop_bounds);
  add(std::make_unique<StepBounds>(), m.step_bounds);
  add(std::make_unique<Dynamics>(), m.dynamics);
  add(std::make_unique<TorqueLimits>(), m.torque_limits);
  add(std::make_unique<ContactsHeld>(), m.contacts_held);
  add(std::make_unique<CopInSole>(), m.cop_in_sole);
  add(std::make_unique<TorsionalFriction>(), m.torsional_friction);
  add(std::make_unique<ComHeight>(), m.com_height);
  add(std::make_unique<ComCoupling>(), m.com_coupling);
  add(std::make_unique<SwingCoupling>(), m.swing_coupling);
  add(std::make_unique<CurrentCop>(), m.current_cop);
  Placement capture = m.capturability;
  capture.enabled = capture.enabled && config.capturability;
  add(std::make_unique<Capturability>(), capture);
  add(std::make_unique<TorsoOrientation>(), m.torso_orientation);
  add(std::make_unique<SwingOrientation>(), m.swing_orientation);
  Placement hand = m.hand;
  hand.enabled = hand.enabled && config.hand_objective;
  add(std::make_unique<HandObjective>(), hand);
  add(std::make_unique<AngularMomentum>(), m.angular_momentum);
  add(std::make_unique<PostureObjective>(), m.posture);
  add(std::make_unique<SwingJerk>(), m.swing_jerk);
  add(std::make_unique<CopCentering>(), m.cop_centering);
  add(std::make_unique<CopVelocity>(), m.cop_velocity);
  add(std::make_unique<ContactForces>(), m.contact_forces);
  return units;
}

}  // namespace poise::wbc
