#include "poise/render/video.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/render/png.hpp"

extern char** environ;

namespace poise::render {
namespace {

std::string format_fps(double fps) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", fps);
  return text;
}

// write() that reports a dead reader as an error instead of letting SIGPIPE kill the process:
// SIGPIPE is blocked for this thread during the write and a pending one is consumed.
bool write_all(int fd, const std::uint8_t* bytes, std::size_t count) {
  sigset_t pipe_only;
  sigset_t previous;
  sigemptyset(&pipe_only);
  sigaddset(&pipe_only, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_only, &previous);
  bool ok = true;
  while (count > 0) {
    const ssize_t written = ::write(fd, bytes, count);
    if (written < 0) {
      if (errno == EINTR)
        continue;
      ok = false;
      break;
    }
    bytes += written;
    count -= static_cast<std::size_t>(written);
  }
  const int write_errno = errno;
  if (!ok && write_errno == EPIPE) {
    const timespec no_wait{0, 0};
    sigtimedwait(&pipe_only, nullptr, &no_wait);
  }
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  errno = write_errno;  // the caller reports why the write failed
  return ok;
}

}  // namespace

VideoWriter::VideoWriter(const std::filesystem::path& path, int width, int height, double fps,
                         const std::string& codec)
    : path_(path), width_(width), height_(height) {
  if (width < 2 || height < 2 || width % 2 != 0 || height % 2 != 0) {
    throw std::invalid_argument(
        "VideoWriter: width and height must be even and >= 2 (yuv420p), got " +
        std::to_string(width) + "x" + std::to_string(height));
  }
  if (!(fps > 0.0) || !std::isfinite(fps)) {
    throw std::invalid_argument("VideoWriter: fps must be > 0, got " + std::to_string(fps));
  }
  if (path.empty())
    throw std::invalid_argument("VideoWriter: empty output path");
  if (path.has_parent_path())
    std::filesystem::create_directories(path.parent_path());

  std::vector<std::string> args = {"ffmpeg",
                                   "-hide_banner",
                                   "-loglevel",
                                   "error",
                                   "-y",
                                   "-f",
                                   "rawvideo",
                                   "-pix_fmt",
                                   "rgb24",
                                   "-s",
                                   std::to_string(width) + "x" + std::to_string(height),
                                   "-framerate",
                                   format_fps(fps),
                                   "-i",
                                   "-",
                                   "-an",
                                   "-c:v",
                                   codec};
  if (codec == "libx264")
    args.insert(args.end(), {"-preset", "veryfast", "-crf", "20"});
  args.insert(args.end(), {"-pix_fmt", "yuv420p", "-movflags", "+faststart", path.string()});
  std::vector<char*> argv;
  for (std::string& a : args)
    argv.push_back(a.data());
  argv.push_back(nullptr);

  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("VideoWriter: pipe failed: ") + std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);  // dup2 clears CLOEXEC
  const int spawn_error = posix_spawnp(&pid_, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  if (spawn_error != 0) {
    ::close(fds[1]);
    pid_ = -1;
    throw std::runtime_error("VideoWriter: cannot start ffmpeg (" +
                             std::string(std::strerror(spawn_error)) +
                             "); install the Debian package ffmpeg");
  }
  pipe_fd_ = fds[1];
}

VideoWriter::~VideoWriter() {
  try {
    finish();
  } catch (const std::exception&) {
    // A destructor must not throw; finish() is the place to see ffmpeg's failure.
  }
}

void VideoWriter::write_frame(std::span<const std::uint8_t> rgb) {
  const std::size_t expected =
      static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3;
  if (rgb.size() != expected) {
    throw std::invalid_argument("VideoWriter::write_frame: expected " + std::to_string(expected) +
                                " RGB bytes (" + std::to_string(width_) + "x" +
                                std::to_string(height_) + "x3), got " + std::to_string(rgb.size()));
  }
  if (pipe_fd_ < 0)
    throw std::runtime_error("VideoWriter: " + path_.string() + " already finished");
  if (!write_all(pipe_fd_, rgb.data(), rgb.size())) {
    throw std::runtime_error("VideoWriter: ffmpeg stopped reading frames for " + path_.string() +
                             " (" + std::strerror(errno) + ")");
  }
  ++frames_written_;
}

void VideoWriter::finish() {
  if (pipe_fd_ >= 0) {
    ::close(pipe_fd_);
    pipe_fd_ = -1;
  }
  if (pid_ < 0)
    return;
  int status = 0;
  pid_t waited = -1;
  do {
    waited = waitpid(pid_, &status, 0);
  } while (waited < 0 && errno == EINTR);
  pid_ = -1;
  if (waited < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const int code = waited >= 0 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    throw std::runtime_error("VideoWriter: ffmpeg failed writing " + path_.string() +
                             " (exit code " + std::to_string(code) + ")");
  }
}

RunRecorder::RunRecorder(const mjModel* model, VideoOptions options)
    : options_(std::move(options)), follow_(model, options_.track_body, options_.camera) {
  if (options_.video_path.empty() && options_.frames_dir.empty()) {
    throw std::invalid_argument("RunRecorder: set VideoOptions::video_path or frames_dir");
  }
  if (!(options_.fps > 0.0) || !std::isfinite(options_.fps)) {
    throw std::invalid_argument("RunRecorder: VideoOptions::fps must be > 0, got " +
                                std::to_string(options_.fps));
  }
  renderer_ =
      std::make_unique<OffscreenRenderer>(model, options_.width, options_.height, options_.scene);
  if (!options_.video_path.empty()) {
    video_ = std::make_unique<VideoWriter>(options_.video_path, options_.width, options_.height,
                                           options_.fps, options_.codec);
  }
  if (!options_.frames_dir.empty())
    std::filesystem::create_directories(options_.frames_dir);
}

RunRecorder::~RunRecorder() = default;

void RunRecorder::frame(const mjData* data, const Overlay& overlay, double t) {
  const double period = 1.0 / options_.fps;
  if (!started_) {
    next_frame_t_ = t;
    started_ = true;
  }
  const double tolerance = 1e-9 * period;  // sim times are sums of dt: allow rounding
  if (t + tolerance < next_frame_t_)
    return;
  const Camera& camera = follow_.update(data, t);
  const std::vector<std::uint8_t>& rgb = renderer_->render(data, overlay, camera);
  ++frames_rendered_;
  // If the simulation jumped over several frame times, repeat the frame to keep the video's
  // clock equal to simulated time.
  const int due = 1 + static_cast<int>(std::floor((t - next_frame_t_ + tolerance) / period));
  if (!options_.frames_dir.empty()) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.png", frames_emitted_);
    write_png(options_.frames_dir / name, rgb, options_.width, options_.height);
  }
  for (int k = 0; k < due; ++k) {
    if (video_)
      video_->write_frame(rgb);
    ++frames_emitted_;
  }
  next_frame_t_ += due * period;
}

void RunRecorder::finish() {
  if (video_)
    video_->finish();
}

}  // namespace poise::render
