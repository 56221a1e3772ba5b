// `poise info [ROBOT]`: one JSON object describing a robot (a description or a model file): mass,
// sizes, standing height, CoM and sites in the standing keyframe, and the description as
// resolved, each walking value with `derived` (from the model) and what the model alone gives.
// `poise info --check ROBOT`: what is missing or inconsistent, each with its fix.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "command.hpp"
#include "poise/robot/data.hpp"
#include "poise/robot/data_dir.hpp"
#include "poise/robot/description.hpp"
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

nlohmann::json pair(const Eigen::Vector2d& v) {
  return {v.x(), v.y()};
}

// Every walking value: as resolved, whether it was derived, and what the model alone gives.
nlohmann::json walking_json(const poise::robot::Model& model) {
  const poise::robot::Walking& w = model.walking();
  const poise::robot::Walking d =
      poise::robot::derive_walking({}, w.standing_stance_width, w.leg_length, w.standing_com_height,
                                   model.sole_half_size(), model.gravity().norm());
  nlohmann::json out = nlohmann::json::object();
  auto put = [&](const char* name, nlohmann::json value, nlohmann::json model_value) {
    out[name] = {{"value", value}, {"derived", w.is_derived(name)}, {"from_model", model_value}};
  };
  put("stance_width", w.stance_width, d.stance_width);
  put("step_length_range", pair(w.step_length_range), pair(d.step_length_range));
  put("step_width_range", pair(w.step_width_range), pair(d.step_width_range));
  put("recovery_step_length_range", pair(w.recovery_step_length_range),
      pair(d.recovery_step_length_range));
  put("recovery_step_width_range", pair(w.recovery_step_width_range),
      pair(d.recovery_step_width_range));
  put("step_height", w.step_height, d.step_height);
  put("com_height", w.com_height, d.com_height);
  put("step_duration", w.step_duration, d.step_duration);
  put("double_support", w.double_support, d.double_support);
  put("cop_half_size", pair(w.cop_half_size), pair(d.cop_half_size));
  out["measured"] = {{"leg_length", w.leg_length},
                     {"standing_com_height", w.standing_com_height},
                     {"standing_stance_width", w.standing_stance_width},
                     {"arm_length", w.arm_length},
                     {"hip_turn_in", std::isfinite(w.hip_turn_in) ? nlohmann::json(w.hip_turn_in)
                                                                  : nlohmann::json(nullptr)}};
  return out;
}

int run_info(const std::string& model_arg, const std::string& keyframe_name) {
  const std::string path =
      model_arg.empty() ? poise::robot::default_model_path().string() : model_arg;
  const poise::robot::Model model = poise::robot::Model::load(path);
  const mjModel* m = model.mj();
  const std::string key = keyframe_name.empty() ? model.standing_keyframe() : keyframe_name;
  const Eigen::VectorXd q = key.empty() ? model.standing_q() : model.keyframe(key);
  poise::robot::Data data(model);
  data.update(q, Eigen::VectorXd::Zero(model.nv()));

  const poise::robot::Description& desc = model.description();
  nlohmann::json out;
  out["robot"] = desc.name;
  out["description"] = desc.file.string();
  out["model"] = model.path();
  out["mass"] = model.mass();
  out["nq"] = model.nq();
  out["nv"] = model.nv();
  out["actuated"] = model.num_actuated();
  out["timestep"] = model.timestep();
  out["keyframe"] = key.empty() ? std::string("qpos0") : key;
  out["height"] = standing_height(m, data.mj());
  out["com"] = {data.com().x(), data.com().y(), data.com().z()};
  out["sole_half_size"] = pair(model.sole_half_size());
  nlohmann::json soles = nlohmann::json::object();
  for (int i = 0; i < 2; ++i) {
    const auto site = i == 0 ? poise::robot::Site::kLeftSole : poise::robot::Site::kRightSole;
    const int g = model.sole_geom_id(site);
    soles[i == 0 ? "left" : "right"] = {
        {"geom", g >= 0 && mj_id2name(m, mjOBJ_GEOM, g)
                     ? nlohmann::json(mj_id2name(m, mjOBJ_GEOM, g))
                     : (g >= 0 ? nlohmann::json("#" + std::to_string(g)) : nlohmann::json())},
        {"size", pair(2.0 * model.sole_half_size())},
        {"given", desc.soles[i].size.has_value()}};
  }
  out["soles"] = soles;
  nlohmann::json sites = nlohmann::json::object();
  for (poise::robot::Site s : poise::robot::kAllSites) {
    const auto& p = data.frame(s).p_world;
    sites[poise::robot::site_role_name(s)] = {{"name", model.site_name(s)},
                                              {"p_world", {p.x(), p.y(), p.z()}}};
  }
  out["sites"] = sites;
  nlohmann::json groups = nlohmann::json::object();
  for (std::string_view g : poise::robot::kJointGroups) {
    nlohmann::json names = nlohmann::json::array();
    for (int i : model.joint_group(g))
      names.push_back(model.actuated_joint_names()[i]);
    groups[std::string(g)] = {{"joints", names}, {"derived", model.joint_group_derived(g)}};
  }
  out["joint_groups"] = groups;
  out["walking"] = walking_json(model);
  out["fall_height"] = {{"value", model.fall_height()}, {"derived", model.fall_height_derived()}};
  nlohmann::json joints = nlohmann::json::array();
  for (int i = 0; i < model.num_actuated(); ++i) {
    joints.push_back({{"name", model.actuated_joint_names()[i]},
                      {"q_min", model.q_min()[i]},
                      {"q_max", model.q_max()[i]},
                      {"tau_max", model.tau_max()[i]},
                      {"armature", m->dof_armature[poise::robot::kBaseDofs + i]}});
  }
  out["joints"] = joints;
  std::cout << out.dump(2) << "\n";
  return 0;
}

// Exit status 0: nothing found; 1: only warnings (it loads and walks, something is off);
// 2: the robot cannot be loaded.
int run_check(const std::string& model_arg) {
  const std::string path =
      model_arg.empty() ? poise::robot::default_model_path().string() : model_arg;
  const std::vector<poise::robot::CheckItem> items = poise::robot::check_robot(path);
  bool fatal = false;
  for (const auto& item : items) {
    fatal = fatal || item.fatal;
    std::cout << (item.fatal ? "error:   " : "warning: ") << item.what << "\n"
              << "  fix:   " << item.fix << "\n";
  }
  if (items.empty())
    std::cout << path << ": ok (no problem found)\n";
  else
    std::cout << path << ": " << items.size() << " problem(s)" << (fatal ? ", cannot load" : "")
              << "\n";
  return items.empty() ? 0 : (fatal ? 2 : 1);
}

const bool registered = poise::app::register_command(
    {"info",
     "Print a robot (description or model file) as resolved, as JSON; --check lists its "
     "problems",
     [](CLI::App& sub) {
       auto path = std::make_shared<std::string>();
       auto key = std::make_shared<std::string>();
       auto check = std::make_shared<bool>(false);
       sub.add_option("robot", *path,
                      "robot.yaml or MJCF/URDF file (default: the HRP-2-like robot)");
       sub.add_option("--keyframe", *key, "keyframe to stand in (default: the standing one)");
       sub.add_flag("--check", *check,
                    "list what is missing or inconsistent, each with its fix (exit 1: "
                    "warnings, 2: errors)");
       return [path, key, check]() { return *check ? run_check(*path) : run_info(*path, *key); };
     }});

}  // namespace
