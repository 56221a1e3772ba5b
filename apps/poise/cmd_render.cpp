// `poise render RUN_DIR|LOG.csv [--video FILE.mp4] [--frames DIR] [--png FILE --at T]`: draws a
// finished run (its log.csv) into a video and/or PNG frames, headless (EGL). `poise run --video`
// uses the same replay. docs/render.md.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "log_video.hpp"
#include "poise/experiment/runner.hpp"
#include "poise/render/video.hpp"
#include "poise/robot/model.hpp"

namespace {

using namespace poise;

struct RenderArgs {
  std::string input;
  std::string model;
  std::string video;
  std::string frames;
  int width = 640;
  int height = 480;
  double fps = 25.0;
  bool shadows = false;
  double at = -1.0;
  std::string png;
  render::Camera camera{};
};

int run_render(const RenderArgs& args) {
  std::filesystem::path log = args.input;
  if (std::filesystem::is_directory(log))
    log /= "log.csv";
  if (args.video.empty() && args.frames.empty() && args.png.empty()) {
    throw std::invalid_argument(
        "poise render: give --video FILE.mp4, --frames DIR or --png FILE --at T");
  }
  if (!args.png.empty() && args.at < 0.0) {
    throw std::invalid_argument("poise render: --png needs --at T (s, the tick to draw)");
  }
  const std::filesystem::path model_path =
      args.model.empty() ? experiment::default_robot_model() : std::filesystem::path(args.model);
  const robot::Model model = robot::Model::load(model_path.string());
  render::VideoOptions options;
  options.video_path = args.video;
  options.frames_dir = args.frames;
  options.width = args.width;
  options.height = args.height;
  options.fps = args.fps;
  options.scene.shadows = args.shadows;
  options.camera = args.camera;
  if (!args.png.empty()) {
    app::render_log_frame(log, model, args.at, args.png, options);
    std::cout << "poise render: t = " << args.at << " s -> " << args.png << "\n";
    if (args.video.empty() && args.frames.empty())
      return 0;
  }
  const int frames = app::record_from_log(log, model, options);
  std::cout << "poise render: " << frames << " frames";
  if (!args.video.empty())
    std::cout << " -> " << args.video;
  if (!args.frames.empty())
    std::cout << " -> " << args.frames << "/frame_NNNNN.png";
  std::cout << "\n";
  return 0;
}

const bool registered = poise::app::register_command({
    "render",
    "Draw a finished run (RUN_DIR/log.csv) into a video and/or PNG frames, headless",
    [](CLI::App& sub) -> std::function<int()> {
      auto args = std::make_shared<RenderArgs>();
      sub.add_option("run", args->input, "Run folder written by `poise run`, or its log.csv")
          ->required()
          ->check(CLI::ExistingPath);
      sub.add_option("--model", args->model, "Robot model of the run (default: the project's)");
      sub.add_option("--video", args->video, "Output video (.mp4, h264)");
      sub.add_option("--frames", args->frames, "Output folder for frame_NNNNN.png");
      sub.add_option("--width", args->width, "Frame width, px (even)")
          ->default_val(640)
          ->check(CLI::Range(16, 8192));
      sub.add_option("--height", args->height, "Frame height, px (even)")
          ->default_val(480)
          ->check(CLI::Range(16, 8192));
      sub.add_option("--fps", args->fps, "Frames per second of simulated time")
          ->default_val(25.0)
          ->check(CLI::PositiveNumber);
      sub.add_option("--png", args->png, "Draw one frame (the tick at --at) into this PNG");
      sub.add_option("--at", args->at, "Time of the --png frame, s")->check(CLI::NonNegativeNumber);
      sub.add_option("--distance", args->camera.distance, "Camera distance to the robot, m")
          ->capture_default_str()
          ->check(CLI::PositiveNumber);
      sub.add_option("--azimuth", args->camera.azimuth_deg,
                     "Camera azimuth, deg (0: looking along +x)")
          ->capture_default_str();
      sub.add_option("--elevation", args->camera.elevation_deg,
                     "Camera elevation, deg (< 0: from above)")
          ->capture_default_str()
          ->check(CLI::Range(-89.0, 89.0));
      sub.add_flag("--shadows", args->shadows, "Draw shadows (3-4x slower)");
      return [args] { return run_render(*args); };
    },
});

}  // namespace
