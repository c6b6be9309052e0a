// Seeded random-input fuzzing of the spec parser (at least 10^5 inputs: no crash, hang
// or sanitizer report; build with -DNADIR_SANITIZE=address,undefined to check the latter).
// Every input must either parse or throw InputError — nothing else. What parses must print and
// re-parse to an equivalent spec, and compile/evaluate/monitor without any other failure.
#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <string>
#include <vector>

#include "nadir/stl/error.hpp"
#include "nadir/stl/evaluate.hpp"
#include "nadir/stl/monitor.hpp"
#include "nadir/stl/program.hpp"
#include "nadir/stl/spec.hpp"
#include "stl/stl_test_util.hpp"
#include "test_data.hpp"

namespace nadir::stl {
namespace {

const std::vector<std::string> kXYZ = {"x", "y", "z"};

const char* const kTokens[] = {
    "x", "y", "z", "f", "foo", "G", "F", "U", "always", "eventually", "until", "not", "and", "or",
    "implies", "true", "false", "abs", "param", "spec", ":=", "=", "==", "!=", "<", "<=", ">", ">=",
    "+", "-", "*", "/", "(", ")", "[", "]", ",", ";", "!", "&&", "||", "->", "=>", "&", "|", "0",
    "1", "2.5", "-3", "1e3", "1e999", ".5", "10s", "500ms", "2min", "3h", "dt", "\n", " ", "\t",
    "# comment\n", "// c\n", "@", "$", "\"", "\xC3\xA9", "\xFF", "s0", "s1", "c", "T", "0s", "1e-9s"};

std::string token_soup(std::mt19937_64& rng) {
  std::string s;
  const int n = std::uniform_int_distribution<int>(0, 40)(rng);
  std::uniform_int_distribution<std::size_t> pick(0, std::size(kTokens) - 1);
  for (int i = 0; i < n; ++i) {
    s += kTokens[pick(rng)];
    if (std::bernoulli_distribution(0.6)(rng)) s += ' ';
  }
  return s;
}

std::string mutate(std::mt19937_64& rng, std::string s) {
  const int edits = std::uniform_int_distribution<int>(0, 2)(rng);  // 0: a valid spec
  for (int e = 0; e < edits && !s.empty(); ++e) {
    const std::size_t at = std::uniform_int_distribution<std::size_t>(0, s.size() - 1)(rng);
    switch (std::uniform_int_distribution<int>(0, 3)(rng)) {
      case 0: s.erase(at, std::uniform_int_distribution<std::size_t>(1, 5)(rng)); break;
      case 1: s.insert(at, kTokens[std::uniform_int_distribution<std::size_t>(0, std::size(kTokens) - 1)(rng)]); break;
      case 2: s[at] = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng)); break;
      default: s.resize(at); break;
    }
  }
  return s;
}

std::string random_bytes(std::mt19937_64& rng) {
  std::string s(std::uniform_int_distribution<std::size_t>(0, 80)(rng), '\0');
  for (char& c : s) c = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
  return s;
}

struct Stats {
  long inputs = 0, parsed = 0, compiled = 0, evaluated = 0;
};

void exercise(const std::string& text, bool as_formula, std::mt19937_64& rng, Stats& st) {
  ++st.inputs;
  Spec spec;
  try {
    spec = as_formula ? parse_formula(text, {{"c", 0.5}}) : parse_spec(text, "<fuzz>", {});
  } catch (const InputError&) {
    return;  // rejected with a message: fine
  }
  ++st.parsed;
  const std::string printed = print(spec);
  Spec back;
  try {
    back = parse_spec(printed, "<printed>");
  } catch (const InputError& e) {
    FAIL() << "printed spec does not parse: " << e.what() << "\ninput:\n" << text << "\nprinted:\n" << printed;
  }
  ASSERT_TRUE(equivalent(spec, back)) << "input:\n" << text << "\nprinted:\n" << printed;
  CompileOptions o;
  o.dt = 0.5;
  o.end = EndMode::kTruncate;
  o.round_bounds = std::bernoulli_distribution(0.5)(rng);
  Program p;
  try {
    p = Program::compile(spec, kXYZ, o);
  } catch (const InputError&) {
    return;
  }
  ++st.compiled;
  if (p.horizon() > 500) return;
  const long n = std::uniform_int_distribution<long>(1, 30)(rng);
  const std::vector<double> x = testing::random_signal(rng, n, 3);
  const double off = evaluate(p, x, n).rho0;
  BatchMonitor mon(p, 1, 1);
  for (long k = 0; k < n; ++k) mon.push(&x[static_cast<std::size_t>(3 * k)], 1, 1);
  mon.finish(1);
  ASSERT_EQ(mon.lower(0), off) << text;
  ++st.evaluated;
}

TEST(FuzzParser, RandomInputsEitherParseOrThrowInputError) {
  std::mt19937_64 rng(0xC0FFEE);
  Stats st;
  const long count = nadir::test::fuzz_inputs();
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < count; ++i) {
    std::string text;
    switch (i % 5) {
      case 0:
      case 1: text = token_soup(rng); break;
      case 2:
      case 3: text = mutate(rng, testing::random_spec_text(rng, 1 + static_cast<int>(i % 4), i % 3 == 0)); break;
      default: text = random_bytes(rng); break;
    }
    exercise(text, i % 7 == 0, rng, st);
    if (HasFatalFailure()) return;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("fuzz: %ld inputs, %ld parsed, %ld compiled, %ld evaluated, %.1f s\n", st.inputs, st.parsed,
              st.compiled, st.evaluated, secs);
  EXPECT_EQ(st.inputs, count);
  // The mutations keep many inputs valid, so deep paths are reached: at 10^5 inputs about a fifth
  // parse; a tenth (and a twentieth evaluated) leaves room for any seed.
  EXPECT_GT(st.parsed, count / 10);
  EXPECT_GT(st.evaluated, count / 20);
}

TEST(FuzzParser, PathologicalInputsAreRefusedWithoutExhaustingTheStack) {
  for (const std::string& text :
       {std::string(100000, '('), std::string(100000, '-') + "x > 0", std::string(50000, '!') + "x > 0",
        [] {
          std::string s;
          for (int i = 0; i < 20000; ++i) s += "always[0,1] ";
          return s + "x > 0";
        }(),
        [] {
          std::string s = "x > 0";
          for (int i = 0; i < 5000; ++i) s += " and x > 0";
          return s;
        }()}) {
    try {
      const Spec s = parse_formula(text);
      // A long flat chain is legal when within the depth limit; it must still print.
      EXPECT_FALSE(print(s).empty());
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_TRUE(m.find("nested too deeply") != std::string::npos ||
                  m.find("a chain of more than 1000 binary operators") != std::string::npos)
          << m.substr(0, 300);
    }
  }
}

// Deep nesting: a random valid spec with a random sub-formula or expression
// wrapped in k levels of one construct (parentheses, not, always, unary minus) or chained k times
// (and, or, implies, +), k up to 2·10^4. Each input parses or throws InputError, and what parses
// prints to text that parses again (the printer never nests deeper than its source).
TEST(FuzzParser, DeeplyNestedInputsParseOrThrowInputErrorAndRoundTrip) {
  std::mt19937_64 rng(0xDEE9);
  Stats st;
  static const int kDepths[] = {1, 5, 50, 199, 200, 201, 999, 1000, 1001, 20000};
  for (int i = 0; i < 10000; ++i) {
    const int k = std::uniform_int_distribution<int>(0, 2)(rng) == 0
                      ? kDepths[std::uniform_int_distribution<std::size_t>(0, std::size(kDepths) - 1)(rng)]
                      : std::uniform_int_distribution<int>(1, 300)(rng);
    std::string inner = "x > 0";
    std::string text;
    switch (i % 8) {
      case 0: text = std::string(static_cast<std::size_t>(k), '(') + inner + std::string(static_cast<std::size_t>(k), ')'); break;
      case 1: for (int j = 0; j < k; ++j) text += "not "; text += inner; break;
      case 2: for (int j = 0; j < k; ++j) text += "always[0,1] "; text += inner; break;
      case 3: text = "x > " + std::string(static_cast<std::size_t>(k), '-') + "y"; break;
      case 4: text = inner; for (int j = 0; j < k; ++j) text += " and y < 1"; break;
      case 5: text = inner; for (int j = 0; j < k; ++j) text += " or y < 1"; break;
      case 6: text = inner; for (int j = 0; j < k; ++j) text += " implies y < 1"; break;
      default: text = "x > 1"; for (int j = 0; j < k; ++j) text += " + 1"; break;
    }
    // Half of them as a named sub-formula of a spec file.
    if (i % 2 == 1) text = "param c = 0.5\nd := " + text + "\nspec := d and x < c\n";
    exercise(text, i % 2 == 0, rng, st);
    if (HasFatalFailure()) return;
  }
  EXPECT_EQ(st.inputs, 10000);
  EXPECT_GT(st.parsed, 1000);
}

}  // namespace
}  // namespace nadir::stl
