// The controller's rigid-body quantities at one state (q, v): M, h, site frames with Jacobians and
// J̇q̇, CoM terms. Owns its own mjData (never the simulator's): computing J̇q̇ overwrites cacc.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <vector>

#include "poise/robot/model.hpp"

namespace poise::robot {

// One site, world-aligned at the site origin.
struct Frame {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_world = Eigen::Matrix3d::Identity();  // site axes in world coordinates
  // Rows [linear; angular], 6 x nv: [p_dot_world; omega_world] = J * v.
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
  // [linear; angular] J̇ v: the CLASSICAL acceleration of the site origin (and the angular
  // acceleration) when v̇ = 0, so that p̈ = J v̇ + J̇v (not the spatial acceleration).
  Eigen::Matrix<double, 6, 1> Jdot_v = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> velocity = Eigen::Matrix<double, 6, 1>::Zero();  // = J v
};

class Data {
 public:
  explicit Data(const Model& model);
  ~Data();
  Data(const Data&) = delete;
  Data& operator=(const Data&) = delete;
  Data(Data&&) noexcept;
  Data& operator=(Data&&) = delete;

  // Computes everything below. No heap allocation. Throws std::invalid_argument on wrong sizes.
  void update(const Eigen::VectorXd& q, const Eigen::VectorXd& v);

  const Eigen::MatrixXd& M() const { return M_; }  // nv x nv, armature included
  const Eigen::VectorXd& h() const { return h_; }  // Coriolis + centrifugal + gravity, nv
  // Floating-base rows (Newton-Euler equations, eq. 2 of the paper): M().topRows(kBaseDofs),
  // h().head(kBaseDofs).

  const Frame& frame(Site s) const { return frames_[static_cast<int>(s)]; }
  // Any other site of the model, by MuJoCo site id: track it once (before the ticks that read
  // it; allocates), then read frame(index) after every update(). The six roles are frames
  // 0 .. kSiteCount-1 (frame(static_cast<int>(Site)) == frame(Site)); tracking a site twice
  // returns the same index. Throws std::invalid_argument for an id outside the model.
  int track_site(int site_id);
  // The root body's frame (the free joint's: J = [I 0; 0 R] on the first six dofs, J̇v = 0) as
  // one more frame, tracked as a site is; frame_site_id() of it is kRootFrame.
  int track_root();
  static constexpr int kRootFrame = -1;
  const Frame& frame(int index) const { return frames_[static_cast<std::size_t>(index)]; }
  int num_frames() const { return static_cast<int>(frames_.size()); }
  // MuJoCo site id of a frame, or kRootFrame.
  int frame_site_id(int index) const { return frame_site_ids_[static_cast<std::size_t>(index)]; }
  const Eigen::Vector3d& com() const { return com_; }
  const Eigen::Vector3d& com_velocity() const { return com_velocity_; }
  const Eigen::Matrix<double, 3, Eigen::Dynamic>& com_jacobian() const { return J_com_; }
  const Eigen::Vector3d& com_jdot_v() const { return com_jdot_v_; }  // c̈ = J_com v̇ + this
  // Centroidal angular momentum (about the CoM, world frame): L = A_L v, L̇ = A_L v̇ + this
  // (the centroidal momentum matrix's angular rows, from MuJoCo's composite inertias and motion
  // subspaces; docs/robot.md).
  const Eigen::Vector3d& angular_momentum() const { return angular_momentum_; }
  const Eigen::Matrix<double, 3, Eigen::Dynamic>& angular_momentum_matrix() const { return A_L_; }
  const Eigen::Vector3d& angular_momentum_bias() const { return angular_momentum_bias_; }

  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& v() const { return v_; }
  const Model& model() const { return model_; }
  const mjData* mj() const { return d_; }

 private:
  Model model_;  // a cheap copy (shares the immutable mjModel), so Data never dangles
  mjData* d_ = nullptr;
  Eigen::VectorXd q_, v_;
  Eigen::MatrixXd M_;
  Eigen::VectorXd h_;
  std::vector<Frame> frames_;        // the roles first, then tracked sites
  std::vector<int> frame_site_ids_;  // MuJoCo site id of each frame (or kRootFrame)
  Eigen::Vector3d com_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity_ = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_com_;
  Eigen::Vector3d com_jdot_v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_momentum_ = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, Eigen::Dynamic> A_L_;
  Eigen::Vector3d angular_momentum_bias_ = Eigen::Vector3d::Zero();
  // Row-major scratch for MuJoCo's 3 x nv Jacobians and nv x nv mass matrix.
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jacp_, jacr_;
};

}  // namespace poise::robot
