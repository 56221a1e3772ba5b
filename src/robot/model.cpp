#include "poise/robot/model.hpp"

#include <cmath>
#include <stdexcept>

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

const std::string& mapped_name(const SiteMap& sites, Site site) {
  switch (site) {
    case Site::kLeftSole:
      return sites.left_sole;
    case Site::kRightSole:
      return sites.right_sole;
    case Site::kRightHand:
      return sites.right_hand;
    case Site::kLeftHand:
      return sites.left_hand;
    case Site::kTorso:
      return sites.torso;
    case Site::kHead:
      return sites.head;
  }
  throw std::invalid_argument("unknown site role");
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("robot model '" + path + "': " + what);
}

// The sole geom: the box of the sole's body whose bottom face contains the sole site.
int find_sole_geom(const mjModel* m, int site, const std::string& path) {
  const int body = m->site_bodyid[site];
  int best = -1;
  double best_distance = 1e9;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body || m->geom_type[g] != mjGEOM_BOX)
      continue;
    // bottom face centre of the box in the body frame (boxes are axis-aligned in their body)
    const double* pos = m->geom_pos + 3 * g;
    const double bottom_z = pos[2] - m->geom_size[3 * g + 2];
    const double* site_pos = m->site_pos + 3 * site;
    const double d = std::abs(bottom_z - site_pos[2]) + std::abs(pos[0] - site_pos[0]) +
                     std::abs(pos[1] - site_pos[1]);
    if (d < best_distance) {
      best_distance = d;
      best = g;
    }
  }
  if (best < 0 || best_distance > 1e-6) {
    fail(path, std::string("no box geom whose bottom face is centred on sole site '") +
                   mj_id2name(m, mjOBJ_SITE, site) + "' (expected one in body '" +
                   mj_id2name(m, mjOBJ_BODY, body) + "')");
  }
  return best;
}

}  // namespace

Model Model::load(const std::string& path, const SiteMap& sites) {
  char error[1000] = "";
  mjModel* raw = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (raw == nullptr)
    fail(path, std::string("cannot load: ") + error);
  return from_mj(std::shared_ptr<mjModel>(raw, MjModelDeleter{}), path, sites);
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
  return from_mj(std::move(copy), path_, sites_);
}

Model Model::from_mj(std::shared_ptr<mjModel> mj, const std::string& path, const SiteMap& sites) {
  Model model;
  model.mj_ = std::move(mj);
  model.path_ = path;
  model.sites_ = sites;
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
    const std::string& name = mapped_name(sites, site);
    const int id = mj_name2id(m, mjOBJ_SITE, name.c_str());
    if (id < 0) {
      fail(path, "missing site '" + name + "' (role " + site_role_name(site) +
                     "; rename it in robot::SiteMap)");
    }
    model.site_ids_[static_cast<int>(site)] = id;
  }
  model.sole_geoms_[0] = find_sole_geom(m, model.site_id(Site::kLeftSole), path);
  model.sole_geoms_[1] = find_sole_geom(m, model.site_id(Site::kRightSole), path);
  const double* size_left = m->geom_size + 3 * model.sole_geoms_[0];
  const double* size_right = m->geom_size + 3 * model.sole_geoms_[1];
  if (std::abs(size_left[0] - size_right[0]) > 1e-9 ||
      std::abs(size_left[1] - size_right[1]) > 1e-9) {
    fail(path, "left and right sole boxes differ in size");
  }
  model.sole_half_size_ = Eigen::Vector2d(size_left[0], size_left[1]);

  model.mass_ = 0.0;
  for (int b = 1; b < m->nbody; ++b)
    model.mass_ += m->body_mass[b];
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
  return mapped_name(sites_, site);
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

}  // namespace poise::robot
