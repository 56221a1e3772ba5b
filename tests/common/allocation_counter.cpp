// Counting replacements of glibc's allocation functions (allocation_counter.hpp); each forwards
// to glibc's own implementation (__libc_*), so free() and realloc() of any block stay glibc's.
#include "allocation_counter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <execinfo.h>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {

std::atomic<bool> g_counting{false};
std::atomic<long> g_counted{0};
std::atomic<long> g_exempt{0};
const char* g_exempt_caller = nullptr;
// The classification itself allocates (backtrace_symbols): not counted, not classified again.
thread_local bool t_inside = false;

// Per return address: 0 not seen yet, 1 in an exempt caller, 2 elsewhere (symbolised once).
constexpr int kCacheSize = 1 << 14;
void* g_cache_key[kCacheSize];
char g_cache_value[kCacheSize];

bool frame_is_exempt(void* frame) {
  std::size_t h = (reinterpret_cast<std::uintptr_t>(frame) >> 2) & (kCacheSize - 1);
  while (g_cache_key[h] != nullptr && g_cache_key[h] != frame)
    h = (h + 1) & (kCacheSize - 1);
  if (g_cache_key[h] == nullptr) {
    char** name = backtrace_symbols(&frame, 1);
    g_cache_key[h] = frame;
    g_cache_value[h] = name != nullptr && std::strstr(name[0], g_exempt_caller) != nullptr ? 1 : 2;
    std::free(name);
  }
  return g_cache_value[h] == 1;
}

void note_allocation() {
  if (!g_counting.load() || t_inside)
    return;
  if (g_exempt_caller == nullptr) {
    ++g_counted;
    return;
  }
  t_inside = true;
  void* frames[48];
  const int n = backtrace(frames, 48);
  bool exempt = false;
  for (int i = 0; i < n && !exempt; ++i)
    exempt = frame_is_exempt(frames[i]);
  ++(exempt ? g_exempt : g_counted);
  t_inside = false;
}

}  // namespace

extern "C" {
void* malloc(std::size_t size) noexcept {
  note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  note_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  note_allocation();
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** pointer, std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr)
    return ENOMEM;
  *pointer = p;
  return 0;
}
}

namespace poise::test {

CountAllocations::CountAllocations(const char* exempt_caller) {
  if (g_counting.load())
    throw std::logic_error("CountAllocations: one counter at a time");
  g_exempt_caller = exempt_caller;
  if (exempt_caller != nullptr) {  // the first backtrace() loads libgcc: not in a counted region
    void* frames[4];
    backtrace(frames, 4);
  }
  g_counted = 0;
  g_exempt = 0;
  g_counting = true;
}

CountAllocations::~CountAllocations() {
  g_counting = false;
  g_exempt_caller = nullptr;
}

long CountAllocations::count() const {
  return g_counted.load();
}

long CountAllocations::exempt() const {
  return g_exempt.load();
}

namespace {

// Where the allocations go, so that the compiler cannot drop an allocation it sees unused.
void* volatile g_sink = nullptr;

TEST(AllocationCounter, SeesEveryKindOfAllocation) {
  const auto counts_one = [](auto allocate) {
    const CountAllocations counted;
    allocate();
    return counted.count() >= 1;
  };
  EXPECT_TRUE(counts_one([] {
    int* p = new int(1);
    g_sink = p;
    delete p;
  })) << "operator new";
  EXPECT_TRUE(counts_one([] {
    auto p = std::make_unique<double[]>(64);
    g_sink = p.get();
  })) << "operator new[]";
  EXPECT_TRUE(counts_one([] {
    struct alignas(128) Wide {
      char bytes[128];
    };
    auto p = std::make_unique<Wide>();
    g_sink = p.get();
  })) << "aligned operator new";
  EXPECT_TRUE(counts_one([] {
    g_sink = std::malloc(32);
    std::free(g_sink);
  })) << "malloc";
  EXPECT_TRUE(counts_one([] {
    g_sink = std::calloc(4, 8);
    std::free(g_sink);
  })) << "calloc";
  EXPECT_TRUE(counts_one([] {
    g_sink = std::realloc(nullptr, 32);
    std::free(g_sink);
  })) << "realloc";
  EXPECT_TRUE(counts_one([] {
    g_sink = std::aligned_alloc(64, 128);
    std::free(g_sink);
  })) << "aligned_alloc";
  EXPECT_TRUE(counts_one([] {
    void* p = nullptr;
    if (posix_memalign(&p, 64, 128) == 0)
      g_sink = p;
    std::free(p);
  })) << "posix_memalign";
  EXPECT_TRUE(counts_one([] {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(1000);
    g_sink = v.data();
  })) << "Eigen";
  // Nothing allocated: nothing counted.
  EXPECT_EQ(allocations_in([] { g_sink = nullptr; }), 0);
}

}  // namespace
}  // namespace poise::test
