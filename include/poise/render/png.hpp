// A small PNG encoder (8-bit RGB, no dependency): zlib stream of deflate blocks, either "stored"
// (no compression) or fixed-Huffman with a greedy LZ77 match finder, plus CRC-32 and Adler-32.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace poise::render {

enum class PngCompression { kStored, kFixedHuffman };

// rgb: width*height*3 bytes, rows top-down. Throws std::invalid_argument on size mismatch.
std::vector<std::uint8_t> encode_png(std::span<const std::uint8_t> rgb, int width, int height,
                                     PngCompression compression = PngCompression::kFixedHuffman);
void write_png(const std::filesystem::path& path, std::span<const std::uint8_t> rgb, int width,
               int height, PngCompression compression = PngCompression::kFixedHuffman);

// Building blocks, exposed for tests.
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);
std::uint32_t adler32(std::span<const std::uint8_t> bytes);
std::vector<std::uint8_t> zlib_compress(std::span<const std::uint8_t> bytes,
                                        PngCompression compression);

}  // namespace poise::render
