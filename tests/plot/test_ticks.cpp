// Nice ticks: steps of 1, 2, 5 × 10^k, inside the range, labels that agree with their values.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "nadir/plot/ticks.hpp"
#include "plot/svg_checks.hpp"

namespace {

using nadir::plot::nice_step;
using nadir::plot::nice_ticks;
using nadir::plot::Scale;

TEST(NiceStep, RoundsUpToOneTwoOrFiveTimesAPowerOfTen) {
  EXPECT_DOUBLE_EQ(nice_step(0.2), 0.2);  // exact values stay (no 0.2 -> 0.5 from rounding)
  EXPECT_DOUBLE_EQ(nice_step(0.21), 0.5);
  EXPECT_DOUBLE_EQ(nice_step(3), 5);
  EXPECT_DOUBLE_EQ(nice_step(7), 10);
  EXPECT_DOUBLE_EQ(nice_step(1e-7), 1e-7);
  EXPECT_DOUBLE_EQ(nice_step(1.5e6), 2e6);
}

TEST(NiceTicks, RandomRangesGiveNiceEquallySpacedTicksInside) {
  // Oracle: the properties themselves (inside, 1-2-5 steps, count), over ranges of every scale.
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> mag(-6, 6), u(-1, 1), span(0.01, 3);
  for (int trial = 0; trial < 5000; ++trial) {
    const double scale = std::pow(10.0, mag(rng));
    const double lo = u(rng) * scale * 10, hi = lo + std::pow(10.0, span(rng)) * scale;
    const int max_ticks = 2 + trial % 8;
    const auto ticks = nice_ticks(lo, hi, Scale::kLinear, max_ticks);
    ASSERT_GE(ticks.size(), 2u) << lo << " " << hi;
    // At most max_ticks + 1, except when the first step left fewer than 2 ticks (span < 2 steps)
    // and one rung down the ladder (factor ≥ 0.4) was taken: then at most 2/0.4 + 1 = 6.
    ASSERT_LE(static_cast<int>(ticks.size()), std::max(max_ticks + 1, 6)) << lo << " " << hi << " " << max_ticks;
    std::vector<double> v;
    for (const auto& t : ticks) {
      EXPECT_GE(t.value, lo - 1e-9 * (hi - lo));
      EXPECT_LE(t.value, hi + 1e-9 * (hi - lo));
      // The label is the value, to the label's precision.
      EXPECT_NEAR(std::stod(t.label), t.value, 1e-9 * std::max(std::fabs(t.value), hi - lo)) << t.label;
      v.push_back(t.value);
    }
    EXPECT_TRUE(nadir::testing::nice_linear(v)) << lo << " " << hi;
  }
}

TEST(NiceTicks, LabelsAreShortAndExact) {
  const auto t = nice_ticks(0.0, 0.3, Scale::kLinear, 3);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[0].label, "0.0");  // every label with the step's decimals
  EXPECT_EQ(t[1].label, "0.1");
  EXPECT_EQ(t[3].label, "0.3");  // 3 × 0.1, not 0.30000000000000004
  const auto f = nice_ticks(49.1, 50.25, Scale::kLinear, 6);
  std::vector<std::string> labels;
  for (const auto& x : f) labels.push_back(x.label);
  EXPECT_EQ(labels, (std::vector<std::string>{"49.2", "49.4", "49.6", "49.8", "50.0", "50.2"}));
  for (const auto& x : nice_ticks(-1.0, 1.0, Scale::kLinear, 4)) EXPECT_NE(x.label, "-0");
}

TEST(NiceTicks, LogAxesTickDecadesWithMinorsAndShortRangesWithTwoAndFive) {
  const auto t = nice_ticks(1e-3, 1.0, Scale::kLog, 6);
  std::vector<std::string> major;
  int minor = 0;
  for (const auto& x : t) {
    if (x.major) major.push_back(x.label);
    else ++minor;
  }
  EXPECT_EQ(major, (std::vector<std::string>{"0.001", "0.01", "0.1", "1"}));
  // One style per axis: a decade beyond the plain range puts every label in superscripts.
  std::vector<std::string> sup;
  for (const auto& x : nice_ticks(1e-5, 1e-1, Scale::kLog, 6))
    if (x.major) sup.push_back(x.label);
  EXPECT_EQ(sup, (std::vector<std::string>{"10⁻⁵", "10⁻⁴", "10⁻³", "10⁻²", "10⁻¹"}));
  EXPECT_EQ(minor, 3 * 8);  // 2 … 9 in each of the three decades
  // Many decades: every k-th is labelled, exponents as superscripts.
  const auto wide = nice_ticks(1e-12, 1e12, Scale::kLog, 5);
  int labelled = 0;
  for (const auto& x : wide)
    if (x.major) {
      ++labelled;
      EXPECT_NEAR(nadir::testing::tick_value(x.label), x.value, 1e-9 * x.value) << x.label;
    }
  EXPECT_GE(labelled, 2);
  EXPECT_LE(labelled, 6);
  // Less than a decade: 1, 2, 5 multiples.
  const auto shortr = nice_ticks(1.5, 9.0, Scale::kLog, 6);
  std::vector<double> v;
  for (const auto& x : shortr) v.push_back(x.value);
  EXPECT_EQ(v, (std::vector<double>{2, 5}));
}

TEST(PowerOfTen, PlainNearOneSuperscriptsFarAway) {
  EXPECT_EQ(nadir::plot::power_of_ten_label(0), "1");
  EXPECT_EQ(nadir::plot::power_of_ten_label(-3), "0.001");
  EXPECT_EQ(nadir::plot::power_of_ten_label(4), "10000");
  EXPECT_EQ(nadir::plot::power_of_ten_label(-5), "10⁻⁵");
  EXPECT_EQ(nadir::plot::power_of_ten_label(12), "10¹²");
}

TEST(PaddedRange, WidensAndHandlesDegenerateData) {
  const auto r = nadir::plot::padded_range(0, 10, Scale::kLinear);
  EXPECT_DOUBLE_EQ(r.lo, -0.5);
  EXPECT_DOUBLE_EQ(r.hi, 10.5);
  const auto z = nadir::plot::padded_range(50, 50, Scale::kLinear);
  EXPECT_LT(z.lo, 50);
  EXPECT_GT(z.hi, 50);
  const auto none = nadir::plot::padded_range(NAN, NAN, Scale::kLog);
  EXPECT_GT(none.lo, 0);
  EXPECT_GT(none.hi, none.lo);
}

}  // namespace
