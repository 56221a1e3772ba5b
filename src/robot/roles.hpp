// The six site roles by name (private to src/robot): the SiteMap entry of a role, a role from its
// name, and the site a description adds for a role it gives as a body and an offset.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "poise/robot/description.hpp"
#include "poise/robot/model.hpp"

namespace poise::robot::detail {

// The SiteMap entry of each role, in the order of Site.
inline constexpr std::array<std::string SiteMap::*, kSiteCount> kSiteMapEntries = {
    &SiteMap::left_sole, &SiteMap::right_sole, &SiteMap::right_hand,
    &SiteMap::left_hand, &SiteMap::torso,      &SiteMap::head};

inline std::string& site_name(SiteMap& sites, Site site) {
  return sites.*kSiteMapEntries[static_cast<std::size_t>(site)];
}

inline const std::string& site_name(const SiteMap& sites, Site site) {
  return sites.*kSiteMapEntries[static_cast<std::size_t>(site)];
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
