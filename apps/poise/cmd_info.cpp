// `poise info [MODEL]`: one JSON object describing a robot model (mass, sizes, standing height,
// CoM and sites in the default keyframe).
#include <mujoco/mujoco.h>

#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "command.hpp"
#include "poise/robot/data.hpp"
#include "poise/robot/data_dir.hpp"
#include "poise/robot/model.hpp"

namespace {

// Highest point of any geom (its bounding sphere for round shapes, exact for boxes) minus the
// floor (z = 0); geoms of the world body (the floor) are skipped.
double standing_height(const mjModel* m, const mjData* d) {
  double top = -1e9;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == 0)
      continue;
    const double* size = m->geom_size + 3 * g;
    const double* R = d->geom_xmat + 9 * g;  // row-major, columns = geom axes in world
    double half_z = 0.0;
    switch (m->geom_type[g]) {
      case mjGEOM_BOX:
        half_z = std::abs(R[6]) * size[0] + std::abs(R[7]) * size[1] + std::abs(R[8]) * size[2];
        break;
      case mjGEOM_SPHERE:
        half_z = size[0];
        break;
      case mjGEOM_CAPSULE:
        half_z = std::abs(R[8]) * size[1] + size[0];
        break;
      default:
        half_z = m->geom_rbound[g];
    }
    top = std::max(top, d->geom_xpos[3 * g + 2] + half_z);
  }
  return top;
}

int run_info(const std::string& model_arg, const std::string& keyframe_name) {
  const std::string path =
      model_arg.empty() ? poise::robot::default_model_path().string() : model_arg;
  const poise::robot::Model model = poise::robot::Model::load(path);
  const mjModel* m = model.mj();
  const Eigen::VectorXd q =
      m->nkey > 0 || !keyframe_name.empty()
          ? model.keyframe(keyframe_name.empty() ? std::string(mj_id2name(m, mjOBJ_KEY, 0))
                                                 : keyframe_name)
          : Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq));
  poise::robot::Data data(model);
  data.update(q, Eigen::VectorXd::Zero(model.nv()));

  nlohmann::json out;
  out["model"] = path;
  out["mass"] = model.mass();
  out["nq"] = model.nq();
  out["nv"] = model.nv();
  out["actuated"] = model.num_actuated();
  out["timestep"] = model.timestep();
  out["keyframe"] =
      m->nkey > 0 ? (keyframe_name.empty() ? mj_id2name(m, mjOBJ_KEY, 0) : keyframe_name.c_str())
                  : "qpos0";
  out["height"] = standing_height(m, data.mj());
  out["com"] = {data.com().x(), data.com().y(), data.com().z()};
  out["sole_half_size"] = {model.sole_half_size().x(), model.sole_half_size().y()};
  nlohmann::json sites = nlohmann::json::object();
  for (poise::robot::Site s : poise::robot::kAllSites) {
    const auto& p = data.frame(s).p_world;
    sites[poise::robot::site_role_name(s)] = {{"name", model.site_name(s)},
                                              {"p_world", {p.x(), p.y(), p.z()}}};
  }
  out["sites"] = sites;
  nlohmann::json joints = nlohmann::json::array();
  for (int i = 0; i < model.num_actuated(); ++i) {
    joints.push_back({{"name", model.actuated_joint_names()[i]},
                      {"q_min", model.q_min()[i]},
                      {"q_max", model.q_max()[i]},
                      {"tau_max", model.tau_max()[i]}});
  }
  out["joints"] = joints;
  std::cout << out.dump(2) << "\n";
  return 0;
}

const bool registered = poise::app::register_command(
    {"info", "Print a robot model's mass, sizes, standing height, CoM and sites as JSON",
     [](CLI::App& sub) {
       auto path = std::make_shared<std::string>();
       auto key = std::make_shared<std::string>();
       sub.add_option("model", *path, "MJCF or URDF file (default: the HRP-2-like model)");
       sub.add_option("--keyframe", *key, "keyframe to stand in (default: the first one)");
       return [path, key]() { return run_info(*path, *key); };
     }});

}  // namespace
