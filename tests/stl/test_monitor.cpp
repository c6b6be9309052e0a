// Behaviours of the incremental monitor the simulator relies on: early verdicts (a nadir
// violation at 3 s decides an 1800 s run), which requirement / generator / sample binds, NaN as a
// violation, no allocation in push(), strict/truncate ends, lane moves.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <stdexcept>
#include <vector>

#include "nadir/stl/error.hpp"
#include "nadir/stl/evaluate.hpp"
#include "nadir/stl/monitor.hpp"
#include "nadir/stl/program.hpp"
#include "nadir/stl/spec.hpp"

// Counting global allocator (for this test binary): push() must not allocate.
namespace {
std::atomic<long> g_allocations{0};
}
// Counts allocations (the monitor must not allocate per push). GCC 12 flags the free() below as
// "mismatched" with operator new although this replacement allocates with malloc itself.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace nadir::stl {
namespace {

const std::vector<std::string> kSignals = {"f", "rocof", "zmax"};
constexpr double kDt = 0.1;

Program uk(EndMode end = EndMode::kStrict) {
  CompileOptions o;
  o.dt = kDt;
  o.end = end;
  return Program::compile(load_spec("uk"), kSignals, o);
}

// Writes one step of a G-instance, B-lane block: f per (g, l), rocof 0, zmax 0.1.
struct Block {
  int G, B;
  std::vector<double> data;
  Block(int g, int b) : G(g), B(b), data(static_cast<std::size_t>(3 * g * b)) {}
  void set(int g, int l, double f, double rocof = 0.0, double zmax = 0.1) {
    data[static_cast<std::size_t>((0 * G + g) * B + l)] = f;
    data[static_cast<std::size_t>((1 * G + g) * B + l)] = rocof;
    data[static_cast<std::size_t>((2 * G + g) * B + l)] = zmax;
  }
};

TEST(Monitor, NadirViolationAtThreeSecondsDecidesTheRunImmediately) {
  const Program p = uk();
  const int G = 3, B = 4;
  BatchMonitor mon(p, G, B);
  mon.reset(B);
  Block blk(G, B);
  for (long k = 0; k <= 40; ++k) {
    for (int g = 0; g < G; ++g)
      for (int l = 0; l < B; ++l) blk.set(g, l, 50.0);
    if (k == 30) blk.set(1, 2, 49.0);  // lane 2, generator 1: 49.0 Hz at 3 s
    mon.push(blk.data.data(), B, B);
    if (k < 30) {
      EXPECT_FALSE(mon.decided(2, 0.0)) << k;
    }
  }
  EXPECT_TRUE(mon.decided(2, 0.0));
  EXPECT_LT(mon.upper(2), 0.0);
  EXPECT_NEAR(mon.upper(2), 49.0 - 49.2, 1e-12);
  const Decision d = mon.decision(2);
  EXPECT_EQ(p.subformula_names()[static_cast<std::size_t>(d.subformula)], "nadir");
  EXPECT_EQ(d.instance, 1);
  EXPECT_EQ(d.sample, 30);
  EXPECT_EQ(d.rho, mon.upper(2));
  // The other lanes meet everything so far: undecided (their lower bound is −∞ until the end).
  for (int l : {0, 1, 3}) {
    EXPECT_FALSE(mon.decided(l, 0.0));
    EXPECT_EQ(mon.lower(l), -std::numeric_limits<double>::infinity());
    EXPECT_GT(mon.upper(l), 0.0);
  }
  // Sub-formula values before the end are upper bounds: nadir is already known to fail.
  const auto sub = mon.subformula_values(2);
  EXPECT_NEAR(sub[1], 49.0 - 49.2, 1e-12);
}

TEST(Monitor, SatisfactionIsCertainOnlyOnceTheLastWindowCloses) {
  const Program p = uk();
  BatchMonitor mon(p, 1, 1);
  mon.reset(1);
  Block blk(1, 1);
  blk.set(0, 0, 50.0);
  for (long k = 0; k < p.horizon(); ++k) {
    mon.push(blk.data.data(), 1, 1);
    ASSERT_FALSE(mon.decided(0, 0.0)) << k;
  }
  mon.push(blk.data.data(), 1, 1);  // sample 18000 = 1800 s closes recovery and angle
  EXPECT_TRUE(mon.decided(0, 0.0));
  EXPECT_EQ(mon.lower(0), mon.upper(0));
  EXPECT_EQ(mon.lower(0), (50.0 + 0.2) - 50.0);
  mon.finish(1);
  EXPECT_EQ(mon.lower(0), (50.0 + 0.2) - 50.0);
  // Binding: the first requirement with the tightest margin (nadir, its first sample).
  const Decision d = mon.decision(0);
  EXPECT_EQ(p.subformula_names()[static_cast<std::size_t>(d.subformula)], "nadir");
  EXPECT_EQ(d.sample, 0);
}

TEST(Monitor, EarlySatisfactionOfAnEventuallyReportsTheWitnessSample) {
  const Program p = Program::compile(parse_formula("eventually[0,100] x >= 1"),
                                     std::vector<std::string>{"x"}, CompileOptions{});
  BatchMonitor mon(p, 1, 1);
  mon.reset(1);
  for (double v : {0.0, 0.5, 0.0, 1.5}) mon.push(&v, 1, 1);
  EXPECT_TRUE(mon.decided(0, 0.0));
  EXPECT_EQ(mon.lower(0), 0.5);
  EXPECT_EQ(mon.upper(0), std::numeric_limits<double>::infinity());
  EXPECT_EQ(mon.decision(0).sample, 3);
}

TEST(Monitor, NanIsAViolation) {
  const Program p = uk();
  BatchMonitor mon(p, 1, 2);
  mon.reset(2);
  Block blk(1, 2);
  blk.set(0, 0, 50.0);
  blk.set(0, 1, std::nan(""));
  mon.push(blk.data.data(), 2, 2);
  EXPECT_EQ(mon.upper(1), -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(mon.decided(1, 0.0));
  EXPECT_FALSE(mon.decided(0, 0.0));
}

TEST(Monitor, PushDoesNotAllocate) {
  // Every preset: the windowed RoCoF of gb-sqss, ce, ie, nem reads a history kept since reset.
  for (const std::string& name : preset_names()) {
    CompileOptions o;
    o.dt = kDt;
    const Program p = Program::compile(load_spec(name), kSignals, o);
    BatchMonitor mon(p, 3, 8);
    mon.reset(8);
    Block blk(3, 8);
    for (int g = 0; g < 3; ++g)
      for (int l = 0; l < 8; ++l) blk.set(g, l, 50.0 - 0.01 * l);
    const long before = g_allocations.load();
    for (long k = 0; k <= p.horizon(); ++k) mon.push(blk.data.data(), 8, 8);
    EXPECT_EQ(g_allocations.load(), before) << name;
    bool ok = true;
    for (int l = 0; l < 8; ++l) ok = ok && mon.lower(l) == mon.upper(l);
    EXPECT_TRUE(ok) << name;
  }
  // The general path too: nested windows, until, delays. Range windows keep their deques sized
  // by what the data needed so far (they double when full), so the first block may allocate a
  // few times; a reused monitor (the simulator keeps one per worker) allocates nothing.
  const Program q = Program::compile(
      parse_formula("(x > 0 until[2,40] always[0,30] y > 0) or eventually[5,50] (x > 1 and G[0,9] y < 1)"),
      std::vector<std::string>{"x", "y"}, CompileOptions{});
  BatchMonitor mon(q, 2, 3);
  std::vector<double> data(12);
  auto block = [&] {
    mon.reset(3);
    for (long k = 0; k < 200; ++k) {
      for (std::size_t i = 0; i < data.size(); ++i) data[i] = std::sin(0.1 * static_cast<double>(k + i));
      mon.push(data.data(), 3, 3);
    }
  };
  const long first = g_allocations.load();
  block();
  const long grown = g_allocations.load() - first;
  EXPECT_LE(grown, 3 * 4);  // three deque arrays, 16 → 32 (a monotone half-period of ~31 samples)
  const long before = g_allocations.load();
  block();
  EXPECT_EQ(g_allocations.load(), before);
}

TEST(Monitor, StrictFinishRefusesAShortSignalTruncateClips) {
  Block blk(1, 1);
  blk.set(0, 0, 50.0);
  {
    BatchMonitor mon(uk(), 1, 1);
    for (int k = 0; k < 100; ++k) mon.push(blk.data.data(), 1, 1);
    EXPECT_THROW(mon.finish(1), InputError);
  }
  {
    BatchMonitor mon(uk(EndMode::kTruncate), 1, 1);
    for (int k = 0; k < 100; ++k) mon.push(blk.data.data(), 1, 1);  // 10 s
    mon.finish(1);
    // steady's window [30 s, 60 s] is empty: +∞; recovery too; the rest see 10 s of 50 Hz.
    const auto sub = mon.subformula_values(0);
    EXPECT_EQ(sub[2], std::numeric_limits<double>::infinity());
    EXPECT_EQ(sub[3], std::numeric_limits<double>::infinity());
    EXPECT_EQ(mon.lower(0), (50.0 + 0.2) - 50.0);
    EXPECT_THROW(mon.push(blk.data.data(), 1, 1), std::logic_error);
    mon.reset(1);  // usable again
    mon.push(blk.data.data(), 1, 1);
    EXPECT_EQ(mon.samples_pushed(), 1);
  }
  BatchMonitor empty(uk(EndMode::kTruncate), 1, 1);
  EXPECT_THROW(empty.finish(1), InputError);
}

TEST(Monitor, MinimumOverInstancesAndMovedLanes) {
  const Program p = Program::compile(parse_formula("always[0,3] x >= 0"), std::vector<std::string>{"x"},
                                     CompileOptions{});
  BatchMonitor mon(p, 2, 3);
  mon.reset(3);
  // data[(s*G + g)*B + l]; lane l, instance g: value 1 + l + 0.5 g, lane 1 instance 1 dips to −2.
  std::vector<double> d(6);
  for (long k = 0; k < 4; ++k) {
    for (int g = 0; g < 2; ++g)
      for (int l = 0; l < 3; ++l) d[static_cast<std::size_t>(g * 3 + l)] = 1.0 + l + 0.5 * g;
    if (k == 2) d[1 * 3 + 1] = -2.0;
    mon.push(d.data(), 3, 3);
    if (k == 2) mon.move_lane(1, 0);  // lane 0 now continues lane 1's run
  }
  mon.finish(3);
  EXPECT_EQ(mon.lower(0), -2.0);
  EXPECT_EQ(mon.decision(0).instance, 1);
  EXPECT_EQ(mon.decision(0).sample, 2);
  EXPECT_EQ(mon.lower(1), -2.0);
  EXPECT_EQ(mon.lower(2), 3.0);
  EXPECT_EQ(mon.decision(2).instance, 0);
}

// Two generators whose ρ differ only in the last bits (another CPU's rounding could order them
// either way) name the FIRST of them, and ρ stays the exact minimum; a gap of 1e-6 (a real one)
// still names the smaller. The same for the children of `and` naming a sub-formula.
TEST(Monitor, TiesAtRoundingLevelNameTheFirstInstanceAndChild) {
  const Program p = Program::compile(parse_formula("always[0,3] x >= 0"), std::vector<std::string>{"x"},
                                     CompileOptions{});
  const int G = 3, B = 2;
  BatchMonitor mon(p, G, B);
  mon.reset(B);
  // Lane 0: instance 0 is 1e-6 above the minimum (not a tie), instance 1 is 4 ulp above it (a
  // tie), instance 2 attains it. Lane 1: instance 2 is 1e-6 below the others (the real minimum).
  const double m = 0.3;
  const double tie = m + 4 * std::numeric_limits<double>::epsilon() * m;
  std::vector<double> d(static_cast<std::size_t>(G * B), 1.0);
  for (long k = 0; k < 4; ++k) {
    d[0 * B + 0] = m + 1e-6;
    d[1 * B + 0] = tie;
    d[2 * B + 0] = m;
    d[0 * B + 1] = m;
    d[1 * B + 1] = m;
    d[2 * B + 1] = m - 1e-6;
    mon.push(d.data(), B, B);
  }
  mon.finish(B);
  const Decision d0 = mon.decision(0);
  EXPECT_EQ(d0.instance, 1);
  EXPECT_EQ(d0.rho, m);  // exact: the minimum itself, not the value of the instance named
  const Decision d1 = mon.decision(1);
  EXPECT_EQ(d1.instance, 2);
  EXPECT_EQ(d1.rho, m - 1e-6);

  const Program q = Program::compile(
      parse_spec("a := always[0,3] x >= 0\nb := always[0,3] y >= 0\nspec := b and a\n"),
      std::vector<std::string>{"x", "y"}, CompileOptions{});
  BatchMonitor mq(q, 1, 1);
  mq.reset(1);
  for (long k = 0; k < 4; ++k) {
    const double xy[2] = {m, tie};  // b (y, the first child) ties with a (x, the exact minimum)
    mq.push(xy, 1, 1);
  }
  mq.finish(1);
  const Decision dq = mq.decision(0);
  EXPECT_EQ(q.subformula_names()[static_cast<std::size_t>(dq.subformula)], "b");
  EXPECT_EQ(dq.rho, m);
}

// The real presets (windows of thousands of samples, uk-paper's range path) through the monitor
// agree exactly with the offline evaluator, per lane, as the minimum over generators.
TEST(Monitor, PresetsAgreeExactlyWithTheOfflineEvaluator) {
  const double dt = 0.5;
  for (const char* name : {"uk", "uk-paper"}) {
    CompileOptions o;
    o.dt = dt;
    const Program p = Program::compile(load_spec(name), kSignals, o);
    const long n = p.horizon() + 1;
    const int G = 3, B = 4;
    // f per (lane, generator): a damped dip whose depth and recovery level differ by lane/generator.
    auto f = [&](int l, int g, long k) {
      const double t = static_cast<double>(k) * dt;
      return 50.0 - (0.3 + 0.15 * l + 0.05 * g) * std::exp(-t / (8.0 + g)) * std::sin(0.3 * t + 0.1 * l) -
             (0.05 + 0.04 * l) * (1.0 - std::exp(-t / 50.0));
    };
    BatchMonitor mon(p, G, B);
    mon.reset(B);
    std::vector<std::vector<double>> offline(static_cast<std::size_t>(B * G));
    for (int l = 0; l < B; ++l)
      for (int g = 0; g < G; ++g) {
        auto& x = offline[static_cast<std::size_t>(l * G + g)];
        x.resize(static_cast<std::size_t>(3 * n));
        for (long k = 0; k < n; ++k) {
          x[3 * k] = f(l, g, k);
          x[3 * k + 1] = (f(l, g, k + 1) - f(l, g, k)) / dt;
          x[3 * k + 2] = 0.2 + 0.01 * l;
        }
      }
    Block blk(G, B);
    for (long k = 0; k < n; ++k) {
      for (int l = 0; l < B; ++l)
        for (int g = 0; g < G; ++g) {
          const auto& x = offline[static_cast<std::size_t>(l * G + g)];
          blk.set(g, l, x[3 * k], x[3 * k + 1], x[3 * k + 2]);
        }
      mon.push(blk.data.data(), B, B);
    }
    mon.finish(B);
    for (int l = 0; l < B; ++l) {
      double expect = std::numeric_limits<double>::infinity();
      std::vector<double> sub(p.subformula_names().size(), std::numeric_limits<double>::infinity());
      for (int g = 0; g < G; ++g) {
        const auto r = evaluate(p, offline[static_cast<std::size_t>(l * G + g)], n);
        expect = std::min(expect, r.rho0);
        for (std::size_t i = 0; i < sub.size(); ++i) sub[i] = std::min(sub[i], r.subformula_rho0[i]);
      }
      EXPECT_EQ(mon.lower(l), expect) << name << " lane " << l;
      EXPECT_EQ(mon.subformula_values(l), sub) << name << " lane " << l;
    }
  }
}

TEST(Monitor, WindowStateGrowsWithWhatTheDataNeedsNotWithTheWindow) {
  // A range node keeps a monotone deque per column: it starts small and doubles when a column's
  // deque is full, up to one entry per sample of the window (a signal monotone over a window).
  const Program p = Program::compile(parse_formula("eventually[0,1000] always[0,1000] x > 0"),
                                     std::vector<std::string>{"x"}, CompileOptions{});
  BatchMonitor mon(p, 1, 4);
  const std::size_t empty = mon.state_bytes();
  EXPECT_LT(empty, 4u * 64u * 24u + 4096u);  // nothing sized by the 1001-sample window yet
  auto run = [&](auto value) {
    mon.reset(4);
    std::vector<double> x(4);
    for (long k = 0; k <= p.horizon(); ++k) {
      for (int l = 0; l < 4; ++l) x[static_cast<std::size_t>(l)] = value(k, l);
      mon.push(x.data(), 4, 4);
    }
    mon.finish(4);
  };
  // A constant signal is one run of equal values: one entry per column, no growth.
  run([](long, int) { return 1.0; });
  EXPECT_EQ(mon.state_bytes(), empty);
  EXPECT_EQ(mon.lower(0), 1.0);
  EXPECT_EQ(mon.decision(0).sample, 0);
  // An oscillation keeps a few entries (the pending minima of a half period and a few older
  // troughs), far fewer than the window's 1001 samples.
  run([](long k, int l) { return 2.0 + std::sin(0.3 * static_cast<double>(k + l)); });
  EXPECT_LT(mon.state_bytes(), 4u * 64u * 24u + 4096u);
  // A signal increasing over the whole window keeps every sample of it: 1001 entries, so the
  // deques reach 1001 entries per column and no more.
  run([](long k, int l) { return 1.0 + static_cast<double>(k + l); });
  const std::size_t full = mon.state_bytes();
  EXPECT_GE(full, 4u * 1001u * 24u);
  EXPECT_LT(full, 4u * 1024u * 24u + 4096u);
  EXPECT_EQ(mon.lower(0), 1.0 + 1000.0);  // max over t ≤ 1000 of min over [t, t+1000] = x(1000)
  // Reused: the grown deques serve the next block without allocating.
  run([](long k, int l) { return 1.0 + static_cast<double>(k + l); });
  EXPECT_EQ(mon.state_bytes(), full);
  EXPECT_THROW(BatchMonitor(p, 0, 4), InputError);
  // Absurd nested windows are refused before anything is allocated (their worst case).
  const Program huge = Program::compile(parse_formula("eventually[0,1000000000] always[0,1000000000] x > 0"),
                                        std::vector<std::string>{"x"}, CompileOptions{});
  EXPECT_THROW(BatchMonitor(huge, 3, 64), InputError);
}

// Ties in nested windows: the decision names the earliest sample that attains the binding value
// (brute force over a signal of few values with long runs of repeats, as after a converged
// simulation), whether the equal values come in consecutive runs (one deque entry) or apart.
TEST(Monitor, NestedWindowTiesNameTheEarliestSample) {
  const long W = 7;
  const Program p = Program::compile(parse_formula("eventually[0,7] always[0,7] x > 0"),
                                     std::vector<std::string>{"x"}, CompileOptions{});
  std::mt19937_64 rng(5);
  for (int iter = 0; iter < 2000; ++iter) {
    const long n = 2 * W + 1;
    std::vector<double> x(static_cast<std::size_t>(n));
    std::uniform_int_distribution<int> v(0, 2);
    std::bernoulli_distribution repeat(0.6);
    for (long k = 0; k < n; ++k)
      x[static_cast<std::size_t>(k)] = k > 0 && repeat(rng) ? x[static_cast<std::size_t>(k - 1)] : v(rng);
    // ρ = max over t in [0, W] of min over s in [t, t + W]; ties: earliest t, then earliest s.
    double best = -INFINITY;
    long t_best = -1;
    for (long t = 0; t <= W; ++t) {
      const double m = *std::min_element(x.begin() + t, x.begin() + t + W + 1);
      if (m > best) {
        best = m;
        t_best = t;
      }
    }
    long s_best = t_best;
    while (x[static_cast<std::size_t>(s_best)] != best) ++s_best;
    BatchMonitor mon(p, 1, 1);
    mon.reset(1);
    for (long k = 0; k < n; ++k) mon.push(&x[static_cast<std::size_t>(k)], 1, 1);
    mon.finish(1);
    ASSERT_EQ(mon.lower(0), best);
    ASSERT_EQ(mon.decision(0).sample, s_best) << "iteration " << iter;
  }
}

}  // namespace
}  // namespace nadir::stl
