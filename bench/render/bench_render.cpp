// Timings of the render module on the project's humanoid (or the test box when it is absent).
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/render/offscreen.hpp"
#include "poise/render/png.hpp"

namespace {

struct Loaded {
  Loaded() {
    char error[1000] = "";
    model = mj_loadXML(POISE_RENDER_BENCH_MODEL, nullptr, error, sizeof error);
    if (model == nullptr)
      throw std::runtime_error(std::string("bench model: ") + error);
    data = mj_makeData(model);
    if (model->nkey > 0)
      mj_resetDataKeyframe(model, data, 0);
    mj_forward(model, data);
  }
  ~Loaded() {
    mj_deleteData(data);
    mj_deleteModel(model);
  }
  mjModel* model = nullptr;
  mjData* data = nullptr;
};

Loaded& loaded() {
  static Loaded instance;
  return instance;
}

poise::render::Overlay demo_overlay() {
  poise::render::Overlay overlay;
  for (int k = 0; k < 6; ++k) {
    overlay.footsteps.push_back({Eigen::Vector3d(0.2 * k, k % 2 == 0 ? 0.1 : -0.1, 0.0), 0.0,
                                 Eigen::Vector2d(0.12, 0.07),
                                 poise::render::palette::kPlannedFootstep});
  }
  for (int k = 0; k < 16; ++k)
    overlay.cop_points.emplace_back(0.05 * k, 0.0, 0.0);
  overlay.capture_point = Eigen::Vector3d(0.1, 0.0, 0.0);
  overlay.hand_target = Eigen::Vector3d(0.8, -0.3, 0.8);
  overlay.status_line = "t = 1.000 s   solve 0.50 ms   3 it";
  return overlay;
}

void render_frame(benchmark::State& state, bool shadows) {
  poise::render::SceneOptions options;
  options.shadows = shadows;
  std::unique_ptr<poise::render::OffscreenRenderer> renderer;
  try {
    renderer = std::make_unique<poise::render::OffscreenRenderer>(
        loaded().model, static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
        options);
  } catch (const poise::render::EglUnavailable& e) {
    state.SkipWithError(e.what());
    return;
  }
  const poise::render::Overlay overlay = demo_overlay();
  const poise::render::Camera camera;
  for (auto _ : state)
    benchmark::DoNotOptimize(renderer->render(loaded().data, overlay, camera).data());
}

void BM_RenderFrame(benchmark::State& state) {
  render_frame(state, false);
}
void BM_RenderFrameShadows(benchmark::State& state) {
  render_frame(state, true);
}
BENCHMARK(BM_RenderFrame)->Args({640, 480})->Args({960, 600})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderFrameShadows)->Args({640, 480})->Unit(benchmark::kMillisecond);

void BM_EncodePng(benchmark::State& state) {
  std::unique_ptr<poise::render::OffscreenRenderer> renderer;
  try {
    renderer = std::make_unique<poise::render::OffscreenRenderer>(loaded().model, 640, 480);
  } catch (const poise::render::EglUnavailable& e) {
    state.SkipWithError(e.what());
    return;
  }
  const std::vector<std::uint8_t> rgb = renderer->render(loaded().data, demo_overlay(), {});
  const auto compression = state.range(0) == 0 ? poise::render::PngCompression::kNone
                                               : poise::render::PngCompression::kFast;
  std::size_t bytes = 0;
  for (auto _ : state)
    bytes = poise::render::encode_png(rgb, 640, 480, compression).size();
  state.counters["png_kB"] = static_cast<double>(bytes) / 1000.0;
}
BENCHMARK(BM_EncodePng)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_CopyData(benchmark::State& state) {
  mjData* copy = mj_makeData(loaded().model);
  for (auto _ : state)
    benchmark::DoNotOptimize(mj_copyData(copy, loaded().model, loaded().data));
  mj_deleteData(copy);
}
BENCHMARK(BM_CopyData)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
