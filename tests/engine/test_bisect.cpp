// Falsification-driven bisection: thresholds against closed forms on the linearised model,
// agreement with naive per-scenario bisection, cost, and independence of threads/batch size.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <span>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "nadir/engine/bisect.hpp"
#include "nadir/engine/check.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/engine/metrics.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/engine/risk.hpp"
#include "../../engine/src/refiner.hpp"  // the secant's estimate (internal)

namespace nadir::engine {
namespace {

Problem make(const std::string& kase, double horizon, long Q, double hold = 0.0) {
  ProblemOptions o;
  o.case_name = kase;
  o.horizon = horizon;
  o.scenarios = Q;
  o.hold = hold;
  o.seed = 11;
  return make_problem(o);
}

// μ_i* of the linearised model from the unit-μ trajectory. Every signal of the `uk` spec is
// affine in μ (f = 50 + μ·y₁/2π, rocof = μ·r₁, zmax = μ·z₁), so each predicate `c₀ + μ·g(k) ≥ 0`
// holds exactly for μ ≤ c₀/(−g(k)) when g(k) < 0; μ_i* is the minimum of those ratios over the
// samples of each window (clipped at the horizon) and over generators.
double linear_threshold(const Problem& pb, const Trajectory& t, double zbar) {
  const int m = pb.build.model.m;
  const long n = t.samples();
  auto win = [&](double a, double b) {
    const long lo = static_cast<long>(std::ceil(a / pb.dt - 1e-9));
    const long hi = std::min(n - 1, static_cast<long>(std::floor(b / pb.dt + 1e-9)));
    return std::pair<long, long>(lo, hi);
  };
  double best = INFINITY;
  auto bound = [&](double margin, double slope) {  // predicate margin − μ·slope ≥ 0
    if (slope > 0) best = std::min(best, margin / slope);
  };
  for (int g = 0; g < m; ++g) {
    auto [a1, b1] = win(0, 0.5);
    for (long k = a1; k <= b1; ++k) {
      bound(1.0, t.rocof[k * m + g]);
      bound(1.0, -t.rocof[k * m + g]);
    }
    struct Band { double a, b, lo, hi; };
    for (const Band& band : {Band{0, 10, 49.2, 50.2}, Band{30, 60, 49.5, 50.2}, Band{60, 1800, 49.8, 50.2}}) {
      auto [lo, hi] = win(band.a, band.b);
      for (long k = lo; k <= hi; ++k) {
        const double d = t.f[k * m + g] - 50.0;  // deviation at μ = 1
        bound(band.hi - 50.0, d);
        bound(50.0 - band.lo, -d);
      }
    }
  }
  for (long k = 0; k < n; ++k) bound(zbar, t.zmax[k]);
  return best;
}

TEST(Bisect, LinearThresholdsMatchClosedFormFromOneSimulation) {
  for (const std::string kase : {"smib", "ieee9"}) {
    Problem pb = make(kase, kase == "smib" ? 100.0 : 40.0, 200, kase == "smib" ? 0.5 : 0.5);
    pb.check.euler.linear_only = true;
    const auto checker = pb.make_checker();
    BisectOptions bo;
    bo.naive = true;
    bo.audit_points = 0;
    const BisectSummary s = bisect(*checker, pb.Q, bo);
    ASSERT_EQ(s.mu_i.size(), 200u);
    for (long i = 0; i < pb.Q; ++i) {
      const TrajectoryResult tr = simulate_trajectory(*checker, {i, 1.0});
      const double closed = std::min(linear_threshold(pb, tr.trajectory, std::numbers::pi / 2), bo.mu_max);
      // T(i) is the largest feasible grid point: closed − h < T ≤ closed, up to rounding of the
      // simulation at μ versus μ × (simulation at 1), which can move a boundary by one step h.
      EXPECT_LE(s.mu_i[i], closed + s.grid_step) << kase << " scenario " << i;
      EXPECT_GE(s.mu_i[i], closed - 2 * s.grid_step) << kase << " scenario " << i;
    }
  }
}

TEST(Bisect, FalsificationDrivenEqualsNaiveAndCostsLess) {
  for (const std::string kase : {"smib", "ieee9"}) {
    const Problem pb = make(kase, kase == "smib" ? 200.0 : 20.0, 150);
    const auto checker = pb.make_checker();
    BisectOptions bo;
    bo.audit_points = 0;
    const BisectSummary fast = bisect(*checker, pb.Q, bo);
    bo.naive = true;
    const BisectSummary naive = bisect(*checker, pb.Q, bo);
    const auto it = std::min_element(naive.mu_i.begin(), naive.mu_i.end());
    EXPECT_EQ(fast.mu_star, *it) << kase;
    EXPECT_EQ(fast.critical_scenario, it - naive.mu_i.begin()) << kase;
    EXPECT_LT(fast.scenario_steps, naive.scenario_steps) << kase;
    std::printf("%s: falsification-driven %lld scenario-steps, naive %lld (%.1f×), full pass %lld\n",
                kase.c_str(), fast.scenario_steps, naive.scenario_steps,
                static_cast<double>(naive.scenario_steps) / fast.scenario_steps, fast.full_pass_steps);
  }
}

// The secant refinement returns the plain octasection's grid point for every scenario whose
// feasible set is an interval (on the grid both are "the feasible point below the first
// infeasible one", which is then unique): every scenario's threshold (--all) on the built-in
// cases, under both presets, and the thresholds the falsification pass refines from its bounds μ̂.
TEST(Bisect, SecantRefinementFindsTheOctasectionThresholdOfEveryScenario) {
  struct Run {
    std::string kase, spec;
    double horizon;
  };
  for (const Run& run : {Run{"smib", "uk", 200.0}, Run{"ieee9", "uk", 20.0}, Run{"smib", "uk-paper", 200.0},
                         Run{"ieee9", "uk-paper", 100.0}}) {
    ProblemOptions o;
    o.case_name = run.kase;
    o.spec = run.spec;
    o.horizon = run.horizon;
    o.scenarios = 120;
    o.seed = 11;
    const Problem pb = make_problem(o);
    const auto checker = pb.make_checker();
    BisectOptions bo;
    bo.audit_points = 0;
    bo.naive = true;
    bo.refinement = Refinement::kOctasection;
    const BisectSummary plain = bisect(*checker, pb.Q, bo);
    bo.refinement = Refinement::kSecant;
    const BisectSummary secant = bisect(*checker, pb.Q, bo);
    const std::string what = run.kase + " " + run.spec;
    ASSERT_EQ(secant.mu_i.size(), plain.mu_i.size()) << what;
    for (std::size_t i = 0; i < plain.mu_i.size(); ++i) EXPECT_EQ(secant.mu_i[i], plain.mu_i[i]) << what << " scenario " << i;
    EXPECT_LT(secant.scenario_steps, plain.scenario_steps) << what;
    // The falsification pass: each refined scenario from its round's μ̂.
    bo.naive = false;
    const BisectSummary fast = bisect(*checker, pb.Q, bo);
    for (const auto& [scenario, t] : fast.refined) EXPECT_EQ(t, plain.mu_i[static_cast<std::size_t>(scenario)]) << what;
    EXPECT_EQ(fast.mu_star, plain.mu_star) << what;
    EXPECT_EQ(fast.critical_scenario, plain.critical_scenario) << what;
    bo.refinement = Refinement::kOctasection;
    const BisectSummary fast_plain = bisect(*checker, pb.Q, bo);
    EXPECT_EQ(fast_plain.mu_star, plain.mu_star) << what;
    EXPECT_EQ(fast_plain.critical_scenario, plain.critical_scenario) << what;
    std::printf("%s: --all %lld scenario-steps (octasection %lld, %ld levels against %ld); main pass %lld "
                "(octasection %lld, %ld levels against %ld)\n",
                what.c_str(), secant.scenario_steps, plain.scenario_steps, secant.refinement_levels,
                plain.refinement_levels, fast.scenario_steps, fast_plain.scenario_steps, fast.refinement_levels,
                fast_plain.refinement_levels);
  }
}

// The secant's estimate on a bracket of a linear model with five named sub-formulas, ρ_p(μ) =
// c_p − a_p·μ: 'rocof' (p = 0) falls from 1 and crosses 0 at μ = 1000, 'recovery' (p = 3) falls
// from 0.2 and crosses at 3000. At the feasible end lo = 500 recovery is the tightest (0.1667
// against rocof's 0.5), and rocof broke the spec at hi = 4000 with a loose upper bound (−0.05, the
// check stopped at its first violation). Through the tightest piece alone the estimate is
// recovery's crossing, 3000; with every sub-formula's value at lo it is rocof's, 1000, exactly
// (both are straight lines through their values at 0 and at lo).
TEST(SecantEstimate, FollowsThePieceThatBreaksFirstWhenAnotherIsTightestAtTheFeasibleEnd) {
  const std::vector<double> c = {1.0, 0.8, 0.5, 0.2, 1.5};
  const std::vector<double> a = {1.0 / 1000, 0.8 / 5000, 0.5 / 4000, 0.2 / 3000, 0.0};
  detail::AtZero z;
  z.sub = c;
  z.g = 0.2;
  detail::Bracket b;
  b.lo = 500;
  b.hi = 4000;
  for (std::size_t p = 0; p < c.size(); ++p) b.sub_lo_rho.push_back(c[p] - a[p] * 500.0);
  b.g_lo = *std::min_element(b.sub_lo_rho.begin(), b.sub_lo_rho.end());
  b.sub_lo = 3;
  b.inst_lo = 0;
  b.sub_hi = 0;
  b.inst_hi = 1;
  b.g_hi = -0.05;
  EXPECT_NEAR(detail::estimate(b, z), 1000.0, 1e-9);
  b.sub_lo_rho.clear();  // a feasible end whose check did not report its sub-formulas
  EXPECT_NEAR(detail::estimate(b, z), 3000.0, 1e-6);
  // With ε > 0 each value is measured against ε: rocof reaches ε = 0.1 at μ = 900.
  z.eps = 0.1;
  for (double& v : z.sub) v -= z.eps;
  for (std::size_t p = 0; p < c.size(); ++p) b.sub_lo_rho.push_back(c[p] - a[p] * 500.0);
  b.g_lo -= z.eps;
  EXPECT_NEAR(detail::estimate(b, z), 900.0, 1e-9);
}

// A feasible set that is not an interval: a spec met by small swings (calm), by large ones
// (swing: it only asks that the frequency leave a band) as long as they stay within bound, and
// broken in between. On the linearised model max |f − 50| is proportional to μ, so for each
// scenario the feasible set is [0, a] ∪ [b, c] with a = 0.3 c and b = 0.34 c (A/C, B/C), c ≈
// 0.45–0.6 for μ_max = 1.
//
// What docs/method.md §6 promises there, and no more: every T(i) is a grid point found feasible
// whose next grid point is infeasible, whichever search found it; which boundary point depends
// on the search. Octasection's first probes (1/8, 2/8, … of μ_max) step over the gap and it stops
// at c; the secant's estimate from the feasible end at 1/8 mostly follows `calm` and stops at a
// (for 19 of the 20 scenarios; for one its fan lands above the gap and it stops at c). A
// level that sees a feasible probe above an infeasible one reports the break; the audit (50
// points in (0, μ*], one of them at 0.32 μ*, inside the gap below c) finds the break below
// octasection's μ*, and finds none below the secant's, where (0, μ*] is indeed feasible.
class NonIntervalFeasibleSet : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string spec_path = ::testing::TempDir() + "/non_interval.stl";
    std::FILE* f = std::fopen(spec_path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("param A = 0.024\nparam B = 0.0272\nparam C = 0.08\n"
               "calm  := always[0s, 100s] (f >= 50 - A and f <= 50 + A)\n"
               "swing := eventually[0s, 100s] (f <= 50 - B or f >= 50 + B)\n"
               "bound := always[0s, 100s] (f >= 50 - C and f <= 50 + C)\n"
               "spec := (calm or swing) and bound\n",
               f);
    std::fclose(f);
    ProblemOptions o;
    o.case_name = "smib";
    o.spec = spec_path;
    o.horizon = 100;
    o.scenarios = 20;
    o.seed = 3;
    pb = std::make_unique<Problem>(make_problem(o));
    pb->check.euler.linear_only = true;  // max |f − 50| exactly proportional to μ
    checker = pb->make_checker();
    bo.mu_max = 1.0;
  }
  bool feasible(long scenario, double mu) const {
    const sim::LaneJob job{scenario, mu};
    CheckResult r;
    checker->check(std::span<const sim::LaneJob>(&job, 1), std::span<CheckResult>(&r, 1));
    return r.feasible;
  }
  std::unique_ptr<Problem> pb;
  std::unique_ptr<Checker> checker;
  BisectOptions bo;
};

TEST_F(NonIntervalFeasibleSet, EachSearchStopsAtABoundaryPointOctasectionAtTheTopSecantBelowTheGap) {
  bo.naive = true;
  bo.audit_points = 0;
  bo.refinement = Refinement::kOctasection;
  const BisectSummary plain = bisect(*checker, pb->Q, bo);
  bo.refinement = Refinement::kSecant;
  const BisectSummary secant = bisect(*checker, pb->Q, bo);
  ASSERT_EQ(plain.status, BisectStatus::kOk);
  ASSERT_EQ(secant.status, BisectStatus::kOk);
  const double h = plain.grid_step;
  int below_gap = 0;
  for (long i = 0; i < pb->Q; ++i) {
    const double tp = plain.mu_i[static_cast<std::size_t>(i)];
    const double ts = secant.mu_i[static_cast<std::size_t>(i)];
    // Both are boundary points of the grid (checked again, independently of either search).
    EXPECT_TRUE(feasible(i, tp)) << i;
    EXPECT_FALSE(feasible(i, tp + h)) << i;
    EXPECT_TRUE(feasible(i, ts)) << i;
    EXPECT_FALSE(feasible(i, ts + h)) << i;
    // Octasection's is c (0.32 c lies in the gap); the secant's is c or a = 0.3 c (within two
    // grid steps: a and c are rounded down to the grid independently).
    EXPECT_FALSE(feasible(i, 0.32 * tp)) << i;
    const bool at_a = std::abs(ts - 0.3 * tp) <= 2 * h;
    EXPECT_TRUE(ts == tp || at_a) << i << ": " << ts << " against " << tp;
    below_gap += at_a ? 1 : 0;
  }
  EXPECT_GT(below_gap, 0);  // the searches do differ here: 19 of the 20 when this was written
  std::printf("secant below the gap on %d of %ld scenarios\n", below_gap, pb->Q);
  // Breaks the secant's levels saw are true breaks, and octasection saw none here.
  EXPECT_TRUE(plain.breaks.empty());
  EXPECT_FALSE(secant.breaks.empty());
  for (const RefinementBreak& b : secant.breaks) {
    EXPECT_LT(b.infeasible_mu, b.feasible_mu);
    EXPECT_FALSE(feasible(b.scenario, b.infeasible_mu)) << b.scenario;
    EXPECT_TRUE(feasible(b.scenario, b.feasible_mu)) << b.scenario;
  }
}

TEST_F(NonIntervalFeasibleSet, AuditReportsTheBreakBelowOctasectionsMuStarAndNoneBelowTheSecants) {
  bo.refinement = Refinement::kOctasection;
  const BisectSummary s = bisect(*checker, pb->Q, bo);
  ASSERT_EQ(s.status, BisectStatus::kOk);
  ASSERT_TRUE(s.audit.ran);
  EXPECT_FALSE(s.audit.passed);
  EXPECT_FALSE(s.audit.infeasible_mu.empty());
  for (double mu : s.audit.infeasible_mu) {
    EXPECT_GT(mu, 0.0);
    EXPECT_LT(mu, s.mu_star);
  }
  EXPECT_FALSE(s.eps_convex.has_value());

  bo.refinement = Refinement::kSecant;
  const BisectSummary t = bisect(*checker, pb->Q, bo);
  ASSERT_EQ(t.status, BisectStatus::kOk);
  EXPECT_LT(t.mu_star, s.mu_star);
  ASSERT_TRUE(t.audit.ran);
  EXPECT_TRUE(t.audit.passed);
  for (int j = 1; j <= 200; ++j)  // (0, μ*] is feasible for the critical scenario, on a finer grid
    EXPECT_TRUE(feasible(t.critical_scenario, t.mu_star * j / 200.0)) << j;
  // The convex bound is withheld exactly when the refinement saw a break.
  EXPECT_EQ(t.eps_convex.has_value(), t.breaks.empty());
  std::printf("octasection μ* %.6g (audit: %zu infeasible); secant μ* %.6g, %zu break(s) seen\n",
              s.mu_star, s.audit.infeasible_mu.size(), t.mu_star, t.breaks.size());
}

TEST(Bisect, ResultIndependentOfThreadsAndBatchSize) {
  Problem pb = make("ieee9", 10.0, 300);
  BisectOptions bo;
  std::vector<BisectSummary> runs;
  for (int threads : {1, 2}) {
    for (int batch : {1, 7, 64}) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
      pb.check.euler.batch_size = batch;
      const auto checker = pb.make_checker();
      runs.push_back(bisect(*checker, pb.Q, bo));
    }
  }
  for (const auto& r : runs) {
    EXPECT_EQ(r.mu_star, runs[0].mu_star);
    EXPECT_EQ(r.critical_scenario, runs[0].critical_scenario);
    EXPECT_EQ(r.simulations, runs[0].simulations);
    EXPECT_EQ(r.scenario_steps, runs[0].scenario_steps);
    EXPECT_EQ(r.refined, runs[0].refined);
    EXPECT_EQ(r.critical_at_mu_star.decision.sample, runs[0].critical_at_mu_star.decision.sample);
  }
}

// The same for exponential Euler on a case where forward Euler is unstable at the step (ieee9 at
// f_s = 50 Hz: stable below 3.7 ms, run at 5 ms): lanes never interact, so the answer, the
// counts and the binding sample are bit-identical for any thread count and block size.
TEST(Bisect, ExpEulerResultIndependentOfThreadsAndBatchSize) {
  ProblemOptions o;
  o.case_name = "ieee9";
  o.settings = {{"f_s", 50.0}};
  o.horizon = 10.0;
  o.scenarios = 60;
  o.seed = 11;
  o.integrator = Integrator::kExpEuler;
  Problem pb = make_problem(o);
  ASSERT_FALSE(pb.stability.stable);
  BisectOptions bo;
  std::vector<BisectSummary> runs;
  for (int threads : {1, 2}) {
    for (int batch : {1, 7, 64}) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
      pb.check.euler.batch_size = batch;
      const auto checker = pb.make_checker();
      runs.push_back(bisect(*checker, pb.Q, bo));
    }
  }
  ASSERT_EQ(runs[0].status, BisectStatus::kOk);
  for (const auto& r : runs) {
    EXPECT_EQ(r.mu_star, runs[0].mu_star);
    EXPECT_EQ(r.critical_scenario, runs[0].critical_scenario);
    EXPECT_EQ(r.simulations, runs[0].simulations);
    EXPECT_EQ(r.scenario_steps, runs[0].scenario_steps);
    EXPECT_EQ(r.critical_at_mu_star.decision.sample, runs[0].critical_at_mu_star.decision.sample);
  }
}

TEST(Bisect, RiskCarriesSupportSizeOneAndConvexBoundAfterAudit) {
  const Problem pb = make("smib", 100.0, 100);
  const auto checker = pb.make_checker();
  BisectOptions bo;
  const BisectSummary s = bisect(*checker, pb.Q, bo);
  ASSERT_EQ(s.status, BisectStatus::kOk);
  EXPECT_EQ(s.support_size, 1);
  EXPECT_DOUBLE_EQ(s.eps_nonconvex, eps_nonconvex(1, 100, 0.05));
  ASSERT_TRUE(s.audit.ran);
  EXPECT_TRUE(s.audit.passed);
  ASSERT_TRUE(s.eps_convex.has_value());
  EXPECT_DOUBLE_EQ(*s.eps_convex, eps_convex(100, 0.05));
  // The critical scenario at μ* meets the spec and one grid step above it does not.
  EXPECT_TRUE(s.critical_at_mu_star.feasible);
  CheckResult above;
  const sim::LaneJob job{s.critical_scenario, s.mu_star + s.grid_step};
  checker->check(std::span<const sim::LaneJob>(&job, 1), std::span<CheckResult>(&above, 1));
  EXPECT_FALSE(above.feasible);
}

void expect_same_metrics(const Metrics& a, const Metrics& b, const std::string& what) {
  EXPECT_EQ(a.dt, b.dt) << what;
  EXPECT_EQ(a.samples, b.samples) << what;
  EXPECT_EQ(a.rocof_window_s, b.rocof_window_s) << what;
  ASSERT_EQ(a.per_generator.size(), b.per_generator.size()) << what;
  for (std::size_t g = 0; g < a.per_generator.size(); ++g) {
    const GeneratorMetrics &x = a.per_generator[g], &y = b.per_generator[g];
    EXPECT_EQ(x.bus, y.bus) << what;
    EXPECT_EQ(x.nadir_hz, y.nadir_hz) << what << " generator " << g;
    EXPECT_EQ(x.t_nadir, y.t_nadir) << what << " generator " << g;
    EXPECT_EQ(x.zenith_hz, y.zenith_hz) << what << " generator " << g;
    EXPECT_EQ(x.t_zenith, y.t_zenith) << what << " generator " << g;
    EXPECT_EQ(x.max_abs_rocof, y.max_abs_rocof) << what << " generator " << g;
    EXPECT_EQ(x.t_max_abs_rocof, y.t_max_abs_rocof) << what << " generator " << g;
    EXPECT_EQ(x.f_end_hz, y.f_end_hz) << what << " generator " << g;
    EXPECT_EQ(x.max_abs_rocof_window, y.max_abs_rocof_window) << what << " generator " << g;
    EXPECT_EQ(x.t_max_abs_rocof_window, y.t_max_abs_rocof_window) << what << " generator " << g;
  }
}

// A check's metrics tap gives the numbers of a simulation of that job alone, wherever the job
// sits in its block: here beside lanes whose verdicts come early, so that the block moves its
// last lane into their slots (run_block's remove_lane) while the tapped one runs on.
TEST(Check, AMetricsTapGivesTheMetricsOfTheJobSimulatedAlone) {
  struct Run {
    const char* kase;
    Integrator integrator;
  };
  for (const Run run : {Run{"ieee9", Integrator::kEuler}, Run{"ieee9", Integrator::kExpEuler},
                        Run{"smib", Integrator::kCvode}}) {
    const Integrator integrator = run.integrator;
    Problem pb = make(run.kase, 30.0, 40);
    pb.check.integrator = integrator;
    const auto checker = pb.make_checker();
    std::vector<sim::LaneJob> jobs;
    // μ = 5 p.u. breaks the spec within a few samples, μ = 0.3 meets it to the end.
    for (long i = 0; i < 20; ++i) jobs.push_back({i, i % 3 == 0 ? 0.3 : 5.0});
    for (const std::size_t tap : {std::size_t{0}, std::size_t{9}, std::size_t{18}}) {
      MetricsAccumulator acc(pb.build.model, pb.check.euler.dt);
      acc.set_rocof_window(kRocofWindowSeconds);
      std::vector<CheckResult> res(jobs.size());
      checker->check(jobs, res, MetricsTap{tap, &acc});
      const std::string what =
          std::string(run.kase) + " " + to_string(integrator) + " job " + std::to_string(tap);
      ASSERT_EQ(res[tap].samples, pb.check.euler.steps + 1) << what;  // μ = 0.3 runs to the end
      EXPECT_FALSE(res[tap + 1].feasible) << what;                    // and its neighbour does not
      expect_same_metrics(acc.metrics(), simulate_metrics(*checker, jobs[tap]), what);
    }
  }
}

// bisect(Problem) takes the critical scenario's metrics from the audit's run of it at μ*; they
// are those of a simulation of their own, and without an audit that simulation gives them.
TEST(Bisect, TheCriticalScenariosMetricsAreThoseOfItsOwnSimulation) {
  const Problem pb = make("ieee9", 60.0, 60);
  for (const int audit_points : {50, 0}) {
    BisectOptions bo;
    bo.audit_points = audit_points;
    const BisectSummary s = bisect(pb, bo);
    ASSERT_EQ(s.status, BisectStatus::kOk);
    ASSERT_TRUE(s.metrics.has_value());
    const auto checker = pb.make_checker();
    expect_same_metrics(*s.metrics, simulate_metrics(*checker, {s.critical_scenario, s.mu_star}),
                        "audit points " + std::to_string(audit_points));
  }
}

TEST(Bisect, DiscardKeepsTheRPlusFirstSmallestAndCurveIsMonotone) {
  const Problem pb = make("smib", 100.0, 60);
  const auto checker = pb.make_checker();
  BisectOptions bo;
  bo.naive = true;
  bo.audit_points = 0;
  const BisectSummary naive = bisect(*checker, pb.Q, bo);
  std::vector<double> sorted = naive.mu_i;
  std::sort(sorted.begin(), sorted.end());
  bo.naive = false;
  bo.discard = 3;
  bo.curve = 5;
  const BisectSummary s = bisect(*checker, pb.Q, bo);
  EXPECT_EQ(s.mu_star, sorted[3]);
  ASSERT_EQ(s.curve.size(), 6u);
  for (int r = 0; r <= 5; ++r) {
    EXPECT_EQ(s.curve[r].mu_star, sorted[r]) << r;
    if (r > 0) {
      EXPECT_LE(s.curve[r - 1].eps_discard, s.curve[r].eps_discard);
    }
  }
}

TEST(Bisect, InfeasibleAtZeroIsReportedWithTheFailingSubformula) {
  ProblemOptions o;
  o.case_name = "smib";
  o.horizon = 100;
  o.scenarios = 10;
  o.eps = 0.5;  // larger than every margin of the undisturbed system (0.2 Hz is the smallest)
  const Problem pb = make_problem(o);
  const auto checker = pb.make_checker();
  const BisectSummary s = bisect(*checker, pb.Q, BisectOptions{});
  EXPECT_EQ(s.status, BisectStatus::kInfeasibleAtZero);
  EXPECT_FALSE(s.at_zero.feasible);
  EXPECT_GE(s.at_zero.decision.subformula, 0);
}

TEST(Bisect, NotBindingBelowTheCapGivesSupportZero) {
  const Problem pb = make("smib", 100.0, 5);
  const auto checker = pb.make_checker();
  BisectOptions bo;
  bo.mu_max = 1e-3;  // far below every threshold
  bo.tol = 1e-5;
  const BisectSummary s = bisect(*checker, pb.Q, bo);
  EXPECT_EQ(s.status, BisectStatus::kNotBinding);
  EXPECT_EQ(s.support_size, 0);
  EXPECT_EQ(s.mu_star, bo.mu_max);
  EXPECT_DOUBLE_EQ(s.eps_nonconvex, eps_nonconvex(0, 5, 0.05));
}

// μ_max / tol beyond 2^48 grid steps would overflow the grid index or make grid points
// coincide in double precision (a silent wrong μ* before): refused as usage errors naming the
// field. At the limit the grid still gives the default run's answer.
TEST(BisectOptions, GridRangesAreValidatedAndTheFinestGridIsExact) {
  auto refuses = [](double mu_max, double tol, const std::string& field) {
    BisectOptions bo;
    bo.mu_max = mu_max;
    bo.tol = tol;
    try {
      bo.validate(10);
      ADD_FAILURE() << "accepted mu_max " << mu_max << " tol " << tol;
    } catch (const OptionError& e) {
      EXPECT_NE(std::string(e.what()).find(field + " = "), std::string::npos) << e.what();
    }
  };
  refuses(100.0, 1e-17, "tol");
  refuses(1e13, 1e-6, "mu_max");
  refuses(1e308, 1e-6, "mu_max");
  refuses(1e308, 1e300, "mu_max");
  refuses(INFINITY, 1e-6, "mu_max");
  refuses(-1.0, 1e-6, "mu_max");
  refuses(100.0, 0.0, "tol");
  refuses(100.0, NAN, "tol");
  refuses(100.0, 200.0, "tol");
  BisectOptions ok;
  ok.mu_max = 1e6;
  ok.tol = std::ldexp(1e6, -48);
  EXPECT_NO_THROW(ok.validate(10));
  // The finest grid: 16 levels of 3 bits below μ_max = 1e6 p.u.
  const Problem pb = make("smib", 100.0, 20);
  const auto checker = pb.make_checker();
  BisectOptions bo;
  bo.audit_points = 0;
  const BisectSummary normal = bisect(*checker, pb.Q, bo);
  const BisectSummary fine = bisect(*checker, pb.Q, ok);
  ASSERT_EQ(fine.status, BisectStatus::kOk);
  EXPECT_EQ(fine.critical_scenario, normal.critical_scenario);
  EXPECT_LE(std::fabs(fine.mu_star - normal.mu_star), normal.grid_step + fine.grid_step);
  EXPECT_EQ(fine.grid_step, std::ldexp(1e6, -48));
}

TEST(BisectOptions, ValidateNamesFieldAndRule) {
  BisectOptions bo;
  bo.beta = 1.5;
  EXPECT_THROW(bo.validate(10), InputError);
  bo = {};
  bo.tol = 0;
  EXPECT_THROW(bo.validate(10), InputError);
  bo = {};
  bo.discard = 10;
  try {
    bo.validate(10);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("discard"), std::string::npos);
  }
  EXPECT_THROW(BisectOptions{}.validate(0), InputError);
}

}  // namespace
}  // namespace nadir::engine

namespace nadir::engine {
namespace {
TEST(Bisect, ConvexBoundNeedsAnAuditThatRan) {
  ProblemOptions o;
  o.case_name = "smib";
  o.horizon = 100;
  o.scenarios = 30;
  const Problem pb = make_problem(o);
  const auto checker = pb.make_checker();
  BisectOptions bo;
  bo.audit_points = 0;
  const BisectSummary s = bisect(*checker, pb.Q, bo);
  EXPECT_EQ(s.status, BisectStatus::kOk);
  EXPECT_FALSE(s.audit.ran);
  EXPECT_FALSE(s.eps_convex.has_value());
}

TEST(Bisect, StopBeforeTheFirstRoundEndsInterruptedWithAnUpperBound) {
  ProblemOptions o;
  o.case_name = "smib";
  o.horizon = 100;
  o.scenarios = 200;
  const Problem pb = make_problem(o);
  const auto checker = pb.make_checker();
  std::atomic<bool> stop{true};  // set before the run: it ends after the first round
  const BisectSummary s = bisect(*checker, pb.Q, BisectOptions{}, nullptr, &stop);
  EXPECT_EQ(s.status, BisectStatus::kInterrupted);
  EXPECT_FALSE(s.audit.ran);
  // μ̂ over the scenarios checked is an upper bound on μ*_Q over all of them.
  const BisectSummary full = bisect(*checker, pb.Q, BisectOptions{});
  EXPECT_GE(s.mu_star, full.mu_star);
}
// The stop flag is polled inside every simulation; a round it cuts
// short is dropped whole, and μ̂ and its risk bound are those of the scenarios of the completed
// rounds alone — the same numbers as a run over just those scenarios.
TEST(Bisect, AStopDuringARoundDropsItAndBoundsOnlyTheCheckedScenarios) {
  ProblemOptions o;
  o.case_name = "smib";
  o.horizon = 100;
  o.scenarios = 200;
  const Problem pb = make_problem(o);
  const auto checker = pb.make_checker();
  std::atomic<bool> stop{false};
  // Rounds take 1, 2, 4, … scenarios: stop once the round of scenarios 1 and 2 was checked. Its
  // falsifiers' refinements run after that (the Refiner's levels), so the stop cuts them short:
  // the scenarios whose answer is known are a prefix 0 … checked−1 of at most those 3.
  auto progress = [&](long done, long, double) {
    if (done >= 3) stop = true;
  };
  const BisectSummary s = bisect(*checker, pb.Q, BisectOptions{}, nullptr, &stop, progress);
  EXPECT_EQ(s.status, BisectStatus::kInterrupted);
  ASSERT_GE(s.checked, 1);
  EXPECT_LE(s.checked, 3);
  EXPECT_EQ(s.risk_Q, s.checked);
  EXPECT_FALSE(s.eps_convex.has_value()) << "no audit after an interruption: no convex bound";
  const BisectSummary three = bisect(*checker, s.checked, BisectOptions{});
  EXPECT_EQ(s.mu_star, three.mu_star);
  EXPECT_EQ(s.critical_scenario, three.critical_scenario);
  EXPECT_EQ(s.eps_nonconvex, eps_nonconvex(three.support_size, s.checked, 0.05));
  EXPECT_EQ(s.eps_nonconvex, three.eps_nonconvex);
  // Nothing checked: no statement at all.
  std::atomic<bool> at_once{true};
  const BisectSummary none = bisect(*checker, pb.Q, BisectOptions{}, nullptr, &at_once);
  EXPECT_EQ(none.checked, 0);
  EXPECT_EQ(none.risk_Q, 0);
  EXPECT_EQ(none.eps_nonconvex, 1.0);
}

TEST(Check, AStopFlagEndsEverySimulationWithinAFewSamples) {
  ProblemOptions o;
  o.case_name = "smib";
  o.horizon = 1800;
  o.scenarios = 8;
  for (const Integrator integrator : {Integrator::kEuler, Integrator::kCvode}) {
    o.integrator = integrator;
    const Problem pb = make_problem(o);
    std::atomic<bool> stop{true};
    CheckOptions co = pb.check;
    co.stop = &stop;
    co.early_stop = false;  // without the flag every run would go to the last of 3600 samples
    const Checker checker(pb.build.model, *pb.program, *pb.scenarios, co);
    std::vector<sim::LaneJob> jobs;
    for (long i = 0; i < 8; ++i) jobs.push_back({i, 0.1});
    std::vector<CheckResult> res(jobs.size());
    checker.check(jobs, res);
    for (const auto& r : res) {
      EXPECT_EQ(r.status, CheckStatus::kInterrupted) << to_string(integrator);
      EXPECT_TRUE(r.interrupted());
      EXPECT_LE(r.samples, co.euler.check_interval + 1) << to_string(integrator);
    }
  }
}

TEST(Check, FailedSolverRunsAreCountedAndInfeasible) {
  ProblemOptions o;
  o.case_name = "smib";
  o.horizon = 100;
  o.scenarios = 4;
  o.integrator = Integrator::kCvode;
  Problem pb = make_problem(o);
  pb.check.cvode.max_num_steps = 1;  // CV_TOO_MUCH_WORK on the first sample with w ≠ 0
  const auto checker = pb.make_checker();
  std::vector<sim::LaneJob> jobs = {{0, 0.3}, {1, 0.3}};
  std::vector<CheckResult> res(2);
  const CheckCounters c = checker->check(jobs, res);
  EXPECT_EQ(c.solver_failures, 2);
  for (const auto& r : res) {
    EXPECT_TRUE(r.solver_failed()) << r.status_text();
    EXPECT_FALSE(r.feasible);
  }
  BisectOptions bo;
  bo.audit_points = 0;
  const BisectSummary s = bisect(*checker, pb.Q, bo);
  EXPECT_GT(s.solver_failures, 0) << "the search counts them, so reports can warn";
  EXPECT_EQ(s.mu_star, 0.0) << "every μ > 0 fails: μ* is lowered to the first grid point";
}

// The convex bound assumes every feasible set is an interval. A spec whose
// feasible set in μ is [0, a] ∪ [b, c] (linear model: zmax = μ·g) makes the search return c; the
// audit's grid in (0, c] falls into the gap (a, b), finds the break, and the bound is withheld.
TEST(Bisect, AnAuditThatFindsABreakWithholdsTheConvexBound) {
  const std::filesystem::path spec =
      std::filesystem::temp_directory_path() / ("nadir_gap_" + std::to_string(::getpid()) + ".stl");
  std::ofstream(spec) << "low := always[0s, 100s](zmax <= 0.5)\n"
                         "high := eventually[0s, 100s](zmax >= 0.8)\n"
                         "spec := (low or high) and always[0s, 100s](zmax <= 5)\n";
  ProblemOptions o;
  o.case_name = "smib";
  o.horizon = 100;
  o.scenarios = 1;
  o.spec = spec.string();
  Problem pb = make_problem(o);
  pb.check.euler.linear_only = true;
  const auto checker = pb.make_checker();
  // g = the largest |z| of scenario 0 at μ = 1; the feasible set is [0, 0.5/g] ∪ [0.8/g, 5/g].
  const Trajectory t = simulate_trajectory(*checker, {0, 1.0}).trajectory;
  const double g = *std::max_element(t.zmax.begin(), t.zmax.end());
  ASSERT_GT(g, 0.0);
  BisectOptions bo;
  bo.mu_max = 7.0 / g;  // the first octasection level (steps of 0.875/g) steps over the gap
  bo.audit_points = 50;  // audit steps of 0.1/g: 0.6/g and 0.7/g fall into it
  const BisectSummary s = bisect(*checker, pb.Q, bo);
  std::filesystem::remove(spec);
  EXPECT_EQ(s.status, BisectStatus::kOk);
  EXPECT_NEAR(s.mu_star, 5.0 / g, 5.0 / g * 1e-5);
  ASSERT_TRUE(s.audit.ran);
  EXPECT_FALSE(s.audit.passed);
  EXPECT_FALSE(s.audit.infeasible_mu.empty());
  for (double mu : s.audit.infeasible_mu) {
    EXPECT_GT(mu, 0.5 / g * (1 - 1e-9));
    EXPECT_LT(mu, 0.8 / g * (1 + 1e-9));
  }
  EXPECT_FALSE(s.eps_convex.has_value()) << "a break found: no convex bound";
  EXPECT_EQ(s.eps_nonconvex, eps_nonconvex(1, 1, 0.05)) << "the paper's bound still holds";
}

}  // namespace
}  // namespace nadir::engine
