// Acceptance 1 and 2: the offline evaluator and the incremental monitor agree EXACTLY with a
// brute-force evaluator written from the recursive definitions, on random formulas (depth ≤ 4,
// every operator, windows [0,0] and past the end) and random signals with ties and plateaus; the
// monitor's interval always contains the final value (so its early verdicts are never wrong).
//
// Exact equality (not a tolerance) is the right test: signal values and constants are multiples
// of 1/4 with small magnitudes, so every affine predicate value is exact in double whatever the
// evaluation order, and min/max/negation introduce no rounding.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "nadir/stl/error.hpp"
#include "nadir/stl/evaluate.hpp"
#include "nadir/stl/monitor.hpp"
#include "nadir/stl/program.hpp"
#include "nadir/stl/spec.hpp"
#include "stl/stl_test_util.hpp"

namespace nadir::stl {
namespace {

using testing::BruteForce;
using testing::kInf;

const std::vector<std::string> kSignals = {"x", "y", "z"};
constexpr double kDt = 0.5;  // bounds with units are whole multiples of 0.5 s

struct Case {
  Spec spec;
  Program program;
  EndMode end;
};

// One random case; returns false when it could not be compiled (never expected).
Case make_case(std::mt19937_64& rng, int depth) {
  const bool units = std::bernoulli_distribution(0.3)(rng);
  const std::string text = testing::random_spec_text(rng, depth, units);
  Spec spec = parse_spec(text, "<random>");
  CompileOptions opt;
  opt.dt = kDt;
  opt.end = std::bernoulli_distribution(0.5)(rng) ? EndMode::kTruncate : EndMode::kStrict;
  Program program = Program::compile(spec, kSignals, opt);
  return {std::move(spec), std::move(program), opt.end};
}

long random_length(std::mt19937_64& rng, const Program& p, EndMode end) {
  if (end == EndMode::kStrict)
    return p.horizon() + 1 + std::uniform_int_distribution<long>(0, 6)(rng);
  return std::uniform_int_distribution<long>(1, std::max<long>(2, p.horizon() + 4))(rng);
}

TEST(Agreement, OfflineEvaluatorEqualsBruteForceAtEverySample) {
  std::mt19937_64 rng(20240601);
  int checked = 0;
  for (int iter = 0; checked < 10000 && iter < 20000; ++iter) {
    Case c = make_case(rng, 1 + iter % 4);
    if (c.program.horizon() > 60) continue;  // keep the brute force quick
    const long n = random_length(rng, c.program, c.end);
    const std::vector<double> x = testing::random_signal(rng, n, 3);
    const OfflineResult r = evaluate(c.program, x, n, true);
    BruteForce bf(c.spec, kSignals, x, n, kDt);
    const long count = c.end == EndMode::kStrict ? n - c.program.horizon() : n;
    ASSERT_EQ(static_cast<long>(r.rho.size()), count) << print(c.spec);
    for (long k = 0; k < count; ++k)
      ASSERT_EQ(r.rho[static_cast<std::size_t>(k)], bf.root(k))
          << "sample " << k << " of " << n << " (" << to_string(c.end) << ")\n"
          << print(c.spec) << c.program.describe();
    ASSERT_EQ(r.rho0, bf.root(0));
    ASSERT_EQ(r.subformula_rho0.size(), c.spec.named.size());
    for (std::size_t i = 0; i < c.spec.named.size(); ++i) ASSERT_EQ(r.subformula_rho0[i], bf.named(i, 0));
    // rho0 alone (only the needed ranges are computed) must be the same number.
    ASSERT_EQ(evaluate(c.program, x, n, false).rho0, r.rho0);
    ++checked;
  }
  std::printf("offline vs brute force: %d random formulas\n", checked);
  EXPECT_GE(checked, 10000);
}

// The monitor across several lanes and instances, lanes moved mid-run, checked after every push
// against the final value (containment) and, under truncate, against the clipped value of the
// prefix itself (stopping now is a continuation too).
TEST(Agreement, MonitorEqualsBruteForceAndItsIntervalAlwaysContainsTheValue) {
  std::mt19937_64 rng(777);
  int checked = 0, early = 0;
  for (int iter = 0; checked < 10000 && iter < 20000; ++iter) {
    Case c = make_case(rng, 1 + iter % 4);
    if (c.program.horizon() > 60) continue;
    const long n = random_length(rng, c.program, c.end);
    const int G = std::uniform_int_distribution<int>(1, 3)(rng);
    const int B = std::uniform_int_distribution<int>(1, 5)(rng);
    // signals[l][g]: an independent random signal per lane and instance.
    std::vector<std::vector<std::vector<double>>> sig(static_cast<std::size_t>(B));
    std::vector<double> final_rho(static_cast<std::size_t>(B), kInf);
    std::vector<std::vector<double>> final_sub(static_cast<std::size_t>(B),
                                               std::vector<double>(c.spec.named.size(), kInf));
    for (int l = 0; l < B; ++l)
      for (int g = 0; g < G; ++g) {
        sig[l].push_back(testing::random_signal(rng, n, 3));
        BruteForce bf(c.spec, kSignals, sig[l].back(), n, kDt);
        final_rho[l] = std::min(final_rho[l], bf.root(0));
        for (std::size_t i = 0; i < c.spec.named.size(); ++i)
          final_sub[l][i] = std::min(final_sub[l][i], bf.named(i, 0));
      }
    BatchMonitor mon(c.program, G, B + 1);  // one spare lane: exercises lane_stride > active
    mon.reset(B);
    std::vector<int> lane_of(static_cast<std::size_t>(B));  // data source of each monitor lane
    for (int l = 0; l < B; ++l) lane_of[l] = l;
    const long stride = B + 3;
    std::vector<double> buf(static_cast<std::size_t>(3 * G * stride), 123.0);
    const bool prefix_checks = c.end == EndMode::kTruncate && iter % 5 == 0;
    const long move_at = std::uniform_int_distribution<long>(0, n)(rng);
    for (long k = 0; k < n; ++k) {
      if (k == move_at && B >= 2) {
        // Compact: lane B−1's state (and its data source) moves into lane 0's slot.
        mon.move_lane(B - 1, 0);
        lane_of[0] = lane_of[B - 1];
      }
      for (int s = 0; s < 3; ++s)
        for (int g = 0; g < G; ++g)
          for (int l = 0; l < B; ++l)
            buf[static_cast<std::size_t>((s * G + g) * stride + l)] =
                sig[lane_of[l]][g][static_cast<std::size_t>(k * 3 + s)];
      mon.push(buf.data(), stride, B);
      for (int l = 0; l < B; ++l) {
        const double v = final_rho[lane_of[l]];
        ASSERT_LE(mon.lower(l), v) << "push " << k << " lane " << l << "\n" << print(c.spec) << c.program.describe();
        ASSERT_GE(mon.upper(l), v) << "push " << k << " lane " << l << "\n" << print(c.spec) << c.program.describe();
        for (double eps : {-0.5, 0.0, 0.25}) {
          if (mon.lower(l) >= eps) {
            ASSERT_GE(v, eps);
          }
          if (mon.upper(l) < eps) {
            ASSERT_LT(v, eps);
          }
        }
        if (k + 1 < n && mon.lower(l) == mon.upper(l)) ++early;
        if (prefix_checks && l == 0) {
          double clipped = kInf;
          for (int g = 0; g < G; ++g) {
            BruteForce bf(c.spec, kSignals, sig[lane_of[l]][g], k + 1, kDt);
            clipped = std::min(clipped, bf.root(0));
          }
          ASSERT_LE(mon.lower(l), clipped) << "prefix " << k + 1 << "\n" << print(c.spec);
          ASSERT_GE(mon.upper(l), clipped) << "prefix " << k + 1 << "\n" << print(c.spec);
        }
      }
    }
    mon.finish(B);
    for (int l = 0; l < B; ++l) {
      const int src = lane_of[l];
      ASSERT_EQ(mon.lower(l), final_rho[src]) << "lane " << l << " n=" << n << " " << to_string(c.end)
                                              << "\n" << print(c.spec) << c.program.describe();
      ASSERT_EQ(mon.upper(l), final_rho[src]);
      const Decision d = mon.decision(l);
      ASSERT_EQ(d.rho, final_rho[src]);
      ASSERT_GE(d.instance, 0);
      ASSERT_LT(d.instance, G);
      const auto sub = mon.subformula_values(l);
      ASSERT_EQ(sub.size(), c.spec.named.size());
      for (std::size_t i = 0; i < sub.size(); ++i) ASSERT_EQ(sub[i], final_sub[src][i]) << print(c.spec);
    }
    ++checked;
  }
  std::printf("monitor vs brute force: %d random formulas, %d early-certain lane-steps\n", checked, early);
  EXPECT_GE(checked, 10000);
  EXPECT_GT(early, 0);  // some verdicts were certain before the end of the signal
}

// Windows far longer than the signal cost O(n) offline and give the clipped values.
TEST(Agreement, HugeWindowsOnShortSignalsAreClippedCheaply) {
  CompileOptions o;
  o.end = EndMode::kTruncate;
  const std::vector<std::string> names = {"x", "y", "z"};
  std::mt19937_64 rng(3);
  for (const char* f : {"always[1,1000000000] x >= 0", "eventually[0,1000000000] x >= 0",
                        "x > -1 until[0,1000000000] x >= 1", "not (y < 0 until[2,1000000000] z > 0)",
                        "eventually[3,900000000] always[0,1000000000] (x > y)"}) {
    const Spec s = parse_formula(f);
    const long n = 12;
    const std::vector<double> x = testing::random_signal(rng, n, 3);
    const auto r = evaluate(Program::compile(s, names, o), x, n, true);
    BruteForce bf(s, names, x, n, 1.0);
    for (long k = 0; k < n; ++k) ASSERT_EQ(r.rho[static_cast<std::size_t>(k)], bf.root(k)) << f << " at " << k;
  }
}

// A reused monitor (reset) gives the same answers as a fresh one.
TEST(Agreement, ResetMonitorBehavesLikeAFreshOne) {
  std::mt19937_64 rng(99);
  for (int iter = 0; iter < 300; ++iter) {
    Case c = make_case(rng, 3);
    if (c.program.horizon() > 40) continue;
    const long n = random_length(rng, c.program, c.end);
    BatchMonitor mon(c.program, 2, 2);
    for (int round = 0; round < 3; ++round) {
      const std::vector<double> a = testing::random_signal(rng, n, 3);
      const std::vector<double> b = testing::random_signal(rng, n, 3);
      mon.reset(2);
      std::vector<double> buf(12);
      for (long k = 0; k < n; ++k) {
        for (int s = 0; s < 3; ++s)
          for (int g = 0; g < 2; ++g)
            for (int l = 0; l < 2; ++l)
              buf[static_cast<std::size_t>((s * 2 + g) * 2 + l)] =
                  (l == 0 ? a : b)[static_cast<std::size_t>(k * 3 + s)] + (g == 1 ? 0.25 : 0.0);
        mon.push(buf.data(), 2, 2);
      }
      mon.finish(2);
      std::vector<double> a1 = a, b1 = b;
      for (auto& v : a1) v += 0.25;
      for (auto& v : b1) v += 0.25;
      BruteForce ba(c.spec, kSignals, a, n, kDt), ba1(c.spec, kSignals, a1, n, kDt);
      BruteForce bb(c.spec, kSignals, b, n, kDt), bb1(c.spec, kSignals, b1, n, kDt);
      ASSERT_EQ(mon.lower(0), std::min(ba.root(0), ba1.root(0))) << print(c.spec);
      ASSERT_EQ(mon.lower(1), std::min(bb.root(0), bb1.root(0))) << print(c.spec);
    }
  }
}

}  // namespace
}  // namespace nadir::stl
