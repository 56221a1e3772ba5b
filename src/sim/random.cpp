#include "poise/sim/random.hpp"

namespace poise::sim {

namespace {

// splitmix64's finaliser (Steele, Lea, Flood 2014): a bijective mix of 64 bits.
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

std::mt19937_64 make_generator(std::uint64_t seed, RandomStream stream) {
  constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ULL;
  return std::mt19937_64(mix(mix(seed) + kGolden * static_cast<std::uint64_t>(stream)));
}

}  // namespace poise::sim
