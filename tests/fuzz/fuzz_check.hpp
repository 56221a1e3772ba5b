// Shared by the fuzz targets: a rejected input must be a std::invalid_argument whose message
// starts with the input's name and says something; anything else (another exception type, an
// empty message, a crash, a sanitizer report) is a finding. The check aborts so that libFuzzer
// (and the replay driver) report it with the input.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace poise::fuzz {

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

inline void check_rejection(const std::invalid_argument& e, const std::string& source) {
  const std::string message = e.what();
  if (message.compare(0, source.size(), source) != 0 || message.size() <= source.size() + 2)
    finding("rejection without a proper message (expected '" + source + ": ...'): " + message);
}

template <typename Read>
void expect_read_or_reject(const std::string& source, Read read) {
  try {
    read();
  } catch (const std::invalid_argument& e) {
    check_rejection(e, source);
  } catch (const std::exception& e) {
    finding(std::string("unexpected exception type: ") + e.what());
  }
}

}  // namespace poise::fuzz
