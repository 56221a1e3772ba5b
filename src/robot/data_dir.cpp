#include "poise/robot/data_dir.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace poise::robot {

namespace {

// A data folder is one that holds the default model.
const std::filesystem::path kModel = std::filesystem::path("models") / "hrp2like" / "hrp2like.xml";

bool holds_data(const std::filesystem::path& dir) {
  std::error_code error;
  return std::filesystem::is_regular_file(dir / kModel, error);
}

// The file of the shared object (or executable) this function was linked into.
std::filesystem::path this_binary() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&this_binary), &info) == 0 || info.dli_fname == nullptr)
    return {};
  std::error_code error;
  const std::filesystem::path path = std::filesystem::canonical(info.dli_fname, error);
  return error ? std::filesystem::path(info.dli_fname) : path;
}

}  // namespace

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("POISE_DATA_DIR"); env != nullptr && *env != '\0') {
    const std::filesystem::path dir(env);
    if (!holds_data(dir)) {
      throw std::runtime_error("POISE_DATA_DIR='" + dir.string() + "': expected a Poise data " +
                               "folder (with " + kModel.string() + "), not found");
    }
    return dir;
  }
  const std::filesystem::path binary = this_binary();
  const std::filesystem::path dir =
      (binary.parent_path() / POISE_DATA_FROM_LIBDIR).lexically_normal();
  if (binary.empty() || !holds_data(dir)) {
    throw std::runtime_error("cannot find Poise's data folder: expected " + kModel.string() +
                             " in '" + dir.string() + "' (next to '" + binary.string() +
                             "'); set POISE_DATA_DIR to <install prefix>/share/poise");
  }
  return dir;
}

std::filesystem::path default_model_path() {
  return data_dir() / kModel;
}

}  // namespace poise::robot
