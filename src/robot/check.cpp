// `poise info --check`: what keeps a robot from being controlled, each with its fix. The checks
// look at the raw mjModel so that every problem is listed, not only the first one
// Model::load() would throw for.
#include <mujoco/mujoco.h>

#include <cmath>
#include <memory>
#include <sstream>

#include "poise/robot/description.hpp"
#include "poise/robot/model.hpp"

#include "load.hpp"
#include "sole_box.hpp"

namespace poise::robot {

namespace {

std::string fmt(double x) {
  std::ostringstream out;
  out.precision(4);
  out << x;
  return out.str();
}

const char* name_or(const mjModel* m, mjtObj type, int id, const char* fallback) {
  const char* n = mj_id2name(m, type, id);
  return n ? n : fallback;
}

void check_actuators(const mjModel* m, std::vector<CheckItem>& out) {
  if (m->njnt < 1 || m->jnt_type[0] != mjJNT_FREE || m->jnt_bodyid[0] < 1) {
    out.push_back({true, "the first joint is not a free joint of the root body",
                   "make the pelvis (the root body) float: <freejoint/> as its first child"});
  }
  for (int j = 1; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) {
      out.push_back(
          {true,
           std::string("joint '") + name_or(m, mjOBJ_JOINT, j, "?") + "' is a ball or free joint",
           "only the root may be free; split it into hinges"});
    }
    if (m->dof_damping[m->jnt_dofadr[j]] != 0.0 || m->dof_frictionloss[m->jnt_dofadr[j]] != 0.0) {
      out.push_back({false,
                     std::string("joint '") + name_or(m, mjOBJ_JOINT, j, "?") +
                         "' has damping or friction loss the controller does not model",
                     "set damping=\"0\" frictionloss=\"0\" (or accept the model error)"});
    }
  }
  const bool floating = m->njnt > 0 && m->jnt_type[0] == mjJNT_FREE;
  const int n = m->nv - (floating ? kBaseDofs : 0);
  if (m->nu != n) {
    out.push_back(
        {true, "nu = " + std::to_string(m->nu) + " actuators for " + std::to_string(n) + " joints",
         "give every joint one <motor joint=\"...\" gear=\"1\"/>, in dof order"});
  }
  for (int i = 0; i < m->nu; ++i) {
    const int joint = m->actuator_trnid[2 * i];
    // Named by the actuator's name, else by the joint it drives.
    std::string act = name_or(m, mjOBJ_ACTUATOR, i, "");
    if (act.empty() && m->actuator_trntype[i] == mjTRN_JOINT && joint >= 0)
      act = name_or(m, mjOBJ_JOINT, joint, "");
    if (act.empty())
      act = "#" + std::to_string(i);
    if (m->actuator_trntype[i] != mjTRN_JOINT || joint < 0 ||
        m->jnt_dofadr[joint] != kBaseDofs + i) {
      out.push_back({true,
                     "actuator '" + act + "' (index " + std::to_string(i) +
                         ") does not drive dof " + std::to_string(kBaseDofs + i),
                     "list the motors in the order of the joints (dof order)"});
    }
    if (m->actuator_gear[6 * i] != 1.0 || m->actuator_gainprm[mjNGAIN * i] != 1.0 ||
        m->actuator_biastype[i] != mjBIAS_NONE || m->actuator_dyntype[i] != mjDYN_NONE) {
      out.push_back({true,
                     "actuator '" + act + "' is not a gear-1 motor (gear " +
                         fmt(m->actuator_gear[6 * i]) + ")",
                     "use <motor gear=\"1\"> with ctrlrange = the joint torque limit times the "
                     "gear ratio; the controller commands joint torques"});
    }
    if (!m->actuator_ctrllimited[i] ||
        m->actuator_ctrlrange[2 * i] != -m->actuator_ctrlrange[2 * i + 1] ||
        m->actuator_ctrlrange[2 * i + 1] <= 0) {
      out.push_back({true, "actuator '" + act + "' has no symmetric ctrlrange",
                     "set ctrllimited=\"true\" ctrlrange=\"-tau_max tau_max\" (N·m)"});
    }
  }
}

void check_sites(const mjModel* m, const Description& d, std::vector<CheckItem>& out,
                 bool& sites_ok) {
  sites_ok = true;
  const SiteMap& s = d.sites;
  const std::pair<const char*, const std::string*> roles[] = {
      {"left_sole", &s.left_sole}, {"right_sole", &s.right_sole}, {"right_hand", &s.right_hand},
      {"left_hand", &s.left_hand}, {"torso", &s.torso},           {"head", &s.head}};
  for (const auto& [role, name] : roles) {
    if (mj_name2id(m, mjOBJ_SITE, name->c_str()) >= 0)
      continue;
    sites_ok = false;
    out.push_back({true, std::string("site '") + *name + "' (role " + role + ") is missing",
                   std::string("add <site name=\"") + *name +
                       "\"/> to the right body, or name "
                       "the model's own site in the description: sites: {" +
                       role + ": ...}"});
  }
  if (!sites_ok)
    return;
  for (int i = 0; i < 2; ++i) {
    const std::string& name = i == 0 ? s.left_sole : s.right_sole;
    const int site = mj_name2id(m, mjOBJ_SITE, name.c_str());
    const SoleSpec& spec = d.soles[i];
    if (spec.size)
      continue;
    const int body = m->site_bodyid[site];
    bool found = false;
    for (int g = 0; g < m->ngeom && !found; ++g) {
      if (!spec.geom.empty() && spec.geom != name_or(m, mjOBJ_GEOM, g, ""))
        continue;
      found = detail::bottom_face_offset(m, g, site) <= detail::kSoleSiteTolerance;
    }
    if (!found) {
      out.push_back(
          {true,
           "sole site '" + name + "' is not at the centre of the bottom face of a box geom of " +
               "its body '" + name_or(m, mjOBJ_BODY, body, "?") + "'",
           "add a box geom (the sole) to that body and put the site at its bottom face centre, "
           "z up; or give the sole's size: soles: {" +
               std::string(i == 0 ? "left" : "right") + ": {size: [length, width]}}"});
    }
  }
}

void check_standing(const Model& model, std::vector<CheckItem>& out) {
  const mjModel* m = model.mj();
  if (model.standing_keyframe().empty()) {
    out.push_back({false, "the model has no keyframe: the robot would start in qpos0",
                   "add <keyframe><key name=\"stand\" qpos=\"...\"/></keyframe> with both feet "
                   "flat on z = 0 and name it in the description (keyframe: stand)"});
  }
  std::unique_ptr<mjData, void (*)(mjData*)> data(mj_makeData(m), mj_deleteData);
  const Eigen::VectorXd q = model.standing_q();
  for (int i = 0; i < m->nq; ++i)
    data->qpos[i] = q[i];
  mj_kinematics(m, data.get());
  mj_comPos(m, data.get());
  const std::string key =
      model.standing_keyframe().empty() ? std::string("qpos0") : model.standing_keyframe();
  double ground = 0.0;
  for (Site s : {Site::kLeftSole, Site::kRightSole}) {
    const int id = model.site_id(s);
    const double z = data->site_xpos[3 * id + 2];
    ground += 0.5 * z;
    const double tilt = std::acos(std::min(1.0, std::abs(data->site_xmat[9 * id + 8])));
    if (tilt > 0.5 * M_PI / 180.0) {
      out.push_back({false,
                     std::string("in keyframe '") + key + "' the " + site_role_name(s) +
                         " is tilted by " + fmt(tilt * 180.0 / M_PI) + " deg",
                     "change the ankle (and hip) angles of the keyframe so that the sole is "
                     "flat (its site's z axis vertical)"});
    }
    if (std::abs(z) > 1e-3) {
      out.push_back({false,
                     std::string("in keyframe '") + key + "' the " + site_role_name(s) +
                         " is at z = " + fmt(z) + " m, not on the ground",
                     "set the root height in the keyframe's qpos[2] to " + fmt(q[2] - z) +
                         " m (both soles on z = 0)"});
    }
  }
  // The CoM above the feet (a standing pose the controller can start from).
  const Eigen::Vector2d com(data->subtree_com[0], data->subtree_com[1]);
  const int l = model.site_id(Site::kLeftSole), r = model.site_id(Site::kRightSole);
  const Eigen::Vector2d mid(0.5 * (data->site_xpos[3 * l] + data->site_xpos[3 * r]),
                            0.5 * (data->site_xpos[3 * l + 1] + data->site_xpos[3 * r + 1]));
  if ((com - mid).norm() > model.sole_half_size().minCoeff()) {
    out.push_back({false,
                   "in keyframe '" + key + "' the CoM is " + fmt((com - mid).norm()) +
                       " m from the middle of the feet",
                   "stand the keyframe with the CoM above the feet (move the hips or the "
                   "torso)"});
  }
  const Eigen::VectorXd& lo = model.q_min();
  const Eigen::VectorXd& hi = model.q_max();
  for (int i = 0; i < model.num_actuated(); ++i) {
    const double a = q[kBaseCoordinates + i];
    if (a < lo[i] - 1e-9 || a > hi[i] + 1e-9) {
      out.push_back({false,
                     "in keyframe '" + key + "' joint '" + model.actuated_joint_names()[i] +
                         "' is outside its range",
                     "change the keyframe's angle or the joint's range"});
    }
  }
  // The walking geometry as given against the model.
  const Walking& w = model.walking();
  const Description& d = model.description();
  const double measured = std::abs(data->site_xpos[3 * l + 1] - data->site_xpos[3 * r + 1]);
  if (!w.is_derived("stance_width") && std::abs(w.stance_width - measured) > 0.005) {
    out.push_back({false,
                   d.where("walking.stance_width") + " = " + fmt(w.stance_width) +
                       " m, but the keyframe's feet stand " + fmt(measured) + " m apart",
                   "give walking.stance_width: " + fmt(measured) + " or leave it out"});
  }
  const double narrowest = 2.0 * model.sole_half_size().y() + 0.02;
  if (w.step_width_range[0] < narrowest - 1e-9) {
    out.push_back({false,
                   "walking.step_width_range starts at " + fmt(w.step_width_range[0]) +
                       " m: the soles (" + fmt(2.0 * model.sole_half_size().y()) +
                       " m wide) would touch",
                   "start it at " + fmt(narrowest) + " m or more"});
  }
  const double single = w.step_duration - w.double_support;
  if (std::abs(single / 0.1 - std::round(single / 0.1)) > 1e-6 ||
      std::abs(w.double_support / 0.1 - std::round(w.double_support / 0.1)) > 1e-6) {
    out.push_back({false,
                   "walking.step_duration " + fmt(w.step_duration) + " s and double_support " +
                       fmt(w.double_support) + " s are not multiples of the 0.1 s preview grid",
                   "round them to 0.1 s (or set controller.preview_interval to divide them)"});
  }
  if (m->opt.timestep > 0.005 + 1e-12) {
    out.push_back({false,
                   "the simulation timestep " + fmt(m->opt.timestep) +
                       " s is longer than the 5 ms control period",
                   "set <option timestep=\"0.001\"/> (5 substeps per control tick)"});
  }
}

}  // namespace

std::vector<CheckItem> check_robot(const std::filesystem::path& path) {
  std::vector<CheckItem> out;
  Description d;
  try {
    d = describe(path);
  } catch (const std::exception& e) {
    out.push_back({true, e.what(), "correct that field of the description (docs/robot.md)"});
    return out;
  }
  if (d.model.extension() == ".urdf") {
    // What the URDF and its description must give for Poise to complete MuJoCo's import.
    std::vector<CheckItem> missing = detail::urdf_problems(d);
    if (!missing.empty())
      return missing;
  }
  char error[1000] = "";
  std::unique_ptr<mjModel, void (*)(mjModel*)> raw(nullptr, mj_deleteModel);
  try {
    raw.reset(detail::load_model_file(d, error, sizeof(error)));
  } catch (const std::exception& e) {
    out.push_back({true, e.what(), "add the <site> to the model, or name an existing body"});
    return out;
  }
  if (!raw) {
    out.push_back({true, "MuJoCo cannot load '" + d.model.string() + "': " + error,
                   "fix the model file (MJCF, or URDF with a <mujoco> extension)"});
    return out;
  }
  check_actuators(raw.get(), out);
  bool sites_ok = false;
  check_sites(raw.get(), d, out, sites_ok);
  bool fatal = false;
  for (const CheckItem& item : out)
    fatal = fatal || item.fatal;
  if (fatal)
    return out;
  try {
    const Model model = Model::load(d);
    check_standing(model, out);
  } catch (const std::exception& e) {
    out.push_back({true, e.what(), "see docs/robot.md, \"Bringing your own robot\""});
  }
  return out;
}

}  // namespace poise::robot
