// Loading a description's model file (private to src/robot): the file as it is, or, when the
// description gives roles as a body and an offset, its text with a <site> added to each such
// body, loaded from memory with the file's own name (so relative assets still resolve); a URDF
// completed from its description (load_urdf).
#pragma once

#include <mujoco/mujoco.h>

#include <filesystem>
#include <string>
#include <vector>

#include "poise/robot/description.hpp"

namespace poise::robot::detail {

// nullptr with MuJoCo's message in `error` when it cannot load the file; throws
// std::invalid_argument naming the field for a body that cannot take a site.
mjModel* load_model_file(const Description& description, char* error, int error_size);

// `text` loaded from memory under `path` (whose folder still resolves the model's assets);
// nullptr with MuJoCo's message in `error`.
mjModel* load_text(const std::filesystem::path& path, const std::string& text, char* error,
                   int error_size);

// A URDF (urdf.cpp): MuJoCo's import completed from the URDF and the description (a free root
// joint, a motor per moving joint with the URDF's efforts, the sites, the standing keyframe, a
// floor, 1 ms steps). Throws std::invalid_argument with the first of urdf_problems().
mjModel* load_urdf(const Description& description, char* error, int error_size);
// What the URDF or its description lacks for that, each with its fix (all fatal).
std::vector<CheckItem> urdf_problems(const Description& description);

}  // namespace poise::robot::detail
