// The abstract MuJoCo scene shared by the offscreen renderer and the viewer: model geoms from a
// private copy of the simulation's mjData (rendering never writes to the caller's data), plus the
// overlay markers appended as extra mjvGeom.
#pragma once

#include <mujoco/mujoco.h>

#include "poise/render/camera.hpp"
#include "poise/render/overlay.hpp"

namespace poise::render {

struct SceneOptions {
  int max_overlay_geoms = 600;  // room reserved in mjvScene for overlay markers
  bool shadows = false;         // 3-4x slower offscreen; off by default for video
  bool reflections = false;
  bool show_contacts = false;
  OverlayStyle style{};
};

// Appends the overlay's markers to `scn` (after mjv_updateScene). Throws std::invalid_argument
// when they do not fit in the room left in the scene.
void append_overlay_geoms(const Overlay& overlay, const OverlayStyle& style, mjvScene* scn);

class Scene {
 public:
  // `model` must outlive the Scene.
  Scene(const mjModel* model, SceneOptions options);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  // Rebuilds the scene from `data` (copied, never modified), the overlay and the camera.
  void update(const mjData* data, const Overlay& overlay, const Camera& camera);

  mjvScene* mjv_scene() { return &scene_; }
  const mjModel* model() const { return model_; }
  const SceneOptions& options() const { return options_; }

 private:
  const mjModel* model_;
  SceneOptions options_;
  mjData* data_copy_ = nullptr;
  mjvScene scene_{};
  mjvOption option_{};
  mjvCamera camera_{};
};

}  // namespace poise::render
