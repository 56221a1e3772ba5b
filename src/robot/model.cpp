#include "poise/robot/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "load.hpp"
#include "roles.hpp"
#include "sole_box.hpp"

namespace poise::robot {

const char* site_role_name(Site site) {
  switch (site) {
    case Site::kLeftSole:
      return "left_sole";
    case Site::kRightSole:
      return "right_sole";
    case Site::kRightHand:
      return "right_hand";
    case Site::kLeftHand:
      return "left_hand";
    case Site::kTorso:
      return "torso";
    case Site::kHead:
      return "head";
  }
  return "unknown";
}

void MjModelDeleter::operator()(mjModel* m) const {
  mj_deleteModel(m);
}

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("robot model '" + path + "': " + what);
}

std::string site_list(const mjModel* m) {
  std::string out = "the model's sites:";
  for (int i = 0; i < m->nsite; ++i)
    out += std::string(i ? ", " : " ") + mj_id2name(m, mjOBJ_SITE, i);
  if (m->nsite == 0)
    out += " none";
  return out;
}

// A box of the site's body, axis-aligned in it (its faces are the sole's), whose bottom face is
// centred on the site.
bool is_sole_box(const mjModel* m, int g, int site) {
  return std::abs(m->geom_quat[4 * g]) >= 1.0 - 1e-9 &&
         detail::bottom_face_offset(m, g, site) <= detail::kSoleSiteTolerance;
}

int sole_box(const mjModel* m, int site) {
  for (int g = 0; g < m->ngeom; ++g) {
    if (is_sole_box(m, g, site))
      return g;
  }
  return -1;
}

// The sole geom: the box of the sole's body whose bottom face contains the sole site.
int find_sole_geom(const mjModel* m, int site, const std::string& path) {
  const int body = m->site_bodyid[site];
  int best = -1;
  double best_distance = 1e9;
  for (int g = 0; g < m->ngeom; ++g) {
    const double d = detail::bottom_face_offset(m, g, site);
    if (d < best_distance) {
      best_distance = d;
      best = g;
    }
  }
  if (best < 0 || best_distance > detail::kSoleSiteTolerance) {
    fail(path, std::string("no box geom whose bottom face is centred on sole site '") +
                   mj_id2name(m, mjOBJ_SITE, site) + "' (expected one in body '" +
                   mj_id2name(m, mjOBJ_BODY, body) + "')");
  }
  return best;
}

}  // namespace

Model Model::load(const std::string& path, const SiteMap& sites) {
  if (sites == SiteMap{})
    return load(describe(path));
  Description d;
  d.model = std::filesystem::absolute(path).lexically_normal();
  d.name = d.model.stem().string();
  d.sites = sites;
  return load(d);
}

Model Model::load(const Description& description) {
  const std::string path = description.model.string();
  if (!std::filesystem::exists(description.model)) {
    if (!description.file.empty()) {
      throw std::invalid_argument(description.where("model") + ": no such model file '" + path +
                                  "' (the path is relative to the description's folder)");
    }
    fail(path, "cannot load: no such file");
  }
  char error[1000] = "";
  mjModel* raw = detail::load_model_file(description, error, sizeof(error));
  if (raw == nullptr)
    fail(path, std::string("cannot load: ") + error);
  Model model = from_mj(std::shared_ptr<mjModel>(raw, MjModelDeleter{}), path, description);
  if (description.armature.empty())
    return model;
  // Armature by joint group, then by joint (which wins); joints left out keep the model's.
  const int n = model.num_actuated();
  std::vector<double> armature(static_cast<std::size_t>(n), -1.0);
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& [key, value] : description.armature) {
      const bool group =
          std::find(kJointGroups.begin(), kJointGroups.end(), key) != kJointGroups.end();
      const auto joint = std::find(model.joint_names_.begin(), model.joint_names_.end(), key);
      if (!group && joint == model.joint_names_.end()) {
        throw std::invalid_argument(
            description.where("armature." + key) +
            ": expected a joint group (legs, arms, torso, neck) or an actuated joint of the "
            "model, got '" +
            key + "' (`poise info` lists both)");
      }
      if (pass == 0 && group) {
        for (int i : model.joint_group(key))
          armature[static_cast<std::size_t>(i)] = value;
      } else if (pass == 1 && !group) {
        armature[static_cast<std::size_t>(joint - model.joint_names_.begin())] = value;
      }
    }
  }
  return model.edited([&](mjModel* m) {
    for (int i = 0; i < n; ++i) {
      if (armature[static_cast<std::size_t>(i)] >= 0.0)
        m->dof_armature[kBaseDofs + i] = armature[static_cast<std::size_t>(i)];
    }
  });
}

Model Model::edited(const std::function<void(mjModel*)>& edit) const {
  mjModel* raw = mj_copyModel(nullptr, mj_.get());
  if (raw == nullptr)
    fail(path_, "mj_copyModel failed");
  std::shared_ptr<mjModel> copy(raw, MjModelDeleter{});
  edit(raw);
  mjData* scratch = mj_makeData(raw);
  if (scratch == nullptr)
    fail(path_, "mj_makeData failed on the edited copy");
  mj_setConst(raw, scratch);  // body_subtreemass (used by mj_comPos), invweights, stat
  mj_deleteData(scratch);
  return from_mj(std::move(copy), path_, description_);
}

Model Model::from_mj(std::shared_ptr<mjModel> mj, const std::string& path,
                     const Description& description) {
  Model model;
  model.mj_ = std::move(mj);
  model.path_ = path;
  model.description_ = description;
  model.sites_ = description.sites;
  const SiteMap& sites = description.sites;
  const mjModel* m = model.mj_.get();

  if (m->njnt < 1 || m->jnt_type[0] != mjJNT_FREE || m->jnt_bodyid[0] < 1) {
    fail(path, "the first joint must be the free joint of the root body (floating base)");
  }
  model.root_body_ = m->jnt_bodyid[0];
  for (int j = 1; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) {
      fail(path, std::string("joint '") + mj_id2name(m, mjOBJ_JOINT, j) +
                     "': expected hinge or slide (only the root may be free)");
    }
  }
  const int n = m->nv - kBaseDofs;
  if (m->nu != n) {
    fail(path, "expected one actuator per joint: nu = " + std::to_string(m->nu) +
                   ", nv - 6 = " + std::to_string(n));
  }
  model.q_min_.resize(n);
  model.q_max_.resize(n);
  model.tau_max_.resize(n);
  model.joint_names_.resize(n);
  for (int i = 0; i < n; ++i) {
    const int joint = m->actuator_trnid[2 * i];
    const char* act_name = mj_id2name(m, mjOBJ_ACTUATOR, i);
    std::string act = act_name ? act_name : "";
    if (act.empty())
      act.append("index ").append(std::to_string(i));
    if (m->actuator_trntype[i] != mjTRN_JOINT || joint < 0 ||
        m->jnt_dofadr[joint] != kBaseDofs + i) {
      fail(path, "actuator '" + act + "' (index " + std::to_string(i) +
                     "): must drive the joint of dof " + std::to_string(kBaseDofs + i) +
                     " (actuator order = dof order)");
    }
    if (m->actuator_gear[6 * i] != 1.0 || m->actuator_gainprm[mjNGAIN * i] != 1.0 ||
        m->actuator_biastype[i] != mjBIAS_NONE || m->actuator_dyntype[i] != mjDYN_NONE) {
      fail(path, "actuator '" + act + "': expected a <motor> with gear 1 (ctrl = torque)");
    }
    if (!m->actuator_ctrllimited[i] ||
        m->actuator_ctrlrange[2 * i] != -m->actuator_ctrlrange[2 * i + 1] ||
        m->actuator_ctrlrange[2 * i + 1] <= 0) {
      fail(path, "actuator '" + act + "': expected a symmetric ctrlrange (-tau_max, tau_max)");
    }
    model.tau_max_[i] = m->actuator_ctrlrange[2 * i + 1];
    if (m->jnt_limited[joint]) {
      model.q_min_[i] = m->jnt_range[2 * joint];
      model.q_max_[i] = m->jnt_range[2 * joint + 1];
    } else {
      model.q_min_[i] = -INFINITY;
      model.q_max_[i] = INFINITY;
    }
    model.joint_names_[i] = mj_id2name(m, mjOBJ_JOINT, joint);
  }

  for (Site site : kAllSites) {
    const std::string& name = detail::site_name(sites, site);
    const int id = mj_name2id(m, mjOBJ_SITE, name.c_str());
    if (id < 0) {
      if (!description.file.empty()) {
        throw std::invalid_argument(
            description.where(std::string("sites.") + site_role_name(site)) + ": the model '" +
            path + "' has no site '" + name + "' (expected the name of one of its sites; " +
            site_list(m) + ")");
      }
      fail(path, "missing site '" + name + "' (role " + site_role_name(site) +
                     "; rename it in robot::SiteMap or a robot description's sites:)");
    }
    model.site_ids_[static_cast<int>(site)] = id;
  }
  for (int i = 0; i < 2; ++i) {
    const Site site = i == 0 ? Site::kLeftSole : Site::kRightSole;
    const SoleSpec& spec = description.soles[i];
    const std::string field = std::string("soles.") + (i == 0 ? "left" : "right");
    const int site_id = model.site_id(site);
    if (!spec.geom.empty()) {
      const int g = mj_name2id(m, mjOBJ_GEOM, spec.geom.c_str());
      if (g < 0) {
        throw std::invalid_argument(description.where(field + ".geom") +
                                    ": the model has no geom '" + spec.geom +
                                    "' (expected a box geom of the foot)");
      }
      if (!is_sole_box(m, g, site_id)) {
        throw std::invalid_argument(
            description.where(field + ".geom") + ": geom '" + spec.geom +
            "' is not a box of the sole site's body whose bottom face is centred on site '" +
            mj_id2name(m, mjOBJ_SITE, site_id) +
            "' (give the sole's size instead, or move the site to the box's bottom face)");
      }
      model.sole_geoms_[i] = g;
    } else if (spec.size) {
      model.sole_geoms_[i] = sole_box(m, site_id);  // -1 if the foot has no such box
    } else {
      model.sole_geoms_[i] = find_sole_geom(m, site_id, path);
    }
  }
  auto half_size = [&](int i) -> Eigen::Vector2d {
    if (description.soles[i].size)
      return 0.5 * *description.soles[i].size;
    const double* size = m->geom_size + 3 * model.sole_geoms_[i];
    return Eigen::Vector2d(size[0], size[1]);
  };
  const Eigen::Vector2d left = half_size(0), right = half_size(1);
  if ((left - right).cwiseAbs().maxCoeff() > 1e-9)
    fail(path, "left and right sole boxes differ in size");
  model.sole_half_size_ = left;

  model.mass_ = 0.0;
  for (int b = 1; b < m->nbody; ++b)
    model.mass_ += m->body_mass[b];
  model.resolve_description();
  return model;
}

Eigen::Vector3d Model::gravity() const {
  return Eigen::Vector3d(mj_->opt.gravity[0], mj_->opt.gravity[1], mj_->opt.gravity[2]);
}

int Model::site_id(const std::string& name) const {
  const int id = mj_name2id(mj_.get(), mjOBJ_SITE, name.c_str());
  if (id < 0) {
    throw std::invalid_argument("robot model '" + path_ + "': no site named '" + name + "'");
  }
  return id;
}

const std::string& Model::site_name(Site site) const {
  return detail::site_name(sites_, site);
}

int Model::sole_body_id(Site sole) const {
  return mj_->site_bodyid[site_id(sole)];
}

int Model::sole_geom_id(Site sole) const {
  if (sole == Site::kLeftSole)
    return sole_geoms_[0];
  if (sole == Site::kRightSole)
    return sole_geoms_[1];
  throw std::invalid_argument(std::string("sole_geom_id: site role '") + site_role_name(sole) +
                              "' is not a sole (expected left_sole or right_sole)");
}

int Model::actuated_index(const std::string& joint_name) const {
  for (std::size_t i = 0; i < joint_names_.size(); ++i) {
    if (joint_names_[i] == joint_name)
      return static_cast<int>(i);
  }
  throw std::invalid_argument("robot model '" + path_ + "': no actuated joint named '" +
                              joint_name + "'");
}

Eigen::VectorXd Model::keyframe(const std::string& name) const {
  const int key = mj_name2id(mj_.get(), mjOBJ_KEY, name.c_str());
  if (key < 0) {
    throw std::invalid_argument("robot model '" + path_ + "': no keyframe named '" + name + "'");
  }
  return Eigen::Map<const Eigen::VectorXd>(mj_->key_qpos + key * mj_->nq, mj_->nq);
}

bool Walking::is_derived(std::string_view field) const {
  return std::find(derived.begin(), derived.end(), field) != derived.end();
}

Walking derive_walking(const WalkingSpec& given, double stance_width, double leg_length,
                       double standing_com_height, const Eigen::Vector2d& sole_half_size,
                       double gravity) {
  Walking w;
  w.leg_length = leg_length;
  w.standing_com_height = standing_com_height;
  w.standing_stance_width = stance_width;
  auto take = [&w](const char* name, const auto& value, auto derived) {
    if (value)
      return *value;
    w.derived.emplace_back(name);
    return derived;
  };
  // The rules (docs/robot.md "Walking geometry"): the feet stand as the keyframe has them; the
  // narrowest step keeps the soles apart by the preview's foot clearance; step lengths and
  // heights are fractions of the leg; the CoP box keeps 4 cm (at least 40 % of the sole) from
  // the sole's edges; a step lasts about 2.8 sqrt(h/g) (0.8 s at 0.81 m), on the 0.1 s grid of
  // the preview.
  constexpr double kFootClearance = 0.02;  // m, walk::PreviewConfig::foot_clearance
  constexpr double kGrid = 0.1;            // s, walk::PreviewConfig::interval
  w.stance_width = take("stance_width", given.stance_width, stance_width);
  const double narrowest = std::max(w.stance_width, 2.0 * sole_half_size.y() + kFootClearance);
  const double L = leg_length;
  w.step_length_range =
      take("step_length_range", given.step_length_range, Eigen::Vector2d(-0.28 * L, 0.28 * L));
  w.step_width_range = take("step_width_range", given.step_width_range,
                            Eigen::Vector2d(narrowest, narrowest + 0.15 * L));
  w.recovery_step_length_range =
      take("recovery_step_length_range", given.recovery_step_length_range,
           Eigen::Vector2d(std::min(-0.35 * L, w.step_length_range[0]),
                           std::max(0.5 * L, w.step_length_range[1])));
  w.recovery_step_width_range =
      take("recovery_step_width_range", given.recovery_step_width_range,
           Eigen::Vector2d(w.step_width_range[0],
                           std::max(w.step_width_range[0] + 0.3 * L, w.step_width_range[1])));
  w.step_height = take("step_height", given.step_height, 0.1 * L);
  w.com_height = take("com_height", given.com_height, standing_com_height);
  w.double_support = take("double_support", given.double_support, kGrid);
  const double single =
      std::max(3.0, std::round(2.44 * std::sqrt(w.com_height / gravity) / kGrid)) * kGrid;
  w.step_duration = take("step_duration", given.step_duration, single + w.double_support);
  w.cop_half_size = take(
      "cop_half_size", given.cop_half_size,
      Eigen::Vector2d((sole_half_size.array() - 0.04).max(0.4 * sole_half_size.array()).matrix()));
  return w;
}

bool is_ancestor_or_self(const mjModel* m, int ancestor, int body) {
  for (int b = body; b > 0; b = m->body_parentid[b]) {
    if (b == ancestor)
      return true;
  }
  return ancestor == 0;
}

// How far the leg of sole `site` can turn its foot in (towards the other foot: clockwise seen
// from above for the left foot) from the keyframe in `data`: the range left to its hinge nearest
// the root whose axis is vertical there (within 25 degrees), +inf without one or unlimited.
double hip_turn_in(const mjModel* m, const mjData* data, int site, int root, bool left) {
  int hip = -1;
  for (int b = m->site_bodyid[site]; b > 0 && b != root; b = m->body_parentid[b]) {
    for (int j = m->body_jntadr[b]; j >= 0 && j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
      if (m->jnt_type[j] == mjJNT_HINGE && std::abs(data->xaxis[3 * j + 2]) > 0.9)
        hip = j;
    }
  }
  if (hip < 0 || !m->jnt_limited[hip])
    return std::numeric_limits<double>::infinity();
  const double q = data->qpos[m->jnt_qposadr[hip]];
  const double low = m->jnt_range[2 * hip], high = m->jnt_range[2 * hip + 1];
  // Turning in is a negative yaw for the left foot, a positive one for the right.
  const bool up = data->xaxis[3 * hip + 2] > 0.0;
  return (up == left) ? q - low : high - q;
}

SiteChain chain_below(const mjModel* m, int site, int stop_body) {
  SiteChain chain;
  chain.length = Eigen::Map<const Eigen::Vector3d>(m->site_pos + 3 * site).norm();
  int body = m->site_bodyid[site];
  while (body > 0 && !is_ancestor_or_self(m, m->body_parentid[body], stop_body)) {
    chain.length += Eigen::Map<const Eigen::Vector3d>(m->body_pos + 3 * body).norm();
    body = m->body_parentid[body];
  }
  chain.top_body = body;
  return chain;
}

Eigen::VectorXd Model::standing_q() const {
  if (keyframe_.empty())
    return Eigen::Map<const Eigen::VectorXd>(mj_->qpos0, mj_->nq);
  return keyframe(keyframe_);
}

const std::vector<int>& Model::joint_group(std::string_view group) const {
  const auto it = groups_.find(group);
  if (it == groups_.end()) {
    throw std::invalid_argument("robot model '" + path_ + "': no joint group '" +
                                std::string(group) + "' (expected legs, arms, torso or neck)");
  }
  return it->second;
}

bool Model::joint_group_derived(std::string_view group) const {
  return std::find(derived_groups_.begin(), derived_groups_.end(), group) != derived_groups_.end();
}

void Model::resolve_description() {
  const mjModel* m = mj_.get();
  const Description& d = description_;
  // The standing keyframe.
  if (!d.keyframe.empty()) {
    if (mj_name2id(m, mjOBJ_KEY, d.keyframe.c_str()) < 0) {
      std::string keys;
      for (int k = 0; k < m->nkey; ++k)
        keys += std::string(k ? ", " : "") + mj_id2name(m, mjOBJ_KEY, k);
      throw std::invalid_argument(d.where("keyframe") + ": the model has no keyframe '" +
                                  d.keyframe +
                                  "' (its keyframes: " + (keys.empty() ? "none" : keys) + ")");
    }
    keyframe_ = d.keyframe;
  } else if (m->nkey > 0) {
    const char* name = mj_id2name(m, mjOBJ_KEY, 0);
    keyframe_ = name ? name : "";
  }

  // Joint groups: the given ones, the rest from the tree (without the given joints).
  const int na = num_actuated();
  std::vector<bool> taken(na, false);
  for (const auto& [group, names] : d.joint_groups) {
    std::vector<int>& out = groups_[group];
    for (std::size_t k = 0; k < names.size(); ++k) {
      const auto it = std::find(joint_names_.begin(), joint_names_.end(), names[k]);
      if (it == joint_names_.end()) {
        throw std::invalid_argument(
            d.where("joint_groups." + group + "[" + std::to_string(k) + "]") +
            ": the model has no actuated joint '" + names[k] +
            "' (expected one of its actuated joints, see `poise info`)");
      }
      const int i = static_cast<int>(it - joint_names_.begin());
      out.push_back(i);
      taken[i] = true;
    }
  }
  const int body_of[kSiteCount] = {
      m->site_bodyid[site_id(Site::kLeftSole)],  m->site_bodyid[site_id(Site::kRightSole)],
      m->site_bodyid[site_id(Site::kRightHand)], m->site_bodyid[site_id(Site::kLeftHand)],
      m->site_bodyid[site_id(Site::kTorso)],     m->site_bodyid[site_id(Site::kHead)]};
  const int left_sole = body_of[0], right_sole = body_of[1], right_hand = body_of[2],
            left_hand = body_of[3], torso = body_of[4], head = body_of[5];
  for (std::string_view group : kJointGroups) {
    if (groups_.count(group))
      continue;
    std::vector<int>& out = groups_[std::string(group)];
    derived_groups_.emplace_back(group);
    for (int i = 0; i < na; ++i) {
      if (taken[i])
        continue;
      const int b = m->jnt_bodyid[m->dof_jntid[kBaseDofs + i]];
      const bool legs =
          is_ancestor_or_self(m, b, left_sole) || is_ancestor_or_self(m, b, right_sole);
      const bool arms =
          (is_ancestor_or_self(m, b, right_hand) || is_ancestor_or_self(m, b, left_hand)) &&
          !is_ancestor_or_self(m, b, head);
      const bool neck = is_ancestor_or_self(m, b, head) && !is_ancestor_or_self(m, b, torso);
      const bool trunk = is_ancestor_or_self(m, b, torso) && !legs;
      if ((group == "legs" && legs) || (group == "arms" && arms && !legs) ||
          (group == "neck" && neck && !legs) || (group == "torso" && trunk))
        out.push_back(i);
    }
  }

  // The walking geometry, measured in the standing keyframe.
  mjData* data = mj_makeData(m);
  if (data == nullptr)
    fail(path_, "mj_makeData failed");
  const Eigen::VectorXd q = standing_q();
  for (int i = 0; i < m->nq; ++i)
    data->qpos[i] = q[i];
  mj_kinematics(m, data);
  mj_comPos(m, data);
  const int ls = site_id(Site::kLeftSole), rs = site_id(Site::kRightSole);
  const Eigen::Map<const Eigen::Vector3d> pl(data->site_xpos + 3 * ls),
      pr(data->site_xpos + 3 * rs);
  // The left sole's y axis (the site frame's second column; site_xmat is row-major).
  const Eigen::Vector3d y_left(data->site_xmat[9 * ls + 1], data->site_xmat[9 * ls + 4],
                               data->site_xmat[9 * ls + 7]);
  const double stance = std::abs((pl - pr).dot(y_left));
  const double ground = 0.5 * (pl.z() + pr.z());
  const double com_height = data->subtree_com[2] - ground;
  fall_height_ = d.fall_height.value_or(0.6 * (data->xpos[3 * root_body_ + 2] - ground));
  const double turn_in = std::min(hip_turn_in(m, data, ls, root_body_, /*left=*/true),
                                  hip_turn_in(m, data, rs, root_body_, /*left=*/false));
  mj_deleteData(data);
  const double leg = chain_below(m, ls, root_body_).length;
  walking_ = derive_walking(d.walking, stance, leg, com_height, sole_half_size_, gravity().norm());
  walking_.arm_length = chain_below(m, site_id(Site::kRightHand), head).length;
  walking_.hip_turn_in = turn_in;
}

}  // namespace poise::robot

namespace poise::robot::detail {

mjModel* load_model_file(const Description& d, char* error, int error_size) {
  // One load at a time: a URDF's completion reads MuJoCo's global "last loaded model" back
  // (mj_saveLastXML), which a load in another thread would replace.
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  const std::string path = d.model.string();
  if (d.model.extension() == ".urdf")
    return load_urdf(d, error, error_size);
  if (!d.keyframe_joints.empty()) {
    throw std::invalid_argument(d.where("keyframe_joints") +
                                ": only for a URDF model (expected the standing keyframe as a "
                                "<key> of the MJCF '" +
                                path + "', named in keyframe:)");
  }
  if (d.site_bodies.empty())
    return mj_loadXML(path.c_str(), nullptr, error, error_size);
  std::ifstream in(d.model);
  if (!in)
    return mj_loadXML(path.c_str(), nullptr, error, error_size);  // MuJoCo's own message
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  for (const auto& [role, point] : d.site_bodies) {
    // The opening tag of the body (any attribute order, either quote).
    std::string name_pattern;
    for (char c : point.body) {
      if (std::strchr("\\^$.|?*+()[]{}", c) != nullptr)
        name_pattern += '\\';
      name_pattern += c;
    }
    const std::regex tag("<body\\b[^>]*\\bname\\s*=\\s*[\"']" + name_pattern + "[\"'][^>]*>");
    std::smatch match;
    if (!std::regex_search(text, match, tag)) {
      throw std::invalid_argument(d.where("sites." + role) +
                                  ": the model file has no <body name=\"" + point.body +
                                  "\"> (expected a body of " + path +
                                  " itself; in an included file, add the <site> "
                                  "there)");
    }
    std::ostringstream site;
    site.precision(17);
    site << "<site name=\"" << detail::body_site_name(role) << "\" pos=\"" << point.offset.x()
         << " " << point.offset.y() << " " << point.offset.z() << "\" size=\"0.01\"/>";
    std::string open = match.str();
    const auto at = static_cast<std::size_t>(match.position(0));
    if (open.size() >= 2 && open[open.size() - 2] == '/') {  // <body .../>: give it a body
      open.erase(open.size() - 2, 1);
      text.replace(at, match.length(0), open + site.str() + "</body>");
    } else {
      text.insert(at + match.length(0), site.str());
    }
  }
  return load_text(d.model, text, error, error_size);
}

mjModel* load_text(const std::filesystem::path& path, const std::string& text, char* error,
                   int error_size) {
  // MuJoCo strips the folder for the lookup in the VFS and keeps it for the model's assets.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const std::string name = path.filename().string();
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(text.size())) != 0) {
    std::snprintf(error, static_cast<std::size_t>(error_size), "cannot stage the model in memory");
    return nullptr;
  }
  std::memcpy(vfs->filedata[vfs->nfile - 1], text.data(), text.size());
  mjModel* m = mj_loadXML(path.string().c_str(), vfs.get(), error, error_size);
  mj_deleteVFS(vfs.get());
  return m;
}

}  // namespace poise::robot::detail
