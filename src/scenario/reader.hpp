// The scenario reader's parts shared by its files (private to src/scenario): the YAML reader
// that reports every error as "<origin>:<line>: <field>: expected <what>, got <value>" (the
// shared poise::yaml::Reader with the scenario's vector3 and enumerated), the table of
// `controller:` keys, and the sections read in files of their own.
//
//   scenario.cpp            top level, names, hand target, pushes, `base:` chains
//   controller_section.cpp  `controller:` (its keys, `tasks`, `hierarchy`)
//   simulation_section.cpp  `simulation:` (mode and the simulated robot's imperfections)
//   to_yaml.cpp             the scenario written back as YAML
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "poise/scenario/scenario.hpp"
#include "poise/yaml/reader.hpp"

namespace poise::scenario::detail {

using Range = yaml::Range;

// The shared reader plus the two value readers only scenarios have.
class Reader : public yaml::Reader {
 public:
  using yaml::Reader::Reader;

  Eigen::Vector3d vector3(const YAML::Node& node, const std::string& field,
                          const std::string& unit) const {
    const std::string what = "a list of 3 numbers [x, y, z] in " + unit;
    if (!node.IsSequence() || node.size() != 3)
      expected(node, field, what);
    Eigen::Vector3d value;
    for (std::size_t i = 0; i < 3; ++i) {
      double component = 0.0;
      if (!node[i].IsScalar() || !YAML::convert<double>::decode(node[i], component) ||
          !std::isfinite(component)) {
        expected(node[i], field + "[" + std::to_string(i) + "]", "a number in " + unit);
      }
      value[static_cast<Eigen::Index>(i)] = component;
    }
    return value;
  }

  template <typename Parse>
  auto enumerated(const YAML::Node& node, const std::string& field, Parse parse) const {
    if (!node.IsScalar())
      expected(node, field, "one of the names listed in docs/scenarios.md");
    try {
      return parse(node.Scalar());
    } catch (const std::invalid_argument& e) {
      fail(node, field, e.what());
    }
  }
};

inline std::string number_unit(const char* unit) {
  return std::string("number") + unit;
}

// Task names (they name log columns and summary fields, and to_yaml writes them as flow keys,
// which YAML limits to 1024 characters): 1 to 64 printable ASCII characters.
void check_task_name(const Reader& r, const YAML::Node& at, const std::string& field,
                     const std::string& name);

// Controller keys: the one table of valid `controller:` keys, their types, ranges and meanings.

using BoolField = std::optional<bool> ControllerOverrides::*;
using IntField = std::optional<int> ControllerOverrides::*;
using NumberField = std::optional<double> ControllerOverrides::*;
using GaitField = std::optional<GaitMode> ControllerOverrides::*;
using BudgetField = std::optional<SolveBudgetKeys> ControllerOverrides::*;

struct ControllerKeySpec {
  const char* name;
  std::variant<BoolField, IntField, NumberField, GaitField, BudgetField> field;
  Range range;
  const char* meaning;
};
const std::vector<ControllerKeySpec>& controller_key_specs();

// `controller:` (controller_section.cpp).
ControllerOverrides read_controller(const Reader& r, const YAML::Node& node);
// `simulation:` in either form (simulation_section.cpp); replaces the scenario's simulation mode
// and imperfections.
void read_simulation(const Reader& r, const YAML::Node& node, Scenario& scenario);

}  // namespace poise::scenario::detail
