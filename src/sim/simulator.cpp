#include "poise/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace poise::sim {

namespace {

int sole_index(robot::Site sole) {
  if (sole == robot::Site::kLeftSole)
    return 0;
  if (sole == robot::Site::kRightSole)
    return 1;
  throw std::invalid_argument(std::string("sim: site role '") + robot::site_role_name(sole) +
                              "' is not a sole (expected left_sole or right_sole)");
}

std::string format_height(double h) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", h);
  return buf;
}

robot::Model simulated_model(const robot::Model& nominal, const SimConfig& config,
                             AppliedModelErrors& applied) {
  if (config.model_errors.empty()) {
    applied.mass_factor.assign(static_cast<std::size_t>(nominal.mj()->nbody), 1.0);
    applied.com_shift.assign(static_cast<std::size_t>(nominal.mj()->nbody),
                             Eigen::Vector3d::Zero());
    applied.nominal_mass = applied.mass = nominal.mass();
    return nominal;
  }
  return apply_model_errors(nominal, config.model_errors, config.seed, &applied);
}

}  // namespace

SimConfig sim_config_for(const robot::Model& model) {
  SimConfig config;
  if (!model.standing_keyframe().empty())
    config.start_keyframe = model.standing_keyframe();
  config.fall_height = model.fall_height();
  return config;
}

Simulator::Simulator(const robot::Model& model, const SimConfig& config)
    : model_(simulated_model(model, config, applied_)), config_(config) {
  const mjModel* m = model_.mj();
  if (!(config_.control_period > 0.0)) {
    throw std::invalid_argument("sim config: control_period must be > 0 s, got " +
                                std::to_string(config_.control_period));
  }
  const double ratio = config_.control_period / m->opt.timestep;
  substeps_ = static_cast<int>(std::lround(ratio));
  if (config_.mode == Mode::kPhysics && (substeps_ < 1 || std::abs(ratio - substeps_) > 1e-6)) {
    throw std::invalid_argument("sim config: control_period " +
                                std::to_string(config_.control_period) +
                                " s must be a positive multiple of the model timestep " +
                                std::to_string(m->opt.timestep) + " s (" + model_.path() + ")");
  }
  if (config_.mode == Mode::kIdeal)
    substeps_ = 1;
  d_ = mj_makeData(m);
  if (d_ == nullptr)
    throw std::runtime_error("sim: mj_makeData failed");
  const int nv = m->nv;
  tau_applied_ = Eigen::VectorXd::Zero(model_.num_actuated());
  Jc_ = Eigen::MatrixXd::Zero(12, nv);
  X_ = Eigen::MatrixXd::Zero(nv, 12);
  dv_ = Eigen::VectorXd::Zero(nv);
  gen_impulse_ = Eigen::VectorXd::Zero(nv);
  jacp_ = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>::Zero(3, nv);
  jacr_ = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>::Zero(3, nv);
  reset(model_.keyframe(config_.start_keyframe), Eigen::VectorXd::Zero(nv));
}

Simulator::~Simulator() {
  if (d_ != nullptr)
    mj_deleteData(d_);
}

void Simulator::reset(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double time) {
  const mjModel* m = model_.mj();
  if (q.size() != m->nq || v.size() != m->nv) {
    throw std::invalid_argument("sim reset: expected q of size " + std::to_string(m->nq) +
                                " and v of size " + std::to_string(m->nv));
  }
  mj_resetData(m, d_);
  q_ = q;
  v_ = v;
  time_ = time;
  fall_ = FallState{};
  tau_applied_.setZero();
  clamped_count_ = 0;
  max_clamp_excess_ = 0.0;
  total_clamped_ticks_ = 0;
  sync_to_mj();
  d_->time = time;
  mj_forward(m, d_);  // positions, contacts and forces of the initial state
  update_contacts_and_fall(true);
  check_pelvis_height();
}

void Simulator::sync_to_mj() {
  const mjModel* m = model_.mj();
  Eigen::Map<Eigen::VectorXd>(d_->qpos, m->nq) = q_;
  Eigen::Map<Eigen::VectorXd>(d_->qvel, m->nv) = v_;
}

void Simulator::refresh_positions() {
  mj_kinematics(model_.mj(), d_);
  mj_comPos(model_.mj(), d_);
}

void Simulator::record_fall(const std::string& reason) {
  if (fall_.fell)
    return;
  fall_.fell = true;
  fall_.time = time_;
  fall_.reason = reason;
}

void Simulator::check_pelvis_height() {
  const double z = d_->xpos[3 * model_.root_body_id() + 2];
  if (z < config_.fall_height) {
    record_fall("pelvis below " + format_height(config_.fall_height) + " m");
  }
}

// Classifies d_->contact: sole-floor contacts feed the per-sole wrench summary; any other
// robot geom touching a world geom is a fall.
void Simulator::update_contacts_and_fall(bool with_forces) {
  const mjModel* m = model_.mj();
  const int sole_bodies[2] = {model_.sole_body_id(robot::Site::kLeftSole),
                              model_.sole_body_id(robot::Site::kRightSole)};
  double cop_num[2][2] = {{0, 0}, {0, 0}};
  for (SoleContact& s : soles_)
    s = SoleContact{};
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    const int body1 = m->geom_bodyid[c.geom1], body2 = m->geom_bodyid[c.geom2];
    if ((body1 == 0) == (body2 == 0))
      continue;  // not robot-vs-world
    const int robot_body = body1 == 0 ? body2 : body1;
    int sole = -1;
    for (int k = 0; k < 2; ++k) {
      if (robot_body == sole_bodies[k])
        sole = k;
    }
    if (sole < 0) {
      const char* name = mj_id2name(m, mjOBJ_BODY, robot_body);
      record_fall(std::string("link ") + (name ? name : std::to_string(robot_body)) +
                  " touched the floor");
      continue;
    }
    SoleContact& s = soles_[sole];
    s.in_contact = true;
    ++s.num_points;
    if (!with_forces)
      continue;  // ideal mode: collision only, no constraint forces exist
    mjtNum f_contact[6];
    mj_contactForce(m, d_, i, f_contact);
    // Contact frame rows: normal (from geom1 to geom2), tangent 1, tangent 2. The force is the
    // one geom1 exerts on geom2; flip it when the foot is geom1.
    Eigen::Vector3d f_world = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      f_world += f_contact[k] * Eigen::Map<const Eigen::Vector3d>(c.frame + 3 * k);
    }
    if (robot_body == body1)
      f_world = -f_world;
    s.force_world += f_world;
    // CoP on the floor plane z = 0: moments of the point forces about the CoP vanish.
    cop_num[sole][0] += c.pos[0] * f_world.z() - c.pos[2] * f_world.x();
    cop_num[sole][1] += c.pos[1] * f_world.z() - c.pos[2] * f_world.y();
  }
  for (int k = 0; k < 2; ++k) {
    SoleContact& s = soles_[k];
    if (s.force_world.z() > 1e-9) {
      s.cop_world = Eigen::Vector3d(cop_num[k][0] / s.force_world.z(),
                                    cop_num[k][1] / s.force_world.z(), 0.0);
    }
  }
}

const SoleContact& Simulator::sole_contact(robot::Site sole) const {
  return soles_[sole_index(sole)];
}

void Simulator::step(const Eigen::VectorXd& tau, const Eigen::VectorXd& qdd,
                     const robot::SoleContacts& contacts) {
  const mjModel* m = model_.mj();
  const double dt = config_.control_period;
  if (config_.mode == Mode::kPhysics) {
    const int n = model_.num_actuated();
    if (tau.size() != n) {
      throw std::invalid_argument("sim step (physics): tau must have " + std::to_string(n) +
                                  " entries, got " + std::to_string(tau.size()));
    }
    const Eigen::VectorXd& tau_max = model_.tau_max();
    clamped_count_ = 0;
    max_clamp_excess_ = 0.0;
    for (int i = 0; i < n; ++i) {
      const double clamped = std::clamp(tau[i], -tau_max[i], tau_max[i]);
      if (clamped != tau[i] || std::isnan(tau[i])) {
        ++clamped_count_;
        max_clamp_excess_ = std::max(max_clamp_excess_, std::abs(tau[i]) - tau_max[i]);
      }
      tau_applied_[i] = std::isnan(tau[i]) ? 0.0 : clamped;
    }
    if (clamped_count_ > 0)
      ++total_clamped_ticks_;
    Eigen::Map<Eigen::VectorXd>(d_->ctrl, n) = tau_applied_;
    const int resets_before = d_->warning[mjWARN_BADQACC].number;
    for (int k = 0; k < substeps_; ++k) {
      mj_step(m, d_);
      update_contacts_and_fall(true);
    }
    q_ = Eigen::Map<const Eigen::VectorXd>(d_->qpos, m->nq);
    v_ = Eigen::Map<const Eigen::VectorXd>(d_->qvel, m->nv);
    time_ += dt;
    d_->time = time_;
    if (d_->warning[mjWARN_BADQACC].number != resets_before) {
      record_fall("simulation diverged (MuJoCo reset the state after a bad qacc)");
    }
  } else {
    if (qdd.size() != m->nv) {
      throw std::invalid_argument("sim step (ideal): qdd must have " + std::to_string(m->nv) +
                                  " entries, got " + std::to_string(qdd.size()));
    }
    // Semi-implicit Euler: v⁺ = v + v̇ dt, q⁺ = q ⊕ v⁺ dt (MuJoCo's exponential map for the base).
    v_ += qdd * dt;
    mj_integratePos(m, q_.data(), v_.data(), dt);
    time_ += dt;
    sync_to_mj();
    d_->time = time_;
    if (config_.ideal_hold_contacts && (contacts.left || contacts.right)) {
      impulse_response(contacts, nullptr);
      v_ += dv_;
      sync_to_mj();
    }
    // Collision only (no forces): a link other than a foot on the floor is a fall.
    refresh_positions();
    mj_collision(m, d_);
    update_contacts_and_fall(false);
  }
  refresh_positions();
  check_pelvis_height();
}

// Velocity jump Δv (into dv_) at the current q for a generalised impulse gen_impulse_ (or none),
// with the held soles' 6D velocities brought to zero:
//   H Δv − Jcᵀ r_c = g,  Jc (v + Δv) = 0   ⇒   Δv = H⁻¹(g + Jcᵀ r_c),
//   (Jc H⁻¹ Jcᵀ) r_c = −Jc v − Jc H⁻¹ g  (Schur complement of the KKT system of eq. 23-24).
void Simulator::impulse_response(const robot::SoleContacts& contacts, const Eigen::VectorXd* g) {
  const mjModel* m = model_.mj();
  sync_to_mj();
  refresh_positions();
  // MuJoCo's sparse L'DL of M (tree structure, no heap): H⁻¹ y by mj_solveM.
  mj_crb(m, d_);
  mj_factorM(m, d_);
  if (g != nullptr) {
    mj_solveM(m, d_, dv_.data(), g->data(), 1);
  } else {
    dv_.setZero();
  }
  int rows = 0;
  for (robot::Site sole : {robot::Site::kLeftSole, robot::Site::kRightSole}) {
    const bool held = sole == robot::Site::kLeftSole ? contacts.left : contacts.right;
    if (!held)
      continue;
    mj_jacSite(m, d_, jacp_.data(), jacr_.data(), model_.site_id(sole));
    Jc_.middleRows<3>(rows) = jacp_;
    Jc_.middleRows<3>(rows + 3) = jacr_;
    rows += 6;
  }
  if (rows == 0)
    return;
  auto Jc = Jc_.topRows(rows);
  auto X = X_.leftCols(rows);
  X = Jc.transpose();
  // X = H⁻¹ Jcᵀ (columns are contiguous nv-vectors) and a coefficient-wise product: Eigen's
  // blocked matrix kernels would allocate their workspace on the heap at every tick.
  mj_solveM(m, d_, X.data(), X.data(), rows);
  schur_.resize(rows, rows);
  schur_.noalias() = Jc.lazyProduct(X);
  contact_rhs_.resize(rows);
  contact_rhs_.noalias() = Jc * v_;  // (a negated product would need a heap temporary)
  contact_rhs_.noalias() += Jc * dv_;
  contact_rhs_ = -contact_rhs_;
  schur_llt_.compute(schur_);
  if (schur_llt_.info() != Eigen::Success) {
    throw std::runtime_error("sim: contact Jacobian is rank deficient");
  }
  schur_llt_.solveInPlace(contact_rhs_);  // r_c
  dv_.noalias() += X * contact_rhs_;
}

void Simulator::apply_impulse(robot::Site site, const Eigen::Vector3d& impulse_world,
                              const robot::SoleContacts& contacts) {
  const mjModel* m = model_.mj();
  sync_to_mj();
  refresh_positions();
  mj_jacSite(m, d_, jacp_.data(), jacr_.data(), model_.site_id(site));
  gen_impulse_.noalias() = jacp_.transpose() * impulse_world;  // J_dᵀ r_d
  impulse_response(contacts, &gen_impulse_);
  v_ += dv_;
  sync_to_mj();
  refresh_positions();
}

Eigen::Vector3d Simulator::com() const {
  return Eigen::Map<const Eigen::Vector3d>(d_->subtree_com);
}

Eigen::Vector3d Simulator::site_position(robot::Site site) const {
  return Eigen::Map<const Eigen::Vector3d>(d_->site_xpos + 3 * model_.site_id(site));
}

Eigen::Vector3d Simulator::total_linear_momentum() const {
  // Σ m_i ċ_i from body CoM velocities, on a scratch mjData (independent of the KKT path).
  const mjModel* m = model_.mj();
  mjData* scratch = mj_makeData(m);
  Eigen::Map<Eigen::VectorXd>(scratch->qpos, m->nq) = q_;
  Eigen::Map<Eigen::VectorXd>(scratch->qvel, m->nv) = v_;
  mj_kinematics(m, scratch);
  mj_comPos(m, scratch);
  mj_comVel(m, scratch);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int b = 1; b < m->nbody; ++b) {
    mjtNum vel[6];
    mj_objectVelocity(m, scratch, mjOBJ_BODY, b, vel, 0);  // [angular; linear] at xipos
    p += m->body_mass[b] * Eigen::Map<const Eigen::Vector3d>(vel + 3);
  }
  mj_deleteData(scratch);
  return p;
}

}  // namespace poise::sim
