#include "poise/render/png.hpp"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

namespace poise::render {

namespace {

int zlib_level(PngCompression compression) {
  switch (compression) {
    case PngCompression::kNone:
      return 0;
    case PngCompression::kFast:
      return 1;
    case PngCompression::kBest:
      return 9;
  }
  return 1;
}

// libpng reports an error by calling on_error, which must not return: it keeps the message and
// jumps back to the setjmp in write_all (libpng's documented error path; no exception ever
// crosses libpng's C frames). Between setjmp and the jump only trivially destructible locals
// live.
struct WriteState {
  std::vector<std::uint8_t>* out = nullptr;
  char message[256] = "";
};

void on_error(png_structp png, png_const_charp message) {
  auto* state = static_cast<WriteState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof state->message, "%s", message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

void append(png_structp png, png_bytep data, png_size_t length) {
  auto* state = static_cast<WriteState*>(png_get_io_ptr(png));
  bool failed = false;
  try {
    state->out->insert(state->out->end(), data, data + length);
  } catch (...) {
    failed = true;
  }
  if (failed)
    png_error(png, "out of memory");
}

void no_flush(png_structp) {}

bool write_all(png_structp png, png_infop info, const std::uint8_t* rgb, int width, int height,
               PngCompression compression) {
  if (setjmp(png_jmpbuf(png)))
    return false;
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, zlib_level(compression));
  if (compression == PngCompression::kNone)
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  png_write_info(png, info);
  const std::size_t stride = static_cast<std::size_t>(width) * 3;
  for (int y = 0; y < height; ++y) {
    // libpng takes non-const rows but only reads them.
    png_write_row(png, const_cast<png_bytep>(rgb + static_cast<std::size_t>(y) * stride));
  }
  png_write_end(png, nullptr);
  return true;
}

}  // namespace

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
  std::vector<std::uint8_t> out;
  out.reserve(expected / 2 + 1024);
  WriteState state;
  state.out = &out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, on_error, on_warning);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  bool ok = png != nullptr && info != nullptr;
  if (ok) {
    png_set_write_fn(png, &state, append, no_flush);
    ok = write_all(png, info, rgb.data(), width, height, compression);
  }
  png_destroy_write_struct(&png, &info);
  if (!ok) {
    throw std::runtime_error(std::string("encode_png: libpng failed: ") +
                             (state.message[0] != '\0' ? state.message : "cannot start"));
  }
  return out;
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
