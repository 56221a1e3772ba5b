// Helpers shared by the two file formats (private to poise_hls_io).
#pragma once

#include <string>

#include "poise/hls/io.hpp"

namespace poise::hls::io::detail {

// Shortest text that reads back to exactly `value` (finite values only).
std::string format_number(double value);

// Throws std::invalid_argument("<source>: <what>") if problem.validate() rejects the problem or
// the extras do not fit it.
void validate_file(const ProblemFile& file, const std::string& source);

}  // namespace poise::hls::io::detail
