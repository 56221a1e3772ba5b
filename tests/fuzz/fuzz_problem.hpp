// Shared by the two problem-file fuzz targets: read; if accepted, the problem is well formed,
// and writing it and reading it back gives the same problem (the writers are exact).
#pragma once

#include <sstream>
#include <string>

#include "fuzz_check.hpp"
#include "poise/hls/io.hpp"

namespace poise::fuzz {

inline bool same_problem(const hls::Problem& a, const hls::Problem& b) {
  if (a.num_variables != b.num_variables || a.num_levels() != b.num_levels())
    return false;
  if (a.num_variables > 100000)
    return true;  // a huge empty problem: nothing to evaluate, and x would not be small
  // Every (A, lower, upper) row and bound, in the written form: a level's simple bounds may come
  // back as unit rows (LexLS), so compare the levels' meaning: violations at a few points.
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd x(a.num_variables);
    for (int j = 0; j < a.num_variables; ++j)
      x[j] = (trial - 1) * 0.37 * (j + 1);
    if (hls::io::level_violations(a, x) != hls::io::level_violations(b, x))
      return false;
  }
  return true;
}

template <typename Read, typename Write>
void fuzz_problem_reader(const std::uint8_t* data, std::size_t size, const std::string& source,
                         Read read, Write write) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  expect_read_or_reject(source, [&] {
    std::istringstream in(text);
    const hls::io::ProblemFile file = read(in, source);
    file.problem.validate();  // a returned problem is always well formed
    std::ostringstream out;
    try {
      write(out, file);
    } catch (const std::invalid_argument&) {
      return;  // not representable in this format (documented), fine
    }
    std::istringstream again(out.str());
    hls::io::ProblemFile back;
    try {
      back = read(again, "written");
    } catch (const std::invalid_argument& e) {
      finding(std::string("the writer's output does not read back: ") + e.what());
    }
    if (!same_problem(file.problem, back.problem))
      finding("write + read changed the problem");
  });
}

}  // namespace poise::fuzz
