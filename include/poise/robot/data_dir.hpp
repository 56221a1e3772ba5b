// Where Poise's data lives: the HRP-2-like model, the scenarios and the plot scripts
// (<data_dir>/models, scenarios, tools). The same lookup serves the build tree and an installed
// tree, which have the same layout (docs/library.md):
//   1. $POISE_DATA_DIR, if set;
//   2. share/poise next to the library folder holding libpoise_robot (a path relative to the
//      library, fixed when the build is configured, so an installed tree can be moved).
#pragma once

#include <filesystem>

namespace poise::robot {

// Throws std::runtime_error naming $POISE_DATA_DIR when it is set but holds no Poise data, or
// the folder looked in and how to point at the data otherwise.
std::filesystem::path data_dir();

// data_dir() / "models/hrp2like/hrp2like.xml".
std::filesystem::path default_model_path();

}  // namespace poise::robot
