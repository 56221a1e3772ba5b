// A minimal closed loop for the controller's tests and the tuning probe: ideal integration of
// the controller's q̈ (v += q̈ dt, q = q ⊕ v dt), then a projection of v onto the held soles'
// zero velocity (the same KKT as a push with zero impulse). Independent of the sim module.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Dense>

#include <cmath>
#include <functional>

#include "poise/robot/model.hpp"
#include "poise/wbc/controller.hpp"

namespace poise::wbc::testing {

struct LoopStats {
  double t_end = 0.0;
  bool fell = false;
  bool all_ok = true;
  int failures = 0;
  int iteration_limits = 0;
  double max_solve_ms = 0.0;
  double max_violation_l01 = 0.0;  // max over ticks of level 0 and 1 violations
  Eigen::Vector3d com_start = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_end = Eigen::Vector3d::Zero();
  double max_com_deviation_xy = 0.0;
  bool finite = true;
};

class IdealLoop {
 public:
  IdealLoop(const robot::Model& model, double dt) : model_(model), dt_(dt) {
    d_ = mj_makeData(model_.mj());
    q_ = model_.keyframe("half_sitting");
    v_ = Eigen::VectorXd::Zero(model_.nv());
  }
  ~IdealLoop() { mj_deleteData(d_); }

  void reset() {
    q_ = model_.keyframe("half_sitting");
    v_.setZero();
  }
  Eigen::VectorXd& q() { return q_; }
  Eigen::VectorXd& v() { return v_; }

  // Integrates one period with the controller's q̈ and projects v onto the held contacts.
  void step(const Eigen::VectorXd& qdd, const ContactState& contacts) {
    v_ += dt_ * qdd;
    Eigen::VectorXd q_next = q_;
    mj_integratePos(model_.mj(), q_next.data(), v_.data(), dt_);
    q_ = q_next;
    project(contacts);
  }

  // Velocity jump from an impulse at a site (paper eq. 23-24), held contacts kept still.
  void push(robot::Site site, const Eigen::Vector3d& impulse, const ContactState& contacts) {
    const int nv = model_.nv();
    sync();
    Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jac(3, nv);
    mj_jacSite(model_.mj(), d_, jac.data(), nullptr, model_.site_id(site));
    project(contacts, Eigen::VectorXd(jac.transpose() * impulse));
  }

 private:
  void sync() {
    Eigen::Map<Eigen::VectorXd>(d_->qpos, model_.nq()) = q_;
    Eigen::Map<Eigen::VectorXd>(d_->qvel, model_.nv()) = v_;
    mj_forward(model_.mj(), d_);
  }
  void project(const ContactState& contacts, const Eigen::VectorXd& generalized_impulse = {}) {
    const int nv = model_.nv();
    sync();
    Eigen::MatrixXd H(nv, nv);
    mj_fullM(model_.mj(), H.data(), d_->qM);  // symmetric: row/col major irrelevant
    int nc = 0;
    Eigen::MatrixXd Jc(12, nv);
    for (int f = 0; f < 2; ++f) {
      if (!(f == 0 ? contacts.left : contacts.right))
        continue;
      const robot::Site s = f == 0 ? robot::Site::kLeftSole : robot::Site::kRightSole;
      Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jp(3, nv), jr(3, nv);
      mj_jacSite(model_.mj(), d_, jp.data(), jr.data(), model_.site_id(s));
      Jc.middleRows(nc, 3) = jp;
      Jc.middleRows(nc + 3, 3) = jr;
      nc += 6;
    }
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nv + nc, nv + nc);
    K.topLeftCorner(nv, nv) = H;
    K.topRightCorner(nv, nc) = -Jc.topRows(nc).transpose();
    K.bottomLeftCorner(nc, nv) = Jc.topRows(nc);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nv + nc);
    if (generalized_impulse.size() == nv)
      rhs.head(nv) = generalized_impulse;
    rhs.tail(nc) = -Jc.topRows(nc) * v_;
    const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
    v_ += sol.head(nv);
  }

  const robot::Model& model_;
  double dt_;
  mjData* d_ = nullptr;
  Eigen::VectorXd q_, v_;
};

}  // namespace poise::wbc::testing
