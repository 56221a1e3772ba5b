// The two feet and their sole sites, in the order the variable layout uses (left, right).
#pragma once

#include "poise/robot/model.hpp"
#include "poise/walk/gait.hpp"

namespace poise::wbc {

inline constexpr walk::Foot kFeet[2] = {walk::Foot::kLeft, walk::Foot::kRight};

inline robot::Site sole_site(walk::Foot foot) {
  return foot == walk::Foot::kLeft ? robot::Site::kLeftSole : robot::Site::kRightSole;
}

}  // namespace poise::wbc
