// PNG files of 8-bit RGB images, through libpng (Debian libpng-dev).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace poise::render {

// zlib effort: none (stored blocks, the size of the pixels), fast (level 1, the default: frames
// of a video), best (level 9).
enum class PngCompression { kNone, kFast, kBest };

// rgb: width*height*3 bytes, rows top-down. Throws std::invalid_argument on a size mismatch,
// std::runtime_error if libpng fails.
std::vector<std::uint8_t> encode_png(std::span<const std::uint8_t> rgb, int width, int height,
                                     PngCompression compression = PngCompression::kFast);
// Same, written to a file; throws std::runtime_error naming the path if it cannot be written.
void write_png(const std::filesystem::path& path, std::span<const std::uint8_t> rgb, int width,
               int height, PngCompression compression = PngCompression::kFast);

}  // namespace poise::render
