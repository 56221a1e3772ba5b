// Cost of one Preview::update (N = 16, T = 0.1) at different points of the gait.
#include <benchmark/benchmark.h>

#include "poise/walk/preview.hpp"

namespace {

void BM_PreviewUpdate(benchmark::State& state) {
  using namespace poise::walk;
  PreviewConfig config;
  config.intervals = static_cast<int>(state.range(0));
  Preview preview(config, GaitTimeline(GaitConfig{}));
  Footholds feet;
  SwingState swing;
  swing.position_world = Eigen::Vector3d(0.02, 0.1, 0.03);
  double t = 0.3;
  for (auto _ : state) {
    preview.update(t, Eigen::Vector2d(0.01, 0.0), Eigen::Vector2d(0.1, 0.0), feet, &swing);
    benchmark::DoNotOptimize(preview.capturability().b.data());
    t += 0.005;
    if (t > 6.0) {
      t = 0.3;
    }
  }
}
BENCHMARK(BM_PreviewUpdate)->Arg(8)->Arg(16)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
