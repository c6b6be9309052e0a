// Numerical edge cases of the main job, each with its documented outcome (README,
// "The main job and what its output means"; docs/model.md, "Euler stability"):
//   * μ_max reached without any falsification: status not_binding, s* = 0, μ* reported as ≥ μ_max;
//   * all scenarios identical: the common threshold, critical scenario 0 (ties → smallest index),
//     s* = 1, a single refinement;
//   * a spec infeasible at μ = 0: status infeasible_at_zero with the failing sub-formula;
//   * a diverging (NaN/Inf) scenario: counted as a violation (status "diverged" once the run
//     reaches the NaN; early stopping usually settles the verdict first), the other scenarios of
//     the batch unaffected;
//   * Δt exactly at the Euler stability limit: refused (stable only strictly below the limit).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iomanip>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "nadir/engine/bisect.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/engine/risk.hpp"
#include "nadir/sim/error.hpp"
#include "nadir/sim/stability.hpp"

namespace nadir::engine {
namespace {

namespace fs = std::filesystem;

ProblemOptions smib(double horizon, long Q) {
  ProblemOptions o;
  o.case_name = "smib";
  o.horizon = horizon;
  o.scenarios = Q;
  o.seed = 5;
  return o;
}

// ---- μ_max reached without falsification ---------------------------------------------------

TEST(EdgeCases, NothingFalsifiedBelowMuMaxSaysMuStarAtLeastMuMax) {
  const auto r = nadir::testing::run_nadir(
      "bisect --case smib --horizon 100 --scenarios 20 --mu-max 0.001 --tol 1e-5 --json -");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "not_binding");
  EXPECT_EQ(j["mu_star"].get<double>(), 0.001);
  EXPECT_TRUE(j["mu_star_is_lower_bound"].get<bool>());
  EXPECT_EQ(j["support_size"], 0);
  EXPECT_TRUE(j["critical_scenario"].is_null());
  EXPECT_TRUE(j["binding"].is_null());
  EXPECT_DOUBLE_EQ(j["risk"]["eps_nonconvex"].get<double>(), eps_nonconvex(0, 20, 0.05));
  // The human summary states the bound the other way round from an answer: μ* ≥ μ_max.
  const auto t = nadir::testing::run_nadir("bisect --case smib --horizon 100 --scenarios 20 --mu-max 0.001 --tol 1e-5");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("μ*_Q ≥ μ_max = 0.001"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("Raise --mu-max"), std::string::npos) << t.out;
}

// ---- all scenarios identical ---------------------------------------------------------------

/// Every scenario is scenario 0 of `base`.
class Repeated : public sim::ScenarioSource {
 public:
  Repeated(const sim::ScenarioSource& base, long q) : base_(base), q_(q) {}
  long count() const override { return q_; }
  int channels() const override { return base_.channels(); }
  long steps() const override { return base_.steps(); }
  void fill(long i, long k0, long len, std::span<double> out) const override {
    if (i < 0 || i >= q_) throw std::out_of_range("Repeated::fill: scenario index");
    base_.fill(0, k0, len, out);
  }

 private:
  const sim::ScenarioSource& base_;
  long q_;
};

TEST(EdgeCases, IdenticalScenariosGiveTheCommonThresholdScenarioZeroAndOneRefinement) {
  const Problem pb = make_problem(smib(100, 1));
  const auto single_checker = pb.make_checker();
  const BisectSummary single = bisect(*single_checker, 1, BisectOptions{});
  ASSERT_EQ(single.status, BisectStatus::kOk);

  const long Q = 300;  // more than one round of every size up to 256
  const Repeated same(*pb.scenarios, Q);
  const Checker checker(pb.build.model, *pb.program, same, pb.check);
  const BisectSummary s = bisect(checker, Q, BisectOptions{});
  EXPECT_EQ(s.status, BisectStatus::kOk);
  EXPECT_EQ(s.mu_star, single.mu_star);   // the same grid and the same arithmetic: exactly equal
  EXPECT_EQ(s.critical_scenario, 0);      // ties go to the smallest index
  EXPECT_EQ(s.support_size, 1);           // the argmin scenario, also with ties (README)
  EXPECT_DOUBLE_EQ(s.eps_nonconvex, eps_nonconvex(1, Q, 0.05));
  // Checked at μ̂ = T(0) every later copy is feasible. Only round 2 is checked before T(0) is
  // known: beside scenario 0's last level, once its bracket is narrow, at its hi − 1 > T(0), where
  // both copies are infeasible; their brackets [0, hi − 1] are not narrow, so no later round rides
  // along, and every later round is checked at T(0): 1 + 2 refinements.
  EXPECT_EQ(s.refinements, 3);
  EXPECT_TRUE(s.audit.ran);
  EXPECT_TRUE(s.audit.passed);

  BisectOptions naive;
  naive.naive = true;
  naive.audit_points = 0;
  const BisectSummary all = bisect(checker, Q, naive);
  ASSERT_EQ(all.mu_i.size(), static_cast<std::size_t>(Q));
  for (long i = 0; i < Q; ++i) EXPECT_EQ(all.mu_i[i], single.mu_star) << i;
  EXPECT_EQ(all.mu_star, single.mu_star);
  EXPECT_EQ(all.critical_scenario, 0);
}

// ---- a spec infeasible at μ = 0 ------------------------------------------------------------

TEST(EdgeCases, SpecInfeasibleAtZeroNamesTheFailingRequirement) {
  // F_nadir = 50.05 Hz: the undisturbed system sits at 50 Hz, below the nadir limit, so the
  // `nadir` requirement fails at every sample of its window with ρ = 50 − 50.05 = −0.05.
  ProblemOptions o = smib(100, 10);
  o.settings = {{"F_nadir", 50.05}};
  const Problem pb = make_problem(o);
  const auto checker = pb.make_checker();
  const BisectSummary s = bisect(*checker, pb.Q, BisectOptions{});
  EXPECT_EQ(s.status, BisectStatus::kInfeasibleAtZero);
  EXPECT_EQ(s.mu_star, 0.0);
  EXPECT_FALSE(s.at_zero.feasible);
  ASSERT_GE(s.at_zero.decision.subformula, 0);
  EXPECT_EQ(pb.program->subformula_names().at(static_cast<std::size_t>(s.at_zero.decision.subformula)), "nadir");
  EXPECT_NEAR(s.at_zero.rho_upper, -0.05, 1e-9);  // 50 − 50.05 in double: a few ulps of 50
  EXPECT_EQ(s.simulations, 1);                     // only the μ = 0 run: nothing else is meaningful
  EXPECT_FALSE(s.audit.ran);

  const auto r = nadir::testing::run_nadir("bisect --case smib --horizon 100 --scenarios 10 --set F_nadir=50.05");
  ASSERT_EQ(r.code, 0) << r.err;  // an answer, not an error (README, "Exit codes")
  EXPECT_NE(r.out.find("already violates the spec"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'nadir'"), std::string::npos) << r.out;
}

// ---- a diverging scenario ------------------------------------------------------------------

/// A smib scenario file of 3 scenarios over `steps` steps; scenario 1 is 1e308 everywhere, so
/// at μ = 0.5 its angle overflows to Inf within a few steps (then sin(Inf) = NaN).
fs::path write_diverging_file(long steps) {
  const fs::path p = nadir::testing::temp_path("diverging.csv");
  std::ofstream out(p);
  out << "scenario,step,w_0\n" << std::setprecision(17);
  for (int s = 0; s < 3; ++s)
    for (long k = 0; k < steps; ++k)
      out << s << "," << k << "," << (s == 1 ? 1e308 : std::sin(0.1 * static_cast<double>(k + 7 * s))) << "\n";
  return p;
}

TEST(EdgeCases, DivergingScenarioIsAViolationWithStatusAndLeavesTheOthersAlone) {
  const long steps = 200;  // smib: Δt = 0.5 s, horizon 100 s
  const fs::path file = write_diverging_file(steps);
  ProblemOptions o = smib(100, 0);
  o.scenario_kind = ScenarioKind::kFile;
  o.scenarios_file = file.string();
  o.allow_unbounded = true;
  const Problem pb = make_problem(o);
  ASSERT_EQ(pb.Q, 3);
  const auto checker = pb.make_checker();

  const std::vector<sim::LaneJob> jobs = {{0, 0.5}, {1, 0.5}, {2, 0.5}};
  // With early stopping (the default) the huge first step already breaks the spec, so the
  // verdict "infeasible" is certain before the state overflows; run to the end, the lane meets
  // Inf/NaN and stops with status "diverged". Either way it is a violation, and the healthy
  // lanes of the same batch give exactly the verdicts they give alone.
  CheckOptions to_end = pb.check;
  to_end.early_stop = false;
  const Checker full(pb.build.model, *pb.program, *pb.scenarios, to_end);
  for (const Checker* ck : std::initializer_list<const Checker*>{checker.get(), &full}) {
    const bool early = ck == checker.get();
    std::vector<CheckResult> together(3);
    ck->check(jobs, together);
    EXPECT_FALSE(together[1].feasible) << early;
    if (!early) {
      EXPECT_EQ(together[1].status, CheckStatus::kDiverged);
      EXPECT_LT(together[1].samples, steps + 1);  // stopped before the end
    }
    for (int i : {0, 2}) {
      EXPECT_EQ(together[i].status, CheckStatus::kOk) << i;
      std::vector<CheckResult> alone(1);
      ck->check(std::span<const sim::LaneJob>(&jobs[i], 1), alone);
      EXPECT_EQ(alone[0].feasible, together[i].feasible) << i;
      EXPECT_EQ(alone[0].rho_lower, together[i].rho_lower) << i;  // same lane arithmetic: bit-equal
      EXPECT_EQ(alone[0].rho_upper, together[i].rho_upper) << i;
    }
  }
  // A trajectory (always run to the end) reports it too.
  EXPECT_EQ(simulate_trajectory(*checker, jobs[1]).verdict.status, CheckStatus::kDiverged);

  // In the search the diverging scenario is infeasible at every grid point μ_j > 0: it is the
  // critical scenario with threshold 0, and the run still finishes (one bad scenario never stops
  // a batch).
  BisectOptions bo;
  bo.naive = true;
  bo.audit_points = 0;
  const BisectSummary s = bisect(*checker, pb.Q, bo);
  EXPECT_EQ(s.status, BisectStatus::kOk);
  EXPECT_EQ(s.critical_scenario, 1);
  EXPECT_EQ(s.mu_star, 0.0);
  ASSERT_EQ(s.mu_i.size(), 3u);
  EXPECT_GT(s.mu_i[0], 0.0);
  EXPECT_GT(s.mu_i[2], 0.0);
  // Diverged runs are counted, by the checker and by the search.
  std::vector<CheckResult> again(3);
  EXPECT_EQ(full.check(jobs, again).diverged, 1);
  const BisectSummary counted = bisect(full, pb.Q, bo);
  EXPECT_GT(counted.diverged, 0);
  EXPECT_EQ(counted.solver_failures, 0);
  std::filesystem::remove(file);
}

// ---- Δt exactly at the stability limit -----------------------------------------------------

TEST(EdgeCases, StepExactlyAtTheStabilityLimitIsRefusedAndJustBelowIsAccepted) {
  for (const char* kase : {"smib", "ieee9"}) {
    ProblemOptions o;
    o.case_name = kase;
    o.scenarios = 4;  // horizon: the spec's (a Δt at the limit divides no round horizon)
    const Problem pb = make_problem(o);
    const double limit = pb.stability.max_stable_dt;
    ASSERT_TRUE(std::isfinite(limit) && limit > 0) << kase;

    // At the limit |1 + Δt λ| = 1 in exact arithmetic for the limiting λ; computed, it is 1 up
    // to a few rounding errors of Δt·λ (|Δt λ| ≤ 2), far inside 1e-12. Stability is documented
    // as Δt strictly below the limit, so the step is unstable whatever the rounding.
    const sim::EulerStability at = sim::euler_stability(pb.build.model, limit);
    EXPECT_NEAR(at.spectral_radius, 1.0, 1e-12) << kase;
    EXPECT_FALSE(at.stable) << kase << ": spectral radius " << std::setprecision(17) << at.spectral_radius;
    o.dt = limit;
    {
      const Problem at_limit = make_problem(o);
      EXPECT_FALSE(at_limit.stability.stable) << kase;
      EXPECT_THROW(at_limit.make_checker(), sim::InputError) << kase;  // the simulator refuses it
    }
    o.allow_unstable = true;
    EXPECT_NO_THROW(make_problem(o).make_checker()) << kase;

    // A relative 1e-6 below the limit, the radius is 1 − O(1e-6) (its derivative in Δt is
    // finite and non-zero at the limit): stable, far beyond rounding.
    const sim::EulerStability below = sim::euler_stability(pb.build.model, limit * (1 - 1e-6));
    EXPECT_TRUE(below.stable) << kase;
    EXPECT_LT(below.spectral_radius, 1.0 - 1e-12) << kase;

    // Through the CLI, with the limit printed to full precision.
    std::ostringstream dt;
    dt << std::setprecision(17) << limit;
    const auto r = nadir::testing::run_nadir(std::string("simulate --case ") + kase + " --mu 0.1 --dt " + dt.str());
    EXPECT_EQ(r.code, 3) << kase << " --dt " << dt.str() << "\n" << r.err;
    EXPECT_NE(r.err.find("unstable"), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace nadir::engine
