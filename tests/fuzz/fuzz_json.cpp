// Fuzz target: the JSON problem reader (hls::io::read_json), and write_json + read_json of what
// it accepts.
#include <cstddef>
#include <cstdint>

#include "fuzz_problem.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  poise::fuzz::fuzz_problem_reader(data, size, "fuzz.json", poise::hls::io::read_json,
                                   poise::hls::io::write_json);
  return 0;
}
