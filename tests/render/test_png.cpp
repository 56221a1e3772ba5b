// PNG writer (libpng): the file structure checked by hand (signature, chunks, their CRCs against
// a bitwise CRC-32 of our own, the IHDR fields), the pixels decoded again by libpng's reader for
// every compression (check_png.py decodes them once more with Python's zlib), what compression
// does to the size, and the errors.
#include <gtest/gtest.h>

#include <png.h>

#include <cstdint>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/render/png.hpp"

namespace poise::render {
namespace {

std::uint32_t crc32_bitwise(const std::uint8_t* bytes, std::size_t n) {
  std::uint32_t crc = 0xFFFFFFFFU;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= bytes[i];
    for (int k = 0; k < 8; ++k)
      crc = (crc >> 1) ^ (0xEDB88320U & (0U - (crc & 1U)));
  }
  return ~crc;
}

std::uint32_t read_u32_be(const std::vector<std::uint8_t>& v, std::size_t at) {
  return (std::uint32_t{v[at]} << 24) | (std::uint32_t{v[at + 1]} << 16) |
         (std::uint32_t{v[at + 2]} << 8) | std::uint32_t{v[at + 3]};
}

std::vector<std::uint8_t> random_bytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> v(n);
  for (auto& b : v)
    b = static_cast<std::uint8_t>(rng() & 0xFFU);
  return v;
}

struct Chunk {
  std::string type;
  std::vector<std::uint8_t> payload;
};

std::vector<Chunk> parse_chunks(const std::vector<std::uint8_t>& png) {
  const std::vector<std::uint8_t> signature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  EXPECT_TRUE(std::equal(signature.begin(), signature.end(), png.begin()));
  std::vector<Chunk> chunks;
  std::size_t at = 8;
  while (at + 12 <= png.size()) {
    const std::uint32_t length = read_u32_be(png, at);
    Chunk c;
    c.type.assign(png.begin() + static_cast<std::ptrdiff_t>(at + 4),
                  png.begin() + static_cast<std::ptrdiff_t>(at + 8));
    c.payload.assign(png.begin() + static_cast<std::ptrdiff_t>(at + 8),
                     png.begin() + static_cast<std::ptrdiff_t>(at + 8 + length));
    EXPECT_EQ(read_u32_be(png, at + 8 + length), crc32_bitwise(png.data() + at + 4, length + 4))
        << c.type;
    chunks.push_back(std::move(c));
    at += 12 + length;
  }
  EXPECT_EQ(at, png.size());
  return chunks;
}

// libpng's own reader (the simplified API), back to 8-bit RGB.
std::vector<std::uint8_t> decode(const std::vector<std::uint8_t>& png, int& width, int& height) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, png.data(), png.size())) {
    ADD_FAILURE() << image.message;
    return {};
  }
  image.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> rgb(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) {
    ADD_FAILURE() << image.message;
    return {};
  }
  width = static_cast<int>(image.width);
  height = static_cast<int>(image.height);
  return rgb;
}

TEST(Png, EveryCompressionDecodesToTheSamePixels) {
  for (const PngCompression c :
       {PngCompression::kNone, PngCompression::kFast, PngCompression::kBest}) {
    for (const auto& [width, height] : {std::pair{1, 1}, std::pair{23, 11}, std::pair{640, 3}}) {
      const auto rgb = random_bytes(static_cast<std::size_t>(width * height * 3),
                                    static_cast<unsigned>(width + height));
      const auto png = encode_png(rgb, width, height, c);
      const auto chunks = parse_chunks(png);
      ASSERT_GE(chunks.size(), 3U);
      EXPECT_EQ(chunks.front().type, "IHDR");
      EXPECT_EQ(chunks.back().type, "IEND");
      EXPECT_EQ(read_u32_be(chunks[0].payload, 0), static_cast<std::uint32_t>(width));
      EXPECT_EQ(read_u32_be(chunks[0].payload, 4), static_cast<std::uint32_t>(height));
      EXPECT_EQ(chunks[0].payload[8], 8);   // bit depth
      EXPECT_EQ(chunks[0].payload[9], 2);   // truecolor RGB
      EXPECT_EQ(chunks[0].payload[12], 0);  // not interlaced
      int w = 0, h = 0;
      EXPECT_EQ(decode(png, w, h), rgb) << width << "x" << height;
      EXPECT_EQ(w, width);
      EXPECT_EQ(h, height);
    }
  }
}

TEST(Png, CompressionShrinksWhatCanShrink) {
  const int width = 320, height = 240;
  std::vector<std::uint8_t> smooth(static_cast<std::size_t>(width * height * 3));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      std::uint8_t* p = &smooth[static_cast<std::size_t>((y * width + x) * 3)];
      p[0] = static_cast<std::uint8_t>(x / 2);
      p[1] = static_cast<std::uint8_t>(y);
      p[2] = 90;
    }
  }
  const std::size_t none = encode_png(smooth, width, height, PngCompression::kNone).size();
  const std::size_t fast = encode_png(smooth, width, height, PngCompression::kFast).size();
  const std::size_t best = encode_png(smooth, width, height, PngCompression::kBest).size();
  EXPECT_GE(none, smooth.size()) << "stored: at least the pixels";
  EXPECT_LT(fast, none / 10);
  EXPECT_LE(best, fast);
}

TEST(Png, RejectsWrongSizesAndNamesAnUnwritablePath) {
  const std::vector<std::uint8_t> rgb(10 * 10 * 3);
  EXPECT_THROW(encode_png(rgb, 10, 11), std::invalid_argument);
  EXPECT_THROW(encode_png(rgb, 0, 10), std::invalid_argument);
  try {
    write_png("/nonexistent/dir/x.png", rgb, 10, 10);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.png"), std::string::npos);
  }
}

}  // namespace
}  // namespace poise::render
