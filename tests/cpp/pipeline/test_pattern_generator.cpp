// Whole-walk properties of the pipeline of Fig. 2, and the proof that a control cycle performs
// no heap allocation (a counting malloc/operator new interposed in this executable).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "fixtures/allocation_counter.hpp"
#include "fixtures/hrp2like.hpp"
#include "legmotion/pattern_generator.hpp"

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
  testing::ScopedAllocationCount counting;
  while (!g.finished()) {
    if (cycles == 150) g.change_footstep(2, Pose2{0.62, -0.07, 0.1});  // an event mid-walk
    g.step();
    ++cycles;
  }
  const testing::AllocationCount c = counting.stop();
  EXPECT_GT(cycles, 1000);
  EXPECT_EQ(c.total(), 0) << "allocations over " << cycles << " cycles (" << c.new_calls << " operator new, "
                          << c.malloc_calls << " malloc)";
  EXPECT_TRUE(g.failure().empty()) << g.failure();
}

TEST(PatternGenerator, CounterSeesAllocations) {
  // The counter itself must be able to fail the test above.
  testing::ScopedAllocationCount counting;
  std::vector<double>* v = new std::vector<double>(100);
  void* p = std::malloc(64);
  const testing::AllocationCount c = counting.stop();
  std::free(p);
  delete v;
  EXPECT_GE(c.total(), 3);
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
