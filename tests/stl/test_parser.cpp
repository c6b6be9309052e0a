// The spec language: what parses to what, the printer round trip, and every class of bad input
// reported with its line, column and a caret under the offending token.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "nadir/stl/error.hpp"
#include "nadir/stl/evaluate.hpp"
#include "nadir/stl/program.hpp"
#include "nadir/stl/spec.hpp"
#include "stl/stl_test_util.hpp"

namespace nadir::stl {
namespace {

const std::vector<std::string> kXYZ = {"x", "y", "z"};

// The message of the InputError thrown by f (fails the test when nothing is thrown).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

// Checks "name:line:col: ..." and that the caret line puts '^' under column `col`.
void expect_located(const std::string& msg, const std::string& where, int col,
                    const std::string& words) {
  EXPECT_NE(msg.find(where), std::string::npos) << msg;
  EXPECT_NE(msg.find(words), std::string::npos) << msg;
  const auto caret = msg.rfind('\n');
  ASSERT_NE(caret, std::string::npos) << msg;
  const std::string last = msg.substr(caret + 1);
  // Two spaces of indent, then col−1 spaces, then the caret.
  EXPECT_EQ(last.find('^'), static_cast<std::size_t>(col - 1 + 2)) << msg;
}

double rho0(const std::string& formula, const std::vector<double>& x, long n,
            const std::vector<std::string>& names = {"x"}, double dt = 1.0) {
  CompileOptions o;
  o.dt = dt;
  o.end = EndMode::kTruncate;
  return evaluate(Program::compile(parse_formula(formula), names, o), x, n).rho0;
}

// ---------------- what parses ----------------

TEST(Parser, PredicatesOnAffineExpressionsGiveTheSignedDistance) {
  const std::vector<double> x = {0.75, 2.0};  // x = 0.75, y = 2 (one sample)
  const std::vector<std::string> xy = {"x", "y"};
  EXPECT_EQ(rho0("y >= 0.5", x, 1, xy), 1.5);
  EXPECT_EQ(rho0("y > 0.5", x, 1, xy), 1.5);            // strict: same robustness
  EXPECT_EQ(rho0("(2.0 * y) - x < -0.25", x, 1, xy), -0.25 - (4.0 - 0.75));
  EXPECT_EQ(rho0("y <= x + 1", x, 1, xy), 1.75 - 2.0);
  EXPECT_EQ(rho0("x / 2 >= y - 2", x, 1, xy), 0.375);
  EXPECT_EQ(rho0("-x <= 1", x, 1, xy), 1.75);
  EXPECT_EQ(rho0("-(x - y) >= 0", x, 1, xy), 1.25);
}

TEST(Parser, AbsIsSugarForTwoPredicates) {
  // abs(e) <= c is min(c − e, c + e); abs(e) >= c is max(e − c, −e − c).
  EXPECT_EQ(rho0("abs(x) <= 1", {0.25}, 1), 0.75);
  EXPECT_EQ(rho0("abs(x) <= 1", {-1.5}, 1), -0.5);
  EXPECT_EQ(rho0("1 >= abs(x)", {-1.5}, 1), -0.5);
  EXPECT_EQ(rho0("abs(x - 1) >= 0.5", {0.75}, 1), -0.25);
  EXPECT_EQ(rho0("abs(x) > 0.5", {-2.0}, 1), 1.5);
}

TEST(Parser, ChainedComparisonIsAConjunction) {
  EXPECT_EQ(rho0("49.5 <= x <= 50.25", {50.0}, 1), 0.25);
  const Spec s = parse_formula("49.5 <= x <= 50.25");
  EXPECT_TRUE(std::holds_alternative<FAnd>(s.formulas[s.root].node));
}

TEST(Parser, BooleanConnectivesAndConstants) {
  const std::vector<double> x = {1.0};
  EXPECT_EQ(rho0("true", x, 1), testing::kInf);
  EXPECT_EQ(rho0("false", x, 1), -testing::kInf);
  EXPECT_EQ(rho0("not x >= 0.5", x, 1), -0.5);
  EXPECT_EQ(rho0("x >= 0.5 and x <= 3", x, 1), 0.5);
  EXPECT_EQ(rho0("x >= 0.5 or x >= 3", x, 1), 0.5);
  EXPECT_EQ(rho0("x >= 3 implies x >= 0.5", x, 1), 2.0);  // max(−(x−3), x−0.5)
  EXPECT_EQ(rho0("!(x >= 3) && x >= 0.5 || false", x, 1), 0.5);
  EXPECT_EQ(rho0("x >= 3 -> x <= 0", x, 1), 2.0);
}

TEST(Parser, PrecedenceNotBindsTighterThanAndWhichBindsTighterThanOrThenImplies) {
  // a or b and c = a or (b and c); not a and b = (not a) and b; a implies b implies c right-assoc.
  const Spec s = parse_formula("x > 0 or x > 1 and x > 2");
  EXPECT_TRUE(std::holds_alternative<FOr>(s.formulas[s.root].node));
  const Spec t = parse_formula("not x > 0 and x > 1");
  EXPECT_TRUE(std::holds_alternative<FAnd>(t.formulas[t.root].node));
  const Spec u = parse_formula("x > 0 implies x > 1 implies x > 2");
  const auto& imp = std::get<FImplies>(u.formulas[u.root].node);
  EXPECT_TRUE(std::holds_alternative<FImplies>(u.formulas[imp.rhs].node));
  // A unary temporal operator takes the next operand only: (G x>0) and y>0.
  const Spec v = parse_formula("always[0,2] x > 0 and x > 1");
  EXPECT_TRUE(std::holds_alternative<FAnd>(v.formulas[v.root].node));
  // until binds tighter than and.
  const Spec w = parse_formula("x > 0 and x > 1 until[0,2] x > 2");
  const auto& a = std::get<FAnd>(w.formulas[w.root].node);
  EXPECT_TRUE(std::holds_alternative<FUntil>(w.formulas[a.rhs].node));
}

TEST(Parser, TemporalOperatorsAndAliases) {
  const std::vector<double> x = {3.0, 1.0, 2.0, 0.0};
  EXPECT_EQ(rho0("always[0,2] x >= 0", x, 4), 1.0);
  EXPECT_EQ(rho0("G[1,3] x >= 0", x, 4), 0.0);
  EXPECT_EQ(rho0("eventually[1,2] x >= 0", x, 4), 2.0);
  EXPECT_EQ(rho0("F[0,0] x >= 0", x, 4), 3.0);
  // until: max over i in [a,b] of min(ψ(i), min φ over [0,i)).
  // φ = x >= 0.5: 2.5, 0.5, 1.5, −0.5; ψ = x >= 1.5: 1.5, −0.5, 0.5, −1.5
  // i=1: min(−0.5, 2.5) = −0.5; i=2: min(0.5, 2.5, 0.5) = 0.5 → 0.5
  EXPECT_EQ(rho0("x >= 0.5 until[1,2] x >= 1.5", x, 4), 0.5);
  EXPECT_EQ(rho0("x >= 0.5 U[1,2] x >= 1.5", x, 4), 0.5);
  // G, F and U are operators only before '['; otherwise plain names.
  EXPECT_EQ(rho0("G >= 1", {2.0}, 1, {"G"}), 1.0);
}

TEST(Parser, BoundsWithUnitsConvertWithDt) {
  const std::vector<double> x = {5, 4, 3, 2, 1, 0};  // dt = 0.5 s
  EXPECT_EQ(rho0("always[0s, 1s] x >= 0", x, 6, {"x"}, 0.5), 3.0);       // samples 0..2
  EXPECT_EQ(rho0("always[500ms, 1500ms] x >= 0", x, 6, {"x"}, 0.5), 2.0);  // samples 1..3
  EXPECT_EQ(rho0("always[0, 0.05min] x >= 0", x, 6, {"x"}, 0.5), 0.0);   // 3 s: samples 0..6 (clipped)
}

TEST(Parser, SpecFilesWithCommentsParamsAndNamedSubformulas) {
  const std::string text = R"(
# a comment
param lo = 1       // another comment
param T  = 2s;
low  := always[0, T] (x >= lo)
high := eventually[0,1] x >= 3
spec := low and high
)";
  const Spec s = parse_spec(text, "test.stl");
  ASSERT_EQ(s.named.size(), 2u);
  EXPECT_EQ(s.named[0].name, "low");
  EXPECT_EQ(s.named[1].name, "high");
  ASSERT_EQ(s.params.size(), 2u);
  EXPECT_EQ(s.params[1].unit, TimeUnit::kSeconds);
  CompileOptions o;
  o.dt = 1.0;
  const Program p = Program::compile(s, std::vector<std::string>{"x"}, o);
  EXPECT_EQ(p.horizon(), 2);
  EXPECT_EQ(p.subformula_names(), (std::vector<std::string>{"low", "high"}));
  const std::vector<double> x = {2.0, 3.5, 1.5};
  const auto r = evaluate(p, x, 3);
  EXPECT_EQ(r.subformula_rho0[0], 0.5);  // min(x) − 1
  EXPECT_EQ(r.subformula_rho0[1], 0.5);  // max(x[0..1]) − 3
  EXPECT_EQ(r.rho0, 0.5);
}

TEST(Parser, ParameterOverridesReplaceValuesAndDurationsTakeSeconds) {
  const std::string text = "param lo = 1\nparam T = 2s\nspec := always[0, T] (x >= lo)\n";
  const Spec s = parse_spec(text, "t", {{"lo", 0.25}, {"T", 1.0}});
  EXPECT_EQ(s.find_param("lo")->value, 0.25);
  EXPECT_TRUE(s.find_param("lo")->overridden);
  EXPECT_EQ(s.find_param("T")->unit, TimeUnit::kSeconds);
  CompileOptions o;
  const Program p = Program::compile(s, std::vector<std::string>{"x"}, o);
  EXPECT_EQ(p.horizon(), 1);
  // For a bare formula the overrides are its parameters.
  const Spec f = parse_formula("x >= c", {{"c", 0.5}});
  EXPECT_EQ(evaluate(Program::compile(f, std::vector<std::string>{"x"}, o), std::vector<double>{1.0}, 1).rho0, 0.5);
}

TEST(Parser, BuiltInDtIsTheSamplePeriod) {
  EXPECT_EQ(rho0("x * dt <= 1", {1.0}, 1, {"x"}, 0.25), 0.75);
}

TEST(Parser, PastReadsTheValueWSamplesEarlierAndSampleZeroBeforeTheStart) {
  const std::vector<double> x = {5, 4, 3, 2, 1, 0};  // dt = 0.5 s
  // past(x, 2)(k) = x(max(k − 2, 0)): 5 5 5 4 3 2.
  EXPECT_EQ(rho0("always[0,5] past(x, 2) <= 5", x, 6, {"x"}, 0.5), 0.0);
  EXPECT_EQ(rho0("eventually[3,3] past(x, 1s) >= 0", x, 6, {"x"}, 0.5), 4.0);  // 1 s = 2 samples
  EXPECT_EQ(rho0("eventually[1,1] past(x, 2) >= 0", x, 6, {"x"}, 0.5), 5.0);   // clamped: x(0)
  EXPECT_EQ(rho0("past(x, 0) >= 0", x, 6, {"x"}, 0.5), 5.0);                    // W = 0: x itself
  EXPECT_EQ(rho0("eventually[5,5] past(past(x, 1), 2) >= 0", x, 6, {"x"}, 0.5), 3.0);  // x(5 − 3)
  // A parameter is the same at every time: past of a constant is the constant.
  EXPECT_EQ(rho0("past(x + 1, 2) >= 0", x, 6, {"x"}, 0.5), 6.0);
}

TEST(Parser, RocofWindowIsTheAverageRateOverTheLastW) {
  // f falls 0.25 Hz per 0.25 s sample: −1 Hz/s. Over 0.5 s (2 samples), from sample 2 on −1 Hz/s;
  // at sample 1 the window reaches back to f(0): (49.75 − 50)/0.5 = −0.5 Hz/s.
  const std::vector<double> f = {50, 49.75, 49.5, 49.25, 49};
  const std::vector<std::string> names = {"f"};
  EXPECT_EQ(rho0("eventually[2,2] rocof_window(f, 500ms) >= -5", f, 5, names, 0.25), -1 + 5);
  EXPECT_EQ(rho0("eventually[1,1] rocof_window(f, 500ms) >= -5", f, 5, names, 0.25), -0.5 + 5);
  EXPECT_EQ(rho0("rocof_window(f, 500ms) >= -5", f, 5, names, 0.25), 5.0);  // 0 at sample 0
  // The default window is 500 ms.
  EXPECT_TRUE(equivalent(parse_formula("rocof_window(f) <= 1"), parse_formula("rocof_window(f, 500ms) <= 1")));
  // In samples, and as a parameter.
  EXPECT_EQ(rho0("eventually[4,4] abs(rocof_window(f, 4)) <= 2", f, 5, names, 0.25), 1.0);
  CompileOptions o;
  o.dt = 0.25;
  o.end = EndMode::kTruncate;
  const Spec w = parse_formula("eventually[4,4] abs(rocof_window(f, W)) <= 2", {{"W", 4.0}});
  EXPECT_EQ(evaluate(Program::compile(w, names, o), f, 5).rho0, 1.0);
}

TEST(Parser, PastAndRocofWindowAreOrdinaryNamesWithoutParentheses) {
  const std::vector<double> x = {1.0, 2.0};  // one sample of signals `past`, `rocof_window`
  EXPECT_EQ(rho0("past + rocof_window >= 0", x, 1, {"past", "rocof_window"}), 3.0);
}

// ---------------- printer ----------------

TEST(Printer, RoundTripOfEveryConstruct) {
  const std::string text = R"(
param a = -0.25
param T = 500ms
param M = 2min
p := abs(x - 1) <= a + 2 and 1 >= abs(y)
q := (x > 0 until[1, T] y < 0) or not (G[0,0] true) implies F[0s, M] false
r := abs(rocof_window(x, T)) <= 1 and past(y - z, 3) > rocof_window(2 * z) + past(x, M)
spec := p and q and r and -(x) * 2 / 4 + -3 >= -(y - z) and 49.5 <= x <= 50.2
)";
  const Spec s = parse_spec(text, "t");
  const std::string printed = print(s);
  const Spec back = parse_spec(printed, "printed");
  EXPECT_TRUE(equivalent(s, back)) << printed;
  EXPECT_EQ(print(back), printed);
}

TEST(Printer, RoundTripOfRandomSpecsAndPresets) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 2000; ++i) {
    const Spec s = parse_spec(testing::random_spec_text(rng, 1 + i % 4, i % 2 == 0), "r");
    const Spec back = parse_spec(print(s), "printed");
    ASSERT_TRUE(equivalent(s, back)) << print(s);
  }
  for (const auto& name : preset_names()) {
    const Spec s = load_spec(name);
    EXPECT_TRUE(equivalent(s, parse_spec(print(s), "printed"))) << name;
  }
}

TEST(Printer, EquivalentDetectsADifference) {
  EXPECT_FALSE(equivalent(parse_formula("x >= 1"), parse_formula("x > 1")));
  EXPECT_FALSE(equivalent(parse_formula("always[0,2] x >= 1"), parse_formula("always[0,3] x >= 1")));
  EXPECT_FALSE(equivalent(parse_formula("always[0s,2s] x >= 1"), parse_formula("always[0,2] x >= 1")));
  EXPECT_TRUE(equivalent(parse_formula("always[0,2]   x>=1"), parse_formula("(always[0, 2] (x >= 1))")));
  EXPECT_FALSE(equivalent(parse_formula("past(x, 2) >= 1"), parse_formula("past(x, 3) >= 1")));
  EXPECT_FALSE(equivalent(parse_formula("past(x, 2) >= 1"), parse_formula("rocof_window(x, 2) >= 1")));
  EXPECT_FALSE(equivalent(parse_formula("past(x, 1s) >= 1"), parse_formula("past(x, 1) >= 1")));
}

// ---------------- bad input: each a clear error naming the place ----------------

TEST(ParseErrors, UnknownSignalOrParameterNamesTheNameWithACaret) {
  const Spec s = parse_spec("param lo = 1\nspec := always[0,2] (freq >= lo)\n", "u.stl");
  const std::string m = error_of([&] { Program::compile(s, kXYZ, CompileOptions{}); });
  expect_located(m, "u.stl:2:22:", 22, "unknown signal or parameter 'freq'");
  EXPECT_NE(m.find("signals: x, y, z"), std::string::npos) << m;
  const Spec tx = parse_spec("spec := always[0, Tx] x > 0", "b.stl");
  const std::string m2 = error_of([&] { Program::compile(tx, kXYZ, CompileOptions{}); });
  expect_located(m2, "b.stl:1:19:", 19, "unknown parameter 'Tx'");
  const std::string m3 = error_of([] { parse_spec("spec := x > 0", "o.stl", {{"F_nadr", 49.0}}); });
  EXPECT_NE(m3.find("no parameter named 'F_nadr'"), std::string::npos) << m3;
}

TEST(ParseErrors, UnbalancedParentheses) {
  expect_located(error_of([] { parse_formula("always[0,5] (x > 0 and y < 2"); }), "<formula>:1:29:", 29,
                 "unbalanced parentheses");
  expect_located(error_of([] { parse_formula("(x > 0))"); }), "<formula>:1:8:", 8, "unbalanced parentheses");
  expect_located(error_of([] { parse_spec("spec := (x > 0\n  and y > 1", "p.stl"); }), "p.stl:2:12:", 12,
                 "expected ')'");
}

TEST(ParseErrors, EmptyWindowNegativeAndNonIntegerBounds) {
  expect_located(error_of([] { parse_formula("x > 0 and always[5,2] x > 1"); }), "<formula>:1:17:", 17,
                 "lower bound exceeds the upper bound");
  expect_located(error_of([] { parse_formula("always[-1,2] x > 1"); }), "<formula>:1:8:", 8, "negative");
  expect_located(error_of([] { parse_formula("eventually[0,2.5] x > 1"); }), "<formula>:1:14:", 14,
                 "not a whole number of samples");
  // A duration that is not a whole number of samples at this dt, and an empty window once
  // converted: errors at compile time, still with a caret.
  CompileOptions o;
  o.dt = 0.1;
  const Spec s = parse_formula("always[0s, 0.25s] x > 1");
  expect_located(error_of([&] { Program::compile(s, kXYZ, o); }), "<formula>:1:12:", 12, "2.5 samples");
  o.round_bounds = true;
  EXPECT_EQ(Program::compile(s, kXYZ, o).horizon(), 2);  // floor(2.5) per docs/method.md §5
  const Spec e = parse_formula("always[0.21s, 0.29s] x > 1");
  EXPECT_NE(error_of([&] { Program::compile(e, kXYZ, o); }).find("the lower bound exceeds"), std::string::npos);
  const Spec mixed = parse_formula("always[5, 0.2s] x > 1");
  EXPECT_NE(error_of([&] { Program::compile(mixed, kXYZ, o); }).find("samples [5, 2]"), std::string::npos);
}

TEST(ParseErrors, WindowedFunctionsNeedAWindowAnExpressionAndWholeSamples) {
  expect_located(error_of([] { parse_formula("past(x) <= 1"); }), "<formula>:1:7", 7,
                 "past(e, W) needs its window W");
  expect_located(error_of([] { parse_formula("rocof_window(x, 0) <= 1"); }), "<formula>:1:17", 17,
                 "longer than zero");
  expect_located(error_of([] { parse_formula("rocof_window(abs(x)) <= 1"); }), "<formula>:1:14", 14,
                 "abs(…) must be a whole side");
  expect_located(error_of([] { parse_formula("past(x, -1) <= 1"); }), "<formula>:1:9", 9, "negative");
  expect_located(error_of([] { parse_formula("past(x, 2 <= 1"); }), "<formula>:1:11", 11, "expected ')'");
  // 0.3 s at dt = 0.25 s is not a whole number of samples; with rounding it is 1 sample.
  CompileOptions o;
  o.dt = 0.25;
  const std::vector<std::string> names = {"x"};
  const std::string msg =
      error_of([&] { Program::compile(parse_formula("rocof_window(x, 300ms) <= 1"), names, o); });
  EXPECT_NE(msg.find("not a whole number of samples"), std::string::npos) << msg;
  o.round_bounds = true;
  EXPECT_NE(Program::compile(parse_formula("rocof_window(x, 300ms) <= 1"), names, o).describe().find("x[-1]"),
            std::string::npos);
  // A window of 1 ms at dt = 0.25 s rounds to 0 samples: no rate over no time.
  const std::string zero =
      error_of([&] { Program::compile(parse_formula("rocof_window(x, 1ms) <= 1"), names, o); });
  EXPECT_NE(zero.find("at least one sample"), std::string::npos) << zero;
}

TEST(ParseErrors, MissingSpecLine) {
  const std::string m = error_of([] { parse_spec("param a = 1\nlow := x > a\n", "m.stl"); });
  EXPECT_NE(m.find("m.stl:3:1:"), std::string::npos) << m;
  EXPECT_NE(m.find("missing `spec :="), std::string::npos) << m;
}

TEST(ParseErrors, OtherMistakesAreLocated) {
  expect_located(error_of([] { parse_formula("x == 1"); }), "<formula>:1:3:", 3, "'==' is not a predicate");
  expect_located(error_of([] { parse_formula("always x > 1"); }), "<formula>:1:8:", 8, "needs a bounded window");
  expect_located(error_of([] { parse_formula("always[0 2] x > 1"); }), "<formula>:1:10:", 10, "expected ','");
  expect_located(error_of([] { parse_formula("x > 1 and"); }), "<formula>:1:10:", 10, "unexpected end");
  expect_located(error_of([] { parse_formula("x and y > 1"); }), "<formula>:1:1:", 1, "'x' is not a formula");
  expect_located(error_of([] { parse_formula("x + (y > 1) > 0"); }), "<formula>:1:5:", 5,
                 "a formula cannot be used as a number");
  expect_located(error_of([] { parse_formula("abs(x) + 1 <= 2"); }), "<formula>:1:1:", 1,
                 "must be a whole side of a comparison");
  expect_located(error_of([] { parse_formula("x > 10s"); }), "<formula>:1:5:", 5, "duration");
  expect_located(error_of([] { parse_formula("x > 10q"); }), "<formula>:1:7:", 7, "unknown unit 'q'");
  expect_located(error_of([] { parse_formula("x @ 1"); }), "<formula>:1:3:", 3, "unexpected character '@'");
  expect_located(error_of([] { parse_formula("(x>0) U[0,1] (x>0) U[0,1] (x>0)"); }), "<formula>:1:20:", 20,
                 "chained `until`");
  expect_located(error_of([] { parse_spec("a := x > 0\na := x > 1\nspec := a", "d.stl"); }), "d.stl:2:1:", 1,
                 "already a named sub-formula");
  expect_located(error_of([] { parse_spec("param dt = 1\nspec := x > 0", "r.stl"); }), "r.stl:1:7:", 7, "reserved");
  expect_located(error_of([] { parse_spec("spec := x > 0\nspec := x > 1", "s.stl"); }), "s.stl:2:1:", 1,
                 "a second `spec :=`");
  const Spec prod = parse_formula("x * y > 1");
  expect_located(error_of([&] { Program::compile(prod, kXYZ, CompileOptions{}); }), "<formula>:1:1:", 1, "not affine");
  const Spec both = parse_formula("x > 1", {{"x", 1.0}});
  EXPECT_NE(error_of([&] { Program::compile(both, kXYZ, CompileOptions{}); }).find("both a signal and a parameter"),
            std::string::npos);
}

TEST(ParseErrors, OptionsAndModesAreValidated) {
  CompileOptions o;
  o.dt = 0;
  EXPECT_NE(error_of([&] { o.validate(); }).find("CompileOptions.dt = 0"), std::string::npos);
  o.dt = -1;
  EXPECT_THROW(Program::compile(parse_formula("x > 0"), kXYZ, o), InputError);
  EXPECT_EQ(end_mode_from_string("truncate"), EndMode::kTruncate);
  EXPECT_EQ(to_string(end_mode_from_string("strict")), "strict");
  EXPECT_NE(error_of([] { end_mode_from_string("clip"); }).find("'clip'"), std::string::npos);
  EXPECT_THROW(load_spec("no-such-preset-or-file"), InputError);
  const std::vector<std::string> dup = {"x", "x"};
  EXPECT_THROW(Program::compile(parse_formula("x > 0"), dup, CompileOptions{}), InputError);
}

TEST(ParseErrors, NanInASignalNamesSignalAndSample) {
  const Program p = Program::compile(parse_formula("x > 0 and y > 0"), std::vector<std::string>{"x", "y"},
                                     CompileOptions{});
  const std::vector<double> v = {1, 2, 3, std::nan("")};
  const std::string m = error_of([&] { evaluate(p, v, 2); });
  EXPECT_NE(m.find("signal 'y' is NaN at sample 1"), std::string::npos) << m;
}

TEST(ParseErrors, ShortSignalIsAnErrorUnlessTruncating) {
  const Program strict = Program::compile(parse_formula("always[0,5] x > 0"), std::vector<std::string>{"x"},
                                          CompileOptions{});
  const std::vector<double> v = {1, 2, 3};
  EXPECT_NE(error_of([&] { evaluate(strict, v, 3); }).find("needs 6"), std::string::npos);
  CompileOptions t;
  t.end = EndMode::kTruncate;
  const Program trunc = Program::compile(parse_formula("always[0,5] x > 0"), std::vector<std::string>{"x"}, t);
  EXPECT_EQ(evaluate(trunc, v, 3).rho0, 1.0);
  EXPECT_EQ(trunc.clipped_operators(3), (std::vector<std::string>{"spec: always[0, 5]"}));
  EXPECT_TRUE(trunc.clipped_operators(6).empty());
}

// Every chain of a binary operator, however long, is parsed in a loop (no stack
// per operator) and is either accepted or refused — never a crash — with a message that says a
// chain was too long (not "nested too deeply": a flat sum is not nested).
TEST(ParseLimits, LongChainsOfEveryBinaryOperatorParseOrAreRefusedWithoutCrashing) {
  for (const char* op : {" and ", " or ", " implies ", " -> ", " => ", " && ", " || "}) {
    for (const int n : {10, 999, 1001, 20000}) {
      std::string text = "x > 0";
      for (int i = 1; i < n; ++i) text += op + std::string("x > 0");
      SCOPED_TRACE(std::string(op) + " x " + std::to_string(n));
      if (n <= 999) {
        const Spec s = parse_formula(text);
        EXPECT_TRUE(equivalent(s, parse_spec(print(s), "printed"))) << "a chain prints flat and re-parses";
      } else {
        const std::string m = error_of([&] { parse_formula(text); });
        EXPECT_NE(m.find("a chain of more than 1000 binary operators"), std::string::npos) << m.substr(0, 300);
        EXPECT_EQ(m.find("nested"), std::string::npos) << m.substr(0, 300);
      }
    }
  }
  for (const char* op : {" + ", " - ", " * ", " / "}) {
    std::string text = "x >= 1";
    for (int i = 1; i < 100000; ++i) text += op + std::string("1");  // a flat sum of 10⁵ terms
    const std::string m = error_of([&] { parse_formula(text); });
    EXPECT_NE(m.find("a chain of more than 1000 binary operators"), std::string::npos) << op << m.substr(0, 300);
    EXPECT_EQ(m.find("nested"), std::string::npos) << op << m.substr(0, 300);
  }
  // A chain mixing + and − is one chain too; a real nesting of sums is still "nested".
  std::string mixed = "x >= 1";
  for (int i = 1; i < 3000; ++i) mixed += i % 2 ? " + 1" : " - 1";
  EXPECT_NE(error_of([&] { parse_formula(mixed); }).find("a chain of more than 1000"), std::string::npos);
  std::string nested = "1";
  for (int i = 0; i < 600; ++i) nested = "2 * (1 + " + nested + ")";
  EXPECT_NE(error_of([&] { parse_formula("x >= " + nested); }).find("nested too deeply"), std::string::npos);
}

TEST(ParseLimits, DeepNestingOfEveryKindIsRefusedWithACaret) {
  const std::string deep = std::string(20000, '(') + "x > 0" + std::string(20000, ')');
  for (const std::string& text :
       {deep, std::string(20000, '-') + "x > 0", [] {
          std::string s;
          for (int i = 0; i < 20000; ++i) s += "not ";
          return s + "x > 0";
        }(),
        [] {
          std::string s;
          for (int i = 0; i < 20000; ++i) s += "eventually[0, 1] ";
          return s + "x > 0";
        }(),
        [] {
          std::string s = "x >= ";
          for (int i = 0; i < 20000; ++i) s += "abs(";
          return s + "1" + std::string(20000, ')');
        }()}) {
    const std::string m = error_of([&] { parse_formula(text); });
    EXPECT_NE(m.find("nested too deeply"), std::string::npos) << m.substr(0, 300);
  }
}

TEST(ParseLimits, AnErrorOnAVeryLongLineShowsAWindowAroundTheCaret) {
  std::string text = "x > 0";
  for (int i = 0; i < 5000; ++i) text += " and x > 0";
  text += " and x @ 1";
  const std::string m = error_of([&] { parse_formula(text); });
  EXPECT_LT(m.size(), 400u) << "the message quotes a window of the line, not 50 kB of it";
  EXPECT_NE(m.find("unexpected character '@'"), std::string::npos) << m;
  // The quoted window starts with "..." (cut on the left) and the caret sits under the '@'.
  const std::size_t l1 = m.find('\n'), l2 = m.find('\n', l1 + 1);
  ASSERT_NE(l2, std::string::npos) << m;
  const std::string shown = m.substr(l1 + 1, l2 - l1 - 1), caret = m.substr(l2 + 1);
  EXPECT_EQ(shown.substr(0, 5), "  ...") << m;
  ASSERT_EQ(caret.find('^'), shown.find('@')) << m;
}

TEST(ParseLimits, TenToTheFiveNamedSubFormulasParseAndLookUpByName) {
  // 2 MB of named sub-formulas, each referring to the one before: name look-ups are hashed, so
  // this parses in linear time (bench_stl BM_ParseNamed measures it); a duplicate at the end is
  // still found.
  std::string text;
  constexpr int kN = 100000;
  for (int i = 0; i < kN; ++i)
    text += "s" + std::to_string(i) + " := " + (i % 250 == 0 ? std::string("x >= 0.5") : "s" + std::to_string(i - 1)) +
            " and y <= 2\n";
  Spec s = parse_spec(text + "spec := s99999\n", "many.stl");
  EXPECT_EQ(s.named.size(), static_cast<std::size_t>(kN));
  EXPECT_GT(text.size(), 2'000'000u);
  const std::string m = error_of([&] { parse_spec(text + "s123 := x > 1\nspec := s1\n", "dup.stl"); });
  EXPECT_NE(m.find("dup.stl:100001:1: 's123' is already a named sub-formula"), std::string::npos) << m;
}

}  // namespace
}  // namespace nadir::stl
