// Headless rendering through EGL (Mesa surfaceless platform: no X server, no window).
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/render/camera.hpp"
#include "poise/render/overlay.hpp"
#include "poise/render/scene.hpp"

namespace poise::render {

// Thrown when no EGL display/context can be had (tests skip on it; other failures stay errors).
class EglUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An OpenGL context without a surface; made current on construction and by make_current().
class EglContext {
 public:
  EglContext();  // throws EglUnavailable
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;
  void make_current() const;

 private:
  void* display_ = nullptr;
  void* context_ = nullptr;
};

class OffscreenRenderer {
 public:
  // `model` must outlive the renderer. width, height in pixels (1..8192); throws
  // std::invalid_argument on bad sizes, EglUnavailable without EGL.
  OffscreenRenderer(const mjModel* model, int width, int height, SceneOptions options = {});
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Renders one frame; returns RGB bytes, rows top-down, width*height*3. `data` is only read.
  const std::vector<std::uint8_t>& render(const mjData* data, const Overlay& overlay,
                                          const Camera& camera);
  const std::vector<std::uint8_t>& last_frame() const { return rgb_top_down_; }
  // Writes the last rendered frame.
  void write_png(const std::filesystem::path& path) const;

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_;
  int height_;
  std::unique_ptr<EglContext> egl_;
  mjrContext context_{};
  Scene scene_;
  std::vector<std::uint8_t> rgb_bottom_up_;
  std::vector<std::uint8_t> rgb_top_down_;
};

// Draws `scene` and the status text into the current framebuffer (shared with the viewer).
void draw_scene(Scene& scene, const mjrContext& context, mjrRect viewport,
                const std::string& status_line);

}  // namespace poise::render
