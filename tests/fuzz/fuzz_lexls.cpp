// Fuzz target: the LexLS text problem reader (hls::io::read_lexls), and write_lexls +
// read_lexls of what it accepts.
#include <cstddef>
#include <cstdint>

#include "fuzz_problem.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  poise::fuzz::fuzz_problem_reader(data, size, "fuzz.dat", poise::hls::io::read_lexls,
                                   poise::hls::io::write_lexls);
  return 0;
}
