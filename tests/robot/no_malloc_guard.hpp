// Force-included (-include) into the allocation tests: any Eigen heap allocation while
// Eigen::internal::set_is_malloc_allowed(false) is in effect throws instead of passing silently.
#pragma once
#include <stdexcept>
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x) \
  if (!(x))             \
  throw std::runtime_error("Eigen assertion failed: " #x)
