// Configuration checks shared by the controller's parts (private to src/wbc).
#pragma once

#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>

namespace poise::wbc::detail {

// Every (value, field) of the configuration group `where` (e.g. "ControllerConfig.stepping")
// must be finite and >= 0; otherwise std::invalid_argument naming where.field.
inline void require_finite_non_negative(
    const std::string& where, std::initializer_list<std::pair<double, const char*>> fields) {
  for (const auto& [value, field] : fields) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      throw std::invalid_argument(where + "." + field + ": expected a finite value >= 0, got " +
                                  std::to_string(value));
    }
  }
}

}  // namespace poise::wbc::detail
