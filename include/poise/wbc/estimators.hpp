// The controller's estimators (docs/wbc.md, "Off the nominal model"): between the measurement and
// the problem, what the measured state and the last command say that the model does not. Each
// is a class of its own with its configuration, reset() and update(), usable without a
// controller (as Pinocchio's algorithms are free functions over a model and its data):
//   VelocityFilter            the velocity the model is evaluated at,
//   JointDisturbanceObserver  the joint accelerations the model does not explain,
//   ComDisturbanceObserver    the horizontal CoM acceleration the model does not explain.
// The controller runs them through StateEstimator; Estimators is the default one (the three
// above, as ControllerConfig configures them). A user replaces it (Controller::set_estimator) or
// extends it by deriving from Estimators.
#pragma once

#include <Eigen/Core>

#include <array>

#include <string>

#include "poise/robot/data.hpp"
#include "poise/wbc/task.hpp"

namespace poise::wbc {

// Filter of the measured velocity v the controller uses (docs/wbc.md, "Velocity filter"): a
// predictor-corrector on the previous tick's solved q̈,
//   v̂ ← v̂ + dt q̈;   v̂ ← v̂ + gain (v − v̂),
// so a velocity that follows the model is not delayed and white measurement noise is reduced to
// sqrt(gain / (2 − gain)) of its σ (0.58 for the default 0.5). gain 1: v unfiltered (the paper).
struct VelocityFilterConfig {
  double gain = 0.5;  // in (0, 1]
  // Throws std::invalid_argument naming `where`.gain.
  void validate(const std::string& where) const;
};

// Estimate of the joint accelerations the model does not explain (docs/wbc.md, "Joint
// disturbance estimate"): a torque the model misses (a mass or CoM error, friction) makes the
// actuated joints accelerate by q̈ + d instead of the solved q̈. Per actuated joint a first-order
// momentum observer on the measured velocity,
//   v̂' = q̈ (solved),   d̂ = gain (v − v̂),
// and the torques are those of q̈ − d̂ (τ −= M_aa d̂), so the real joints follow the solved q̈
// and the PD tasks lose their steady-state errors. A one-tick velocity change that the model does
// not explain by more than `impulse` (a push, an impact) moves v̂ instead of entering d̂; |d̂_j| is
// clipped to max_acceleration (anti-windup: v̂ follows). gain 0 disables it (the paper).
// A joint on the chain of a sole held on the ground is not free to accelerate: the contact, not
// its torque, decides its motion, so what the observer sees there is not a joint disturbance,
// and the estimate integrates it (the ankles reach 3-4 rad/s² after 50 s of walking on the exact
// model). hold_in_contact holds the estimate of those joints while the sole is held (learnt in
// swing). Off by default: it changed no soak figure and cost a waypoint of mirrored Test 2
// (docs/wbc.md, "Joint disturbance estimate").
struct JointDisturbanceConfig {
  double gain = 0.5;               // 1/s
  double max_acceleration = 10.0;  // rad/s², per joint
  double impulse = 0.05;           // rad/s per tick
  bool hold_in_contact = false;
  // Throws std::invalid_argument naming `where`.field.
  void validate(const std::string& where) const;
};

// Estimate of a constant horizontal disturbance of the CoM dynamics (docs/wbc.md, "CoM
// disturbance estimate"): a CoM that is not where the model puts it, a constant external force,
// a mass error. A first-order momentum observer on the measured CoM velocity,
//   v̂' = a_m + d̂,   d̂ = gain (ċ − v̂),
// with a_m the CoM acceleration the model was asked for (com_coupling), so d̂ → d with the time
// constant 1/gain for a constant d. The preview then runs on the CoM shifted by d̂/ω² (the offset
// that explains d at equal CoP) and com_coupling asks the model for c̈₀ − d̂, so the preview's
// c̈₀ and CoPs are the real robot's. A one-tick velocity change that the model does not explain by
// more than `impulse` (a push, an impact) moves v̂ with it instead of entering d̂; |d̂|/ω² is
// clipped to max_offset (anti-windup: v̂ follows). gain 0 (the default) disables it (d̂ = 0).
struct ComDisturbanceConfig {
  double gain = 0.0;         // 1/s (0: off, the default)
  double max_offset = 0.03;  // m, |d̂|/ω² at most this
  double impulse = 0.03;     // m/s per tick
  // Throws std::invalid_argument naming `where`.field.
  void validate(const std::string& where) const;
};

// Whether an estimator last updated at t_last predicts over to t, or restarts from the
// measurement: the clock must have moved forward by at most kMaxTickGap (task.hpp).
inline bool continues(double t_last, double t) {
  const double dt = t - t_last;
  return dt > 0.0 && dt <= kMaxTickGap;
}

class VelocityFilter {
 public:
  using Config = VelocityFilterConfig;
  VelocityFilter(const Config& config, int nv);
  const Config& config() const { return config_; }
  // The next update starts from the measurement.
  void reset() { ready_ = false; }
  // The velocity to use at time t from the measured v (nv) and the q̈ (nv) commanded since the
  // last update. With gain 1 that is v itself (the reference returned).
  const Eigen::VectorXd& update(double t, const Eigen::VectorXd& v, const Eigen::VectorXd& qdd);

 private:
  Config config_;
  bool ready_ = false;
  double t_ = 0.0;
  Eigen::VectorXd v_hat_;
};

class JointDisturbanceObserver {
 public:
  using Config = JointDisturbanceConfig;
  JointDisturbanceObserver(const Config& config, int num_actuated);
  const Config& config() const { return config_; }
  bool enabled() const { return config_.gain > 0.0; }
  // d̂ = 0; the next update starts from the measurement.
  void reset();
  // At time t from the actuated joints' velocity and the q̈ commanded on them since the last
  // update (both num_actuated): d̂, rad/s². Off (gain 0): stays zero. Joints marked in `held`
  // (num_actuated, or nullptr: none) keep their estimate.
  const Eigen::VectorXd& update(double t, const Eigen::Ref<const Eigen::VectorXd>& v,
                                const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                const JointMask* held = nullptr);
  const Eigen::VectorXd& estimate() const { return d_hat_; }

 private:
  Config config_;
  bool ready_ = false;
  double t_ = 0.0;
  Eigen::VectorXd v_hat_, v_last_, d_hat_;
};

class ComDisturbanceObserver {
 public:
  using Config = ComDisturbanceConfig;
  explicit ComDisturbanceObserver(const Config& config);
  const Config& config() const { return config_; }
  bool enabled() const { return config_.gain > 0.0; }
  // d̂ = 0; the next update starts from the measurement.
  void reset();
  // At time t from the measured horizontal CoM velocity, the CoM acceleration the model was asked
  // for since the last update (a_m = c̈₀ − d̂) and the preview's ω (the clip |d̂| <= ω² max_offset):
  // d̂, m/s² (world x, y). Off (gain 0): zero.
  const Eigen::Vector2d& update(double t, const Eigen::Vector2d& com_velocity,
                                const Eigen::Vector2d& model_acceleration, double omega);
  const Eigen::Vector2d& estimate() const { return d_hat_; }

 private:
  Config config_;
  bool ready_ = false;
  double t_ = 0.0;
  Eigen::Vector2d v_hat_ = Eigen::Vector2d::Zero(), v_last_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d d_hat_ = Eigen::Vector2d::Zero();
};

// One tick's measurement and the command of the last one: what every estimator reads.
struct EstimatorInputs {
  double t = 0.0;                        // s, the controller's clock
  const Eigen::VectorXd* q = nullptr;    // measured, nq
  const Eigen::VectorXd* v = nullptr;    // measured, nv
  const Eigen::VectorXd* qdd = nullptr;  // the last command's q̈ (nv; zero before the first)
  // The CoM acceleration the last solve asked the model for, c̈₀ − d̂ (world x, y).
  Eigen::Vector2d com_acceleration = Eigen::Vector2d::Zero();
  double omega = 0.0;  // 1/s, the preview's
};

// The estimation stage of a tick. The controller calls velocity(), evaluates the model at
// (q, velocity()), then estimate(); nothing may allocate after the first tick.
class StateEstimator {
 public:
  virtual ~StateEstimator() = default;
  // Controller::reset: a new run, nothing of the last one carried over.
  virtual void reset() = 0;
  // The velocity the model is evaluated at this tick (robot::Data::update(q, velocity)).
  virtual const Eigen::VectorXd& velocity(const EstimatorInputs& in) = 0;
  // With the model at that state: the estimates this tick's problem is built with,
  // out.com_disturbance, out.com_offset and out.joint_disturbance (sized num_actuated).
  virtual void estimate(const EstimatorInputs& in, const robot::Data& robot, TickInputs& out) = 0;
};

// The default estimation: the velocity filter, then the joint and the CoM disturbance observers on
// the model at the filtered state (robot.v() and robot.com_velocity()).
class Estimators : public StateEstimator {
 public:
  Estimators(const VelocityFilterConfig& velocity, const JointDisturbanceConfig& joint,
             const ComDisturbanceConfig& com, int nv);

  void reset() override;
  const Eigen::VectorXd& velocity(const EstimatorInputs& in) override;
  void estimate(const EstimatorInputs& in, const robot::Data& robot, TickInputs& out) override;

  const VelocityFilter& velocity_filter() const { return velocity_; }
  const JointDisturbanceObserver& joint_observer() const { return joint_; }
  const ComDisturbanceObserver& com_observer() const { return com_; }

 private:
  VelocityFilter velocity_;
  JointDisturbanceObserver joint_;
  ComDisturbanceObserver com_;
  // The actuated joints on each sole's chain (left, right), from the model at the first
  // estimate, and this tick's union of the held ones.
  std::array<JointMask, 2> sole_chains_;
  JointMask held_;
};

}  // namespace poise::wbc
