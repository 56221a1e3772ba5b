// Replay of a recorded control run (`poise run ... --record-problems DIR`): every tick's problem
// solved warm from the previous tick's solution, as the controller does, and cold. `make bench`
// records a short walking run of Test 2 first and points POISE_REPLAY_DIR at it; without the
// variable this benchmark has nothing to replay and says so.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "poise/hls/io.hpp"
#include "poise/hls/solver.hpp"

namespace {

namespace hls = poise::hls;

std::vector<hls::Problem>& recorded() {
  static std::vector<hls::Problem> problems = [] {
    std::vector<hls::Problem> out;
    const char* dir = std::getenv("POISE_REPLAY_DIR");
    if (dir == nullptr)
      return out;
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir))
      if (entry.path().extension() == ".json")
        files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files)
      out.push_back(hls::io::read_problem_file(f.string()).problem);
    return out;
  }();
  return problems;
}

// Each solve's own time, so that the report has the median, the 99th percentile and the
// maximum next to Google Benchmark's mean (docs/hls.md, "Speed", states its figures in those).
// Sized before the loop: nothing is allocated while solves are timed.
struct SolveTimes {
  std::vector<double> us;
  std::size_t count = 0;
  explicit SolveTimes(std::size_t capacity) : us(capacity) {}
  void add(std::chrono::steady_clock::duration d) {
    if (count < us.size())
      us[count++] = std::chrono::duration<double, std::micro>(d).count();
  }
  void report(benchmark::State& state) {
    if (count == 0)
      return;
    std::sort(us.begin(), us.begin() + static_cast<std::ptrdiff_t>(count));
    state.counters["median_us"] = us[count / 2];
    state.counters["p99_us"] = us[std::min(count - 1, count * 99 / 100)];
    state.counters["max_us"] = us[count - 1];
  }
};

constexpr std::size_t kMaxTimedSolves = 1 << 20;

// One benchmark iteration = the next tick, warm-started from the tick before (the first tick
// of each pass from the last one: one poor start in N).
void BM_ReplayWarm(benchmark::State& state) {
  const auto& problems = recorded();
  hls::Solver solver;
  solver.reserve(problems.front());
  hls::Solution previous;
  solver.solve(problems.front());
  previous = solver.solution();
  std::size_t t = 1 % problems.size();
  int not_optimal = 0;
  SolveTimes times(kMaxTimedSolves);
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    not_optimal += solver.solve(problems[t], previous) != hls::Status::kOptimal;
    times.add(std::chrono::steady_clock::now() - start);
    state.PauseTiming();
    previous = solver.solution();
    t = (t + 1) % problems.size();
    state.ResumeTiming();
  }
  state.counters["ticks"] = static_cast<double>(problems.size());
  state.counters["not_optimal"] = not_optimal;
  times.report(state);
}

void BM_ReplayCold(benchmark::State& state) {
  const auto& problems = recorded();
  hls::Solver solver;
  solver.reserve(problems.front());
  std::size_t t = 0;
  int not_optimal = 0;
  SolveTimes times(kMaxTimedSolves);
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    not_optimal += solver.solve(problems[t]) != hls::Status::kOptimal;
    times.add(std::chrono::steady_clock::now() - start);
    t = (t + 1) % problems.size();
  }
  state.counters["ticks"] = static_cast<double>(problems.size());
  state.counters["not_optimal"] = not_optimal;
  times.report(state);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (recorded().empty()) {
    std::cout << "bench_hls_replay: set POISE_REPLAY_DIR to a folder of recorded tick_*.json "
                 "(`make bench` records one)\n";
    return 0;
  }
  benchmark::RegisterBenchmark("ReplayWarm", BM_ReplayWarm)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("ReplayCold", BM_ReplayCold)->Unit(benchmark::kMicrosecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
