#include "poise/render/png.hpp"

#include <array>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

namespace poise::render {
namespace {

// ---- bit output for deflate (LSB first, Huffman codes sent MSB first) ----
class BitWriter {
 public:
  explicit BitWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void bits(std::uint32_t value, int count) {
    buffer_ |= static_cast<std::uint64_t>(value) << filled_;
    filled_ += count;
    while (filled_ >= 8) {
      out_.push_back(static_cast<std::uint8_t>(buffer_ & 0xFFU));
      buffer_ >>= 8;
      filled_ -= 8;
    }
  }
  void huffman(std::uint32_t code, int length) {
    std::uint32_t reversed = 0;
    for (int i = 0; i < length; ++i)
      reversed |= ((code >> i) & 1U) << (length - 1 - i);
    bits(reversed, length);
  }
  void flush() {
    if (filled_ > 0)
      out_.push_back(static_cast<std::uint8_t>(buffer_ & 0xFFU));
    buffer_ = 0;
    filled_ = 0;
  }

 private:
  std::vector<std::uint8_t>& out_;
  std::uint64_t buffer_ = 0;
  int filled_ = 0;
};

// RFC 1951 3.2.6: the fixed literal/length code.
void fixed_literal(BitWriter& w, int symbol) {
  if (symbol <= 143) {
    w.huffman(0x30U + static_cast<std::uint32_t>(symbol), 8);
  } else if (symbol <= 255) {
    w.huffman(0x190U + static_cast<std::uint32_t>(symbol - 144), 9);
  } else if (symbol <= 279) {
    w.huffman(static_cast<std::uint32_t>(symbol - 256), 7);
  } else {
    w.huffman(0xC0U + static_cast<std::uint32_t>(symbol - 280), 8);
  }
}

constexpr std::array<int, 29> kLengthBase = {3,  4,  5,  6,   7,   8,   9,   10,  11, 13,
                                             15, 17, 19, 23,  27,  31,  35,  43,  51, 59,
                                             67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::array<int, 29> kLengthExtra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                              2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr std::array<int, 30> kDistanceBase = {
    1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
    193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
constexpr std::array<int, 30> kDistanceExtra = {0, 0, 0,  0,  1,  1,  2,  2,  3,  3,
                                                4, 4, 5,  5,  6,  6,  7,  7,  8,  8,
                                                9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

void fixed_match(BitWriter& w, int length, int distance) {
  int l = 28;
  while (kLengthBase[static_cast<std::size_t>(l)] > length)
    --l;
  fixed_literal(w, 257 + l);
  w.bits(static_cast<std::uint32_t>(length - kLengthBase[static_cast<std::size_t>(l)]),
         kLengthExtra[static_cast<std::size_t>(l)]);
  int d = 29;
  while (kDistanceBase[static_cast<std::size_t>(d)] > distance)
    --d;
  w.huffman(static_cast<std::uint32_t>(d), 5);
  w.bits(static_cast<std::uint32_t>(distance - kDistanceBase[static_cast<std::size_t>(d)]),
         kDistanceExtra[static_cast<std::size_t>(d)]);
}

// One fixed-Huffman block; greedy LZ77 with hash chains over a 32 KiB window.
void deflate_fixed(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out) {
  constexpr int kWindow = 32768;
  constexpr int kMinMatch = 3;
  constexpr int kMaxMatch = 258;
  constexpr int kMaxChain = 32;  // tries per position: enough for rendered images
  constexpr int kHashBits = 15;
  BitWriter w(out);
  w.bits(1, 1);  // BFINAL
  w.bits(1, 2);  // BTYPE = 01, fixed Huffman
  const auto n = static_cast<std::ptrdiff_t>(in.size());
  std::vector<std::int32_t> head(1U << kHashBits, -1);
  std::vector<std::int32_t> previous(static_cast<std::size_t>(kWindow), -1);
  auto hash_at = [&](std::ptrdiff_t i) {
    const std::uint32_t v = (static_cast<std::uint32_t>(in[static_cast<std::size_t>(i)]) << 16) |
                            (static_cast<std::uint32_t>(in[static_cast<std::size_t>(i + 1)]) << 8) |
                            in[static_cast<std::size_t>(i + 2)];
    return (v * 2654435761U) >> (32 - kHashBits);
  };
  auto insert = [&](std::ptrdiff_t i) {
    if (i + kMinMatch > n)
      return;
    const std::uint32_t h = hash_at(i);
    previous[static_cast<std::size_t>(i % kWindow)] = head[h];
    head[h] = static_cast<std::int32_t>(i);
  };
  std::ptrdiff_t i = 0;
  while (i < n) {
    int best_length = 0;
    std::ptrdiff_t best_distance = 0;
    if (i + kMinMatch <= n) {
      std::int32_t candidate = head[hash_at(i)];
      const std::ptrdiff_t max_length = std::min<std::ptrdiff_t>(kMaxMatch, n - i);
      for (int tries = 0; candidate >= 0 && tries < kMaxChain; ++tries) {
        const std::ptrdiff_t distance = i - candidate;
        if (distance > kWindow - 1 || distance <= 0)
          break;
        int length = 0;
        while (length < max_length && in[static_cast<std::size_t>(candidate + length)] ==
                                          in[static_cast<std::size_t>(i + length)]) {
          ++length;
        }
        if (length > best_length) {
          best_length = length;
          best_distance = distance;
          if (length == max_length)
            break;
        }
        const std::int32_t next = previous[static_cast<std::size_t>(candidate % kWindow)];
        if (next >= candidate)
          break;  // slot reused by a newer position: chain ends
        candidate = next;
      }
    }
    if (best_length >= kMinMatch) {
      fixed_match(w, best_length, static_cast<int>(best_distance));
      for (int k = 0; k < best_length; ++k)
        insert(i + k);
      i += best_length;
    } else {
      fixed_literal(w, in[static_cast<std::size_t>(i)]);
      insert(i);
      ++i;
    }
  }
  fixed_literal(w, 256);  // end of block
  w.flush();
}

void deflate_stored(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out) {
  constexpr std::size_t kMaxBlock = 65535;
  std::size_t offset = 0;
  do {
    const std::size_t length = std::min(kMaxBlock, in.size() - offset);
    const bool final_block = offset + length == in.size();
    out.push_back(final_block ? 1 : 0);  // BFINAL, BTYPE = 00, then byte aligned
    out.push_back(static_cast<std::uint8_t>(length & 0xFFU));
    out.push_back(static_cast<std::uint8_t>(length >> 8));
    out.push_back(static_cast<std::uint8_t>(~length & 0xFFU));
    out.push_back(static_cast<std::uint8_t>((~length >> 8) & 0xFFU));
    out.insert(out.end(), in.begin() + static_cast<std::ptrdiff_t>(offset),
               in.begin() + static_cast<std::ptrdiff_t>(offset + length));
    offset += length;
  } while (offset < in.size());
}

void put_u32_be(std::vector<std::uint8_t>& out, std::uint32_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 24));
  out.push_back(static_cast<std::uint8_t>(v >> 16));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v));
}

void put_chunk(std::vector<std::uint8_t>& png, const char type[4],
               std::span<const std::uint8_t> payload) {
  put_u32_be(png, static_cast<std::uint32_t>(payload.size()));
  const std::size_t type_at = png.size();
  png.insert(png.end(), type, type + 4);
  png.insert(png.end(), payload.begin(), payload.end());
  // The CRC covers the chunk type and the payload.
  put_u32_be(png, crc32(std::span(png).subspan(type_at, 4 + payload.size())));
}

// PNG filter per row: the one among None/Sub/Up with the smallest sum of |signed residual|
// (the usual heuristic; flat and gradient regions turn into runs of small numbers).
void filter_rows(std::span<const std::uint8_t> rgb, int width, int height, bool allow_filters,
                 std::vector<std::uint8_t>& out) {
  const std::size_t stride = static_cast<std::size_t>(width) * 3;
  std::array<std::vector<std::uint8_t>, 3> candidate;
  for (auto& c : candidate)
    c.resize(stride);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = rgb.data() + static_cast<std::size_t>(y) * stride;
    const std::uint8_t* up = y > 0 ? row - stride : nullptr;
    int best = 0;
    if (allow_filters) {
      std::array<long, 3> cost{};
      for (std::size_t x = 0; x < stride; ++x) {
        candidate[0][x] = row[x];
        candidate[1][x] = static_cast<std::uint8_t>(row[x] - (x >= 3 ? row[x - 3] : 0));
        candidate[2][x] = static_cast<std::uint8_t>(row[x] - (up != nullptr ? up[x] : 0));
        for (int f = 0; f < 3; ++f)
          cost[static_cast<std::size_t>(f)] += std::abs(static_cast<int>(
              static_cast<std::int8_t>(candidate[static_cast<std::size_t>(f)][x])));
      }
      for (int f = 1; f < 3; ++f) {
        if (cost[static_cast<std::size_t>(f)] < cost[static_cast<std::size_t>(best)])
          best = f;
      }
    } else {
      std::copy(row, row + stride, candidate[0].begin());
    }
    out.push_back(static_cast<std::uint8_t>(best));
    out.insert(out.end(), candidate[static_cast<std::size_t>(best)].begin(),
               candidate[static_cast<std::size_t>(best)].end());
  }
}

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k)
        c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::uint8_t b : bytes)
    crc = table[(crc ^ b) & 0xFFU] ^ (crc >> 8);
  return ~crc;
}

std::uint32_t adler32(std::span<const std::uint8_t> bytes) {
  constexpr std::uint32_t kModulus = 65521;
  std::uint32_t a = 1;
  std::uint32_t b = 0;
  for (std::uint8_t byte : bytes) {
    a = (a + byte) % kModulus;
    b = (b + a) % kModulus;
  }
  return (b << 16) | a;
}

std::vector<std::uint8_t> zlib_compress(std::span<const std::uint8_t> bytes,
                                        PngCompression compression) {
  std::vector<std::uint8_t> out;
  out.reserve(bytes.size() / 2 + 64);
  out.push_back(0x78);  // CMF: deflate, 32 KiB window
  out.push_back(0x01);  // FLG: no dictionary, check bits make 0x7801 a multiple of 31
  if (compression == PngCompression::kStored) {
    deflate_stored(bytes, out);
  } else {
    deflate_fixed(bytes, out);
  }
  put_u32_be(out, adler32(bytes));
  return out;
}

std::vector<std::uint8_t> encode_png(std::span<const std::uint8_t> rgb, int width, int height,
                                     PngCompression compression) {
  if (width < 1 || height < 1) {
    throw std::invalid_argument("encode_png: width and height must be >= 1, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  const std::size_t expected =
      static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3;
  if (rgb.size() != expected) {
    throw std::invalid_argument(
        "encode_png: expected width*height*3 = " + std::to_string(expected) + " RGB bytes, got " +
        std::to_string(rgb.size()));
  }
  std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> header;
  put_u32_be(header, static_cast<std::uint32_t>(width));
  put_u32_be(header, static_cast<std::uint32_t>(height));
  header.insert(header.end(),
                {8, 2, 0, 0, 0});  // 8 bits, truecolor RGB, deflate, filters, no interlace
  put_chunk(png, "IHDR", header);
  std::vector<std::uint8_t> filtered;
  filtered.reserve(expected + static_cast<std::size_t>(height));
  filter_rows(rgb, width, height, compression != PngCompression::kStored, filtered);
  put_chunk(png, "IDAT", zlib_compress(filtered, compression));
  put_chunk(png, "IEND", {});
  return png;
}

void write_png(const std::filesystem::path& path, std::span<const std::uint8_t> rgb, int width,
               int height, PngCompression compression) {
  const std::vector<std::uint8_t> png = encode_png(rgb, width, height, compression);
  std::ofstream file(path, std::ios::binary);
  if (!file)
    throw std::runtime_error("write_png: cannot open " + path.string() + " for writing");
  file.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  if (!file)
    throw std::runtime_error("write_png: writing " + path.string() + " failed");
}

}  // namespace poise::render
