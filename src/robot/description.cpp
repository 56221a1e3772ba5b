// Reading robot descriptions (robot.yaml). Every error names the file, the line, the field and
// what was expected.
#include "poise/robot/description.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "poise/yaml/reader.hpp"
#include "roles.hpp"

namespace poise::robot {

namespace {

using yaml::Range;

// The shared YAML reader (poise/yaml/reader.hpp) plus the two value readers only robot.yaml has.
class Reader : public yaml::Reader {
 public:
  using yaml::Reader::Reader;

  // A non-empty text: a name or a file path.
  std::string non_empty_text(const YAML::Node& node, const std::string& field,
                             const std::string& what) const {
    if (!node.IsScalar() || node.Scalar().empty())
      expected(node, field, what);
    return node.Scalar();
  }

  // [a, b] with a < b; with `positive`, two positive numbers in either order.
  Eigen::Vector2d pair(const YAML::Node& node, const std::string& field, const std::string& what,
                       bool positive) const {
    if (!node.IsSequence() || node.size() != 2)
      expected(node, field, what);
    Eigen::Vector2d v;
    for (int i = 0; i < 2; ++i) {
      double x = 0.0;
      if (!node[i].IsScalar() || !YAML::convert<double>::decode(node[i], x) || !std::isfinite(x))
        expected(node, field, what);
      if (positive && !(x > 0.0))
        expected(node, field, what);
      v[i] = x;
    }
    if (!positive && !(v[0] < v[1]))
      expected(node, field, what);
    return v;
  }
};

// The role names, the keys of `sites:`.
std::vector<std::string> role_names() {
  std::vector<std::string> names;
  for (const Site s : kAllSites)
    names.emplace_back(site_role_name(s));
  return names;
}

bool is_description_file(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  return ext == ".yaml" || ext == ".yml";
}

std::filesystem::path normal(const std::filesystem::path& p) {
  std::error_code ec;
  const std::filesystem::path c = std::filesystem::weakly_canonical(p, ec);
  return ec ? std::filesystem::absolute(p).lexically_normal() : c;
}

void read_walking(const Reader& r, const YAML::Node& node, Description& d) {
  r.check_keys(node, "walking", walking_keys());
  WalkingSpec& w = d.walking;
  auto range = [&](const char* key, std::optional<Eigen::Vector2d>& out, bool nonnegative) {
    const YAML::Node n = node[key];
    if (!n)
      return;
    const std::string field = std::string("walking.") + key;
    out = r.pair(n, field,
                 nonnegative ? "[min, max] with 0 <= min < max, m" : "[min, max] with min < max, m",
                 false);
    if (nonnegative && (*out)[0] < 0.0)
      r.expected(n, field, "[min, max] with 0 <= min < max, m");
    d.origins[field] = r.where(n, field);
  };
  auto positive = [&](const char* key, std::optional<double>& out, const char* noun) {
    const YAML::Node n = node[key];
    if (!n)
      return;
    const std::string field = std::string("walking.") + key;
    out = r.number(n, field, Range::kPositive, noun);
    d.origins[field] = r.where(n, field);
  };
  positive("stance_width", w.stance_width, "number, m");
  range("step_length_range", w.step_length_range, false);
  range("step_width_range", w.step_width_range, true);
  range("recovery_step_length_range", w.recovery_step_length_range, false);
  range("recovery_step_width_range", w.recovery_step_width_range, true);
  positive("step_height", w.step_height, "number, m");
  positive("com_height", w.com_height, "number, m");
  positive("step_duration", w.step_duration, "number, s");
  if (const YAML::Node n = node["double_support"]) {
    w.double_support = r.number(n, "walking.double_support", Range::kAny, "number, s");
    if (*w.double_support < 0.0)
      r.expected(n, "walking.double_support", "a number >= 0, s");
    d.origins["walking.double_support"] = r.where(n, "walking.double_support");
  }
  if (const YAML::Node n = node["cop_half_size"]) {
    w.cop_half_size =
        r.pair(n, "walking.cop_half_size", "[half length, half width], both > 0, m", true);
    d.origins["walking.cop_half_size"] = r.where(n, "walking.cop_half_size");
  }
  if (w.step_duration && w.double_support && !(*w.step_duration > *w.double_support)) {
    r.expected(node["step_duration"], "walking.step_duration",
               "a duration longer than walking.double_support (" +
                   std::to_string(*w.double_support) + " s)");
  }
  // A recovery range holds its nominal one (the step timer widens the bounds, never narrows).
  auto contains = [&](const char* outer, const std::optional<Eigen::Vector2d>& o, const char* inner,
                      const std::optional<Eigen::Vector2d>& i) {
    if (o && i && ((*o)[0] > (*i)[0] || (*o)[1] < (*i)[1])) {
      r.expected(node[outer], std::string("walking.") + outer,
                 std::string("a range containing walking.") + inner);
    }
  };
  contains("recovery_step_length_range", w.recovery_step_length_range, "step_length_range",
           w.step_length_range);
  contains("recovery_step_width_range", w.recovery_step_width_range, "step_width_range",
           w.step_width_range);
}

}  // namespace

std::string Description::where(const std::string& field) const {
  const auto it = origins.find(field);
  if (it != origins.end())
    return it->second;
  return (file.empty() ? model.string() : file.string()) + ": " + field;
}

const std::vector<std::string>& description_keys() {
  static const std::vector<std::string> keys = {
      "name",         "model",    "sites",   "soles",      "keyframe", "keyframe_joints",
      "joint_groups", "armature", "walking", "fall_height"};
  return keys;
}

const std::vector<std::string>& walking_keys() {
  static const std::vector<std::string> keys = {"stance_width",
                                                "step_length_range",
                                                "step_width_range",
                                                "recovery_step_length_range",
                                                "recovery_step_width_range",
                                                "step_height",
                                                "com_height",
                                                "step_duration",
                                                "double_support",
                                                "cop_half_size"};
  return keys;
}

Description parse_description(const std::string& yaml_text, const std::filesystem::path& origin) {
  const Reader r(origin.string());
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(origin.string() + ":" + std::to_string(e.mark.line + 1) +
                                ": not valid YAML: " + e.msg);
  }
  r.require_unique_keys(root);
  if (!root.IsMap())
    r.expected(root, "", "a map with keys " + Reader::join(description_keys()));
  r.check_keys(root, "", description_keys());

  Description d;
  d.file = origin.empty() ? origin : normal(origin);
  const std::filesystem::path dir = d.file.parent_path();
  const YAML::Node model = root["model"];
  if (!model)
    r.fail(root, "model", "missing: expected the model file (MJCF or URDF), relative to this file");
  const std::string model_text =
      r.non_empty_text(model, "model", "a model file path (MJCF or URDF)");
  const std::filesystem::path model_path(model_text);
  d.model = normal(model_path.is_absolute() ? model_path : dir / model_path);
  d.origins["model"] = r.where(model, "model");
  if (is_description_file(d.model))
    r.expected(model, "model", "a model file (.xml MJCF or .urdf), not another description");
  d.name = root["name"] ? r.non_empty_text(root["name"], "name", "a robot name")
                        : d.model.stem().string();

  if (const YAML::Node sites = root["sites"]) {
    r.check_keys(sites, "sites", role_names());
    for (const auto& entry : sites) {
      const std::string role = entry.first.Scalar();
      const std::string field = "sites." + role;
      if (entry.second.IsMap()) {
        const YAML::Node point = entry.second;
        r.check_keys(point, field, {"body", "offset"});
        BodyPoint bp;
        if (!point["body"])  // an absent key is no node to ask for its type (yaml-cpp throws)
          r.fail(point, field + ".body", "missing; expected the name of a body of the model");
        bp.body =
            r.non_empty_text(point["body"], field + ".body", "the name of a body of the model");
        d.origins[field + ".body"] = r.where(point["body"], field + ".body");
        if (point["offset"]) {
          const YAML::Node o = point["offset"];
          if (!o.IsSequence() || o.size() != 3)
            r.expected(o, field + ".offset", "[x, y, z] in the body's frame, m");
          for (int k = 0; k < 3; ++k)
            bp.offset[k] = r.number(o[k], field + ".offset", Range::kAny, "number (m)");
        }
        d.site_bodies[role] = bp;
        detail::site_name(d.sites, *detail::site_of_role(role)) = detail::body_site_name(role);
        d.origins[field] = r.where(entry.second, field);
        continue;
      }
      detail::site_name(d.sites, *detail::site_of_role(role)) =
          r.non_empty_text(entry.second, field, "the name of a site of the model");
      d.origins[field] = r.where(entry.second, field);
    }
  }

  if (const YAML::Node soles = root["soles"]) {
    r.check_keys(soles, "soles", {"left", "right"});
    for (int i = 0; i < 2; ++i) {
      const std::string side = i == 0 ? "left" : "right";
      const YAML::Node s = soles[side];
      if (!s)
        continue;
      const std::string field = "soles." + side;
      r.check_keys(s, field, {"geom", "size"});
      if (s["geom"] && s["size"])
        r.fail(s, field, "expected either geom (a box of the foot) or size, not both");
      if (s["geom"]) {
        d.soles[i].geom =
            r.non_empty_text(s["geom"], field + ".geom", "the name of a box geom of the foot");
        d.origins[field + ".geom"] = r.where(s["geom"], field + ".geom");
      }
      if (s["size"]) {
        d.soles[i].size =
            r.pair(s["size"], field + ".size", "[length, width] of the sole, both > 0, m", true);
        d.origins[field + ".size"] = r.where(s["size"], field + ".size");
      }
    }
  }

  if (const YAML::Node key = root["keyframe"]) {
    d.keyframe = r.non_empty_text(key, "keyframe", "the name of the model's standing keyframe");
    d.origins["keyframe"] = r.where(key, "keyframe");
  }

  // A map of name: number, each entry's origin recorded (for the loader's messages).
  auto number_map = [&](const char* key, const std::string& what, Range range,
                        const std::string& number_what, std::map<std::string, double>& out) {
    const YAML::Node map = root[key];
    if (!map)
      return;
    if (!map.IsMap())
      r.expected(map, key, what);
    for (const auto& entry : map) {
      const std::string field = std::string(key) + "." + entry.first.Scalar();
      out[entry.first.Scalar()] = r.number(entry.second, field, range, number_what);
      d.origins[field] = r.where(entry.second, field);
    }
    d.origins[key] = r.where(map, key);
  };
  number_map("keyframe_joints",
             "a map of joint name: angle (degrees), e.g. {knee: 40, hip_pitch: -20}", Range::kAny,
             "number, degrees (m for a prismatic joint)", d.keyframe_joints);
  number_map("armature",
             "a map of joint group (legs, arms, torso, neck) or joint name: armature, kg·m²",
             Range::kNonNegative, "number >= 0, kg·m²", d.armature);

  if (const YAML::Node groups = root["joint_groups"]) {
    std::vector<std::string> valid(kJointGroups.begin(), kJointGroups.end());
    r.check_keys(groups, "joint_groups", valid);
    std::map<std::string, std::string> owner;
    for (const auto& entry : groups) {
      const std::string group = entry.first.Scalar();
      const std::string field = "joint_groups." + group;
      if (!entry.second.IsSequence())
        r.expected(entry.second, field, "a list of actuated joint names");
      std::vector<std::string>& names = d.joint_groups[group];
      for (std::size_t k = 0; k < entry.second.size(); ++k) {
        const std::string item = field + "[" + std::to_string(k) + "]";
        const std::string name = r.non_empty_text(entry.second[k], item, "an actuated joint name");
        const auto [it, fresh] = owner.emplace(name, item);
        if (!fresh) {
          r.fail(entry.second[k], item,
                 "joint '" + name + "' is already in " + it->second + " (one group per joint)");
        }
        names.push_back(name);
        d.origins[item] = r.where(entry.second[k], item);
      }
      d.origins[field] = r.where(entry.second, field);
    }
  }

  if (const YAML::Node walking = root["walking"])
    read_walking(r, walking, d);
  if (const YAML::Node fall = root["fall_height"]) {
    d.fall_height =
        r.number(fall, "fall_height", Range::kPositive, "number, m (root body height of a fall)");
    d.origins["fall_height"] = r.where(fall, "fall_height");
  }
  return d;
}

Description read_description(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in)
    throw std::runtime_error("robot description '" + file.string() + "': cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return parse_description(text.str(), file);
}

Description describe(const std::filesystem::path& path) {
  if (is_description_file(path))
    return read_description(path);
  Description d;
  d.model = normal(path);
  d.name = d.model.stem().string();
  const std::filesystem::path beside = d.model.parent_path() / "robot.yaml";
  std::error_code ec;
  if (std::filesystem::exists(beside, ec)) {
    Description own = read_description(beside);
    if (own.model == d.model)
      return own;
  }
  return d;
}

}  // namespace poise::robot
