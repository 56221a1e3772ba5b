// Preview::update, shift_guess and the accessors never allocate after construction. Counts
// malloc calls by interposing glibc's malloc family in this test executable only.
#include <gtest/gtest.h>

#include <cstddef>

#include "poise/walk/preview.hpp"

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {
bool g_counting = false;
long g_allocations = 0;
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  g_allocations += g_counting ? 1 : 0;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  g_allocations += g_counting ? 1 : 0;
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  g_allocations += g_counting ? 1 : 0;
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  g_allocations += g_counting ? 1 : 0;
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** pointer, std::size_t alignment, std::size_t size) {
  g_allocations += g_counting ? 1 : 0;
  *pointer = __libc_memalign(alignment, size);
  return *pointer == nullptr ? 12 : 0;
}
}

namespace poise::walk {
namespace {

TEST(PreviewAllocation, UpdateAndShiftNeverAllocate) {
  Preview preview(PreviewConfig{}, GaitTimeline(GaitConfig{}));
  Footholds feet;
  SwingState swing;
  swing.position_world = Eigen::Vector3d(0.05, 0.1, 0.03);
  swing.velocity_world = Eigen::Vector3d(0.2, 0.0, 0.1);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(preview.num_variables());
  preview.update(0.0, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), feet, &swing);

  // Sanity: the counter sees an allocation.
  g_counting = true;
  Eigen::VectorXd probe(1000);
  g_counting = false;
  ASSERT_GE(g_allocations, 1);
  g_allocations = 0;

  double checksum = 0.0;
  g_counting = true;
  for (int tick = 0; tick < 1200; ++tick) {  // 6 s at 5 ms: every phase, several landings
    const double t = tick * 0.005;
    preview.update(t, Eigen::Vector2d(0.01 * t, 0.0), Eigen::Vector2d(0.1, 0.0), feet, &swing);
    preview.shift_guess(w);
    checksum += preview.com_states().b[0] + preview.capturability().A(0, 2) +
                preview.swing_acceleration().b[2] + preview.lower()[2] +
                preview.cop_velocity_rows().b[3] + preview.footstep(0, w).p_world.x();
  }
  g_counting = false;
  EXPECT_EQ(g_allocations, 0);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace poise::walk
