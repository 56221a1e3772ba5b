#include "poise/robot/data.hpp"

#include <Eigen/Geometry>

#include <stdexcept>
#include <string>

namespace poise::robot {

Data::Data(const Model& model) : model_(model) {
  const mjModel* m = model_.mj();
  d_ = mj_makeData(m);
  if (d_ == nullptr)
    throw std::runtime_error("robot::Data: mj_makeData failed");
  const int nv = m->nv;
  q_ = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);  // the model's reference pose
  v_ = Eigen::VectorXd::Zero(nv);
  M_ = Eigen::MatrixXd::Zero(nv, nv);
  h_ = Eigen::VectorXd::Zero(nv);
  for (Site site : kAllSites) {
    frames_.emplace_back();
    frames_.back().J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, nv);
    frame_site_ids_.push_back(model_.site_id(site));
  }
  J_com_ = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, nv);
  A_L_ = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, nv);
  jacp_ = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>::Zero(3, nv);
  jacr_ = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>::Zero(3, nv);
  update(q_, v_);
}

Data::~Data() {
  if (d_ != nullptr)
    mj_deleteData(d_);
}

Data::Data(Data&& other) noexcept
    : model_(other.model_),
      d_(other.d_),
      q_(std::move(other.q_)),
      v_(std::move(other.v_)),
      M_(std::move(other.M_)),
      h_(std::move(other.h_)),
      frames_(std::move(other.frames_)),
      frame_site_ids_(std::move(other.frame_site_ids_)),
      com_(other.com_),
      com_velocity_(other.com_velocity_),
      J_com_(std::move(other.J_com_)),
      com_jdot_v_(other.com_jdot_v_),
      angular_momentum_(other.angular_momentum_),
      A_L_(std::move(other.A_L_)),
      angular_momentum_bias_(other.angular_momentum_bias_),
      jacp_(std::move(other.jacp_)),
      jacr_(std::move(other.jacr_)) {
  other.d_ = nullptr;
}

int Data::track_site(int site_id) {
  if (site_id < 0 || site_id >= model_.mj()->nsite) {
    throw std::invalid_argument("robot::Data::track_site: no site with id " +
                                std::to_string(site_id) + " (the model has " +
                                std::to_string(model_.mj()->nsite) + ")");
  }
  for (std::size_t k = 0; k < frame_site_ids_.size(); ++k) {
    if (frame_site_ids_[k] == site_id)
      return static_cast<int>(k);
  }
  frames_.emplace_back();
  frames_.back().J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, model_.nv());
  frame_site_ids_.push_back(site_id);
  update(q_, v_);  // the new frame is valid at once
  return static_cast<int>(frames_.size()) - 1;
}

int Data::track_root() {
  for (std::size_t k = 0; k < frame_site_ids_.size(); ++k) {
    if (frame_site_ids_[k] == kRootFrame)
      return static_cast<int>(k);
  }
  frames_.emplace_back();
  frames_.back().J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, model_.nv());
  frames_.back().J.topLeftCorner<3, 3>().setIdentity();
  frame_site_ids_.push_back(kRootFrame);
  update(q_, v_);
  return static_cast<int>(frames_.size()) - 1;
}

void Data::update(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  const mjModel* m = model_.mj();
  if (q.size() != m->nq || v.size() != m->nv) {
    throw std::invalid_argument("robot::Data::update: expected q of size " + std::to_string(m->nq) +
                                " and v of size " + std::to_string(m->nv) + ", got " +
                                std::to_string(q.size()) + " and " + std::to_string(v.size()));
  }
  if (&q != &q_)
    q_ = q;  // sizes match: no allocation
  if (&v != &v_)
    v_ = v;
  Eigen::Map<Eigen::VectorXd>(d_->qpos, m->nq) = q_;
  Eigen::Map<Eigen::VectorXd>(d_->qvel, m->nv) = v_;
  Eigen::Map<Eigen::VectorXd>(d_->qacc, m->nv).setZero();

  // Position stage: frames, CoM, composite inertia -> M (armature included by mj_crb).
  mj_kinematics(m, d_);
  mj_comPos(m, d_);
  mj_crb(m, d_);
  mj_fullM(m, M_.data(), d_->qM);  // symmetric, so row- vs column-major does not matter

  // Velocity stage: cvel, cdof_dot; h = bias (C v + g) minus passive forces (joint damping,
  // springs) so that M v̇ + h = S τ + Jᵀ f holds even if the model has damping.
  mj_comVel(m, d_);
  mj_passive(m, d_);
  mj_rne(m, d_, 0, d_->qfrc_bias);
  h_ = Eigen::Map<const Eigen::VectorXd>(d_->qfrc_bias, m->nv) -
       Eigen::Map<const Eigen::VectorXd>(d_->qfrc_passive, m->nv);

  // J̇v: accelerations with v̇ = 0. No collision was run on this mjData, so no contact force
  // enters cacc. MuJoCo seeds the world acceleration with -g: add g back.
  mj_rnePostConstraint(m, d_);
  const Eigen::Vector3d g = model_.gravity();

  for (std::size_t k = 0; k < frames_.size(); ++k) {
    Frame& f = frames_[k];
    const int id = frame_site_ids_[k];
    if (id == kRootFrame) {
      // MuJoCo's free joint velocity is [ṗ world; ω body]: the root's world angular velocity is
      // R ω, and with v̇ = 0 neither its origin nor its orientation accelerates.
      const int root = model_.root_body_id();
      f.p_world = Eigen::Map<const Eigen::Vector3d>(d_->xpos + 3 * root);
      f.R_world =
          Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d_->xmat + 9 * root);
      f.J.block<3, 3>(3, 3) = f.R_world;
      f.velocity.noalias() = f.J * v_;
      f.Jdot_v.setZero();
      continue;
    }
    f.p_world = Eigen::Map<const Eigen::Vector3d>(d_->site_xpos + 3 * id);
    f.R_world =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d_->site_xmat + 9 * id);
    mj_jacSite(m, d_, jacp_.data(), jacr_.data(), id);
    f.J.topRows<3>() = jacp_;
    f.J.bottomRows<3>() = jacr_;
    f.velocity.noalias() = f.J * v_;
    // [angular; linear] classical accelerations of the site origin (MuJoCo adds ω × v).
    mjtNum acc[6];
    mj_objectAcceleration(m, d_, mjOBJ_SITE, id, acc, 0);
    f.Jdot_v.head<3>() = Eigen::Map<const Eigen::Vector3d>(acc + 3) + g;
    f.Jdot_v.tail<3>() = Eigen::Map<const Eigen::Vector3d>(acc);
  }

  // CoM of the whole model (subtree of the world body) and its Jacobian.
  com_ = Eigen::Map<const Eigen::Vector3d>(d_->subtree_com);
  mj_jacSubtreeCom(m, d_, jacp_.data(), 0);
  J_com_ = jacp_;
  com_velocity_.noalias() = J_com_ * v_;
  // c̈ at v̇ = 0 = mass-weighted classical accelerations of the body CoMs (mjOBJ_BODY = xipos).
  // The same loop gives the centroidal angular momentum's rate at v̇ = 0:
  //   L̇ = Σ_b I_b ω̇_b + ω_b × I_b ω_b + m_b (x_b − c) × ẍ_b
  // (the terms m (ẋ_b − ċ) × ẋ_b sum to zero).
  com_jdot_v_.setZero();
  angular_momentum_bias_.setZero();
  double total_mass = 0.0;
  for (int b = 1; b < m->nbody; ++b) {
    const double mass = m->body_mass[b];
    if (mass <= 0.0)
      continue;
    mjtNum acc[6], vel[6];
    mj_objectAcceleration(m, d_, mjOBJ_BODY, b, acc, 0);
    mj_objectVelocity(m, d_, mjOBJ_BODY, b, vel, 0);
    const Eigen::Vector3d linear = Eigen::Map<const Eigen::Vector3d>(acc + 3) + g;
    com_jdot_v_ += mass * linear;
    total_mass += mass;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d_->ximat + 9 * b);
    const Eigen::Matrix3d I =
        R * Eigen::Map<const Eigen::Vector3d>(m->body_inertia + 3 * b).asDiagonal() * R.transpose();
    const Eigen::Map<const Eigen::Vector3d> omega(vel), omega_dot(acc);
    const Eigen::Vector3d arm = Eigen::Map<const Eigen::Vector3d>(d_->xipos + 3 * b) - com_;
    angular_momentum_bias_ += I * omega_dot + omega.cross(I * omega) + mass * arm.cross(linear);
  }
  com_jdot_v_ /= total_mass;

  // Centroidal momentum matrix: column j is the composite inertia of the subtree moved by dof j
  // (mj_crb's crb, about the CoM of the tree) times its motion subspace cdof_j; rows [angular;
  // linear] in MuJoCo's convention. The c-frame origin is subtree_com of the tree's root body.
  // A spatial inertia about the c-frame origin O stores (I_O: xx yy zz xy xz yz, h = m c, m); the
  // angular momentum about O of the motion (ω, v) of O is I_O ω + h × v.
  for (int j = 0; j < m->nv; ++j) {
    const mjtNum* i = d_->crb + 10 * m->dof_bodyid[j];
    Eigen::Matrix3d I_O;
    I_O << i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2];
    const Eigen::Map<const Eigen::Vector3d> h(i + 6), omega(d_->cdof + 6 * j),
        v(d_->cdof + 6 * j + 3);
    A_L_.col(j) = I_O * omega + h.cross(v);
  }
  angular_momentum_.noalias() = A_L_ * v_;
}

}  // namespace poise::robot
