// One small type per constraint or objective of the hierarchy (TSID-like). A unit has a name, a
// fixed row count, and fill() writing its rows for the current tick from read-only inputs into a
// block of a level. Which level a unit sits on is configuration (ControllerConfig::levels).
//
// General units write rows (a, l, u) of  l <= a x <= u  over the whole variable vector x
// (layout.hpp). The caller hands over rows that are zero with l = -inf, u = +inf (inert); a unit
// leaves rows it does not need this tick inert (e.g. the contact rows of a foot in the air).
// Bound units write simple bounds l <= x[index] <= u.
#pragma once

#include <Eigen/Core>

#include <array>
#include <memory>
#include <string_view>
#include <vector>

#include "poise/robot/data.hpp"
#include "poise/walk/preview.hpp"
#include "poise/wbc/controller.hpp"
#include "poise/wbc/layout.hpp"

namespace poise::wbc {

// Contact model of one sole (the same for both feet).
struct ContactGeometry {
  Eigen::Matrix<double, 3, kGeneratorsPerFoot> G;  // unit pyramid edges, sole frame (eq. 4)
  Eigen::Vector2d cop_half_size = Eigen::Vector2d::Zero();  // sole box minus margin (eq. 7)
  double torsional_friction = 0.0;                          // γ (eq. 6)

  static ContactGeometry make(double friction, double torsional_friction,
                              const Eigen::Vector2d& cop_half_size);
  // Force component along the sole normal as a row over λ: f_z = normal_row() λ.
  Eigen::Matrix<double, 1, kGeneratorsPerFoot> normal_row() const { return G.row(2); }
};

// Everything a unit may read in one tick. Filled by the controller (or a test).
struct TickInputs {
  const robot::Data* robot = nullptr;
  const walk::Preview* preview = nullptr;  // update()d this tick
  const VariableLayout* layout = nullptr;
  const ControllerConfig* config = nullptr;
  ContactGeometry contact;
  ContactState contacts;                       // soles held this tick
  const HandTarget* target = nullptr;          // nullptr: the hand objective is inert
  const walk::Footholds* footholds = nullptr;  // the feet on the ground (the preview input)
  Eigen::VectorXd q_ref;                       // reference posture, actuated joints
  Eigen::VectorXd posture_kp, posture_kd;      // per actuated joint
  double com_height_ref = 0.0;                 // world z of the CoM to hold
  Eigen::Matrix3d R_torso_ref = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_swing_ref = Eigen::Matrix3d::Identity();
  // Generalised force of each foot's contact variables: Jᵀ-map S_foot (nv x 7) such that the
  // contact's generalised force is S_foot [λ; μ]. Call compute_contact_maps() after robot update.
  std::array<Eigen::MatrixXd, 2> contact_map;  // [left, right]

  void resize(int nv);  // sizes the per-joint vectors and contact maps
  void compute_contact_maps();
  const Eigen::MatrixXd& map(walk::Foot foot) const {
    return contact_map[foot == walk::Foot::kLeft ? 0 : 1];
  }
};

struct Rows {
  Eigen::Ref<Eigen::MatrixXd> A;
  Eigen::Ref<Eigen::VectorXd> lower;
  Eigen::Ref<Eigen::VectorXd> upper;
  // Sets row i to the equality a x = value.
  void equal(int i, double value) { lower[i] = upper[i] = value; }
};

struct BoundRows {
  Eigen::Ref<Eigen::VectorXi> index;
  Eigen::Ref<Eigen::VectorXd> lower;
  Eigen::Ref<Eigen::VectorXd> upper;
};

class Unit {
 public:
  virtual ~Unit() = default;
  virtual std::string_view name() const = 0;
  virtual bool is_bounds() const { return false; }
  virtual int rows(const VariableLayout& layout, const walk::Preview& preview) const = 0;
  // General units override this one ...
  virtual void fill(const TickInputs& in, Rows rows) const;
  // ... bound units this one.
  virtual void fill_bounds(const TickInputs& in, BoundRows rows) const;
};

// Critically damped derivative gain when kd < 0.
double derivative_gain(double kp, double kd);
// Rotation vector e with exp([e]) R_current = R_target (world frame).
Eigen::Vector3d orientation_error(const Eigen::Matrix3d& R_target,
                                  const Eigen::Matrix3d& R_current);

// ---- simple bounds -------------------------------------------------------------------------
class JointLimitBounds : public Unit {  // eq. 9: ½T²q̈ + q + Tq̇ within [q_min, q_max]
 public:
  std::string_view name() const override { return "joint_limits"; }
  bool is_bounds() const override { return true; }
  int rows(const VariableLayout& l, const walk::Preview&) const override { return l.qdd.size - 6; }
  void fill_bounds(const TickInputs& in, BoundRows rows) const override;
};
class ContactBounds : public Unit {  // eq. 5: λ ≥ 0; λ = μ = 0 for a foot in the air
 public:
  std::string_view name() const override { return "contact_bounds"; }
  bool is_bounds() const override { return true; }
  int rows(const VariableLayout&, const walk::Preview&) const override {
    return 2 * (kGeneratorsPerFoot + kMomentsPerFoot);
  }
  void fill_bounds(const TickInputs& in, BoundRows rows) const override;
};
class CopBounds : public Unit {  // eq. 11
 public:
  std::string_view name() const override { return "cop_bounds"; }
  bool is_bounds() const override { return true; }
  int rows(const VariableLayout&, const walk::Preview& p) const override {
    return 2 * p.intervals();
  }
  void fill_bounds(const TickInputs& in, BoundRows rows) const override;
};
class StepBounds : public Unit {  // eq. 12
 public:
  std::string_view name() const override { return "step_bounds"; }
  bool is_bounds() const override { return true; }
  int rows(const VariableLayout&, const walk::Preview& p) const override {
    return 2 * p.max_steps();
  }
  void fill_bounds(const TickInputs& in, BoundRows rows) const override;
};

// ---- whole-body constraints --------------------------------------------------------------
class Dynamics : public Unit {  // eq. 2: M₂q̈ + h₂ = S₂ [λ μ]
 public:
  std::string_view name() const override { return "dynamics"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 6; }
  void fill(const TickInputs& in, Rows rows) const override;
};
class TorqueLimits : public Unit {  // |M₁q̈ + h₁ − S₁[λ μ]| ≤ τ_max
 public:
  std::string_view name() const override { return "torque_limits"; }
  int rows(const VariableLayout& l, const walk::Preview&) const override { return l.qdd.size - 6; }
  void fill(const TickInputs& in, Rows rows) const override;
};
class ContactsHeld : public Unit {  // eq. 8, left rows 0-5, right rows 6-11
 public:
  std::string_view name() const override { return "contacts_held"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 12; }
  void fill(const TickInputs& in, Rows rows) const override;
};
class CopInSole : public Unit {  // eq. 7, 4 rows per foot
 public:
  std::string_view name() const override { return "cop_in_sole"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 8; }
  void fill(const TickInputs& in, Rows rows) const override;
};
class TorsionalFriction : public Unit {  // eq. 6, 2 rows per foot
 public:
  std::string_view name() const override { return "torsional_friction"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 4; }
  void fill(const TickInputs& in, Rows rows) const override;
};
class ComHeight : public Unit {  // c̈_z = kp (h_ref − c_z) − kd ċ_z
 public:
  std::string_view name() const override { return "com_height"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 1; }
  void fill(const TickInputs& in, Rows rows) const override;
};
class ComCoupling : public Unit {  // eq. 15: J_com q̈ + J̇q̇ = c̈₀ (x, y)
 public:
  std::string_view name() const override { return "com_coupling"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 2; }
  void fill(const TickInputs& in, Rows rows) const override;
};
class SwingCoupling : public Unit {  // eq. 16 (translation): J q̈ + J̇q̇ = s̈₀(Δp̂₀)
 public:
  std::string_view name() const override { return "swing_coupling"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 3; }
  void fill(const TickInputs& in, Rows rows) const override;
};

class CurrentCop : public Unit {  // z₀ = c − c̈₀/ω² in the support of interval 0
 public:
  std::string_view name() const override { return "current_cop"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 2; }
  void fill(const TickInputs& in, Rows rows) const override;
};

// ---- long-term balance --------------------------------------------------------------------
class Capturability : public Unit {  // eq. 14: ċ_N + c̈_N/ω = 0
 public:
  std::string_view name() const override { return "capturability"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 2; }
  void fill(const TickInputs& in, Rows rows) const override;
};

// ---- orientations ---------------------------------------------------------------------------
class TorsoOrientation : public Unit {  // eq. 18
 public:
  std::string_view name() const override { return "torso_orientation"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 3; }
  void fill(const TickInputs& in, Rows rows) const override;
};
class SwingOrientation : public Unit {  // eq. 16 (rotation)
 public:
  std::string_view name() const override { return "swing_orientation"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 3; }
  void fill(const TickInputs& in, Rows rows) const override;
};

// ---- weighted objectives --------------------------------------------------------------------
class HandObjective : public Unit {  // eq. 17, saturated PD on the hand position
 public:
  std::string_view name() const override { return "hand"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 3; }
  void fill(const TickInputs& in, Rows rows) const override;
};
class AngularMomentum : public Unit {  // not in the paper: L̇ = −kd L (centroidal, world)
 public:
  std::string_view name() const override { return "angular_momentum"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 3; }
  void fill(const TickInputs& in, Rows rows) const override;
};
class PostureObjective : public Unit {  // eq. 19
 public:
  std::string_view name() const override { return "posture"; }
  int rows(const VariableLayout& l, const walk::Preview&) const override { return l.qdd.size - 6; }
  void fill(const TickInputs& in, Rows rows) const override;
};
class SwingJerk : public Unit {  // eq. 20
 public:
  std::string_view name() const override { return "swing_jerk"; }
  int rows(const VariableLayout&, const walk::Preview&) const override { return 3; }
  void fill(const TickInputs& in, Rows rows) const override;
};
class CopCentering : public Unit {  // eq. 21
 public:
  std::string_view name() const override { return "cop_centering"; }
  int rows(const VariableLayout&, const walk::Preview& p) const override {
    return 2 * p.intervals();
  }
  void fill(const TickInputs& in, Rows rows) const override;
};
class CopVelocity : public Unit {  // eq. 22
 public:
  std::string_view name() const override { return "cop_velocity"; }
  int rows(const VariableLayout&, const walk::Preview& p) const override {
    return 2 * p.intervals();
  }
  void fill(const TickInputs& in, Rows rows) const override;
};
class ContactForces : public Unit {  // λ, μ → 0 (least effort, splits the load in DS)
 public:
  std::string_view name() const override { return "contact_forces"; }
  int rows(const VariableLayout&, const walk::Preview&) const override {
    return 2 * (kGeneratorsPerFoot + kMomentsPerFoot);
  }
  void fill(const TickInputs& in, Rows rows) const override;
};

// A unit with its placement, as the controller uses them.
struct PlacedUnit {
  std::unique_ptr<Unit> unit;
  Placement placement;
  int first_row = 0;  // within its level's general rows or bound rows
  int num_rows = 0;
};

// All units of the configuration, in the documented order, enabled or not.
std::vector<PlacedUnit> make_units(const ControllerConfig& config);

}  // namespace poise::wbc
