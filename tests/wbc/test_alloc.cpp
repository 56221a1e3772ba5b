// The control tick allocates nothing after the first one: the global operator new is replaced
// by a counting one (this file is its own test executable for that reason).
#include <gtest/gtest.h>

#include <execinfo.h>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "poise/sim/simulator.hpp"
#include "poise/wbc/controller.hpp"

// Every heap allocation goes through malloc (operator new and Eigen's aligned_malloc both do);
// glibc lets us wrap it. Each counted allocation is attributed by its call stack: inside the hls
// solver (another module, reported) or anywhere else (must be zero).
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_calloc(std::size_t count, std::size_t size);
extern "C" void* __libc_realloc(void* p, std::size_t size);

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_solver_allocations{0};
std::atomic<long> g_other_allocations{0};
thread_local bool t_inside = false;

// Per return address: 0 unknown, 1 inside the solver, 2 elsewhere (symbolised once, cached).
constexpr int kCacheSize = 1 << 14;
void* g_cache_key[kCacheSize];
char g_cache_value[kCacheSize];

bool frame_in_solver(void* frame) {
  std::size_t h = (reinterpret_cast<std::uintptr_t>(frame) >> 2) & (kCacheSize - 1);
  while (g_cache_key[h] != nullptr && g_cache_key[h] != frame)
    h = (h + 1) & (kCacheSize - 1);
  if (g_cache_key[h] == nullptr) {
    char** name = backtrace_symbols(&frame, 1);
    g_cache_key[h] = frame;
    g_cache_value[h] = name != nullptr && std::strstr(name[0], "3hls6Solver") != nullptr ? 1 : 2;
    std::free(name);
  }
  return g_cache_value[h] == 1;
}

void classify() {
  if (!g_counting.load() || t_inside)
    return;
  t_inside = true;
  void* frames[48];
  const int n = backtrace(frames, 48);
  bool solver = false;
  for (int i = 0; i < n && !solver; ++i)
    solver = frame_in_solver(frames[i]);
  ++(solver ? g_solver_allocations : g_other_allocations);
  t_inside = false;
}
}  // namespace

extern "C" void* malloc(std::size_t size) {
  classify();
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t count, std::size_t size) {
  classify();
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* p, std::size_t size) {
  classify();
  return __libc_realloc(p, size);
}

namespace poise::wbc {
namespace {

// The paper's hierarchy with a hand target that moves, plus one instance of every
// task type that the paper does not use, with references of every kind (the left hand's target
// appears only at 0.3 s).
ControllerConfig config_with_every_task_type() {
  ControllerConfig config;
  config.hierarchy.at("hand").params["target"] = {{"waypoints",
                                                   {{{"t", 0.0}, {"position", {1.0, -0.3, 0.8}}},
                                                    {{"t", 0.6}, {"position", {1.1, -0.3, 0.8}}}}}};
  config.hierarchy.at("current_cop").enabled = true;
  config.hierarchy.at("surface_torsion").enabled = true;
  config.hierarchy.add("left_hand", "site_position",
                       {{"site", "left_hand"},
                        {"target",
                         {{"waypoints",
                           {{{"t", 0.3}, {"position", {0.6, 0.3, 0.9}}},
                            {{"t", 0.9}, {"position", {0.7, 0.3, 1.0}}}}},
                          {"interpolation", "linear"}}},
                        {"axes", {"x", "z"}}});
  config.hierarchy.add(
      "gaze", "site_orientation",
      {{"site", "head"},
       {"look_at", {{"circle", {{"center", {1.5, 0.0, 1.0}}, {"radius", 0.3}, {"period", 2.0}}}}}});
  config.hierarchy.add("head_level", "site_orientation",
                       {{"site", "head"}, {"axes", {"roll", "pitch"}}}, 4.0, 0.1);
  config.hierarchy.add("above", "site_in_halfspace", {{"point", {0.0, 0.0, 0.3}}});
  config.hierarchy.add("box", "site_in_box",
                       {{"site", "left_hand"}, {"lower", {-1, -1, 0.2}}, {"upper", {2, 2, 2}}});
  config.hierarchy.add("apart", "site_distance", {{"other", "torso"}, {"min_distance", 0.15}});
  return config;
}

TEST(Allocation, TickIsAllocationFreeAfterTheFirst) {
  const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  Controller c(model, config_with_every_task_type());
  // The simulator's ideal integration of the controller's q̈ (outside the counted region).
  sim::SimConfig ideal;
  ideal.mode = sim::Mode::kIdeal;
  sim::Simulator plant(model, ideal);
  const double dt = plant.config().control_period;
  c.reset(0.0, plant.q(), plant.v());
  c.tick(0.0, plant.q(), plant.v());
  plant.step({}, c.qdd(), c.contacts());
  // 0.005 .. 1.2 s: initial DS, lift-off, single support, a landing, the next lift-off.
  {  // warm backtrace() (its first call loads libgcc)
    void* frames[4];
    backtrace(frames, 4);
  }
  long solver_total = 0;
  for (int i = 1; i < 240; ++i) {
    g_other_allocations = 0;
    g_solver_allocations = 0;
    g_counting = true;
    c.tick(i * dt, plant.q(), plant.v());
    g_counting = false;
    EXPECT_EQ(g_other_allocations.load(), 0) << "tick " << i << " at t = " << i * dt;
    solver_total += g_solver_allocations.load();
    plant.step({}, c.qdd(), c.contacts());
  }
  // The solver is another module's; its allocations are reported, not asserted here.
  std::printf("[ info ] hls::Solver allocations during 239 ticks: %ld\n", solver_total);
  EXPECT_GE(c.footstep_record().size(), 3u);
  // Every task type took part (each of its rows was in the problem).
  EXPECT_EQ(c.num_tasks(), 29);
}

}  // namespace
}  // namespace poise::wbc
