// VideoWriter error paths (ffmpeg needed) and RunRecorder's frame clock (EGL needed).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "box_model.hpp"
#include "poise/render/video.hpp"

namespace poise::render {
namespace {

bool have_ffmpeg() {
  return std::system("ffmpeg -hide_banner -version > /dev/null 2>&1") == 0;
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("poise_render_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(VideoWriter, RejectsOddSizesAndBadFps) {
  EXPECT_THROW(VideoWriter("x.mp4", 641, 480, 25.0), std::invalid_argument);
  EXPECT_THROW(VideoWriter("x.mp4", 640, 480, 0.0), std::invalid_argument);
  EXPECT_THROW(VideoWriter("", 640, 480, 25.0), std::invalid_argument);
}

TEST(VideoWriter, AnFfmpegFailureIsAnErrorNotACrash) {
  if (!have_ffmpeg())
    GTEST_SKIP() << "ffmpeg not installed";
  const auto dir = fresh_dir("bad_codec");
  const std::vector<std::uint8_t> frame(64 * 48 * 3, 100);
  bool threw = false;
  try {
    VideoWriter writer(dir / "out.mp4", 64, 48, 25.0, "no_such_codec");
    // ffmpeg exits at once; writing into its closed pipe must raise, not kill us with SIGPIPE.
    for (int k = 0; k < 200; ++k)
      writer.write_frame(frame);
    writer.finish();
  } catch (const std::runtime_error& e) {
    threw = true;
    EXPECT_NE(std::string(e.what()).find("ffmpeg"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(threw);
}

TEST(VideoWriter, WrongFrameSizeIsRejected) {
  if (!have_ffmpeg())
    GTEST_SKIP() << "ffmpeg not installed";
  const auto dir = fresh_dir("frame_size");
  VideoWriter writer(dir / "out.mp4", 64, 48, 25.0);
  EXPECT_THROW(writer.write_frame(std::vector<std::uint8_t>(10)), std::invalid_argument);
  writer.write_frame(std::vector<std::uint8_t>(64 * 48 * 3, 50));
  writer.finish();
  EXPECT_GT(std::filesystem::file_size(dir / "out.mp4"), 0U);
}

using testing::BoxModel;

TEST(RunRecorder, EmitsOneFramePerPeriodOfSimulatedTimeAndRepeatsOverJumps) {
  BoxModel m;
  const auto dir = fresh_dir("recorder_frames");
  VideoOptions options;
  options.frames_dir = dir;
  options.width = 64;
  options.height = 48;
  options.fps = 10.0;
  std::unique_ptr<RunRecorder> recorder;
  try {
    recorder = std::make_unique<RunRecorder>(m.model, options);
  } catch (const EglUnavailable& e) {
    GTEST_SKIP() << "no EGL: " << e.what();
  }
  const double dt = 0.001;
  const int ticks = 450;  // 0 .. 0.449 s
  for (int k = 0; k < ticks; ++k)
    recorder->frame(m.data, {}, k * dt);
  const int expected =
      static_cast<int>(std::floor((ticks - 1) * dt * options.fps)) + 1;  // 0, .1, .. .4
  EXPECT_EQ(recorder->frames_rendered(), expected);
  EXPECT_EQ(recorder->frames_emitted(), expected);
  // A jump over 2.5 periods: rendered once, emitted for every frame time passed.
  recorder->frame(m.data, {}, 0.75);
  EXPECT_EQ(recorder->frames_rendered(), expected + 1);
  EXPECT_EQ(recorder->frames_emitted(), static_cast<int>(std::floor(0.75 * options.fps)) + 1);
  recorder->finish();
  int pngs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    pngs += entry.path().extension() == ".png";
  EXPECT_EQ(pngs, recorder->frames_rendered());
}

TEST(RunRecorder, NeedsSomewhereToWrite) {
  BoxModel m;
  EXPECT_THROW(RunRecorder(m.model, VideoOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace poise::render
