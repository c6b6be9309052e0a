// The report library: what the text and JSON say is what the engine's Summary holds, and the JSON
// keeps the shapes documented in the README (non-finite numbers as strings, sorted keys for risk).
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "nadir/engine/bisect.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/engine/risk.hpp"
#include "nadir/report/bisect.hpp"
#include "nadir/report/bisect_shard.hpp"
#include "nadir/report/common.hpp"
#include "nadir/report/risk.hpp"

namespace {

using namespace nadir;

TEST(BisectShardFile, BreaksAndCountsSurviveTheRoundTrip) {
  report::BisectShardFile f;
  f.version = "test";
  f.config_hash = "0123456789abcdef";
  f.command = {"--case", "smib"};
  f.cwd = "/";
  engine::BisectShardResult& r = f.result;
  r.shard = engine::Shard{1, 3};
  r.Q = 10;
  r.checked = 3;  // 1, 4, 7
  r.mu_max = 100.0;
  r.grid_step = 100.0 / 134217728.0;
  r.keep = 2;
  r.smallest = {{0.1 + 0.2, 4}, {1.0 / 3.0, 7}};
  r.breaks = {{7, 0.25, 1.0 / 3.0 + 0.125}};
  r.refinements = 2;
  r.refinement_levels = 5;
  r.simulations = 40;
  r.scenario_steps = 1234;
  const auto path = std::filesystem::temp_directory_path() / "nadir_report_test_shard.json";
  std::ofstream(path) << report::json_text(report::bisect_shard_json(f));
  const report::BisectShardFile g = report::read_bisect_shard(path.string());
  std::filesystem::remove(path);
  EXPECT_EQ(g.result.smallest, r.smallest);  // shortest round-trip numbers: the same doubles
  ASSERT_EQ(g.result.breaks.size(), 1u);
  EXPECT_EQ(g.result.breaks[0].scenario, 7);
  EXPECT_EQ(g.result.breaks[0].infeasible_mu, 0.25);
  EXPECT_EQ(g.result.breaks[0].feasible_mu, 1.0 / 3.0 + 0.125);
  EXPECT_EQ(g.result.refinement_levels, 5);
  EXPECT_EQ(g.result.refinements, 2);
}

TEST(ReportJsonNumbers, NonFiniteValuesBecomeStringsFiniteOnesStayNumbers) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(report::json_number(inf), "inf");
  EXPECT_EQ(report::json_number(-inf), "-inf");
  EXPECT_EQ(report::json_number(std::nan("")), "nan");
  EXPECT_TRUE(report::json_number(0.25).is_number_float());
  EXPECT_EQ(report::json_number(0.25).get<double>(), 0.25);
}

TEST(RiskReport, JsonHasTheSortedKeysOfAPlainJsonObject) {
  engine::RiskOptions o;
  o.Q = 1000;
  for (auto bound : {engine::BoundKind::kNonconvex, engine::BoundKind::kConvex, engine::BoundKind::kDiscard}) {
    o.bound = bound;
    o.discard = bound == engine::BoundKind::kDiscard ? 3 : 0;
    const engine::RiskSummary s = engine::evaluate_risk(o);
    for (const std::optional<double> target : {std::optional<double>(), std::optional<double>(0.01)}) {
      const report::Json j = report::risk_json(s, target);
      // nlohmann::json (not ordered) sorts its keys: the same object must print identically.
      const nlohmann::json sorted = nlohmann::json::parse(j.dump());
      EXPECT_EQ(j.dump(2), sorted.dump(2));
      EXPECT_EQ(j["eps"].get<double>(), s.eps);
      EXPECT_EQ(j.contains("target_eps"), target.has_value());
    }
  }
}

// A confidence is never printed as the certainty 1: where 1 − β rounds to 1 in the text's
// precision (β = 1e-300), the text says "1 − 1e-300"; an ordinary β keeps its usual digits.
TEST(RiskReport, AConfidenceThatRoundsToOneIsWrittenAsOneMinusBeta) {
  engine::RiskOptions o;
  o.Q = 1000;
  o.beta = 1e-300;
  const std::string tiny = report::risk_text(engine::evaluate_risk(o), std::nullopt);
  EXPECT_NE(tiny.find("With confidence 1 - beta = 1 - 1e-300,"), std::string::npos) << tiny;
  o.beta = 0.05;
  const std::string usual = report::risk_text(engine::evaluate_risk(o), std::nullopt);
  EXPECT_NE(usual.find("With confidence 1 - beta = 0.95,"), std::string::npos) << usual;
  EXPECT_EQ(report::confidence_text(1e-9, "1"), "1 − 1e-09");
  EXPECT_EQ(report::confidence_text(0.05, "0.95"), "0.95");
  EXPECT_EQ(report::confidence_text(1e-7, "1.0000", "-"), "1 - 1e-07");
}

// smib over 10 s with 5 scenarios: a bisection in milliseconds.
engine::Problem smib_problem() {
  engine::ProblemOptions o;
  o.case_name = "smib";
  o.horizon = 10.0;
  o.scenarios = 5;
  return engine::make_problem(o);
}

TEST(BisectReport, TextAndJsonStateTheSummarysNumbers) {
  const engine::Problem pb = smib_problem();
  const engine::BisectOptions bo;
  const engine::BisectSummary s = engine::bisect(pb, bo);
  ASSERT_EQ(s.status, engine::BisectStatus::kOk);
  const report::Json j = report::bisect_json(pb, bo, s);
  EXPECT_EQ(j["mu_star"].get<double>(), s.mu_star);  // JSON: shortest round trip, exact
  EXPECT_EQ(j["critical_scenario"].get<long>(), s.critical_scenario);
  EXPECT_EQ(j["risk"]["eps_nonconvex"].get<double>(), s.eps_nonconvex);
  EXPECT_EQ(j["Q"].get<long>(), 5);
  // Text: 7 significant digits, so within half a unit of the 7th digit of μ*.
  const std::string text = report::bisect_text(pb, bo, s);
  const auto at = text.find("μ*_Q = ");
  ASSERT_NE(at, std::string::npos) << text;
  const double printed = std::stod(text.substr(at + std::string("μ*_Q = ").size()));
  EXPECT_NEAR(printed, s.mu_star, 0.5e-6 * s.mu_star);
  EXPECT_NE(text.find("critical scenario: " + std::to_string(s.critical_scenario) + " (0-based)"), std::string::npos);
}

// Diverged or failed simulations count as violations; the report counts them in its text and the
// warning that μ* may be lowered by them is a warning (logged, so in the JSON `warnings`), not a
// line of the text. A run without them has no such warning.
TEST(BisectReport, SolverFailuresAreCountedInTheTextAndWarnedOnce) {
  const engine::Problem pb = smib_problem();
  const engine::BisectOptions bo;
  engine::BisectSummary s = engine::bisect(pb, bo);
  EXPECT_FALSE(report::solver_failure_warning(s));
  s.diverged = 2;
  s.solver_failures = 1;
  const auto w = report::solver_failure_warning(s);
  ASSERT_TRUE(w);
  EXPECT_NE(w->find("μ* may be lowered by 2 diverged simulation(s) and 1 failed CVODE run(s)"),
            std::string::npos) << *w;
  const std::string text = report::bisect_text(pb, bo, s);
  EXPECT_NE(text.find("solver: 2 simulation(s) diverged (NaN/Inf state) and 1 CVODE run(s) failed"),
            std::string::npos) << text;
  EXPECT_EQ(text.find("warning:"), std::string::npos) << text;
}

// Why the convex bound is withheld, in bisect()'s order: a break the refinement found is named
// even when the audit passed, and a bound withheld because the run was interrupted after a passed
// audit is never blamed on the audit (the text and the JSON give the same reason).
TEST(BisectReport, TheConvexBoundsReasonNamesWhatWithheldIt) {
  const engine::Problem pb = smib_problem();
  const engine::BisectOptions bo;
  engine::BisectSummary s = engine::bisect(pb, bo);
  ASSERT_TRUE(s.eps_convex);
  ASSERT_TRUE(s.audit.ran && s.audit.passed);
  EXPECT_EQ(report::convex_assumption(s).rfind("assumes the feasible sets are intervals", 0), 0u);

  s.eps_convex.reset();
  s.status = engine::BisectStatus::kInterrupted;  // e.g. stopped in the run at μ* after the audit
  EXPECT_EQ(report::convex_assumption(s), "withheld: the run was interrupted after the audit (no bound on trust)");
  EXPECT_NE(report::bisect_text(pb, bo, s).find("convex bound withheld: the run was interrupted after the audit"),
            std::string::npos);

  s.breaks.push_back(engine::RefinementBreak{});
  EXPECT_EQ(report::convex_assumption(s), "withheld: the refinement found a feasible set that is not an interval");
  EXPECT_EQ(report::bisect_json(pb, bo, s)["risk"]["convex_assumption"].get<std::string>(),
            report::convex_assumption(s));

  s.breaks.clear();
  s.audit.passed = false;
  EXPECT_EQ(report::convex_assumption(s, "μ"),
            "withheld: the audit found a break on the critical scenario (an infeasible μ below μ*), so the "
            "feasible sets are not all intervals");
}

// A stop during the critical scenario's metrics run, after every round completed: the text says
// the search finished (μ*_Q, not an upper bound over unchecked scenarios) and that the metrics
// are not known; the JSON's metrics is {"status": "interrupted"}.
TEST(BisectReport, AStopInTheMetricsRunKeepsTheAnswerAndSaysTheMetricsAreNotKnown) {
  const engine::Problem pb = smib_problem();
  const engine::BisectOptions bo;
  engine::BisectSummary s = engine::bisect(pb, bo);
  ASSERT_EQ(s.status, engine::BisectStatus::kOk);
  std::atomic<bool> stop{true};
  engine::describe_critical_scenario(pb, s, &stop);  // status kOk: the metrics run again, stopped
  ASSERT_TRUE(s.metrics_interrupted);
  const std::string text = report::bisect_text(pb, bo, s);
  EXPECT_NE(text.find("INTERRUPTED after the search: μ*_Q = "), std::string::npos) << text;
  EXPECT_NE(text.find("at μ*: not known (interrupted)"), std::string::npos) << text;
  EXPECT_EQ(text.find("an upper bound"), std::string::npos) << text;
  EXPECT_EQ(text.find("not Q = "), std::string::npos) << text;  // the risk is for all Q
  const report::Json j = report::bisect_json(pb, bo, s);
  EXPECT_EQ(j["status"].get<std::string>(), "interrupted");
  EXPECT_EQ(j["metrics"]["status"].get<std::string>(), "interrupted");
  EXPECT_EQ(j["mu_star"].get<double>(), s.mu_star);
}

}  // namespace
