// `simulation:`: the mode, and in the map form the simulated robot's imperfections (model
// errors, sensor noise, delay, torque noise).
#include <yaml-cpp/yaml.h>

#include <string>

#include "reader.hpp"

namespace poise::scenario {

namespace detail {

namespace {

// `simulation.model_errors`: mass (list), com_shift (list), friction, torque_limits.
ModelErrors read_model_errors(const Reader& r, const YAML::Node& node) {
  const std::string field = "simulation.model_errors";
  r.check_keys(node, field, {"mass", "com_shift", "friction", "torque_limits"});
  ModelErrors errors;
  if (const YAML::Node mass = node["mass"]) {
    if (!mass.IsSequence())
      r.expected(mass, field + ".mass", "a list of {body, scale} or {body, random: [min, max]}");
    for (std::size_t i = 0; i < mass.size(); ++i) {
      const std::string item = field + ".mass[" + std::to_string(i) + "]";
      const YAML::Node e = mass[i];
      r.check_keys(e, item, {"body", "scale", "random"});
      MassError error;
      if (e["body"]) {
        error.body = r.text(e["body"], item + ".body");
        if (error.body.empty())
          r.expected(e["body"], item + ".body", "a body name of the model or all");
      }
      error.origin = r.where(e["body"] ? e["body"] : e, item + ".body");
      if (e["scale"].IsDefined() == e["random"].IsDefined()) {
        r.fail(e, item, "expected exactly one of scale (a factor) or random ([min, max])");
      }
      if (e["scale"]) {
        error.scale = r.number(e["scale"], item + ".scale", Range::kPositive, "number (factor)");
      } else {
        const YAML::Node range = e["random"];
        const std::string what = "a list of 2 positive numbers [min, max], min <= max";
        if (!range.IsSequence() || range.size() != 2)
          r.expected(range, item + ".random", what);
        error.random = true;
        error.random_min = r.number(range[0], item + ".random[0]", Range::kPositive, "number");
        error.random_max = r.number(range[1], item + ".random[1]", Range::kPositive, "number");
        if (error.random_min > error.random_max)
          r.expected(range, item + ".random", what);
      }
      errors.mass.push_back(error);
    }
  }
  if (const YAML::Node shifts = node["com_shift"]) {
    if (!shifts.IsSequence())
      r.expected(shifts, field + ".com_shift", "a list of {body, offset}");
    for (std::size_t i = 0; i < shifts.size(); ++i) {
      const std::string item = field + ".com_shift[" + std::to_string(i) + "]";
      const YAML::Node e = shifts[i];
      r.check_keys(e, item, {"body", "offset"});
      if (!e["body"])
        r.fail(e, item + ".body", "missing; expected a body name of the model");
      if (!e["offset"])
        r.fail(e, item + ".offset", "missing; expected [x, y, z] in m (body frame)");
      ComShift shift;
      shift.body = r.text(e["body"], item + ".body");
      if (shift.body.empty())
        r.expected(e["body"], item + ".body", "a body name of the model");
      shift.origin = r.where(e["body"], item + ".body");
      shift.offset_body = r.vector3(e["offset"], item + ".offset", "m (body frame)");
      errors.com_shift.push_back(shift);
    }
  }
  if (const YAML::Node friction = node["friction"]) {
    errors.friction =
        r.number(friction, field + ".friction", Range::kPositive, "number (friction factor)");
    errors.friction_origin = r.where(friction, field + ".friction");
  }
  if (const YAML::Node torque = node["torque_limits"]) {
    errors.torque_limits = r.number(torque, field + ".torque_limits", Range::kPositive,
                                    "number (torque limit factor)");
    errors.torque_limits_origin = r.where(torque, field + ".torque_limits");
  }
  return errors;
}

SensorNoise read_sensor_noise(const Reader& r, const YAML::Node& node) {
  const std::string field = "simulation.sensor_noise";
  r.check_keys(node, field, {"q", "v", "base_position", "base_velocity"});
  SensorNoise noise;
  const auto sigma = [&](const char* key, double& value, const char* unit) {
    if (node[key])
      value = r.number(node[key], field + "." + key, Range::kNonNegative, unit);
  };
  sigma("q", noise.q, "number (standard deviation, rad)");
  sigma("v", noise.v, "number (standard deviation, rad/s)");
  sigma("base_position", noise.base_position, "number (standard deviation, m)");
  sigma("base_velocity", noise.base_velocity, "number (standard deviation, m/s)");
  return noise;
}

TorqueNoise read_torque_noise(const Reader& r, const YAML::Node& node) {
  const std::string field = "simulation.torque_noise";
  r.check_keys(node, field, {"absolute", "relative"});
  TorqueNoise noise;
  if (node["absolute"]) {
    noise.absolute = r.number(node["absolute"], field + ".absolute", Range::kNonNegative,
                              "number (standard deviation, N*m)");
  }
  if (node["relative"]) {
    noise.relative = r.number(node["relative"], field + ".relative", Range::kNonNegative,
                              "number (standard deviation, fraction of the torque)");
  }
  return noise;
}

constexpr int kMaxDelay = 1000;  // control ticks

}  // namespace

// `simulation: physics | ideal`, or the map {mode, seed, model_errors, sensor_noise, delay,
// torque_noise}. Either form replaces the whole simulation setting (also a base file's).
void read_simulation(const Reader& r, const YAML::Node& node, Scenario& scenario) {
  scenario.simulation = SimulationMode::kPhysics;
  scenario.imperfections = Imperfections{};
  if (node.IsScalar()) {
    scenario.simulation = r.enumerated(node, "simulation", parse_simulation_mode);
    return;
  }
  if (!node.IsMap()) {
    r.expected(node, "simulation",
               "physics, ideal or a map with keys " + Reader::join(simulation_keys()));
  }
  r.check_keys(node, "simulation", simulation_keys());
  Imperfections& im = scenario.imperfections;
  if (node["mode"])
    scenario.simulation = r.enumerated(node["mode"], "simulation.mode", parse_simulation_mode);
  if (node["seed"])
    im.seed = r.seed(node["seed"], "simulation.seed");
  if (node["model_errors"])
    im.model_errors = read_model_errors(r, node["model_errors"]);
  if (node["sensor_noise"])
    im.sensor_noise = read_sensor_noise(r, node["sensor_noise"]);
  if (node["delay"]) {
    im.delay = r.integer(node["delay"], "simulation.delay", Range::kNonNegative);
    if (im.delay > kMaxDelay) {
      r.expected(node["delay"], "simulation.delay",
                 "a number of control ticks in 0.." + std::to_string(kMaxDelay));
    }
  }
  if (node["torque_noise"])
    im.torque_noise = read_torque_noise(r, node["torque_noise"]);
}

}  // namespace detail

bool ModelErrors::empty() const {
  return mass.empty() && com_shift.empty() && friction == 1.0 && torque_limits == 1.0;
}

bool Imperfections::any() const {
  return !model_errors.empty() || sensor_noise.any() || delay > 0 || torque_noise.any();
}

const std::vector<std::string>& simulation_keys() {
  static const std::vector<std::string> keys = {"mode",         "seed",  "model_errors",
                                                "sensor_noise", "delay", "torque_noise"};
  return keys;
}

}  // namespace poise::scenario
