// The decision variables of the controller's hierarchy, as named blocks of one vector x.
//
//   x = [ q̈ (nv) | λ_left (4) | μ_left (3) | λ_right (4) | μ_right (3) | w (preview) ]
//
// - q̈: generalised accelerations in MuJoCo's qvel convention (base linear world, base angular
//   body frame, then the actuated joints).
// - λ_foot: the generators of a 4-edge friction pyramid applied at the sole origin (eq. 4-5); the
//   force on the foot in its sole frame is f = G λ with G's columns the unit edges
//   (±μ_f, 0, 1)/n and (0, ±μ_f, 1)/n.
// - μ_foot: the contact moment about the sole origin, sole frame (eq. 3).
// - w: the point-mass preview block of walk::Preview, [c̈₀ | ẑ | Δp̂].
// Both feet's contact variables are always present; those of a foot in the air are fixed to zero
// by simple bounds, so the layout never changes size and warm starts line up index by index.
#pragma once

#include "poise/walk/gait.hpp"

namespace poise::wbc {

inline constexpr int kGeneratorsPerFoot = 4;  // edges of the friction pyramid
inline constexpr int kMomentsPerFoot = 3;
inline constexpr int kContactVariablesPerFoot = kGeneratorsPerFoot + kMomentsPerFoot;

struct Block {
  int offset = 0;
  int size = 0;
  int end() const { return offset + size; }
};

// One foot's contact variables: [λ (4) | μ (3)], contiguous.
struct FootVariables {
  Block all;     // kContactVariablesPerFoot
  Block lambda;  // the first kGeneratorsPerFoot of `all`
  Block mu;      // the last kMomentsPerFoot of `all`
};

struct VariableLayout {
  Block qdd, preview;
  FootVariables left, right;
  int num_variables = 0;

  // Throws std::invalid_argument for nv < 7 or preview_size < 1.
  static VariableLayout make(int nv, int preview_size);

  const FootVariables& contact(walk::Foot foot) const {
    return foot == walk::Foot::kLeft ? left : right;
  }
  const Block& lambda(walk::Foot foot) const { return contact(foot).lambda; }
  const Block& mu(walk::Foot foot) const { return contact(foot).mu; }
};

}  // namespace poise::wbc
