#include "nadir/engine/bisect.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "nadir/engine/error.hpp"
#include "nadir/engine/risk.hpp"

namespace nadir::engine {

const char* to_string(BisectStatus status) {
  switch (status) {
    case BisectStatus::kOk: return "ok";
    case BisectStatus::kNotBinding: return "not_binding";
    case BisectStatus::kInfeasibleAtZero: return "infeasible_at_zero";
    case BisectStatus::kInterrupted: return "interrupted";
  }
  return "?";
}

void BisectOptions::validate_options(long Q) const {
  auto fail = [](const std::string& what) { throw InputError(what); };
  if (Q < 1) fail("Q = " + std::to_string(Q) + ": at least one scenario is needed (--scenarios 1000)");
  if (!(tol > 0.0) || !std::isfinite(tol))
    fail("tol = " + std::to_string(tol) + ": must be > 0 (default 1e-6 p.u.)");
  if (!(mu_max > 0.0) || !std::isfinite(mu_max))
    fail("mu_max = " + std::to_string(mu_max) + ": must be > 0 (default 100 p.u.)");
  if (tol >= mu_max)
    fail("tol = " + std::to_string(tol) + ": must be smaller than mu_max = " + std::to_string(mu_max));
  if (!(beta > 0.0 && beta < 1.0))
    fail("beta = " + std::to_string(beta) + ": must lie in (0, 1) (default 0.05: 95 % confidence)");
  if (discard < 0 || discard >= Q)
    fail("discard = " + std::to_string(discard) + ": must be in 0 … Q−1 = " + std::to_string(Q - 1));
  if (curve >= Q)
    fail("curve = " + std::to_string(curve) + ": must be below Q = " + std::to_string(Q));
  if (audit_points < 0)
    fail("audit_points = " + std::to_string(audit_points) + ": must be ≥ 0 (default 50)");
  if (validate < 0) fail("validate = " + std::to_string(validate) + ": must be ≥ 0");
  if (round_size < 1) fail("round_size = " + std::to_string(round_size) + ": must be ≥ 1");
}

namespace {

// The fixed dyadic grid μ_j = j·h, h = μ_max·2^−K, K a multiple of 3 (octasection levels).
struct Grid {
  int levels = 0;        // K / 3
  long long top = 0;     // 2^K: index of μ_max
  double h = 0.0;
  double mu(long long j) const { return static_cast<double>(j) * h; }
};

Grid make_grid(double mu_max, double tol) {
  Grid g;
  g.levels = std::max(1, static_cast<int>(std::ceil(std::log2(mu_max / tol) / 3.0 - 1e-12)));
  g.top = 1LL << (3 * g.levels);
  g.h = std::ldexp(mu_max, -3 * g.levels);
  return g;
}

// T(i) for every scenario in `scenarios`, by octasection on the grid from [0, top] (top assumed
// infeasible). Level by level all scenarios advance together: 7 jobs per scenario per level.
std::vector<long long> thresholds(const Checker& checker, const Grid& grid,
                                  const std::vector<long>& scenarios, CheckCounters& counters) {
  const std::size_t n = scenarios.size();
  std::vector<long long> lo(n, 0), hi(n, grid.top);
  std::vector<sim::LaneJob> jobs(n * 7);
  std::vector<CheckResult> res(n * 7);
  for (int level = 0; level < grid.levels; ++level) {
    for (std::size_t s = 0; s < n; ++s) {
      const long long span = (hi[s] - lo[s]) / 8;
      for (int q = 1; q <= 7; ++q) jobs[s * 7 + q - 1] = {scenarios[s], grid.mu(lo[s] + q * span)};
    }
    const CheckCounters c = checker.check(jobs, res);
    counters.simulations += c.simulations;
    counters.scenario_steps += c.scenario_steps;
    for (std::size_t s = 0; s < n; ++s) {
      const long long span = (hi[s] - lo[s]) / 8;
      int first_bad = 8;
      for (int q = 1; q <= 7; ++q) {
        if (!res[s * 7 + q - 1].feasible) {
          first_bad = q;
          break;
        }
      }
      const long long base = lo[s];
      lo[s] = base + (first_bad - 1) * span;
      hi[s] = base + first_bad * span;
    }
  }
  return lo;
}

BisectSummary bisect_scenarios(const Checker& checker, long Q, const BisectOptions& options,
                               const Checker* validation_checker, const std::atomic<bool>* stop,
                               const std::function<void(long, long, double)>& progress,
                               const SharedBound* shared) {
  options.validate_options(Q);
  if (checker.source().count() < Q)
    throw InputError("the scenario set holds " + std::to_string(checker.source().count()) +
                     " scenarios but Q = " + std::to_string(Q) + " were asked for");
  BisectSummary out;
  out.Q = Q;
  const Grid grid = make_grid(options.mu_max, options.tol);
  out.grid_step = grid.h;
  out.full_pass_steps = static_cast<long long>(Q) * checker.options().euler.steps;
  CheckCounters counters;
  auto run = [&](std::span<const sim::LaneJob> jobs, std::span<CheckResult> res) {
    const CheckCounters c = checker.check(jobs, res);
    counters.simulations += c.simulations;
    counters.scenario_steps += c.scenario_steps;
  };
  auto finish_counts = [&] {
    out.simulations = counters.simulations;
    out.scenario_steps = counters.scenario_steps;
  };

  // μ = 0: the undisturbed system (x stays at the equilibrium) must meet the spec.
  {
    const sim::LaneJob zero{0, 0.0};
    CheckResult r;
    run(std::span<const sim::LaneJob>(&zero, 1), std::span<CheckResult>(&r, 1));
    out.at_zero = r;
    if (!r.feasible) {
      out.status = BisectStatus::kInfeasibleAtZero;
      out.mu_star = 0.0;
      finish_counts();
      return out;
    }
  }

  const std::size_t keep = static_cast<std::size_t>(std::max(options.discard, options.curve) + 1);
  // The `keep` smallest (T, scenario) found so far, sorted.
  std::vector<std::pair<long long, long>> best;
  auto insert_best = [&](long long t, long s) {
    best.emplace_back(t, s);
    std::sort(best.begin(), best.end());
    if (best.size() > keep) best.resize(keep);
  };
  const std::size_t rank = static_cast<std::size_t>(options.discard);  // μ̂ = best[rank]
  auto mu_hat_index = [&]() -> long long {
    // Checking against the largest kept threshold keeps every value the curve needs exact.
    const std::size_t need = keep - 1;
    return best.size() > need ? best[need].first : grid.top;
  };
  // The bound a round is checked at: this run's own, or one above a shared bound b when that is
  // lower. A scenario feasible at b + 1 has T > b, so at least `keep` scenarios of the whole
  // bisection (those behind b) come before it and it cannot be among the `keep` smallest; every
  // scenario with T ≤ b, ties with b's own included, is refined as without the bound.
  auto round_index = [&]() -> long long {
    long long hat = mu_hat_index();
    if (shared == nullptr || !shared->read) return hat;
    const std::optional<long long> b = shared->read();
    if (b && (*b < 0 || *b >= grid.top))
      throw InputError("shared bound: grid index " + std::to_string(*b) + " is not in 0 … " +
                       std::to_string(grid.top - 1) + " (a bound of another bisection?)");
    if (b && *b + 1 < hat) {
      hat = *b + 1;
      ++out.shared_bound_rounds;
    }
    return hat;
  };
  long long offered = grid.top;
  auto offer_bound = [&] {
    const long long own = mu_hat_index();
    if (shared == nullptr || !shared->offer || own >= offered) return;
    offered = own;
    shared->offer(own, grid.mu(own));
  };
  bool interrupted = false;

  if (options.naive) {
    out.mu_i.assign(static_cast<std::size_t>(Q), options.mu_max);
    for (long start = 0; start < Q && !interrupted; start += options.round_size) {
      const long end = std::min<long>(Q, start + options.round_size);
      std::vector<sim::LaneJob> jobs;
      for (long i = start; i < end; ++i) jobs.push_back({i, options.mu_max});
      std::vector<CheckResult> res(jobs.size());
      run(jobs, res);
      std::vector<long> bad;
      for (std::size_t j = 0; j < jobs.size(); ++j)
        if (!res[j].feasible) bad.push_back(jobs[j].scenario);
      const auto t = thresholds(checker, grid, bad, counters);
      for (std::size_t j = 0; j < bad.size(); ++j) {
        out.mu_i[bad[j]] = grid.mu(t[j]);
        insert_best(t[j], bad[j]);
        out.refined.emplace_back(bad[j], grid.mu(t[j]));
      }
      out.refinements += static_cast<long>(bad.size());
      if (progress) progress(end, Q, grid.mu(mu_hat_index()));
      if (stop && stop->load()) interrupted = true;
    }
  } else {
    long start = 0, size = 1;
    while (start < Q && !interrupted) {
      const long end = std::min<long>(Q, start + size);
      const long long hat = round_index();
      std::vector<sim::LaneJob> jobs;
      for (long i = start; i < end; ++i) jobs.push_back({i, grid.mu(hat)});
      std::vector<CheckResult> res(jobs.size());
      run(jobs, res);
      std::vector<long> bad;
      for (std::size_t j = 0; j < jobs.size(); ++j)
        if (!res[j].feasible) bad.push_back(jobs[j].scenario);
      if (!bad.empty()) {
        const auto t = thresholds(checker, grid, bad, counters);
        for (std::size_t j = 0; j < bad.size(); ++j) {
          insert_best(t[j], bad[j]);
          out.refined.emplace_back(bad[j], grid.mu(t[j]));
        }
        out.refinements += static_cast<long>(bad.size());
        offer_bound();
      }
      start = end;
      size = std::min<long>(2 * size, options.round_size);
      if (progress) progress(start, Q, grid.mu(mu_hat_index()));
      if (stop && stop->load()) interrupted = true;
    }
  }

  // The answer: the (r+1)-th smallest threshold, or μ_max when fewer scenarios bind.
  if (best.size() > rank) {
    out.mu_star = grid.mu(best[rank].first);
    out.critical_scenario = best[rank].second;
    out.support_size = options.discard + 1;
    out.status = BisectStatus::kOk;
  } else {
    out.mu_star = options.mu_max;
    out.critical_scenario = -1;
    out.support_size = 0;
    out.status = BisectStatus::kNotBinding;
  }
  if (interrupted) out.status = BisectStatus::kInterrupted;

  // Binding requirement: the critical scenario at μ*, run to the end.
  if (out.critical_scenario >= 0) {
    CheckOptions full = checker.options();
    full.early_stop = false;
    const Checker full_checker(checker.model(), checker.program(), checker.source(), full);
    const sim::LaneJob job{out.critical_scenario, out.mu_star};
    CheckResult r;
    const CheckCounters c = full_checker.check(std::span<const sim::LaneJob>(&job, 1),
                                               std::span<CheckResult>(&r, 1));
    counters.simulations += c.simulations;
    counters.scenario_steps += c.scenario_steps;
    out.critical_at_mu_star = r;
  }

  // Audit (docs/method.md §6): the critical scenario(s) must be feasible on a grid in (0, μ*].
  // (Skipped after an interruption: the user asked to stop, and μ̂ is only an upper bound.)
  if (options.audit_points > 0 && out.critical_scenario >= 0 && out.mu_star > 0.0 && !interrupted) {
    out.audit.ran = true;
    out.audit.points = options.audit_points;
    std::vector<long> audited;
    for (std::size_t j = 0; j <= rank && j < best.size(); ++j) audited.push_back(best[j].second);
    for (long s : audited) {
      std::vector<sim::LaneJob> jobs;
      for (int j = 1; j <= options.audit_points; ++j)
        jobs.push_back({s, out.mu_star * static_cast<double>(j) / options.audit_points});
      std::vector<CheckResult> res(jobs.size());
      run(jobs, res);
      for (std::size_t j = 0; j < jobs.size(); ++j)
        if (!res[j].feasible) out.audit.infeasible_mu.push_back(jobs[j].mu);
    }
    out.audit.passed = out.audit.infeasible_mu.empty();
  }

  // Risk (docs/method.md §7).
  out.eps_nonconvex = out.support_size == 0 ? eps_nonconvex(0, Q, options.beta)
                                            : eps_nonconvex(out.support_size, Q, options.beta);
  // The convex bound needs interval-shaped feasible sets: given only when the audit ran and
  // found no break (never on trust, e.g. with --audit-points 0 or after an interruption).
  if (out.audit.ran && out.audit.passed) {
    out.eps_convex = options.discard == 0 ? eps_convex(Q, options.beta)
                                          : eps_discard(options.discard, Q, options.beta);
  }
  for (int r = 0; r <= options.curve; ++r) {
    CurvePoint p;
    p.discarded = r;
    if (static_cast<std::size_t>(r) < best.size()) {
      p.mu_star = grid.mu(best[r].first);
      p.scenario = best[r].second;
    } else {
      p.mu_star = options.mu_max;
    }
    p.eps_nonconvex = eps_nonconvex(std::min<long>(r + 1, Q), Q, options.beta);
    p.eps_discard = r == 0 ? eps_convex(Q, options.beta) : eps_discard(r, Q, options.beta);
    out.curve.push_back(p);
  }

  // Validation on fresh scenarios.
  if (options.validate > 0 && validation_checker && !interrupted) {
    out.validation.ran = true;
    out.validation.scenarios = options.validate;
    for (long start = 0; start < options.validate; start += 4096) {
      const long end = std::min<long>(options.validate, start + 4096);
      std::vector<sim::LaneJob> jobs;
      for (long i = start; i < end; ++i) jobs.push_back({i, out.mu_star});
      std::vector<CheckResult> res(jobs.size());
      const CheckCounters c = validation_checker->check(jobs, res);
      counters.simulations += c.simulations;
      counters.scenario_steps += c.scenario_steps;
      for (const auto& r : res) out.validation.violations += r.feasible ? 0 : 1;
    }
    out.validation.rate =
        static_cast<double>(out.validation.violations) / static_cast<double>(options.validate);
    out.validation.clopper_pearson_upper =
        out.validation.violations >= options.validate
            ? 1.0
            : eps_discard(out.validation.violations, options.validate, options.beta);
  }
  finish_counts();
  return out;
}

}  // namespace

BisectSummary bisect(const Checker& checker, long Q, const BisectOptions& options,
                     const Checker* validation_checker, const std::atomic<bool>* stop,
                     const std::function<void(long, long, double)>& progress, const SharedBound* shared) {
  const auto t0 = std::chrono::steady_clock::now();
  BisectSummary out = bisect_scenarios(checker, Q, options, validation_checker, stop, progress, shared);
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

BisectSummary bisect(const Problem& problem, const BisectOptions& options, const std::atomic<bool>* stop,
                     const std::function<void(long, long, double)>& progress) {
  const auto checker = problem.make_checker();
  std::unique_ptr<sim::ScenarioSource> vsrc;
  std::unique_ptr<Checker> vchecker;
  if (options.validate > 0) {
    vsrc = make_validation_scenarios(problem, options.validate);
    vchecker = std::make_unique<Checker>(problem.build.model, *problem.program, *vsrc, problem.check);
  }
  return bisect(*checker, problem.Q, options, vchecker.get(), stop, progress);
}

CriticalResponse critical_response(const Problem& problem, const BisectSummary& s, const BisectOptions& options) {
  CriticalResponse c;
  const bool critical = s.critical_scenario >= 0;
  c.scenario = critical ? s.critical_scenario : 0;
  c.mu = critical ? s.mu_star : (s.status == BisectStatus::kInfeasibleAtZero ? 0.0 : options.mu_max);
  const auto checker = problem.make_checker();
  c.response = simulate_trajectory(*checker, sim::LaneJob{c.scenario, c.mu});
  return c;
}

}  // namespace nadir::engine
