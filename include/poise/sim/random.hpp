// Seeded random numbers for the simulated robot's imperfections (docs/sim.md).
//
// One seed feeds every random draw of a run, through separate streams: each consumer (model
// errors, sensor noise, torque noise) has its own generator, so switching one of them on or off
// does not change the numbers another one draws. Same seed, same numbers, same run.
#pragma once

#include <cstdint>
#include <random>

namespace poise::sim {

enum class RandomStream : std::uint64_t {
  kModelErrors = 1,
  kSensorNoise = 2,
  kTorqueNoise = 3,
  kScenario = 4,        // generated scenarios: the soak run's hand targets
  kScenarioPushes = 5,  // and its pushes (apart, so a shorter run is a prefix of a longer one)
};

// A std::mt19937_64 seeded from (seed, stream) through the splitmix64 finaliser, so nearby seeds
// and streams start far apart in the generator's state space.
std::mt19937_64 make_generator(std::uint64_t seed, RandomStream stream);

}  // namespace poise::sim
