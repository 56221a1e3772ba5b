// The humanoid model: an immutable wrapper around a MuJoCo mjModel with the named sites the
// controller needs. Conventions (MuJoCo 2.2.2):
//   q = qpos, nq = 7 + n: base position (world), base quaternion (w, x, y, z), joint angles.
//   v = qvel, nv = 6 + n: base linear velocity in the WORLD frame, base angular velocity in the
//   BODY (pelvis) frame, then joint velocities. Actuated joints are v[6:nv], in actuator order
//   (load() checks that actuator i drives dof kBaseDofs + i).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <array>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "poise/robot/description.hpp"

namespace poise::robot {

// The floating base in q and v: 7 coordinates (position, quaternion w x y z) and 6 velocities
// (linear world, angular body). The actuated joints follow: q[kBaseCoordinates + i],
// v[kBaseDofs + i].
inline constexpr int kBaseCoordinates = 7;
inline constexpr int kBaseDofs = 6;

enum class Site { kLeftSole, kRightSole, kRightHand, kLeftHand, kTorso, kHead };
inline constexpr int kSiteCount = 6;
inline constexpr std::array<Site, kSiteCount> kAllSites = {Site::kLeftSole,  Site::kRightSole,
                                                           Site::kRightHand, Site::kLeftHand,
                                                           Site::kTorso,     Site::kHead};
// "left_sole", "right_sole", ... (the role, not the model's site name).
const char* site_role_name(Site site);

// Which soles are held (in support): the controller decides it each tick (wbc), the simulator's
// ideal mode and pushes hold them (sim). Here because both modules depend on robot, not on each
// other.
struct SoleContacts {
  bool left = true;
  bool right = true;
  bool operator==(const SoleContacts&) const = default;
};

// The kinematic tree of a MuJoCo model (robot, wbc): whether `ancestor` is `body` or one of its
// parents (the world, body 0, is every body's).
bool is_ancestor_or_self(const mjModel* m, int ancestor, int body);

// The chain that carries a site: from the site's body up to the first body whose parent carries
// `stop_body` (is_ancestor_or_self(parent, stop_body)); a hand's arm up to its shoulder with the
// head's body, a leg up to its hip with the root's.
struct SiteChain {
  int top_body = 0;     // MuJoCo body id of its top
  double length = 0.0;  // m: the site's offset and every body offset up to the top
};
SiteChain chain_below(const mjModel* m, int site, int stop_body);

// The walking geometry of a robot as resolved: the description's values, the rest derived from
// the model in its standing keyframe (docs/robot.md "Walking geometry"). Ranges are (min, max) in
// the frame of the stance foot: length along x, width = |y| of the landing foot.
struct Walking {
  double stance_width = 0.0;                                             // m
  Eigen::Vector2d step_length_range = Eigen::Vector2d::Zero();           // m
  Eigen::Vector2d step_width_range = Eigen::Vector2d::Zero();            // m
  Eigen::Vector2d recovery_step_length_range = Eigen::Vector2d::Zero();  // m
  Eigen::Vector2d recovery_step_width_range = Eigen::Vector2d::Zero();   // m
  double step_height = 0.0;                                              // m
  double com_height = 0.0;                                               // m above the soles
  double step_duration = 0.0;                                            // s
  double double_support = 0.0;                                           // s
  Eigen::Vector2d cop_half_size = Eigen::Vector2d::Zero();               // m
  // What the derivation measured on the model (standing keyframe).
  double leg_length = 0.0;           // m, along the leg's chain from its top joint to the sole site
  double standing_com_height = 0.0;  // m, CoM above the mean sole height
  double standing_stance_width = 0.0;  // m, lateral distance of the soles (left sole's y axis)
  // m, the right hand's chain from its site up to the first body below one carrying the head
  // (the shoulder), as wbc::TaskContext::reach_chain measures it.
  double arm_length = 0.0;
  // rad, how far the hips can turn the feet in (toes towards each other) from the keyframe: the
  // smaller of the two legs' vertical-axis joints nearest the root (a hip yaw), +inf for a leg
  // without one or an unlimited one.
  double hip_turn_in = std::numeric_limits<double>::infinity();
  // Names of the fields above (walking_keys()) that the description left out: derived.
  std::vector<std::string> derived;
  bool is_derived(std::string_view field) const;
};

// The rules that derive Walking from the model (docs/robot.md): fractions of the leg length for
// the steps, the stance width for the narrowest step, sqrt(h/g) for the step duration.
Walking derive_walking(const WalkingSpec& given, double stance_width, double leg_length,
                       double standing_com_height, const Eigen::Vector2d& sole_half_size,
                       double gravity);

struct MjModelDeleter {
  void operator()(mjModel* m) const;
};

class Model {
 public:
  // Loads a robot: a description (.yaml/.yml, robot/description.hpp) or an MJCF (or URDF) file
  // (with the robot.yaml beside it if that names it, else the given site names). Throws
  // std::runtime_error naming the file (load error, missing site, missing sole geom, root not a
  // free joint, actuator order != dof order), std::invalid_argument for a bad description.
  static Model load(const std::string& path, const SiteMap& sites = {});
  static Model load(const Description& description);

  // A copy with its own mjModel, changed by `edit` (the simulator's model errors: masses,
  // inertias, CoM offsets, friction, actuator ranges). MuJoCo's derived constants (subtree
  // masses, ...) are recomputed and the copy is checked and cached like load() does (mass(),
  // tau_max() follow the edit). This model is not changed.
  Model edited(const std::function<void(mjModel*)>& edit) const;

  const mjModel* mj() const { return mj_.get(); }
  const std::string& path() const { return path_; }
  int nq() const { return mj_->nq; }
  int nv() const { return mj_->nv; }
  int num_actuated() const { return mj_->nv - kBaseDofs; }  // == mj()->nu
  double mass() const { return mass_; }
  Eigen::Vector3d gravity() const;  // world frame, m/s^2 (0, 0, -9.81)
  double timestep() const { return mj_->opt.timestep; }

  int site_id(Site site) const { return site_ids_[static_cast<int>(site)]; }
  int site_id(const std::string& name) const;  // throws std::invalid_argument if unknown
  const std::string& site_name(Site site) const;
  const SiteMap& site_map() const { return sites_; }

  int root_body_id() const { return root_body_; }  // the pelvis (free-joint body)
  int sole_body_id(Site sole) const;               // body carrying the sole site
  int sole_geom_id(Site sole) const;               // the box geom whose bottom face is the sole

  // Actuated joints, size num_actuated(), index i <-> v[kBaseDofs + i] <-> ctrl[i].
  const Eigen::VectorXd& q_min() const { return q_min_; }
  const Eigen::VectorXd& q_max() const { return q_max_; }
  const Eigen::VectorXd& tau_max() const { return tau_max_; }  // symmetric: |tau| <= tau_max
  const std::vector<std::string>& actuated_joint_names() const { return joint_names_; }
  int actuated_index(const std::string& joint_name) const;  // throws if unknown

  Eigen::VectorXd keyframe(const std::string& name) const;  // qpos; throws if absent
  // The standing keyframe (the description's, else the model's first; "" if it has none) and
  // its qpos (qpos0 without one).
  const std::string& standing_keyframe() const { return keyframe_; }
  Eigen::VectorXd standing_q() const;

  // What the robot is: the description it was loaded with (a bare model file: the default one),
  // its walking geometry resolved, and the actuated joints of each group (kJointGroups), as
  // given or derived from the tree: legs above a sole, arms above a hand and not above the head,
  // neck above the head and not above the torso site, torso above the torso site.
  const Description& description() const { return description_; }
  const Walking& walking() const { return walking_; }
  const std::vector<int>& joint_group(std::string_view group) const;  // throws if unknown
  bool joint_group_derived(std::string_view group) const;
  // The root body's height below which the robot has fallen (the description's, else 0.6 of
  // the root's height in the standing keyframe).
  double fall_height() const { return fall_height_; }
  bool fall_height_derived() const { return !description_.fall_height.has_value(); }
  Eigen::Vector2d sole_half_size() const { return sole_half_size_; }  // (x, y) half extents

 private:
  Model() = default;
  // The checks and cached values of load() on an owned mjModel.
  static Model from_mj(std::shared_ptr<mjModel> mj, const std::string& path,
                       const Description& description);
  void resolve_description();
  std::shared_ptr<mjModel> mj_;  // shared so that Model is cheap to copy; never modified
  std::string path_;
  SiteMap sites_;
  std::array<int, kSiteCount> site_ids_{};
  std::array<int, 2> sole_geoms_{};
  int root_body_ = -1;
  double mass_ = 0.0;
  Eigen::VectorXd q_min_, q_max_, tau_max_;
  std::vector<std::string> joint_names_;
  Eigen::Vector2d sole_half_size_ = Eigen::Vector2d::Zero();
  Description description_;
  std::string keyframe_;
  Walking walking_;
  double fall_height_ = 0.0;
  std::map<std::string, std::vector<int>, std::less<>> groups_;
  std::vector<std::string> derived_groups_;
};

}  // namespace poise::robot
