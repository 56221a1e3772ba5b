// Model errors: the simulated robot differs from the model the controller knows.
//
// The simulator applies them to its own copy of the mjModel (robot::Model::edited); the
// controller keeps the nominal model. Plain data, filled from a scenario's
// `simulation.model_errors` (docs/scenarios.md) or by hand; docs/sim.md.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "poise/robot/model.hpp"

namespace poise::sim {

// The body name that selects every body of the robot (all but MuJoCo's world body).
inline constexpr const char* kAllBodies = "all";

// Mass and rotational inertia of one body (or of all) multiplied by the same factor: the body
// keeps its shape and its CoM, only its density changes.
struct MassError {
  std::string body = kAllBodies;  // a body name of the model, or "all"
  double scale = 1.0;             // the factor, > 0 (used when !random)
  // A factor drawn per body from U(random_min, random_max), 0 < min <= max, from the seed.
  bool random = false;
  double random_min = 1.0;
  double random_max = 1.0;
  std::string origin;  // where this came from, prefixed to error messages ("file:12: field")
};

// A body's centre of mass moved by `offset` in the body's own frame (MuJoCo's body_ipos); its
// inertia about the CoM is unchanged.
struct ComShift {
  std::string body;
  Eigen::Vector3d offset_body = Eigen::Vector3d::Zero();  // m
  std::string origin;
};

struct ModelErrors {
  std::vector<MassError> mass;      // applied in order; factors on one body multiply
  std::vector<ComShift> com_shift;  // applied in order; offsets on one body add
  // Every geom's friction coefficients (sliding, torsional, rolling) times this. MuJoCo uses the
  // larger of the two geoms' coefficients in a contact, so every contact's friction, the sole on
  // the floor included, is scaled by exactly this factor.
  double friction_scale = 1.0;
  std::string friction_origin;
  // The actuators' torque limits (ctrlrange, and forcerange where limited) times this: the
  // simulator clamps to the scaled limits while the controller plans with the nominal ones.
  double torque_limit_scale = 1.0;
  std::string torque_limit_origin;

  bool empty() const;
};

// What was applied, per body id (index 0, the world, stays 1 / zero).
struct AppliedModelErrors {
  std::vector<double> mass_factor;
  std::vector<Eigen::Vector3d> com_shift;
  double nominal_mass = 0.0;  // kg, robot total
  double mass = 0.0;          // kg, robot total after the errors
};

// The nominal model with the errors applied (a copy: `nominal` is untouched). Random factors are
// drawn per matched body in body-id order from the seed's kModelErrors stream. Throws
// std::invalid_argument prefixed with the entry's origin: unknown body (the message lists the
// model's bodies), a scale that is not finite and > 0, a random range with min > max, a
// non-finite offset.
robot::Model apply_model_errors(const robot::Model& nominal, const ModelErrors& errors,
                                std::uint64_t seed, AppliedModelErrors* applied = nullptr);

}  // namespace poise::sim
