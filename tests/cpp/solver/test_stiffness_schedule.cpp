#include "legmotion/solver/stiffness_schedule.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "legmotion/common.hpp"

using namespace legmotion;

TEST(StiffnessSchedule, PaperValuesAtTheEndsAndInTheMiddle) {
  const StiffnessSchedule s;
  EXPECT_EQ(s.weight(0.0), 1e5);
  EXPECT_EQ(s.weight(1.0), 1e5);
  EXPECT_EQ(s.weight(0.5), 1e3);
  const auto& c = s.settings();
  // Plateaus: high on [0, h] and [1 - h, 1], low on [h + r, 1 - h - r].
  for (double p = 0.0; p <= c.hold_fraction; p += 1e-3) {
    EXPECT_EQ(s.weight(p), c.high);
    EXPECT_EQ(s.weight(1.0 - p), c.high);
  }
  for (double p = c.hold_fraction + c.ramp_fraction; p <= 1.0 - c.hold_fraction - c.ramp_fraction; p += 1e-3)
    EXPECT_EQ(s.weight(p), c.low);
}

TEST(StiffnessSchedule, SymmetricMonotoneAndBounded) {
  const StiffnessSchedule s;
  double prev = s.weight(0.0);
  for (double p = 0.0; p <= 0.5; p += 1e-4) {
    const double w = s.weight(p);
    EXPECT_NEAR(w, s.weight(1.0 - p), 1e-9 * w);
    EXPECT_LE(w, prev * (1 + 1e-15));
    EXPECT_GE(w, 1e3 * (1 - 1e-15));
    EXPECT_LE(w, 1e5);
    prev = w;
  }
}

// |ln W(s + h) - ln W(s)| <= h (pi / 2) ln(high / low) / r (the stated bound) for every s, and the
// slope of ln W is continuous: the one-sided difference quotients at the plateau edges vanish
// as O(h) (beta'(u) = (pi / 2r) sin(pi (u - h0) / r) -> 0 at both ends of a ramp).
TEST(StiffnessSchedule, LogSlopeBoundedAndContinuous) {
  for (const double ramp : {0.05, 0.25, 0.4}) {
    StiffnessScheduleSettings c;
    c.ramp_fraction = ramp;
    c.hold_fraction = 0.1;
    const StiffnessSchedule s(c);
    const double bound = s.log_slope_bound();
    EXPECT_NEAR(bound, 0.5 * M_PI * std::log(100.0) / ramp, 1e-12);
    const double h = 1e-5;
    double max_slope = 0.0;
    for (double p = 0.0; p + h <= 1.0; p += h) {
      const double slope = std::abs(std::log(s.weight(p + h)) - std::log(s.weight(p))) / h;
      ASSERT_LE(slope, bound * (1 + 1e-6)) << p;
      max_slope = std::max(max_slope, slope);
    }
    EXPECT_GT(max_slope, 0.99 * bound);  // the bound is tight
    for (const double edge : {c.hold_fraction, c.hold_fraction + ramp, 1.0 - c.hold_fraction - ramp,
                              1.0 - c.hold_fraction}) {
      const double left = (std::log(s.weight(edge)) - std::log(s.weight(edge - h))) / h;
      const double right = (std::log(s.weight(edge + h)) - std::log(s.weight(edge))) / h;
      // |slope| within h of an edge <= bound * pi h / r (second derivative bound (pi/r) * bound).
      EXPECT_LE(std::abs(left), bound * M_PI * h / ramp * 1.01);
      EXPECT_LE(std::abs(right), bound * M_PI * h / ramp * 1.01);
    }
  }
}

TEST(StiffnessSchedule, ClampsPhaseAndIsStiffOnNaN) {
  const StiffnessSchedule s;
  EXPECT_EQ(s.weight(-0.3), 1e5);
  EXPECT_EQ(s.weight(1.7), 1e5);
  EXPECT_EQ(s.weight(std::nan("")), 1e5);
  EXPECT_EQ(s.weight(-INFINITY), 1e5);
}

TEST(StiffnessSchedule, ConstantWhenHighEqualsLow) {
  StiffnessScheduleSettings c;
  c.high = c.low = 42.0;
  const StiffnessSchedule s(c);
  for (double p = 0.0; p <= 1.0; p += 0.01) EXPECT_DOUBLE_EQ(s.weight(p), 42.0);
}

TEST(StiffnessSchedule, ValidateNamesTheField) {
  auto field_of = [](const StiffnessScheduleSettings& c) -> std::string {
    try {
      c.validate();
    } catch (const InvalidArgument& e) {
      return e.field();
    }
    return "";
  };
  StiffnessScheduleSettings c;
  EXPECT_EQ(field_of(c), "");
  c.low = 0.0;
  EXPECT_EQ(field_of(c), "stiffness_low");
  c = {};
  c.high = 10.0;
  EXPECT_EQ(field_of(c), "stiffness_high");
  c = {};
  c.ramp_fraction = 0.45;
  EXPECT_EQ(field_of(c), "stiffness_ramp_fraction");
  c = {};
  c.hold_fraction = -0.1;
  EXPECT_EQ(field_of(c), "stiffness_hold_fraction");
  c = {};
  c.ramp_fraction = 0.0;
  EXPECT_THROW(StiffnessSchedule{c}, InvalidArgument);
}
