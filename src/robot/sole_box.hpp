// The sole box of a foot (private to src/robot): the model's loader and `poise info --check`
// both look for the box geom whose bottom face is centred on the sole site.
#pragma once

#include <mujoco/mujoco.h>

#include <cmath>

namespace poise::robot::detail {

// How far the bottom face centre of geom g is from the site (both in the body frame, the box
// taken as axis-aligned in its body), m; a large number for a geom that is not a box of the
// site's body.
inline double bottom_face_offset(const mjModel* m, int g, int site) {
  if (m->geom_bodyid[g] != m->site_bodyid[site] || m->geom_type[g] != mjGEOM_BOX)
    return 1e9;
  const double* pos = m->geom_pos + 3 * g;
  const double* site_pos = m->site_pos + 3 * site;
  const double bottom_z = pos[2] - m->geom_size[3 * g + 2];
  return std::abs(bottom_z - site_pos[2]) + std::abs(pos[0] - site_pos[0]) +
         std::abs(pos[1] - site_pos[1]);
}

// A bottom face this close to the site (m) holds it.
inline constexpr double kSoleSiteTolerance = 1e-6;

}  // namespace poise::robot::detail
