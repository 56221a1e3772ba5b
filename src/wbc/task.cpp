#include "poise/wbc/task.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>
#include <string>

#include "poise/wbc/feet.hpp"

namespace poise::wbc {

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
  released = JointMask::Constant(nv - robot::kBaseDofs, false);
  joint_disturbance = Eigen::VectorXd::Zero(nv - robot::kBaseDofs);
  for (auto& m : contact_map)
    m = Eigen::MatrixXd::Zero(nv, kContactVariablesPerFoot);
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

const char* to_string(RowKind kind) {
  switch (kind) {
    case RowKind::kEquality:
      return "equalities";
    case RowKind::kInequality:
      return "inequalities";
    case RowKind::kBounds:
      return "bounds";
  }
  return "?";
}

void Task::fill(const TickInputs&, Rows) const {
  throw std::logic_error("this wbc task has no general rows (a bound task: fill_bounds)");
}

void Task::fill_bounds(const TickInputs&, BoundRows) const {
  throw std::logic_error("this wbc task has no bounds (a general task: fill)");
}

int TaskContext::site(const std::string& name, const std::string& field) const {
  const mjModel* m = model->mj();
  int id = mj_name2id(m, mjOBJ_SITE, name.c_str());
  if (id < 0 && name == kRootSite)
    return robot->track_root();
  if (id < 0) {
    for (robot::Site role : robot::kAllSites) {
      if (name == robot::site_role_name(role))
        id = model->site_id(role);
    }
  }
  if (id < 0) {
    std::string list;
    for (int s = 0; s < m->nsite; ++s) {
      const char* n = mj_id2name(m, mjOBJ_SITE, s);
      list += (list.empty() ? "" : ", ") + std::string(n != nullptr ? n : "(unnamed)");
    }
    throw TaskError("", field, "unknown site '" + name + "'; the model's sites: " + list);
  }
  return robot->track_site(id);
}

int TaskContext::joint(const std::string& name, const std::string& field) const {
  const auto& names = model->actuated_joint_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name)
      return static_cast<int>(i);
  }
  throw TaskError("", field, "unknown actuated joint '" + name + "' (see `poise info`)");
}

JointMask TaskContext::chain_below_head(int frame) const {
  const mjModel* m = model->mj();
  const int na = model->num_actuated();
  if (robot->frame_site_id(frame) == robot::Data::kRootFrame)
    return JointMask::Constant(na, false);  // no joint moves the root below the head
  const int site_body = m->site_bodyid[robot->frame_site_id(frame)];
  const int head_body = m->site_bodyid[model->site_id(robot::Site::kHead)];
  JointMask mask = JointMask::Constant(na, false);
  for (int i = 0; i < na; ++i) {
    const int body = m->jnt_bodyid[m->dof_jntid[robot::kBaseDofs + i]];
    mask[i] = robot::is_ancestor_or_self(m, body, site_body) &&
              !robot::is_ancestor_or_self(m, body, head_body);
  }
  // A site on an arm (the robot's `arms` joint group, robot::Model::joint_group): its arm's
  // joints only, as the description lists them.
  JointMask arm = JointMask::Constant(na, false);
  bool on_arm = false;
  for (int i : model->joint_group("arms")) {
    const int body = m->jnt_bodyid[m->dof_jntid[robot::kBaseDofs + i]];
    arm[i] = robot::is_ancestor_or_self(m, body, site_body);
    on_arm = on_arm || arm[i];
  }
  return on_arm ? arm : mask;
}

ReachChain TaskContext::reach_chain(int frame) const {
  const mjModel* m = model->mj();
  if (robot->frame_site_id(frame) == robot::Data::kRootFrame)
    return ReachChain{model->root_body_id(), 0.0};
  return robot::chain_below(m, robot->frame_site_id(frame),
                            m->site_bodyid[model->site_id(robot::Site::kHead)]);
}

void preview_equality(const TickInputs& in, const walk::AffineRows& affine, Rows& rows) {
  const Block& pb = in.layout->preview;
  for (int i = 0; i < affine.rows(); ++i) {
    rows.A.row(i).segment(pb.offset, pb.size) = affine.A.row(i);
    rows.equal(i, -affine.b[i]);
  }
}

double derivative_gain(double kp, double kd) {
  return kd < 0.0 ? 2.0 * std::sqrt(kp) : kd;
}

Eigen::Vector3d orientation_error(const Eigen::Matrix3d& R_target,
                                  const Eigen::Matrix3d& R_current) {
  const Eigen::AngleAxisd aa(R_target * R_current.transpose());
  return aa.angle() * aa.axis();
}

}  // namespace poise::wbc
