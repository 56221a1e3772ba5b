// Video files through ffmpeg, and the recording hook the experiment runner calls every tick.
#pragma once

#include <mujoco/mujoco.h>

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include "poise/render/camera.hpp"
#include "poise/render/offscreen.hpp"
#include "poise/render/overlay.hpp"

namespace poise::render {

// Pipes raw RGB frames (rows top-down) into `ffmpeg -f rawvideo ... -pix_fmt yuv420p FILE`.
// ffmpeg is started without a shell (no quoting issues with the path).
class VideoWriter {
 public:
  // width and height must be even (yuv420p); codec e.g. "libx264" or "mpeg4". Throws
  // std::invalid_argument on bad sizes/fps, std::runtime_error if ffmpeg cannot be started.
  VideoWriter(const std::filesystem::path& path, int width, int height, double fps,
              const std::string& codec = "libx264");
  ~VideoWriter();  // finishes quietly if finish() was not called
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  void write_frame(std::span<const std::uint8_t> rgb);  // throws if ffmpeg went away
  // Closes the pipe and waits for ffmpeg; throws std::runtime_error if it failed.
  void finish();
  int frames_written() const { return frames_written_; }

 private:
  std::filesystem::path path_;
  int width_;
  int height_;
  int pipe_fd_ = -1;
  pid_t pid_ = -1;
  int frames_written_ = 0;
};

struct VideoOptions {
  std::filesystem::path video_path;  // empty: no video
  std::filesystem::path frames_dir;  // empty: no PNG frames (frame_00000.png, ...)
  int width = 640;
  int height = 480;
  double fps = 25.0;  // frames per second of *simulated* time
  std::string codec = "libx264";
  std::string track_body;  // body the camera follows; empty = floating base
  Camera camera{};         // initial camera (its lookat is replaced by the tracking)
  SceneOptions scene{};
};

// Records a run: call frame() after every simulation tick; it renders when the next video frame
// is due (every 1/fps of simulated time), from a private copy of the data.
class RunRecorder {
 public:
  RunRecorder(const mjModel* model, VideoOptions options);
  ~RunRecorder();
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  void frame(const mjData* data, const Overlay& overlay, double t);
  void finish();  // flushes the video; throws if ffmpeg failed
  int frames_rendered() const { return frames_rendered_; }
  int frames_emitted() const { return frames_emitted_; }  // >= rendered if the sim jumped
  const OffscreenRenderer& renderer() const { return *renderer_; }

 private:
  VideoOptions options_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  std::unique_ptr<VideoWriter> video_;
  FollowCamera follow_;
  double next_frame_t_ = 0.0;
  bool started_ = false;
  int frames_rendered_ = 0;
  int frames_emitted_ = 0;
};

}  // namespace poise::render
