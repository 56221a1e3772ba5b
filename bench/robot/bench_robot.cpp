// Data::update: M, h, the 6 site frames with J and J̇v, CoM, CoM Jacobian and J̇_com v.
#include <benchmark/benchmark.h>

#include "poise/robot/data.hpp"
#include "poise/robot/model.hpp"

namespace {

void BM_DataUpdate(benchmark::State& state) {
  const poise::robot::Model model = poise::robot::Model::load(POISE_HRP2LIKE_MODEL);
  poise::robot::Data data(model);
  Eigen::VectorXd q = model.keyframe("half_sitting");
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(model.nv(), -0.5, 0.5);
  for (auto _ : state) {
    data.update(q, v);
    benchmark::DoNotOptimize(data.M().data());
    benchmark::DoNotOptimize(data.frame(poise::robot::Site::kRightHand).Jdot_v.data());
  }
}
BENCHMARK(BM_DataUpdate)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
