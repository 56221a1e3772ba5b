// PNG encoder: checksums against independent bitwise implementations and published check values,
// chunk structure, and a full decode of stored blocks (the fixed-Huffman path is decoded by
// Python's zlib in check_png.py).
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/render/png.hpp"

namespace poise::render {
namespace {

std::vector<std::uint8_t> bytes_of(const std::string& s) {
  return {s.begin(), s.end()};
}

std::uint32_t crc32_bitwise(const std::vector<std::uint8_t>& bytes) {
  std::uint32_t crc = 0xFFFFFFFFU;
  for (std::uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k)
      crc = (crc >> 1) ^ (0xEDB88320U & (0U - (crc & 1U)));
  }
  return ~crc;
}

std::uint32_t adler32_naive(const std::vector<std::uint8_t>& bytes) {
  std::uint64_t a = 1;
  std::uint64_t b = 0;
  for (std::uint8_t byte : bytes) {
    a += byte;
    b += a;
  }
  return static_cast<std::uint32_t>(((b % 65521) << 16) | (a % 65521));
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

TEST(PngChecksums, Crc32MatchesCheckValueAndBitwiseReference) {
  EXPECT_EQ(crc32(bytes_of("123456789")), 0xCBF43926U);  // the CRC-32 catalogue's check value
  for (unsigned seed = 0; seed < 5; ++seed) {
    const auto data = random_bytes(1000 + seed * 77, seed);
    EXPECT_EQ(crc32(data), crc32_bitwise(data));
  }
}

TEST(PngChecksums, Crc32CanBeChained) {
  const auto data = random_bytes(500, 7);
  const std::span<const std::uint8_t> all(data);
  EXPECT_EQ(crc32(all.subspan(200), crc32(all.first(200))), crc32(all));
}

TEST(PngChecksums, Adler32MatchesReference) {
  EXPECT_EQ(adler32(bytes_of("Wikipedia")), 0x11E60398U);  // the worked example on Wikipedia
  EXPECT_EQ(adler32({}), 1U);
  const auto data = random_bytes(200000, 3);  // long enough for the modulus to matter
  EXPECT_EQ(adler32(data), adler32_naive(data));
}

// Inflates a zlib stream made only of stored blocks.
std::vector<std::uint8_t> inflate_stored(const std::vector<std::uint8_t>& z) {
  EXPECT_EQ((z[0] * 256 + z[1]) % 31, 0) << "zlib header check bits";
  EXPECT_EQ(z[0] & 0x0F, 8) << "deflate method";
  std::vector<std::uint8_t> out;
  std::size_t at = 2;
  bool final_block = false;
  while (!final_block) {
    final_block = (z[at] & 1) != 0;
    EXPECT_EQ((z[at] >> 1) & 3, 0) << "not a stored block";
    const unsigned length = z[at + 1] | (z[at + 2] << 8);
    const unsigned inverse = z[at + 3] | (z[at + 4] << 8);
    EXPECT_EQ(length ^ 0xFFFFU, inverse);
    out.insert(out.end(), z.begin() + static_cast<std::ptrdiff_t>(at + 5),
               z.begin() + static_cast<std::ptrdiff_t>(at + 5 + length));
    at += 5 + length;
  }
  EXPECT_EQ(read_u32_be(z, at), adler32_naive(out));
  EXPECT_EQ(at + 4, z.size());
  return out;
}

TEST(ZlibStored, RoundTripsAcrossSeveralBlocks) {
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{65535}, std::size_t{65536},
                        std::size_t{200001}}) {
    const auto data = random_bytes(n, static_cast<unsigned>(n));
    EXPECT_EQ(inflate_stored(zlib_compress(data, PngCompression::kStored)), data) << n;
  }
}

TEST(ZlibFixed, CompressesRunsAndKeepsAdler) {
  const std::vector<std::uint8_t> flat(100000, 42);
  const auto z = zlib_compress(flat, PngCompression::kFixedHuffman);
  EXPECT_LT(z.size(), flat.size() / 50) << "a constant run must compress";
  EXPECT_EQ(read_u32_be(z, z.size() - 4), adler32_naive(flat));
  EXPECT_EQ(z[2] & 0x07, 0x03) << "BFINAL=1, BTYPE=01 (fixed Huffman)";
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
  while (at < png.size()) {
    const std::uint32_t length = read_u32_be(png, at);
    Chunk c;
    c.type.assign(png.begin() + static_cast<std::ptrdiff_t>(at + 4),
                  png.begin() + static_cast<std::ptrdiff_t>(at + 8));
    c.payload.assign(png.begin() + static_cast<std::ptrdiff_t>(at + 8),
                     png.begin() + static_cast<std::ptrdiff_t>(at + 8 + length));
    const std::vector<std::uint8_t> covered(
        png.begin() + static_cast<std::ptrdiff_t>(at + 4),
        png.begin() + static_cast<std::ptrdiff_t>(at + 8 + length));
    EXPECT_EQ(read_u32_be(png, at + 8 + length), crc32_bitwise(covered)) << c.type;
    chunks.push_back(std::move(c));
    at += 12 + length;
  }
  EXPECT_EQ(at, png.size());
  return chunks;
}

TEST(PngEncoder, StoredImageDecodesToTheSamePixels) {
  const int width = 23;
  const int height = 11;
  const auto rgb = random_bytes(static_cast<std::size_t>(width * height * 3), 11);
  const auto png = encode_png(rgb, width, height, PngCompression::kStored);
  const auto chunks = parse_chunks(png);
  ASSERT_EQ(chunks.size(), 3U);
  EXPECT_EQ(chunks[0].type, "IHDR");
  EXPECT_EQ(chunks[1].type, "IDAT");
  EXPECT_EQ(chunks[2].type, "IEND");
  EXPECT_EQ(read_u32_be(chunks[0].payload, 0), static_cast<std::uint32_t>(width));
  EXPECT_EQ(read_u32_be(chunks[0].payload, 4), static_cast<std::uint32_t>(height));
  EXPECT_EQ(chunks[0].payload[8], 8);  // bit depth
  EXPECT_EQ(chunks[0].payload[9], 2);  // truecolor RGB
  const auto raw = inflate_stored(chunks[1].payload);
  const std::size_t stride = static_cast<std::size_t>(width) * 3;
  ASSERT_EQ(raw.size(), static_cast<std::size_t>(height) * (stride + 1));
  for (int y = 0; y < height; ++y) {
    const std::size_t row_at = static_cast<std::size_t>(y) * (stride + 1);
    EXPECT_EQ(raw[row_at], 0) << "stored mode uses filter None";
    EXPECT_TRUE(
        std::equal(raw.begin() + static_cast<std::ptrdiff_t>(row_at + 1),
                   raw.begin() + static_cast<std::ptrdiff_t>(row_at + 1 + stride),
                   rgb.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(y) * stride)))
        << "row " << y;
  }
}

TEST(PngEncoder, RejectsWrongSizes) {
  const std::vector<std::uint8_t> rgb(10 * 10 * 3);
  EXPECT_THROW(encode_png(rgb, 10, 11), std::invalid_argument);
  EXPECT_THROW(encode_png(rgb, 0, 10), std::invalid_argument);
}

}  // namespace
}  // namespace poise::render
