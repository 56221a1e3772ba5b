// Helper for the scripted render checks (tests/render/check_png.py, check_video.py):
//   poise_render_tool png-pattern OUT.png none|fast|best WIDTH HEIGHT
//   poise_render_tool video MODEL.xml OUT.mp4 SECONDS      (model standing still, 640x480, 25 fps)
//   poise_render_tool frame MODEL.xml OUT.png              (one frame with demo overlay markers)
// Exit code 77 means "skipped": no EGL or no ffmpeg here.
#include <mujoco/mujoco.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/render/offscreen.hpp"
#include "poise/render/png.hpp"
#include "poise/render/video.hpp"

namespace {

constexpr int kSkipped = 77;

// Must match pattern() in check_png.py: a checkerboard (long runs), a product (structure) and
// an LCG hash (incompressible noise), so both literals and matches are exercised.
std::vector<std::uint8_t> pattern(int width, int height) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
      rgb[i] = ((x / 8 + y / 8) % 2) != 0 ? 200 : 30;
      rgb[i + 1] = static_cast<std::uint8_t>((x * y) & 0xFF);
      const std::uint32_t h = (static_cast<std::uint32_t>(x) * 1103515245U + 12345U) ^
                              (static_cast<std::uint32_t>(y) * 2654435761U);
      rgb[i + 2] = x < width / 2 ? static_cast<std::uint8_t>(h >> 24) : 77;
    }
  }
  return rgb;
}

struct Model {
  explicit Model(const std::string& path) {
    char error[1000] = "";
    model = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
    if (model == nullptr)
      throw std::runtime_error("cannot load " + path + ": " + error);
    data = mj_makeData(model);
    if (model->nkey > 0)
      mj_resetDataKeyframe(model, data, 0);  // the model's standing pose
    mj_forward(model, data);
  }
  ~Model() {
    mj_deleteData(data);
    mj_deleteModel(model);
  }
  mjModel* model = nullptr;
  mjData* data = nullptr;
};

int video(const std::string& model_path, const std::string& out, double seconds) {
  Model m(model_path);
  poise::render::VideoOptions options;
  options.video_path = out;
  options.camera.distance = 4.0;
  poise::render::RunRecorder recorder(m.model, options);
  const double dt = m.model->opt.timestep;
  const auto start = std::chrono::steady_clock::now();
  const long ticks = std::lround(seconds / dt);
  for (long k = 0; k < ticks; ++k) {
    m.data->time = static_cast<double>(k) * dt;
    poise::render::Overlay overlay;
    char status[64];
    std::snprintf(status, sizeof status, "t = %.2f s", m.data->time);
    overlay.status_line = status;
    recorder.frame(m.data, overlay, m.data->time);
  }
  recorder.finish();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("frames %d rendered %d wall %.2f s (%.1f ms per frame incl. encoding)\n",
              recorder.frames_emitted(), recorder.frames_rendered(), wall,
              1e3 * wall / std::max(1, recorder.frames_rendered()));
  return 0;
}

int frame(const std::string& model_path, const std::string& out) {
  Model m(model_path);
  poise::render::OffscreenRenderer renderer(m.model, 640, 480);
  poise::render::Overlay overlay;
  using poise::render::Rect;
  for (int k = 0; k < 4; ++k) {
    const double side = k % 2 == 0 ? 0.1 : -0.1;
    overlay.footsteps.push_back(Rect{Eigen::Vector3d(0.25 * k, side, 0.0), 0.1 * k,
                                     Eigen::Vector2d(0.12, 0.07),
                                     k == 0 ? poise::render::palette::kCurrentSupport
                                            : poise::render::palette::kPlannedFootstep});
  }
  for (int k = 0; k < 12; ++k)
    overlay.cop_points.emplace_back(0.07 * k, 0.02 * (k % 3), 0.0);
  overlay.capture_point = Eigen::Vector3d(0.3, 0.0, 0.0);
  overlay.hand_target = Eigen::Vector3d(0.4, -0.3, 1.0);
  overlay.status_line = "t = 0.000 s\nsolve 0.42 ms, 3 iterations";
  poise::render::Camera camera;
  const auto start = std::chrono::steady_clock::now();
  renderer.render(m.data, overlay, camera);
  const double ms =
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  renderer.write_png(out);
  std::printf("rendered in %.1f ms (first frame)\n", ms);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.size() == 5 && args[0] == "png-pattern") {
      const int width = std::stoi(args[3]);
      const int height = std::stoi(args[4]);
      const auto compression = args[2] == "none"   ? poise::render::PngCompression::kNone
                               : args[2] == "best" ? poise::render::PngCompression::kBest
                                                   : poise::render::PngCompression::kFast;
      poise::render::write_png(args[1], pattern(width, height), width, height, compression);
      return 0;
    }
    if (args.size() == 4 && args[0] == "video")
      return video(args[1], args[2], std::stod(args[3]));
    if (args.size() == 3 && args[0] == "frame")
      return frame(args[1], args[2]);
  } catch (const poise::render::EglUnavailable& e) {
    std::cerr << "skipped: " << e.what() << "\n";
    return kSkipped;
  } catch (const std::exception& e) {
    std::cerr << "poise_render_tool: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "usage: poise_render_tool png-pattern OUT.png none|fast|best W H\n"
               "       poise_render_tool video MODEL.xml OUT.mp4 SECONDS\n"
               "       poise_render_tool frame MODEL.xml OUT.png\n";
  return 2;
}
