// Scenario sources: the counter-based generator (bit-exact reference values, prefix property,
// independence of Q, uniformity, hold), profiles, helpers and their errors.
// File round trips and file errors are in test_scenarios_io.cpp.
#include <gtest/gtest.h>

#include "expect_error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "nadir/sim/error.hpp"
#include "nadir/sim/scenarios.hpp"

namespace nadir::sim {
namespace {

using u64 = std::uint64_t;

// Expects `f` to throw InputError whose message contains every string in `parts`.
template <class F>
void expect_input_error(F&& f, const std::vector<std::string>& parts) {
  nadir::testing::expect_error_containing<InputError>(f, parts);
}

std::vector<double> fill_all(const ScenarioSource& s, long i) {
  std::vector<double> v(static_cast<std::size_t>(s.steps() * s.channels()));
  s.fill(i, 0, s.steps(), v);
  return v;
}

// Known-answer vectors of Random123 (tests/kat_vectors, philox4x32 10).
TEST(Philox, MatchesRandom123KnownAnswers) {
  using A4 = std::array<std::uint32_t, 4>;
  EXPECT_EQ(philox4x32_10({0, 0, 0, 0}, {0, 0}), (A4{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}));
  const std::uint32_t f = 0xffffffffu;
  EXPECT_EQ(philox4x32_10({f, f, f, f}, {f, f}), (A4{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}));
  EXPECT_EQ(philox4x32_10({0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344}, {0xa4093822, 0x299f31d0}),
            (A4{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}));
}

// Reference values computed by the pure-Python recipe of docs/scenarios.md (independent of this
// C++ code); compared bit for bit.
TEST(RandomScenarios, ReferenceValuesMatchTheDocumentedRecipeBitExactly) {
  struct Ref {
    u64 seed, i, j, c, stream;
    double w;
  };
  const Ref refs[] = {
      {1, 0, 0, 0, 0, 0x1.8fa019c394282p-1},
      {1, 0, 0, 1, 0, 0x1.5f222c0b615a8p-3},
      {1, 0, 0, 5, 0, -0x1.fee259aa98cfcp-1},
      {1, 0, 1, 0, 0, 0x1.6040a0defe2e4p-2},
      {1, 1, 0, 0, 0, -0x1.e3e38fb6f5f68p-1},
      {42, 7, 123, 8, 0, 0x1.43badf0d6ea9ep-1},
      {~u64{0}, (u64{1} << 40) + 3, 99999, 3, 0, -0x1.a9045680814b0p-1},
      {1, 0, 0, 2, 1, 0x1.c9925ab5090eep-1},
      {1, 0, 1, 2, 1, -0x1.5323d7573ebc6p-1},
  };
  for (const auto& r : refs)
    EXPECT_EQ(scenario_uniform(r.seed, r.i, r.j, r.c, r.stream), r.w)
        << "seed " << r.seed << " i " << r.i << " j " << r.j << " c " << r.c;
  // The same values through a source (seed 1, 9 channels, hold 1): scenario 0, step 0.
  RandomScenarioOptions o;
  o.channels = 9;
  o.steps = 3;
  auto src = make_random_scenarios(o, 2);
  const auto w0 = fill_all(*src, 0);
  EXPECT_EQ(w0[0], 0x1.8fa019c394282p-1);
  EXPECT_EQ(w0[1], 0x1.5f222c0b615a8p-3);
  EXPECT_EQ(w0[5], -0x1.fee259aa98cfcp-1);
  EXPECT_EQ(w0[9 + 0], 0x1.6040a0defe2e4p-2);  // step 1 = hold interval 1
  EXPECT_EQ(fill_all(*src, 1)[0], -0x1.e3e38fb6f5f68p-1);
}

TEST(RandomScenarios, ValuesLieOnTheDyadicGridInMinusOneToOne) {
  for (u64 i = 0; i < 20000; ++i) {
    const double w = scenario_uniform(3, i, i % 7, i % 11);
    ASSERT_GE(w, -1.0);
    ASSERT_LT(w, 1.0);
    const double m = w * 0x1p52;  // an integer: w = m·2^−52 exactly
    ASSERT_EQ(m, std::floor(m));
  }
}

TEST(RandomScenarios, ShorterHorizonIsAPrefixAndBlockSizesDoNotMatter) {
  RandomScenarioOptions o;
  o.seed = 77;
  o.channels = 9;
  o.hold_steps = 3;
  o.steps = 40;
  auto shortsrc = make_random_scenarios(o, 5);
  o.steps = 1000;
  auto longsrc = make_random_scenarios(o, 5);
  for (long i = 0; i < 5; ++i) {
    const auto a = fill_all(*shortsrc, i);
    const auto b = fill_all(*longsrc, i);
    for (std::size_t t = 0; t < a.size(); ++t) ASSERT_EQ(a[t], b[t]) << "i " << i << " t " << t;
    // The long source filled in blocks of 7 steps (not aligned to the hold) gives the same.
    std::vector<double> blk(7 * 9);
    for (long k0 = 0; k0 < 1000; k0 += 7) {
      const long len = std::min(7L, 1000 - k0);
      longsrc->fill(i, k0, len, blk);
      for (long t = 0; t < len * 9; ++t) ASSERT_EQ(blk[t], b[k0 * 9 + t]);
    }
  }
}

TEST(RandomScenarios, ScenarioDoesNotDependOnQ) {
  RandomScenarioOptions o;
  o.channels = 4;
  o.steps = 50;
  auto q10 = make_random_scenarios(o, 10);
  auto q10k = make_random_scenarios(o, 10000);
  for (long i : {0L, 3L, 9L}) EXPECT_EQ(fill_all(*q10, i), fill_all(*q10k, i));
  EXPECT_EQ(q10->count(), 10);
  EXPECT_EQ(q10k->count(), 10000);
  EXPECT_NE(fill_all(*q10k, 0), fill_all(*q10k, 1));
}

TEST(RandomScenarios, HoldKeepsValuesConstantOverEachInterval) {
  RandomScenarioOptions o;
  o.channels = 3;
  o.steps = 50;
  o.hold_steps = 4;
  auto src = make_random_scenarios(o, 1);
  const auto w = fill_all(*src, 0);
  for (long k = 0; k < 50; ++k)
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(w[k * 3 + c], scenario_uniform(1, 0, k / 4, c));
      if (k % 4 != 0) {
        EXPECT_EQ(w[k * 3 + c], w[(k - 1) * 3 + c]);
      } else if (k > 0) {
        EXPECT_NE(w[k * 3 + c], w[(k - 1) * 3 + c]);  // a new draw: P(equal) = 2^-53
      }
    }
}

TEST(RandomScenarios, InactiveChannelsAreZeroAndActiveOnesKeepTheirValues) {
  RandomScenarioOptions o;
  o.channels = 9;
  o.steps = 20;
  auto all = make_random_scenarios(o, 3);
  o.active_channels = {8, 0, 2, 6};
  auto some = make_random_scenarios(o, 3);
  const auto a = fill_all(*all, 2), s = fill_all(*some, 2);
  for (long k = 0; k < 20; ++k)
    for (int c = 0; c < 9; ++c) {
      const bool active = c == 0 || c == 2 || c == 6 || c == 8;
      EXPECT_EQ(s[k * 9 + c], active ? a[k * 9 + c] : 0.0) << "k " << k << " c " << c;
    }
}

// The vectorised fill (16 Philox blocks at a time over (interval, channel pair) items) against
// the scalar recipe scenario_uniform, for windows that start and end anywhere, odd channel
// counts, half-active pairs and holds of 1 and 3 steps.
TEST(RandomScenarios, EveryFillWindowMatchesTheScalarRecipe) {
  for (long hold : {1L, 3L}) {
    for (const std::vector<int>& active : {std::vector<int>{}, std::vector<int>{1, 4, 5, 8}}) {
      RandomScenarioOptions o;
      o.seed = 0x123456789abcdefULL;
      o.channels = 9;
      o.steps = 100;
      o.hold_steps = hold;
      o.active_channels = active;
      auto src = make_random_scenarios(o, 3);
      std::vector<double> buf(100 * 9);
      for (long k0 = 0; k0 < 100; k0 += 13)
        for (long len : {1L, 2L, 15L, 16L, 17L, 87L}) {
          if (k0 + len > 100) continue;
          src->fill(2, k0, len, buf);
          for (long k = k0; k < k0 + len; ++k)
            for (int c = 0; c < 9; ++c) {
              const bool on = active.empty() || std::count(active.begin(), active.end(), c) > 0;
              ASSERT_EQ(buf[(k - k0) * 9 + c], on ? scenario_uniform(o.seed, 2, k / hold, c) : 0.0)
                  << "hold " << hold << " k0 " << k0 << " len " << len << " k " << k << " c " << c;
            }
        }
    }
  }
}

// fill_lanes(lanes, k0, len) into a block of the given stride (padding pre-set to −7) against
// the scalar recipe: the first wrong value, or padding that was written, is the failure.
::testing::AssertionResult lane_major_fill_matches(const ScenarioSource& src, const RandomScenarioOptions& o,
                                                   const std::vector<long>& lanes, long k0, long len,
                                                   long stride) {
  const long n = static_cast<long>(lanes.size());
  const int nc = o.channels;
  std::vector<double> out(static_cast<std::size_t>(len * nc * stride), -7.0);
  if (!src.fill_lanes(lanes, k0, len, out.data(), stride))
    return ::testing::AssertionFailure() << "fill_lanes returned false";
  const auto& active = o.active_channels;
  for (long k = k0; k < k0 + len; ++k)
    for (int c = 0; c < nc; ++c) {
      const bool on = active.empty() || std::count(active.begin(), active.end(), c) > 0;
      const double* row = out.data() + ((k - k0) * nc + c) * stride;
      for (long l = 0; l < n; ++l) {
        const double want = on ? scenario_uniform(o.seed, lanes[l], k / o.hold_steps, c) : 0.0;
        if (row[l] != want)
          return ::testing::AssertionFailure() << "k " << k << " c " << c << " lane " << l << ": "
                                               << row[l] << " instead of " << want;
      }
      for (long l = n; l < stride; ++l)
        if (row[l] != -7.0) return ::testing::AssertionFailure() << "padding lane " << l << " written";
    }
  return ::testing::AssertionSuccess();
}

// The lane-major path of the simulator's blocks: every lane count around the generator's 32-lane
// groups (a partial group, one full group, one and a bit), scenario indices out of order and past
// 2³² (counter word 3), windows that start inside a hold interval, and inactive channels, against
// the scalar recipe; a stride wider than the lane count leaves the padding untouched.
TEST(RandomScenarios, LaneMajorFillMatchesTheScalarRecipeForAnyLaneSet) {
  for (long hold : {1L, 4L}) {
    for (const std::vector<int>& active : {std::vector<int>{}, std::vector<int>{0, 3, 4, 8}}) {
      RandomScenarioOptions o;
      o.seed = 0xfeedfacecafebeefULL;
      o.channels = 9;
      o.steps = 60;
      o.hold_steps = hold;
      o.active_channels = active;
      const long count = (1L << 33) + 10;
      auto src = make_random_scenarios(o, count);
      for (long n : {1L, 7L, 32L, 33L, 70L}) {
        std::vector<long> lanes;
        for (long l = 0; l < n; ++l) lanes.push_back(l % 3 == 0 ? (1L << 32) + 5 * l : (97 * l) % 1000);
        std::reverse(lanes.begin(), lanes.end());
        const long stride = n + 3;
        for (auto [k0, len] : {std::pair{0L, 60L}, std::pair{5L, 17L}, std::pair{59L, 1L}})
          ASSERT_TRUE(lane_major_fill_matches(*src, o, lanes, k0, len, stride))
              << "hold " << hold << " lanes " << n << " k0 " << k0 << " len " << len;
      }
    }
  }
}

// Lanes that repeat their neighbour's scenario (a refinement level, an audit) are copied, not
// generated again: the values must still be each lane's own, for runs of any length, runs that
// come back (3, 3, 9, 3), a single run, and more lanes than fill_lanes looks through for runs.
TEST(RandomScenarios, LaneMajorFillWithRepeatedScenariosGivesEachLaneItsOwnValues) {
  for (long hold : {1L, 3L}) {
    for (const std::vector<int>& active : {std::vector<int>{}, std::vector<int>{1, 2, 6}}) {
      RandomScenarioOptions o;
      o.seed = 77;
      o.channels = 7;
      o.steps = 40;
      o.hold_steps = hold;
      o.active_channels = active;
      auto src = make_random_scenarios(o, (1L << 32) + 4);
      std::vector<std::vector<long>> sets = {
          std::vector<long>(7, 5), {3, 3, 9, 9, 9, 3, (1L << 32) + 1, (1L << 32) + 1}, {}, {}};
      for (long l = 0; l < 70; ++l) sets[2].push_back(l / 7 * 11);
      for (long l = 0; l < 600; ++l) sets[3].push_back(l / 7);
      for (const auto& lanes : sets) {
        const long n = static_cast<long>(lanes.size());
        const long stride = n + 2;
        for (auto [k0, len] : {std::pair{0L, 40L}, std::pair{7L, 9L}})
          ASSERT_TRUE(lane_major_fill_matches(*src, o, lanes, k0, len, stride))
              << "hold " << hold << " lanes " << n << " k0 " << k0 << " len " << len;
      }
    }
  }
}

TEST(RandomScenarios, LaneMajorFillRejectsOutOfRangeArguments) {
  RandomScenarioOptions o;
  o.channels = 2;
  o.steps = 10;
  auto src = make_random_scenarios(o, 3);
  std::vector<double> w(2 * 10 * 4);
  const std::vector<long> ok{0, 2}, bad{0, 3};
  EXPECT_TRUE(src->fill_lanes(ok, 0, 10, w.data(), 4));
  EXPECT_THROW(src->fill_lanes(bad, 0, 10, w.data(), 4), std::out_of_range);
  EXPECT_THROW(src->fill_lanes(ok, 5, 6, w.data(), 4), std::out_of_range);
  EXPECT_THROW(src->fill_lanes(ok, 0, 10, w.data(), 1), std::out_of_range);
}

// Uniform on [−1, 1): mean 0, E w² = 1/3, Var w² = 1/5 − 1/9 = 4/45, adjacent values
// uncorrelated (E w_k w_{k+1} = 0, Var = 1/9), each of 10 equal bins has probability 1/10.
// With n values the sample statistics have standard deviations sqrt(1/(3n)), sqrt(4/(45n)),
// sqrt(1/(9n)) and sqrt(0.09 n) (bin counts); each check allows 6σ (CLT; false alarm ~2e-9).
TEST(RandomScenarios, MomentsCorrelationAndHistogramAreThoseOfTheUniformLaw) {
  RandomScenarioOptions o;
  o.seed = 2024;
  o.channels = 9;
  o.steps = 2000;
  auto src = make_random_scenarios(o, 100);
  double sum = 0, sum2 = 0, lag = 0;
  long n = 0, nlag = 0;
  std::vector<long> bins(10, 0);
  std::vector<double> w(static_cast<std::size_t>(o.steps * o.channels));
  for (long i = 0; i < 100; ++i) {
    src->fill(i, 0, o.steps, w);
    for (std::size_t t = 0; t < w.size(); ++t) {
      sum += w[t];
      sum2 += w[t] * w[t];
      ++bins[static_cast<int>((w[t] + 1.0) * 5.0)];
      ++n;
      if (t + o.channels < w.size()) {
        lag += w[t] * w[t + o.channels];
        ++nlag;
      }
    }
  }
  const double dn = static_cast<double>(n);
  EXPECT_LT(std::fabs(sum / dn), 6.0 * std::sqrt(1.0 / (3.0 * dn)));
  EXPECT_LT(std::fabs(sum2 / dn - 1.0 / 3.0), 6.0 * std::sqrt(4.0 / (45.0 * dn)));
  EXPECT_LT(std::fabs(lag / nlag), 6.0 * std::sqrt(1.0 / (9.0 * nlag)));
  for (long b : bins) EXPECT_LT(std::fabs(b - 0.1 * dn), 6.0 * std::sqrt(0.09 * dn));
}

// fill() is const and keeps no state: concurrent calls from several threads, each on its own
// scenarios and with its own block size, give exactly the single-threaded values.
TEST(RandomScenarios, ConcurrentFillsGiveTheSingleThreadedValues) {
  RandomScenarioOptions o;
  o.channels = 9;
  o.steps = 500;
  o.hold_steps = 2;
  auto src = make_random_scenarios(o, 64);
  std::vector<std::vector<double>> serial(64);
  for (long i = 0; i < 64; ++i) serial[i] = fill_all(*src, i);
  std::vector<std::vector<double>> par(64, std::vector<double>(500 * 9));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      const long blk = 1 + 13 * t;
      for (long i = t; i < 64; i += 4)
        for (long k0 = 0; k0 < 500; k0 += blk) {
          const long len = std::min(blk, 500 - k0);
          src->fill(i, k0, len, std::span<double>(par[i].data() + k0 * 9, len * 9));
        }
    });
  for (auto& th : threads) th.join();
  for (long i = 0; i < 64; ++i) EXPECT_EQ(par[i], serial[i]) << i;
}

TEST(RandomScenarios, FillRejectsOutOfRangeArguments) {
  RandomScenarioOptions o;
  o.channels = 2;
  o.steps = 10;
  auto src = make_random_scenarios(o, 3);
  std::vector<double> w(20);
  EXPECT_THROW(src->fill(3, 0, 10, w), std::out_of_range);
  EXPECT_THROW(src->fill(-1, 0, 10, w), std::out_of_range);
  EXPECT_THROW(src->fill(0, 5, 6, w), std::out_of_range);
  EXPECT_THROW(src->fill(0, 0, 10, std::span<double>(w.data(), 19)), std::out_of_range);
}

TEST(RandomScenarios, BadOptionsGiveClearErrors) {
  RandomScenarioOptions o;
  o.channels = 9;
  o.steps = 10;
  o.active_channels = {1, 9};
  expect_input_error([&] { make_random_scenarios(o, 1); }, {"active_channels", "9", "[0, channels = 9)"});
  o.active_channels = {1, 1};
  expect_input_error([&] { make_random_scenarios(o, 1); }, {"listed twice"});
  o.active_channels = {};
  o.hold_steps = 0;
  expect_input_error([&] { make_random_scenarios(o, 1); }, {"hold_steps", "≥ 1"});
  o.hold_steps = 1;
  o.steps = 0;
  expect_input_error([&] { make_random_scenarios(o, 1); }, {"steps", "horizon / dt"});
  o.steps = 10;
  o.channels = 0;
  expect_input_error([&] { make_random_scenarios(o, 1); }, {"channels"});
  o.channels = 9;
  expect_input_error([&] { make_random_scenarios(o, 0); }, {"Q = 0"});
}

TEST(Hold, WholeMultiplesOfDtAreAcceptedUpToRounding) {
  EXPECT_EQ(hold_steps_from_seconds(0.005, 0.005), 1);
  EXPECT_EQ(hold_steps_from_seconds(0.5, 0.005), 100);
  EXPECT_EQ(hold_steps_from_seconds(0.015, 0.005), 3);  // 0.015/0.005 = 2.9999999999999996
  EXPECT_EQ(hold_steps_from_seconds(0.3, 0.1), 3);      // 0.3/0.1 = 2.9999999999999996
  EXPECT_EQ(hold_steps_from_seconds(1.0, 0.001), 1000);
}

TEST(Hold, NotAMultipleOfDtIsAnErrorWithAHint) {
  expect_input_error([] { hold_steps_from_seconds(0.0075, 0.005); },
                     {"0.0075", "not a whole multiple", "0.005", "hint"});
  expect_input_error([] { hold_steps_from_seconds(0.002, 0.005); }, {"not a whole multiple"});
  expect_input_error([] { hold_steps_from_seconds(0.0, 0.005); }, {"hold", "> 0"});
  expect_input_error([] { hold_steps_from_seconds(-1.0, 0.005); }, {"hold", "> 0"});
  expect_input_error([] { hold_steps_from_seconds(0.01, 0.0); }, {"dt"});
  expect_input_error([] { hold_steps_from_seconds(std::nan(""), 0.005); }, {"hold"});
}

TEST(Buses, BusIdsMapToChannelsInGThenLOrder) {
  const std::vector<int> gen = {1, 2, 3}, load = {4, 5, 6, 7, 8, 9};
  const std::vector<int> buses = {9, 1, 3, 7};
  EXPECT_EQ(channels_from_buses(buses, gen, load), (std::vector<int>{0, 2, 6, 8}));
  // Generator buses need not be the lowest ids.
  const std::vector<int> gen2 = {30, 10}, load2 = {20, 40};
  const std::vector<int> b2 = {10, 20};
  EXPECT_EQ(channels_from_buses(b2, gen2, load2), (std::vector<int>{1, 2}));
}

TEST(Buses, UnknownOrRepeatedBusIsAnErrorListingValidBuses) {
  const std::vector<int> gen = {1, 2, 3}, load = {4, 5, 6, 7, 8, 9};
  const std::vector<int> bad = {1, 10};
  expect_input_error([&] { channels_from_buses(bad, gen, load); },
                     {"bus 10", "valid buses", "1, 2, 3", "4, 5, 6, 7, 8, 9"});
  const std::vector<int> twice = {3, 3};
  expect_input_error([&] { channels_from_buses(twice, gen, load); }, {"bus 3", "twice"});
}

ProfileOptions profile_options() {
  ProfileOptions o;
  o.dt = 0.5;
  o.steps = 200;  // 100 s
  o.channels = 4;
  o.active_channels = {0, 3};
  return o;
}

TEST(Profiles, StepIsMinusOneOnTheActiveChannelsFromTimeZero) {
  auto p = make_profile("step", profile_options());
  EXPECT_EQ(p->count(), 1);
  const auto w = fill_all(*p, 0);
  for (long k = 0; k < 200; ++k) {
    EXPECT_EQ(w[k * 4 + 0], -1.0);
    EXPECT_EQ(w[k * 4 + 1], 0.0);
    EXPECT_EQ(w[k * 4 + 2], 0.0);
    EXPECT_EQ(w[k * 4 + 3], -1.0);
  }
}

TEST(Profiles, Scenario1LosesOneThenRecoversInTwoStages) {
  auto o = profile_options();
  o.stage1_s = 10.0;
  o.stage1_level = 0.4;
  o.stage2_s = 30.0;
  auto p = make_profile("scenario1", o);
  const auto w = fill_all(*p, 0);
  for (long k = 0; k < 200; ++k) {
    const double t = k * o.dt;
    const double expect = t < 10.0 ? -1.0 : t < 30.0 ? -0.4 : 0.0;
    EXPECT_EQ(w[k * 4 + 0], expect) << "t = " << t;
    EXPECT_EQ(w[k * 4 + 3], expect) << "t = " << t;
    EXPECT_EQ(w[k * 4 + 1], 0.0);
  }
  // A stage time that is a multiple of dt only up to rounding (0.3 s at dt = 0.1 s) starts on it.
  o.dt = 0.1;
  o.stage1_s = 0.3;
  o.stage2_s = 0.7;
  const auto w2 = fill_all(*make_profile("scenario1", o), 0);
  EXPECT_EQ(w2[2 * 4], -1.0);
  EXPECT_EQ(w2[3 * 4], -0.4);
  EXPECT_EQ(w2[6 * 4], -0.4);
  EXPECT_EQ(w2[7 * 4], 0.0);
}

TEST(Profiles, Scenario2DrawsALossRecoversInStagesThenCompensates) {
  auto o = profile_options();
  o.recovery_s = {10.0, 20.0};
  o.compensation_s = 30.0;
  o.compensation_end_s = 60.0;
  o.seed = 5;
  auto p = make_profile("scenario2", o);
  for (long i : {0L, 1L, 17L}) {
    const auto w = fill_all(*p, i);
    for (int c : {0, 3}) {
      const double a = w[c];  // −a at t = 0
      ASSERT_GE(a, -1.0);
      ASSERT_LT(a, 0.0);
      EXPECT_EQ(a, 0.5 * (scenario_uniform(5, i, 0, c, 1) - 1.0));
      const double b = w[static_cast<std::size_t>(30.0 / o.dt) * 4 + c];
      ASSERT_GE(b, 0.0);
      ASSERT_LT(b, 1.0);
      EXPECT_EQ(b, 0.5 * (scenario_uniform(5, i, 1, c, 1) + 1.0));
      for (long k = 0; k < 200; ++k) {
        const double t = k * o.dt;
        const double expect = t < 10 ? a : t < 20 ? a / 2 : t < 30 ? 0.0 : t < 60 ? b : 0.0;
        EXPECT_EQ(w[k * 4 + c], expect) << "i " << i << " t " << t;
      }
    }
    for (long k = 0; k < 200; ++k) EXPECT_EQ(w[k * 4 + 1], 0.0);
  }
  // Deterministic: a second source gives the same numbers; another seed different ones.
  EXPECT_EQ(fill_all(*make_profile("scenario2", o), 1), fill_all(*p, 1));
  o.seed = 6;
  EXPECT_NE(fill_all(*make_profile("scenario2", o), 1), fill_all(*p, 1));
}

TEST(Profiles, UnknownNameListsTheKnownOnes) {
  expect_input_error([] { make_profile("scenario3", profile_options()); },
                     {"unknown profile 'scenario3'", "step", "scenario1", "scenario2"});
  EXPECT_EQ(profile_names(), (std::vector<std::string>{"step", "scenario1", "scenario2"}));
}

TEST(Profiles, BadStageTimesGiveClearErrors) {
  auto o = profile_options();
  o.stage2_s = 5.0;
  expect_input_error([&] { make_profile("scenario1", o); }, {"stage2_s", "stage1_s"});
  o = profile_options();
  o.stage1_level = 1.5;
  expect_input_error([&] { make_profile("scenario1", o); }, {"stage1_level", "[0, 1]"});
  o = profile_options();
  o.recovery_s = {10.0, 5.0};
  expect_input_error([&] { make_profile("scenario2", o); }, {"recovery_s[1]", "increasing"});
  o = profile_options();
  o.compensation_s = 20.0;
  expect_input_error([&] { make_profile("scenario2", o); }, {"compensation_s", "last recovery"});
  o = profile_options();
  o.compensation_end_s = 30.0;
  expect_input_error([&] { make_profile("scenario2", o); }, {"compensation_end_s"});
  o = profile_options();
  o.dt = 0.0;
  expect_input_error([&] { make_profile("step", o); }, {"dt"});
  o = profile_options();
  o.active_channels = {4};
  expect_input_error([&] { make_profile("step", o); }, {"active_channels", "4"});
}

}  // namespace
}  // namespace nadir::sim
