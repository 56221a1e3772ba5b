// One constraint or objective of the controller's hierarchy: a task (TSID's word). A task type
// is a class derived from Task plus its registration (registry.hpp), together one file in
// src/wbc/tasks/ (docs/extending.md). An instance has a fixed row count and writes its rows for
// the current tick from read-only inputs into a block of its level; where it sits (level,
// weight) is configuration (hierarchy.hpp).
//
// General tasks write rows (a, l, u) of  l <= a x <= u  over the whole variable vector x
// (layout.hpp). The caller hands over rows that are zero with l = -inf, u = +inf (inert); a task
// leaves rows it does not need this tick inert (e.g. the contact rows of a foot in the air).
// Bound tasks write simple bounds l <= x[index] <= u.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

#include "poise/hls/problem.hpp"
#include "poise/robot/data.hpp"
#include "poise/robot/model.hpp"
#include "poise/walk/preview.hpp"
#include "poise/wbc/layout.hpp"
#include "poise/wbc/params.hpp"

namespace poise::wbc {

// Whether `foot` is held in `contacts`.
inline bool is_held(const robot::SoleContacts& contacts, walk::Foot foot) {
  return foot == walk::Foot::kLeft ? contacts.left : contacts.right;
}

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

// A gap in the controller's clock longer than this (s) is not a tick: what integrates over ticks
// (the estimators, a task's integral) starts again from the measurement instead of predicting
// across it (a paused run, a clock set back).
inline constexpr double kMaxTickGap = 0.1;

// Actuated joints (index i <-> v[kBaseDofs + i]) a task moves on its own this tick.
using JointMask = Eigen::Array<bool, Eigen::Dynamic, 1>;

// Everything a task may read in one tick, what the problem is built from. Filled by the
// controller (or a test): the estimation stage (estimators.hpp) fills the disturbance estimates,
// the gait component (gait_driver.hpp) the preview, footholds, contacts and capture_margin.
struct TickInputs {
  double t = 0.0;  // s, the controller's clock (Controller::tick's t); moving references read it
  const robot::Data* robot = nullptr;
  const walk::Preview* preview = nullptr;  // update()d this tick
  const VariableLayout* layout = nullptr;
  ContactGeometry contact;
  robot::SoleContacts contacts;                // soles held this tick
  const walk::Footholds* footholds = nullptr;  // the feet on the ground (the preview input)
  double com_height_ref = 0.0;                 // world z of the CoM to hold (set at reset)
  // The way the feet face now (rad, world): the mean of the two soles' measured yaws, continuous
  // through a swing (the torso's `heading` reference, velocity commands' frame).
  double heading = 0.0;
  // With ControllerConfig::turning, for a reaching target too far to reach without walking (the
  // farthest beyond ControllerConfig::turning's distance from the top of its chain): what is
  // left to walk (m, world, horizontal), along the direction from the CoM to the target, as far
  // as the top of the chain still is from one hysteresis inside where the target stops turning
  // the robot (distance - 2 hysteresis; so at least one hysteresis while the target is faced);
  // zero for a target straight above the CoM, NaN when there is no such target.
  Eigen::Vector2d walk_target = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  // With turning: no target is left to walk to, and one that was beyond distance - hysteresis
  // of its chain's top has its point on it (SteppingOnDemand::arrived): the walk that brought it
  // there stops (walk_velocity asks the CoM to stand still) rather than going idle, in which the
  // CoM ran on with the last step's momentum and the robot trod over a low target.
  bool walk_arrived = false;
  // Estimated constant disturbance of the horizontal CoM acceleration (m/s², world; zero unless
  // ControllerConfig::com_disturbance is on): com_coupling asks the model for c̈₀ − this.
  Eigen::Vector2d com_disturbance = Eigen::Vector2d::Zero();
  // Its offset d̂/ω² (m): the preview runs on the CoM shifted by it.
  Eigen::Vector2d com_offset = Eigen::Vector2d::Zero();
  // Estimated joint accelerations the model does not explain (rad/s², num_actuated; zero unless
  // ControllerConfig::joint_disturbance is on): the torques are those of q̈ − this.
  Eigen::VectorXd joint_disturbance;
  // The step timer's DCM margin of the plan chosen this tick (m, the worse axis; negative: no
  // plan is capturable with the CoP now in the support; walk::StepTimingDecision::axis_margin).
  // +inf without a timer (the fixed gait).
  double capture_margin = std::numeric_limits<double>::infinity();
  // Joints that tasks with an active target move on their own this tick (release_joints); the
  // posture task leaves them free (no stiffness, damping only), as the paper does for the arm
  // that reaches.
  JointMask released;
  // Generalised force of each foot's contact variables: Jᵀ-map S_foot (nv x 7) such that the
  // contact's generalised force is S_foot [λ; μ]. Call compute_contact_maps() after robot update.
  std::array<Eigen::MatrixXd, 2> contact_map;  // [left, right]

  void resize(int nv);  // sizes the joint mask, the joint disturbance and the contact maps
  void compute_contact_maps();
  const Eigen::MatrixXd& map(walk::Foot foot) const {
    return contact_map[foot == walk::Foot::kLeft ? 0 : 1];
  }
};

// What a task asks of the gait this tick (Task::velocity_command): walk at this horizontal
// velocity (m/s, in the heading frame: x forward, y to the left) turning at this yaw rate.
struct VelocityCommand {
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
  double yaw_rate = 0.0;  // rad/s
  bool moving() const { return velocity.norm() > 1e-3 || std::abs(yaw_rate) > 1e-3; }
};

// A task's `recovery_scale` as the factor on its rows this tick: the scale while the step timer
// finds no capturable plan (TickInputs::capture_margin < 0), else 1. 0 makes the rows inert.
inline double recovery_factor(const TickInputs& in, double recovery_scale) {
  return in.capture_margin < 0.0 ? recovery_scale : 1.0;
}

struct Rows {
  Eigen::Ref<Eigen::MatrixXd> A;
  Eigen::Ref<Eigen::VectorXd> lower;
  Eigen::Ref<Eigen::VectorXd> upper;
  // Sets row i to the equality a x = value.
  void equal(int i, double value) { lower[i] = upper[i] = value; }
  // Multiplies every row by s > 0 (in a weighted level: its weight by s²).
  void scale(double s) {
    A *= s;
    lower *= s;
    upper *= s;
  }
};

struct BoundRows {
  Eigen::Ref<Eigen::VectorXi> index;
  Eigen::Ref<Eigen::VectorXd> lower;
  Eigen::Ref<Eigen::VectorXd> upper;
};

enum class RowKind { kEquality, kInequality, kBounds };
const char* to_string(RowKind kind);  // "equalities" | "inequalities" | "bounds"

// How well a task is met at the state of this tick (metrics, overlays, reports).
struct TaskStatus {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool active = false;     // has a reference (target) this tick, or constrains
  double error = kNaN;     // objectives: norm of the error (m or rad) at this state
  double violation = 0.0;  // inequalities: how far the state is beyond the limit (m), >= 0
  int waypoint = -1;       // the waypoint in force (waypoint references)
  Eigen::Vector3d target = Eigen::Vector3d::Constant(kNaN);  // the point in force, world
};

// A reaching task's request to walk (stepping on demand, gait_driver.hpp): the point it moves,
// where that point should go, and how far the task reaches without walking: a chain of length
// reach_length from reach_origin (a hand's: from the shoulder).
struct WalkRequest {
  bool active = false;  // a target in force this tick
  int waypoint = -1;    // the waypoint in force (a new one restarts the stall rule's latch)
  Eigen::Vector3d target = Eigen::Vector3d::Constant(TaskStatus::kNaN);  // world
  Eigen::Vector3d point = Eigen::Vector3d::Zero();                       // world, now
  Eigen::Vector3d reach_origin = Eigen::Vector3d::Zero();                // world, now
  double reach_length = 0.0;                                             // m
};

// The chain that carries a site up to the head's (TaskContext::reach_chain).
using ReachChain = robot::SiteChain;  // top_body: the shoulder of a hand

// What a task may use while it is built: the model, the controller's robot data (to track the
// sites it reads), the layout and the preview's sizes.
struct TaskContext {
  const robot::Model* model = nullptr;
  robot::Data* robot = nullptr;
  const VariableLayout* layout = nullptr;
  const walk::Preview* preview = nullptr;

  // Frame index (robot::Data::frame(int)) of a site: a model site name, one of the six role
  // names of robot::SiteMap, or kRootSite (unless the model has a site of that name): the root
  // body, the free joint's frame (robot::Data::track_root). Throws TaskError naming `field` and
  // listing the model's sites.
  static constexpr const char* kRootSite = "root";
  int site(const std::string& name, const std::string& field) const;
  // Index (0 .. num_actuated-1) of an actuated joint by name; throws TaskError naming `field`.
  int joint(const std::string& name, const std::string& field) const;
  // Actuated joints whose bodies lie on the chain from the site's body up to, not including, the
  // first body that also carries the head (the arm of a hand site, nothing for the head itself);
  // for a site moved by joints of the robot's `arms` group, those joints of the group.
  JointMask chain_below_head(int frame) const;
  // The chain from the site's body up to the first body below one that carries the head: its top
  // body and its length in the model.
  ReachChain reach_chain(int frame) const;
};

class Task {
 public:
  virtual ~Task() = default;
  virtual RowKind kind() const { return RowKind::kEquality; }
  bool is_bounds() const { return kind() == RowKind::kBounds; }
  // Fixed: the problem is sized once.
  virtual int rows(const VariableLayout& layout, const walk::Preview& preview) const = 0;
  // Controller::reset: `in` holds the robot data at the initial state (references taken from
  // it, such as the initial torso yaw).
  virtual void reset(const TickInputs& in) { (void)in; }
  // Once per tick before release_joints and fill: tasks with a state of their own (an integral)
  // advance it here.
  virtual void advance(const TickInputs& in) { (void)in; }
  // Sets the joints this task moves on its own this tick (called before any fill).
  virtual void release_joints(const TickInputs& in, JointMask& released) const {
    (void)in;
    (void)released;
  }
  // General tasks override this one ...
  virtual void fill(const TickInputs& in, Rows rows) const;
  // ... bound tasks this one.
  virtual void fill_bounds(const TickInputs& in, BoundRows rows) const;
  // Bound tasks on the preview's CoPs/footsteps: the number of (x, y) row pairs the warm start's
  // bound states move up this tick as the horizon shifts (walk::Preview::cop_shift/step_shift).
  virtual int warm_start_shift(const walk::Preview& preview) const {
    (void)preview;
    return 0;
  }
  // ... and whether row pair `pair`'s shifted states still apply (false: they start inactive,
  // as where the preview's support under that pair changed: walk::Preview::cop_support_kept).
  virtual bool warm_start_keeps(const walk::Preview& preview, int pair) const {
    (void)preview;
    (void)pair;
    return true;
  }
  // General rows whose meaning follows the soles held (a held sole's CoP or torsion): at a tick
  // whose contacts differ from those of the solution the warm start comes from, their states
  // start inactive (they described a sole that has since lifted off or landed).
  virtual bool warm_start_follows_contacts() const { return false; }
  // Replaces the task's point reference at run time (a dragged target); false if it has none.
  virtual bool set_target(const Eigen::Vector3d& p_world) {
    (void)p_world;
    return false;
  }
  // Tasks whose status means something (targets, constraints) say so.
  virtual bool has_status() const { return false; }
  // What TaskStatus::error measures: a distance (m) or an angle (rad).
  enum class ErrorKind { kDistance, kAngle };
  virtual ErrorKind error_kind() const { return ErrorKind::kDistance; }
  virtual TaskStatus status(const TickInputs& in) const {
    (void)in;
    return {};
  }
  // The point reference, for per-waypoint metrics (nullptr: none).
  virtual const PointReference* reference() const { return nullptr; }
  // A walking command in force this tick (walk_velocity): the gait turns at its yaw rate and,
  // with the adaptive gait, steps while it is moving. nullptr: the task commands no walking.
  virtual const VelocityCommand* velocity_command(const TickInputs& in) const {
    (void)in;
    return nullptr;
  }
  // Replaces a velocity command at run time; false if the task takes none.
  virtual bool set_velocity_command(const VelocityCommand& command) {
    (void)command;
    return false;
  }
  // Reaching tasks say where their point should go and how far they reach (stepping on demand:
  // the gait component asks for steps while the target is out of reach); inactive: no request.
  virtual WalkRequest walk_request(const TickInputs& in) const {
    (void)in;
    return {};
  }
};

// Rows value = A w + b of the preview (walk::AffineRows over the preview block w) as the
// equalities A w = −b: the preview's objectives and constraints.
void preview_equality(const TickInputs& in, const walk::AffineRows& affine, Rows& rows);

// Critically damped derivative gain when kd < 0.
double derivative_gain(double kp, double kd);
// Rotation vector e with exp([e]) R_current = R_target (world frame).
Eigen::Vector3d orientation_error(const Eigen::Matrix3d& R_target,
                                  const Eigen::Matrix3d& R_current);

// Velocity damper for a distance d that must stay >= d_min (Faverjon and Tournassoud's damper,
// without an influence distance): the approach speed is limited to (d − d_min)/approach_time,
// and that velocity bound is reached within response_time, so the acceleration bound is
//   d̈ >= (−(d − d_min)/approach_time − ḋ) / response_time.
// Far from the limit it never binds; near it the distance converges to d_min exponentially.
struct Damper {
  double min_distance = 0.0;    // m
  double approach_time = 0.2;   // s
  double response_time = 0.02;  // s
  double lower_acceleration(double d, double d_dot) const {
    return (-(d - min_distance) / approach_time - d_dot) / response_time;
  }
};

}  // namespace poise::wbc
