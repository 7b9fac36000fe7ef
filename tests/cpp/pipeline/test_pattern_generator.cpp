// Whole-walk properties of the pipeline of Fig. 2, and the proof that a control cycle performs
// no heap allocation (a counting malloc/operator new interposed in this executable).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "fixtures/hrp2like.hpp"
#include "legmotion/pattern_generator.hpp"

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* __libc_memalign(std::size_t, std::size_t);
extern "C" void __libc_free(void*);

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
inline void count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(std::size_t n) { count(); return __libc_malloc(n); }
void* calloc(std::size_t a, std::size_t b) { count(); return __libc_calloc(a, b); }
void* realloc(void* p, std::size_t n) { count(); return __libc_realloc(p, n); }
void free(void* p) { __libc_free(p); }
int posix_memalign(void** p, std::size_t a, std::size_t n) {
  count();
  *p = __libc_memalign(a, n);
  return *p ? 0 : ENOMEM;
}
void* aligned_alloc(std::size_t a, std::size_t n) { count(); return __libc_memalign(a, n); }
}
void* operator new(std::size_t n) {
  count();
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }

namespace legmotion {
namespace {

PatternGenerator straight_walk(int steps, const GeneratorSettings& s = {}) {
  PatternGenerator g(testing::hrp2like_config(), s, Pose2{0.0, 0.095, 0.0}, Pose2{0.0, -0.095, 0.0}, 1.0, 1.0);
  for (int i = 0; i < steps; ++i) {
    Footstep f;
    f.side = i % 2 == 0 ? Side::Right : Side::Left;
    f.pose = Pose2{0.2 * (i + 1), f.side == Side::Right ? -0.095 : 0.095, 0.0};
    g.add_footstep(f);
  }
  return g;
}

TEST(PatternGenerator, CycleDoesNotAllocate) {
  PatternGenerator g = straight_walk(6);
  for (int k = 0; k < 20; ++k) g.step();  // first cycles may size solver workspaces
  long cycles = 0;
  g_allocations = 0;
  g_counting = true;
  while (!g.finished()) {
    if (cycles == 150) g.change_footstep(2, Pose2{0.62, -0.07, 0.1});  // an event mid-walk
    g.step();
    ++cycles;
  }
  g_counting = false;
  EXPECT_GT(cycles, 1000);
  EXPECT_EQ(g_allocations.load(), 0) << "allocations over " << cycles << " cycles";
  EXPECT_TRUE(g.failure().empty()) << g.failure();
}

TEST(PatternGenerator, CounterSeesAllocations) {
  // The counter itself must be able to fail the test above.
  g_allocations = 0;
  g_counting = true;
  std::vector<double>* v = new std::vector<double>(100);
  void* p = std::malloc(64);
  g_counting = false;
  std::free(p);
  delete v;
  EXPECT_GE(g_allocations.load(), 3);
}

TEST(PatternGenerator, StraightWalkInvariants) {
  PatternGenerator g = straight_walk(6);
  const RobotModel& m = g.model();
  double min_d = 1e9, max_ratio = 0.0;
  while (!g.finished()) {
    const CycleOutput& o = g.step();
    ASSERT_TRUE(o.q.allFinite());
    for (int j = 0; j < 12; ++j) {
      ASSERT_GE(o.q[j], m.lower_limits()[j] - 1e-9);
      ASSERT_LE(o.q[j], m.upper_limits()[j] + 1e-9);
      max_ratio = std::max(max_ratio, std::abs(o.qdot[j]) / m.velocity_limits()[j]);
    }
    min_d = std::min(min_d, o.min_distance);
  }
  EXPECT_TRUE(g.failure().empty()) << g.failure();
  EXPECT_EQ(g.steps_completed(), 6);
  EXPECT_GE(min_d, 0.03 - 1e-3);
  EXPECT_LE(max_ratio, 1.0 + 1e-9);
  for (const auto& f : g.footprints()) {
    EXPECT_TRUE(f.landed);
    EXPECT_NEAR(f.realized.x, f.given.x, 0.01);
  }
}

}  // namespace
}  // namespace legmotion
