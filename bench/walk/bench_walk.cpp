// Cost of one Preview::update (N = 16, T = 0.1) at different points of the gait.
#include <benchmark/benchmark.h>

#include "poise/walk/preview.hpp"
#include "poise/walk/step_timing.hpp"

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
BENCHMARK(BM_PreviewUpdate)->Arg(8)->Arg(16)->Arg(32)->Arg(48)->Unit(benchmark::kMicrosecond);

// One StepTimer::choose (every candidate re-timing scored by Preview::capture_range) over the
// phases of a walk, N = 16: what the adaptive gait adds to a control tick.
void BM_StepTimerChoose(benchmark::State& state) {
  using namespace poise::walk;
  GaitConfig gait;
  gait.adaptive = true;
  Preview preview(PreviewConfig{}, GaitTimeline(gait));
  StepTimer timer;
  Footholds feet;
  SwingState swing;
  swing.position_world = Eigen::Vector3d(0.02, 0.1, 0.03);
  StepTimingInputs in;
  in.walk = true;
  in.acc_lower = Eigen::Vector2d(-1.0, -1.0);
  in.acc_upper = Eigen::Vector2d(1.0, 1.0);
  double t = 0.3;
  long candidates = 0, ticks = 0;
  for (auto _ : state) {
    preview.update(t, Eigen::Vector2d(0.01, 0.0), Eigen::Vector2d(0.1, 0.0), feet, &swing);
    in.swing = preview.swing_active() ? &swing : nullptr;
    candidates += timer.choose(t, preview, in).candidates;
    ++ticks;
    t += 0.005;
    if (t > 6.0) {
      t = 0.3;
    }
  }
  state.counters["candidates"] = static_cast<double>(candidates) / static_cast<double>(ticks);
}
BENCHMARK(BM_StepTimerChoose)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
