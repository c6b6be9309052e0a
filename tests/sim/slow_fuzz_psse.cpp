// Seeded random-mutation fuzzing of the PSS/E readers (psse.hpp), as slow_fuzz_case.cpp does for
// the MATPOWER and JSON readers: 10^5 mutated RAW files and 10^5 mutated DYR files (with a fixed
// RAW file), each either accepted or refused with sim::InputError carrying a message; whatever is
// accepted must also build a model (or refuse it with InputError) and get a stability verdict.
// Mutations: byte edits, PSS/E tokens (separators, quotes, the '/' comment, section ends, the Q
// record, extreme and malformed numbers, model names), line duplication, deletion and truncation.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nadir/sim/error.hpp"
#include "nadir/sim/model.hpp"
#include "nadir/sim/psse.hpp"
#include "nadir/sim/stability.hpp"
#include "test_data.hpp"

namespace nadir::sim {
namespace {

using Clock = std::chrono::steady_clock;

std::string read_text(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const char* const kRawTokens[] = {
    ",", ", ", ",,", " ", "\t", "'", "''", "\"", "/", "/ comment", "0", "0 / END OF DATA\n",
    "Q\n", "q", "\n", "\r\n", "1", "-1", "2", "3", "4", "33", "34", "32", "31", "1e999", "-1e999",
    "1e-320", "NaN", "inf", "1.0D-3", "1.5.5", "0x10", "99999", "2147483648", "-2147483649", "'1 '",
    "'NAME'", "1.05", "0.0", "-0.0", "+", "e", "\xFF", "\xC3\xA9", "\x01"};

const char* const kDyrTokens[] = {
    "'GENROU'", "'GENCLS'", "'GENSAL'", "'GENTPJ'", "'TGOV1'", "'IEEEG1'", "'HYGOV'", "'GAST'",
    "'ESST3A'", "'USRMDL'", "/", " /\n", "'", "\"", ",", " ", "\n", "0", "1", "-1", "2", "3", "6",
    "8", "99", "1e308", "-1e308", "1e999", "NaN", "0.0", "1.0D-3", "'1 '", "'2'", "x", "\xFF"};

template <std::size_t N>
std::string mutate(std::mt19937_64& rng, std::string s, const char* const (&tokens)[N]) {
  const int edits = std::uniform_int_distribution<int>(1, 4)(rng);
  for (int e = 0; e < edits; ++e) {
    if (s.empty()) s = "x";
    const std::size_t at = std::uniform_int_distribution<std::size_t>(0, s.size() - 1)(rng);
    switch (std::uniform_int_distribution<int>(0, 7)(rng)) {
      case 0: s.erase(at, std::uniform_int_distribution<std::size_t>(1, 8)(rng)); break;
      case 1: s.insert(at, tokens[std::uniform_int_distribution<std::size_t>(0, N - 1)(rng)]); break;
      case 2: s[at] = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng)); break;
      case 3: s.resize(at); break;  // truncation
      case 4: {                     // duplicate a line
        const std::size_t b = s.rfind('\n', at), e2 = s.find('\n', at);
        const std::size_t lo = b == std::string::npos ? 0 : b + 1, hi = e2 == std::string::npos ? s.size() : e2;
        s.insert(lo, s.substr(lo, hi - lo) + "\n");
        break;
      }
      case 5: {  // delete a line
        const std::size_t b = s.rfind('\n', at), e2 = s.find('\n', at);
        const std::size_t lo = b == std::string::npos ? 0 : b + 1, hi = e2 == std::string::npos ? s.size() : e2 + 1;
        s.erase(lo, hi - lo);
        break;
      }
      default: {  // replace the item under `at` by a token
        std::size_t lo = at, hi = at;
        auto item = [](char c) { return c != ',' && c != ' ' && c != '\n' && c != '/' && c != '\''; };
        while (lo > 0 && item(s[lo - 1])) --lo;
        while (hi < s.size() && item(s[hi])) ++hi;
        s.replace(lo, hi - lo, tokens[std::uniform_int_distribution<std::size_t>(0, N - 1)(rng)]);
        break;
      }
    }
  }
  return s;
}

/// What an accepted case must survive: validation, the model build (or InputError) and a
/// stability verdict.
void exercise(const Case& c) {
  ModelBuild b;
  try {
    validate_case(c);
    b = build_model(c);
  } catch (const InputError& e) {
    ASSERT_GT(std::string(e.what()).size(), 0u);
    return;
  }
  const double dt = c.recommended_dt > 0 && std::isfinite(c.recommended_dt) ? c.recommended_dt : 0.005;
  try {
    (void)euler_stability(b.model, dt);
  } catch (const InputError&) {
  }
}

void run_all(const std::string& what, long count, const std::function<std::string(std::mt19937_64&, long)>& make,
             const std::function<void(const std::string&, long)>& f, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  long inputs = 0, accepted = 0;
  double slowest = 0.0;
  for (long i = 0; i < count; ++i) {
    const std::string text = make(rng, i);
    const auto t0 = Clock::now();
    ++inputs;
    try {
      f(text, i);
      ++accepted;
    } catch (const InputError& e) {
      if (std::string(e.what()).empty()) {
        ADD_FAILURE() << what << " input " << i << ": InputError without a message";
        return;
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << what << " input " << i << ": not an InputError: " << e.what() << "\ninput:\n" << text;
      return;
    }
    if (::testing::Test::HasFatalFailure()) {
      ADD_FAILURE() << what << " input " << i << ":\n" << text;
      return;
    }
    slowest = std::max(slowest, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  // Every seed builds in milliseconds; an input taking seconds would be a hang in the making.
  EXPECT_LT(slowest, 10.0) << what;
  std::cout << what << ": " << inputs << " inputs, " << accepted << " accepted, slowest " << slowest * 1e3
            << " ms\n";
  // Some mutated files must still be accepted, or the fuzzing only ever tests the first check.
  EXPECT_GT(accepted, count / 100) << what;
}

TEST(FuzzPsse, RawReaderAcceptsOrThrowsInputErrorOnMutatedFiles) {
  std::vector<std::string> seeds;
  for (const char* f : {"ieee14.raw", "kundur.raw", "wscc9.raw"})
    seeds.push_back(read_text(nadir::test::psse_case(f)));
  run_all(
      "psse raw", nadir::test::fuzz_inputs(),
      [&](std::mt19937_64& rng, long i) {
        const std::string& base = seeds[static_cast<std::size_t>(i) % seeds.size()];
        return i % 50 == 0 ? base : mutate(rng, base, kRawTokens);
      },
      [](const std::string& text, long) {
        exercise(psse_to_case(parse_psse_raw(text, "<fuzz>.raw"), nullptr));
      },
      0x5EED0101);
}

TEST(FuzzPsse, DyrReaderAcceptsOrThrowsInputErrorOnMutatedFiles) {
  const PsseRaw ieee14 = parse_psse_raw(read_text(nadir::test::psse_case("ieee14.raw")), "ieee14.raw");
  const PsseRaw kundur = parse_psse_raw(read_text(nadir::test::psse_case("kundur.raw")), "kundur.raw");
  const std::string d14 = read_text(nadir::test::psse_case("ieee14.dyr"));
  const std::string dk = read_text(nadir::test::psse_case("kundur_full.dyr"));
  run_all(
      "psse dyr", nadir::test::fuzz_inputs(),
      [&](std::mt19937_64& rng, long i) {
        const std::string& base = i % 2 == 0 ? d14 : dk;
        return i % 50 < 2 ? base : mutate(rng, base, kDyrTokens);
      },
      [&](const std::string& text, long i) {
        const PsseDyr d = parse_psse_dyr(text, "<fuzz>.dyr");
        exercise(psse_to_case(i % 2 == 0 ? ieee14 : kundur, &d));  // each DYR with its RAW file
      },
      0x5EED0102);
}

}  // namespace
}  // namespace nadir::sim
