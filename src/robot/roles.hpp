// The six site roles by name (private to src/robot): the SiteMap entry of a role, a role from its
// name, and the site a description adds for a role it gives as a body and an offset.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "poise/robot/description.hpp"
#include "poise/robot/model.hpp"

namespace poise::robot::detail {

inline std::string& site_name(SiteMap& sites, Site site) {
  switch (site) {
    case Site::kLeftSole:
      return sites.left_sole;
    case Site::kRightSole:
      return sites.right_sole;
    case Site::kRightHand:
      return sites.right_hand;
    case Site::kLeftHand:
      return sites.left_hand;
    case Site::kTorso:
      return sites.torso;
    case Site::kHead:
      return sites.head;
  }
  throw std::invalid_argument("unknown site role");
}

inline const std::string& site_name(const SiteMap& sites, Site site) {
  return site_name(const_cast<SiteMap&>(sites), site);
}

// The role named `role` (site_role_name), if any.
inline std::optional<Site> site_of_role(std::string_view role) {
  for (Site s : kAllSites) {
    if (role == site_role_name(s))
      return s;
  }
  return std::nullopt;
}

// The name of the site added to a body for `role` (Description::site_bodies).
inline std::string body_site_name(const std::string& role) {
  return "poise_" + role;
}

}  // namespace poise::robot::detail
