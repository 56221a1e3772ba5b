#include "poise/scenario/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "poise/yaml/utf8.hpp"
#include "reader.hpp"

namespace poise::scenario {

namespace {

using detail::check_task_name;
using detail::number_unit;
using detail::Range;
using detail::read_controller;
using detail::read_simulation;
using detail::Reader;
using yaml::first_invalid_character;
using yaml::require_utf8_scalars;

// ---------------------------------------------------------------------------------------------
// Names

struct SiteSpelling {
  SiteName site;
  const char* text;
};
constexpr SiteSpelling kSiteSpellings[] = {
    {SiteName::kLeftSole, "left_sole"},   {SiteName::kRightSole, "right_sole"},
    {SiteName::kRightHand, "right_hand"}, {SiteName::kLeftHand, "left_hand"},
    {SiteName::kTorso, "torso"},          {SiteName::kHead, "head"},
};

// ---------------------------------------------------------------------------------------------
// Sections

HandTarget read_hand_target(const Reader& r, const YAML::Node& node) {
  const std::string field = "hand_target";
  r.check_keys(node, field, {"site", "waypoints", "task"});
  HandTarget target;
  if (node["task"]) {
    target.task = r.text(node["task"], field + ".task");
    check_task_name(r, node["task"], field + ".task", target.task);
  }
  if (node["site"]) {
    target.site = r.enumerated(node["site"], field + ".site", parse_site_name);
    if (target.site != SiteName::kRightHand && target.site != SiteName::kLeftHand) {
      r.expected(node["site"], field + ".site", "right_hand or left_hand");
    }
  }
  const YAML::Node waypoints = node["waypoints"];
  if (!waypoints)
    r.fail(node, field + ".waypoints", "missing; expected a list of {t, position}");
  if (!waypoints.IsSequence() || waypoints.size() == 0) {
    r.expected(waypoints, field + ".waypoints", "a non-empty list of {t, position}");
  }
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const std::string item = field + ".waypoints[" + std::to_string(i) + "]";
    const YAML::Node w = waypoints[i];
    r.check_keys(w, item, {"t", "position"});
    if (!w["t"])
      r.fail(w, item + ".t", "missing; expected a time in s");
    if (!w["position"])
      r.fail(w, item + ".position", "missing; expected [x, y, z] in m");
    Waypoint waypoint;
    waypoint.t = r.number(w["t"], item + ".t", Range::kNonNegative, number_unit(" of s"));
    if (!target.waypoints.empty() && !(waypoint.t > target.waypoints.back().t)) {
      r.expected(w["t"], item + ".t",
                 "a time later than the previous waypoint's " +
                     std::to_string(target.waypoints.back().t) + " s");
    }
    waypoint.position_world = r.vector3(w["position"], item + ".position", "m (world frame)");
    target.waypoints.push_back(waypoint);
  }
  return target;
}

std::vector<Push> read_pushes(const Reader& r, const YAML::Node& node) {
  if (!node.IsSequence())
    r.expected(node, "pushes", "a list of {t, impulse, site}");
  std::vector<Push> pushes;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string item = "pushes[" + std::to_string(i) + "]";
    const YAML::Node p = node[i];
    r.check_keys(p, item, {"t", "impulse", "site"});
    if (!p["t"])
      r.fail(p, item + ".t", "missing; expected a time in s");
    if (!p["impulse"])
      r.fail(p, item + ".impulse", "missing; expected [x, y, z] in N*s");
    Push push;
    push.t = r.number(p["t"], item + ".t", Range::kNonNegative, number_unit(" of s"));
    push.impulse_world = r.vector3(p["impulse"], item + ".impulse", "N*s (world frame)");
    if (p["site"])
      push.site = r.enumerated(p["site"], item + ".site", parse_site_name);
    pushes.push_back(push);
  }
  std::stable_sort(pushes.begin(), pushes.end(),
                   [](const Push& a, const Push& b) { return a.t < b.t; });
  return pushes;
}

std::filesystem::path resolve(const std::filesystem::path& base_dir, const std::string& text) {
  const std::filesystem::path path(text);
  if (path.is_absolute() || base_dir.empty())
    return path.lexically_normal();
  return (base_dir / path).lexically_normal();
}

}  // namespace

// -----------------------------------------------------------------------------------------------

const char* to_string(SimulationMode mode) {
  return mode == SimulationMode::kPhysics ? "physics" : "ideal";
}

const char* to_string(SiteName site) {
  for (const auto& s : kSiteSpellings) {
    if (s.site == site)
      return s.text;
  }
  return "?";
}

const char* to_string(GaitMode mode) {
  return mode == GaitMode::kFixed ? "fixed" : "adaptive";
}

GaitMode parse_gait_mode(std::string_view text) {
  if (text == "fixed")
    return GaitMode::kFixed;
  if (text == "adaptive")
    return GaitMode::kAdaptive;
  throw std::invalid_argument("expected fixed or adaptive, got '" + std::string(text) + "'");
}

SimulationMode parse_simulation_mode(std::string_view text) {
  if (text == "physics")
    return SimulationMode::kPhysics;
  if (text == "ideal")
    return SimulationMode::kIdeal;
  throw std::invalid_argument("expected physics or ideal, got '" + std::string(text) + "'");
}

SiteName parse_site_name(std::string_view text) {
  std::string valid;
  for (const auto& s : kSiteSpellings) {
    if (text == s.text)
      return s.site;
    valid += (valid.empty() ? "" : ", ") + std::string(s.text);
  }
  throw std::invalid_argument("expected one of " + valid + ", got '" + std::string(text) + "'");
}

int HandTarget::active_index(double t) const {
  int index = -1;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (waypoints[i].t <= t)
      index = static_cast<int>(i);
  }
  return index;
}

const std::vector<std::string>& top_level_keys() {
  static const std::vector<std::string> keys = {"base",        "name",       "description",
                                                "duration",    "simulation", "robot",
                                                "hand_target", "pushes",     "controller"};
  return keys;
}

namespace {

Scenario load_chain(const std::filesystem::path& file, std::vector<std::filesystem::path>& chain);

Scenario parse_chain(const std::string& yaml_text, const std::filesystem::path& origin,
                     std::vector<std::filesystem::path>& chain) {
  const Reader r(origin.empty() ? std::string("<scenario>") : origin.string());
  bool control = false;
  if (const std::size_t bad = first_invalid_character(yaml_text, control);
      bad != std::string::npos) {
    const auto line = 1 + std::count(yaml_text.begin(), yaml_text.begin() + bad, '\n');
    char byte[8];
    std::snprintf(byte, sizeof(byte), "0x%02x", static_cast<unsigned char>(yaml_text[bad]));
    const std::string where =
        (origin.empty() ? std::string("<scenario>") : origin.string()) + ":" + std::to_string(line);
    throw std::invalid_argument(
        control ? where + ": control character (byte " + byte +
                      ") not allowed in YAML; expected printable text (tab, line feed and "
                      "carriage return are the only control characters allowed)"
                : where + ": not valid UTF-8 (byte " + byte + "); a scenario is UTF-8 text");
  }
  YAML::Node loaded;
  try {
    loaded = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    std::ostringstream out;
    out << (origin.empty() ? "<scenario>" : origin.string());
    if (e.mark.line >= 0)
      out << ":" << e.mark.line + 1;
    out << ": not valid YAML: " << e.msg;
    throw std::invalid_argument(out.str());
  }
  // Read through a const view: yaml-cpp's non-const operator[] would insert missing keys.
  const YAML::Node& root = loaded;
  require_utf8_scalars(root, origin.empty() ? std::string("<scenario>") : origin.string());
  r.require_unique_keys(root);
  if (!root.IsMap())
    r.expected(root, "", "a map with keys " + Reader::join(top_level_keys()));
  r.check_keys(root, "", top_level_keys());

  const std::filesystem::path base_dir = origin.parent_path();
  Scenario scenario;
  if (root["base"]) {
    const std::string text = r.text(root["base"], "base");
    if (text.empty())
      r.expected(root["base"], "base", "a scenario file path");
    const std::filesystem::path base = resolve(base_dir, text);
    if (std::find(chain.begin(), chain.end(), base) != chain.end())
      r.fail(root["base"], "base", "'" + base.string() + "' is already in this chain of bases");
    if (static_cast<int>(chain.size()) >= kMaxBaseDepth) {
      r.fail(root["base"], "base",
             "more than " + std::to_string(kMaxBaseDepth) + " bases in a chain");
    }
    try {
      scenario = load_chain(base, chain);
    } catch (const std::runtime_error& e) {
      r.fail(root["base"], "base", e.what());
    }
  }
  scenario.source = origin;
  scenario.name = origin.stem().string();

  if (root["name"])
    scenario.name = r.text(root["name"], "name");
  if (scenario.name.empty())
    r.expected(root["name"], "name", "a non-empty name");
  if (root["description"])
    scenario.description = r.text(root["description"], "description");
  if (root["duration"]) {
    scenario.duration =
        r.number(root["duration"], "duration", Range::kPositive, number_unit(" of s"));
  }
  if (root["simulation"])
    read_simulation(r, root["simulation"], scenario);
  if (root["robot"]) {
    const std::string text = r.text(root["robot"], "robot");
    if (text.empty())
      r.expected(root["robot"], "robot", "a model file path");
    scenario.robot = resolve(base_dir, text);
  }
  if (root["hand_target"])
    scenario.hand_target = read_hand_target(r, root["hand_target"]);
  if (root["pushes"])
    scenario.pushes = read_pushes(r, root["pushes"]);
  if (root["controller"])
    scenario.controller = read_controller(r, root["controller"]);
  return scenario;
}

Scenario load_chain(const std::filesystem::path& file, std::vector<std::filesystem::path>& chain) {
  std::error_code error;
  // Only regular files: a device such as /dev/zero would never end.
  if (!std::filesystem::is_regular_file(file, error))
    throw std::runtime_error("cannot read scenario file '" + file.string() + "': not a file");
  std::ifstream in(file);
  if (!in)
    throw std::runtime_error("cannot read scenario file '" + file.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  const std::filesystem::path absolute = std::filesystem::absolute(file, error);
  const std::filesystem::path origin = error ? file : absolute.lexically_normal();
  chain.push_back(origin);
  Scenario scenario = parse_chain(text.str(), origin, chain);
  chain.pop_back();
  return scenario;
}

}  // namespace

Scenario parse(const std::string& yaml_text, const std::filesystem::path& origin) {
  std::vector<std::filesystem::path> chain;
  if (!origin.empty())
    chain.push_back(origin.lexically_normal());
  return parse_chain(yaml_text, origin, chain);
}

Scenario load(const std::filesystem::path& file) {
  std::vector<std::filesystem::path> chain;
  return load_chain(file, chain);
}

}  // namespace poise::scenario
