// The closed-loop substrate: the "real" robot. Owns its own mjData (never the controller's).
//   Physics mode: mj_step substeps with ctrl = tau (clamped to the torque limits).
//   Ideal mode: the paper's perfect-model simulation, integrating the controller's v̇ exactly.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <string>

#include "poise/robot/model.hpp"
#include "poise/sim/model_errors.hpp"

namespace poise::sim {

enum class Mode { kPhysics, kIdeal };

struct SimConfig {
  Mode mode = Mode::kPhysics;
  double control_period = 0.005;  // s; physics substeps = control_period / model timestep
  double fall_height = 0.4;       // m; the pelvis (root body) origin below this height = a fall
  std::string start_keyframe = "half_sitting";
  // Ideal mode: after integrating, project v so that the held soles have exactly zero velocity
  // (same KKT as a push with zero impulse); removes the O(dt) drift of the discrete integration.
  bool ideal_hold_contacts = true;
  // The simulated robot differs from the model given to the constructor by these (its own
  // mjModel copy; the caller's model is untouched). model_errors.hpp, docs/sim.md.
  ModelErrors model_errors;
  std::uint64_t seed = 0;  // for the random factors of model_errors (random.hpp)
};

// The defaults, starting and falling as `model`'s robot does: its standing keyframe (when its
// description names one) and its fall height.
SimConfig sim_config_for(const robot::Model& model);

struct FallState {
  bool fell = false;
  double time = 0.0;   // s, first tick at which the fall was seen
  std::string reason;  // "pelvis below 0.4 m", "link <body name> touched the floor"
};

// Contact summary of one sole against the floor. Physics mode: points, force and CoP; ideal
// mode: only in_contact / num_points from collision (forces and CoP stay zero).
struct SoleContact {
  bool in_contact = false;
  int num_points = 0;
  Eigen::Vector3d force_world = Eigen::Vector3d::Zero();  // total force ON the foot, world frame
  Eigen::Vector3d cop_world = Eigen::Vector3d::Zero();    // CoP on the floor plane (valid if f_z>0)
};

class Simulator {
 public:
  // Copies the (cheap, shared) model, or builds its own changed copy when config.model_errors
  // is not empty; starts at config.start_keyframe with v = 0.
  // Throws std::invalid_argument if the control period is not a positive multiple of the
  // model timestep (physics mode), the keyframe does not exist or a model error is invalid.
  Simulator(const robot::Model& model, const SimConfig& config = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  void reset(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double time = 0.0);

  double time() const { return time_; }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& v() const { return v_; }
  const robot::Model& model() const { return model_; }  // the simulated robot, errors included
  const AppliedModelErrors& applied_model_errors() const { return applied_; }
  const SimConfig& config() const { return config_; }
  int substeps() const { return substeps_; }

  // Advances one control period. tau: num_actuated torques (physics mode), qdd: nv
  // accelerations (ideal mode); the unused one may be empty. No heap allocation.
  // Ideal: v⁺ = v + qdd·dt, q⁺ = mj_integratePos(q, v⁺, dt) (semi-implicit Euler), then the
  // optional projection onto held-sole velocities = 0.
  void step(const Eigen::VectorXd& tau, const Eigen::VectorXd& qdd,
            const robot::SoleContacts& contacts);

  // Push (paper eq. 23-24): impulse (N·s, world frame) at a site; velocities jump, held soles
  // keep zero velocity: [H, -Jcᵀ; Jc, 0][Δv; r_c] = [Jdᵀ r_d; -Jc v⁻].
  void apply_impulse(robot::Site site, const Eigen::Vector3d& impulse_world,
                     const robot::SoleContacts& contacts);

  FallState fall() const { return fall_; }

  // Torques actually applied in the last step (after clamping) and how many were clamped.
  const Eigen::VectorXd& applied_torque() const { return tau_applied_; }
  int clamped_count() const { return clamped_count_; }
  double max_clamp_excess() const { return max_clamp_excess_; }  // N·m over the limit, last step
  long total_clamped_ticks() const { return total_clamped_ticks_; }

  // Contact summary per sole from the last physics substep.
  const SoleContact& sole_contact(robot::Site sole) const;

  // Positions from the simulator's data at the current state (for logs).
  Eigen::Vector3d com() const;
  Eigen::Vector3d site_position(robot::Site site) const;
  Eigen::Vector3d total_linear_momentum() const;  // Σ m_i ċ_i, world frame, at the current (q, v)

  const mjData* mj() const { return d_; }  // for the renderer; state = (q(), v())

 private:
  void sync_to_mj();
  void refresh_positions();  // kinematics + CoM at the current q
  void update_contacts_and_fall(bool with_forces);
  void check_pelvis_height();
  void impulse_response(const robot::SoleContacts& contacts, const Eigen::VectorXd* g);
  void record_fall(const std::string& reason);

  AppliedModelErrors applied_;  // before model_: the constructor fills it while building model_
  robot::Model model_;
  SimConfig config_;
  mjData* d_ = nullptr;
  int substeps_ = 1;
  double time_ = 0.0;
  Eigen::VectorXd q_, v_;
  Eigen::VectorXd tau_applied_;
  int clamped_count_ = 0;
  double max_clamp_excess_ = 0.0;
  long total_clamped_ticks_ = 0;
  FallState fall_;
  std::array<SoleContact, 2> soles_;
  // Scratch for the KKT solve of pushes / projections (sized once).
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 12, 12>;
  Eigen::MatrixXd Jc_, X_;
  Small schur_;
  Eigen::LLT<Small> schur_llt_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1> contact_rhs_;
  Eigen::VectorXd dv_, gen_impulse_;
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jacp_, jacr_;
};

}  // namespace poise::sim
