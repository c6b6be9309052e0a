// The falsification-driven bisection (nadir/engine/bisect.hpp): its options, the pass over the
// scenarios in rounds (or every scenario with --all), then the audit, the binding run, the risk
// bounds, the curve and the validation. A falsifying scenario's threshold search, and the
// refinements in progress, are in refiner.hpp/.cpp.
#include "nadir/engine/bisect.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <utility>

#include "nadir/core/error.hpp"
#include "nadir/core/memory.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/engine/metrics.hpp"
#include "nadir/engine/risk.hpp"
#include "grid.hpp"
#include "refiner.hpp"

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

const char* to_string(Refinement refinement) {
  return refinement == Refinement::kSecant ? "secant" : "octasection";
}

Refinement refinement_from_string(std::string_view text) {
  if (text == "secant") return Refinement::kSecant;
  if (text == "octasection") return Refinement::kOctasection;
  throw OptionError("unknown refinement '" + std::string(text) + "': expected secant or octasection");
}

void BisectOptions::validate(long Q) const {
  using std::to_string;
  require(Q >= 1, "Q", to_string(Q), "at least one scenario is needed", "--scenarios 1000");
  detail::validate_grid("BisectOptions", mu_max, tol);
  validate_beta(beta);
  require(discard >= 0 && discard < Q, "discard", to_string(discard), "must be in 0 … Q−1 = " + to_string(Q - 1));
  require(curve < Q, "curve", to_string(curve), "must be below Q = " + to_string(Q));
  // Each curve point inverts a binomial tail (eps_discard) and the audit simulates every point on
  // each of the r + 1 critical scenarios: bounded, so that a typo cannot start a run of days.
  require<OptionError>(curve >= -1 && curve <= kMaxCurve, "BisectOptions.curve", to_string(curve),
                       "must lie in 0 … " + to_string(kMaxCurve), "−1: no curve");
  require<OptionError>(audit_points >= 0 && audit_points <= kMaxAuditPoints, "BisectOptions.audit_points",
                       to_string(audit_points), "must lie in 0 … " + to_string(kMaxAuditPoints), "default 50");
  require<OptionError>(!(static_cast<double>(discard + 1) * audit_points > kMaxAuditSimulations),
                       "BisectOptions.audit_points", to_string(audit_points) + " with discard = " + to_string(discard),
                       "the audit would run (discard + 1) × audit_points = " +
                           to_string((discard + 1LL) * audit_points) + " simulations, more than " +
                           to_string(kMaxAuditSimulations) + "; use fewer audit points");
  require(validation_scenarios >= 0, "validate", to_string(validation_scenarios), "must be ≥ 0");
  require(round_size >= 1, "round_size", to_string(round_size), "must be ≥ 1");
  require<OptionError>(refine_lanes >= 8 && refine_lanes <= 256, "BisectOptions.refine_lanes", to_string(refine_lanes),
                       "must lie in 8 … 256", "lanes a refinement level fills; default 16");
  // --all keeps T(i) for every scenario (and each refinement): 24 bytes per scenario.
  if (naive) require_memory(24.0 * static_cast<double>(Q), "every scenario's threshold (--all) for Q = " + std::to_string(Q));
}

void require_memory(double bytes, const std::string& what, const std::string& hint) {
  const double have = static_cast<double>(core::physical_memory_bytes());
  if (have <= 0.0) return;  // unknown: let the allocation decide
  if (bytes > have) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.3g GB, more than this machine's %.3g GB of memory", bytes / 1e9,
                  have / 1e9);
    throw InputError(what + " needs " + buf + "; " + hint);
  }
}

namespace {

using detail::AtZero;
using detail::completed_prefix;
using detail::Grid;
using detail::make_grid;
using detail::Refiner;  // the refinements in progress (refiner.hpp)

// Rounds of at least this many scenarios are checked beside the refinement levels of earlier
// falsifiers, at the bound known then (a level is one lane vector; such a round is 8 or more).
constexpr long kRideAlong = 64;

// `metrics` (may be null): set to the critical scenario's metrics at μ* when the audit's run of
// it went to the end (describe_critical_scenario then needs no simulation of its own).
BisectSummary bisect_scenarios(const Checker& checker, long Q, const BisectOptions& options,
                               const Checker* validation_checker, const std::atomic<bool>* stop,
                               const std::function<void(long, long, double)>& progress,
                               const SharedBound* shared, std::optional<Metrics>* metrics) {
  options.validate(Q);
  if (checker.source().count() < Q)
    throw InputError("the scenario set holds " + std::to_string(checker.source().count()) +
                     " scenarios but Q = " + std::to_string(Q) + " were asked for");
  // Copies of the checkers that poll the stop flag inside every simulation, so that an interrupt
  // takes effect within a few samples of work, not at the end of a round of refinements.
  std::unique_ptr<Checker> own_checker, own_validation;
  if (stop) {
    CheckOptions co = checker.options();
    co.stop = stop;
    own_checker = std::make_unique<Checker>(checker.model(), checker.program(), checker.source(), co);
    if (validation_checker) {
      CheckOptions vo = validation_checker->options();
      vo.stop = stop;
      own_validation = std::make_unique<Checker>(validation_checker->model(), validation_checker->program(),
                                                 validation_checker->source(), vo);
    }
  }
  const Checker& ch = own_checker ? *own_checker : checker;
  const Checker* vch = own_validation ? own_validation.get() : validation_checker;
  auto stopped = [&] { return stop && stop->load(); };
  BisectSummary out;
  out.Q = Q;
  const Grid grid = make_grid(options.mu_max, options.tol);
  out.grid_step = grid.h;
  out.full_pass_steps = static_cast<long long>(Q) * ch.options().euler.steps;
  CheckCounters counters;
  auto run = [&](std::span<const sim::LaneJob> jobs, std::span<CheckResult> res) {
    counters += ch.check(jobs, res);
  };
  auto finish_counts = [&] {
    out.simulations = counters.simulations;
    out.scenario_steps = counters.scenario_steps;
    out.diverged = counters.diverged;
    out.solver_failures = counters.solver_failures;
  };

  // μ = 0: the undisturbed system (x stays at the equilibrium) must meet the spec. It is run to
  // the end, for the value of every sub-formula there.
  std::vector<double> zero_subformulas;
  {
    const TrajectoryResult z = simulate_to_end(ch, {0, 0.0});
    const CheckResult& r = z.verdict;
    counters.simulations += 1;
    counters.scenario_steps += std::max(0L, r.samples - 1);
    counters.diverged += r.status == CheckStatus::kDiverged;
    counters.solver_failures += r.solver_failed();
    zero_subformulas = z.subformula_rho;
    out.at_zero = r;
    if (r.interrupted() || stopped()) {
      out.status = BisectStatus::kInterrupted;
      out.mu_star = options.mu_max;
      finish_counts();
      return out;
    }
    if (!r.feasible) {
      out.status = BisectStatus::kInfeasibleAtZero;
      out.mu_star = 0.0;
      finish_counts();
      return out;
    }
  }

  const double eps = ch.options().eps;
  AtZero zero;  // ρ − ε of the undisturbed system and of its sub-formulas (the secant's intercepts)
  zero.g = out.at_zero.rho_lower - eps;
  zero.eps = eps;
  for (double v : zero_subformulas) zero.sub.push_back(v - eps);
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
  Refiner refiner(grid, options, zero, eps);
  // The bound a round is checked at: this run's own — the keep-th smallest upper bound known on
  // the kept thresholds, open refinements' hi − 1 included (Refiner::bound; the kept thresholds
  // alone when none is open) — or one above a shared bound b when that is lower. A scenario
  // feasible at b + 1 has T > b, so at least `keep` scenarios of the whole bisection (those
  // behind b) come before it and it cannot be among the `keep` smallest; every scenario with
  // T ≤ b, ties with b's own included, is refined as without the bound.
  auto round_index = [&]() -> long long {
    long long hat = std::min(mu_hat_index(), refiner.bound(best, keep));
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
  std::vector<long long> refined_at;  // the grid index of each entry of out.refined

  std::vector<sim::LaneJob> jobs;
  std::vector<CheckResult> res;
  // One check of `jobs`; false when the stop flag cut it short: its verdicts then mean nothing
  // and are not used.
  auto check = [&] {
    res.assign(jobs.size(), CheckResult{});
    run(jobs, res);
    if (stopped()) interrupted = true;
    return !interrupted;
  };
  if (options.naive) {
    out.mu_i.assign(static_cast<std::size_t>(Q), options.mu_max);
    for (long start = 0; start < Q && !interrupted; start += options.round_size) {
      const long end = std::min<long>(Q, start + options.round_size);
      jobs.clear();
      for (long i = start; i < end; ++i) jobs.push_back({i, options.mu_max});
      if (!check()) break;
      for (std::size_t j = 0; j < jobs.size(); ++j)
        if (!res[j].feasible) {
          refiner.add({jobs[j].scenario, grid.top, res[j]});
          ++out.refinements;
        }
      while (!refiner.idle() && !interrupted) {
        jobs.clear();
        refiner.probes(nullptr, keep, jobs, options.refine_lanes);
        if (!check()) break;
        ++out.refinement_levels;
        refiner.update(res);
      }
      // A block the stop flag cut short is dropped whole (its scenarios keep no threshold).
      if (interrupted) break;
      for (const auto& [sc, t] : refiner.take_finished()) {
        out.mu_i[static_cast<std::size_t>(sc)] = grid.mu(t);
        insert_best(t, sc);
        out.refined.emplace_back(sc, grid.mu(t));
        refined_at.push_back(t);
      }
      out.checked = end;
      if (progress) progress(end, Q, grid.mu(mu_hat_index()));
    }
    // Thresholds only for the blocks that completed.
    if (interrupted) out.mu_i.resize(static_cast<std::size_t>(out.checked));
  } else {
    // Rounds of sizes 1, 2, 4, … round_size, each checked at the bound of that moment; small
    // rounds wait for the refinements before them (the bound drops fast) until those are narrow
    // (Refiner::tight: the bound is then close to where it will end), large ones are checked
    // beside the refinement levels of the earlier falsifiers (both cores busy while a level of a
    // few lanes runs). A small round beside a level takes lanes from its probes, so that the two
    // fill the level's refine_lanes (one lane vector per worker). The order of events depends
    // only on results, never on threads.
    long start = 0, size = 1;
    auto collect = [&] {
      for (const auto& [sc, t] : refiner.take_finished()) {
        if (t < 0) continue;  // stopped: it cannot be among the kept thresholds
        insert_best(t, sc);
        out.refined.emplace_back(sc, grid.mu(t));
        refined_at.push_back(t);
      }
      offer_bound();  // when the keep-th smallest dropped
    };
    while (((start < Q) || !refiner.idle()) && !interrupted) {
      jobs.clear();
      // (The plain octasection keeps the strictly sequential pass: its counts are the reference.)
      const bool secant = options.refinement == Refinement::kSecant;
      const bool small_beside =
          secant && start < Q && size < kRideAlong && !refiner.idle() && refiner.tight();
      const int lanes = options.refine_lanes - (small_beside ? static_cast<int>(size) : 0);
      refiner.probes(&best, keep, jobs, std::max(0, lanes));
      collect();
      const std::size_t nprobe = jobs.size();
      const bool ride_along = secant && (size >= kRideAlong || small_beside);
      const bool round = start < Q && (nprobe == 0 || ride_along);
      const long long hat = round ? round_index() : grid.top;
      // A large round beside probes leaves them room in its lanes (whole blocks of `size` lanes
      // in all, so that both workers get the same number of blocks), taking at least half.
      const long take = ride_along && size >= kRideAlong
                            ? std::max<long>(size / 2, size - static_cast<long>(nprobe)) : size;
      const long end = round ? std::min<long>(Q, start + take) : start;
      for (long i = start; i < end; ++i) jobs.push_back({i, grid.mu(hat)});
      if (jobs.empty()) continue;  // every open refinement was stopped
      if (!check()) break;  // neither this level nor this round counts
      if (nprobe > 0) {
        ++out.refinement_levels;
        refiner.update(std::span<const CheckResult>(res.data(), nprobe));
        collect();
      }
      if (round) {
        for (std::size_t j = nprobe; j < jobs.size(); ++j)
          if (!res[j].feasible) {
            refiner.add({jobs[j].scenario, hat, res[j]});
            ++out.refinements;
          }
        collect();
        start = end;
        size = std::min<long>(2 * size, options.round_size);
        if (progress) progress(start, Q, grid.mu(mu_hat_index()));
      }
    }
    out.checked = interrupted ? completed_prefix(start, refiner) : Q;
    if (interrupted) {
      // μ̂ of the scenarios 0 … checked−1 alone: their thresholds, none of a later scenario.
      best.clear();
      for (std::size_t j = 0; j < out.refined.size(); ++j)
        if (out.refined[j].first < out.checked) insert_best(refined_at[j], out.refined[j].first);
    }
    // The last report: every refinement finished (or, after an interruption, the scenarios whose
    // answer is known, which may be fewer than the last round reported), at the final μ̂.
    if (progress) progress(out.checked, Q, grid.mu(mu_hat_index()));
  }
  if (!interrupted) out.checked = Q;

  out.breaks = refiner.breaks();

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

  // Audit (docs/method.md §6): the critical scenario(s) must be feasible on a grid in (0, μ*], all in
  // one check. (Skipped after an interruption: the user asked to stop, and μ̂ is only an upper
  // bound.) Its last point is μ* itself.
  std::optional<CheckResult> critical_run;  // the audit's check of (critical scenario, μ*)
  if (options.audit_points > 0 && out.critical_scenario >= 0 && out.mu_star > 0.0 && !interrupted) {
    out.audit.ran = true;
    out.audit.points = options.audit_points;
    std::vector<sim::LaneJob> jobs;
    for (std::size_t k = 0; k <= rank && k < best.size(); ++k)
      for (int j = 1; j <= options.audit_points; ++j)
        jobs.push_back({best[k].second, j == options.audit_points
                                            ? out.mu_star
                                            : out.mu_star * static_cast<double>(j) / options.audit_points});
    std::vector<CheckResult> res(jobs.size());
    // The run of (critical scenario, μ*) also feeds the critical scenario's metrics.
    std::size_t at_mu_star = 0;
    while (jobs[at_mu_star].scenario != out.critical_scenario || jobs[at_mu_star].mu != out.mu_star)
      ++at_mu_star;
    std::optional<MetricsAccumulator> acc;
    if (metrics) {
      acc.emplace(ch.model(), ch.options().euler.dt);
      acc->set_rocof_window(kRocofWindowSeconds);
    }
    counters += ch.check(jobs, res, MetricsTap{at_mu_star, acc ? &*acc : nullptr});
    for (std::size_t j = 0; j < jobs.size(); ++j)
      if (!res[j].feasible) out.audit.infeasible_mu.push_back(jobs[j].mu);
    critical_run = res[at_mu_star];
    out.audit.passed = out.audit.infeasible_mu.empty();
    if (stopped()) {  // an audit cut short proves nothing: no convex bound
      out.audit = AuditResult{};
      critical_run.reset();
      interrupted = true;
    } else if (acc && critical_run->ok() && critical_run->samples == ch.options().euler.steps + 1) {
      *metrics = acc->metrics();
    }
  }

  // Binding requirement: the critical scenario at μ*, run to the end. A check that ran all its
  // samples (a feasible verdict the monitor could only give at the end) is that run already.
  if (out.critical_scenario >= 0) {
    const long all_samples = ch.options().euler.steps + 1;
    if (critical_run && critical_run->samples == all_samples) {
      out.critical_at_mu_star = *critical_run;
    } else {
      CheckOptions full = ch.options();
      full.early_stop = false;
      const Checker full_checker(ch.model(), ch.program(), ch.source(), full);
      const sim::LaneJob job{out.critical_scenario, out.mu_star};
      CheckResult r;
      counters += full_checker.check(std::span<const sim::LaneJob>(&job, 1), std::span<CheckResult>(&r, 1));
      out.critical_at_mu_star = r;
      if (r.interrupted()) interrupted = true;
    }
  }
  if (interrupted) out.status = BisectStatus::kInterrupted;

  // Risk (docs/method.md §7), for the scenarios whose answer is known: after an interruption μ̂
  // is the scenario solution of those `checked` scenarios alone, and the bound is theirs.
  const long q_risk = out.checked;
  out.risk_Q = q_risk;
  if (q_risk >= 1) {
    const long k = std::min<long>(out.support_size, q_risk);
    out.eps_nonconvex = eps_nonconvex(k, q_risk, options.beta);
  } else {
    out.eps_nonconvex = 1.0;  // nothing checked: no statement
  }
  // The convex bound needs interval-shaped feasible sets: given only when the audit ran and
  // found no break and the refinement saw none (never on trust, e.g. with --audit-points 0 or
  // after an interruption).
  if (out.audit.ran && out.audit.passed && out.breaks.empty() && !interrupted) {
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
    if (q_risk >= 1) {
      p.eps_nonconvex = eps_nonconvex(std::min<long>(r + 1, q_risk), q_risk, options.beta);
      p.eps_discard = r == 0 ? eps_convex(q_risk, options.beta)
                             : r < q_risk ? eps_discard(r, q_risk, options.beta) : 1.0;
    }
    out.curve.push_back(p);
  }

  // Validation on fresh scenarios, in batches; an interrupt keeps the batches that completed.
  if (options.validation_scenarios > 0 && vch && !interrupted) {
    long done = 0;
    for (long start = 0; start < options.validation_scenarios; start += 4096) {
      const long end = std::min<long>(options.validation_scenarios, start + 4096);
      std::vector<sim::LaneJob> jobs;
      for (long i = start; i < end; ++i) jobs.push_back({i, out.mu_star});
      std::vector<CheckResult> res(jobs.size());
      counters += vch->check(jobs, res);
      if (stopped()) {
        out.validation.interrupted = true;
        out.status = BisectStatus::kInterrupted;
        break;
      }
      for (const auto& r : res) out.validation.violations += r.feasible ? 0 : 1;
      done = end;
    }
    if (done > 0) {
      out.validation.ran = true;
      out.validation.scenarios = done;
      out.validation.rate = static_cast<double>(out.validation.violations) / static_cast<double>(done);
      out.validation.clopper_pearson_upper =
          out.validation.violations >= done ? 1.0 : eps_discard(out.validation.violations, done, options.beta);
    }
  }
  finish_counts();
  return out;
}

// describe_critical_scenario, with the metrics the audit already gave (if any): the same
// simulation of the critical scenario at μ* to the end, so the same numbers.
void describe(const Problem& problem, BisectSummary& s, std::optional<Metrics> known,
              const std::atomic<bool>* stop) {
  if (s.status != BisectStatus::kOk || s.critical_scenario < 0) return;
  s.disturbance = disturbance_size(problem, s.critical_scenario, s.mu_star);
  if (known) {
    s.metrics = std::move(known);
    return;
  }
  CheckOptions co = problem.check;
  co.stop = stop;  // one run to the end: ~20 s of CPU under CVODE on ieee39, so it polls too
  const Checker checker(problem.build.model, *problem.program, *problem.scenarios, co);
  try {
    s.metrics = simulate_metrics(checker, sim::LaneJob{s.critical_scenario, s.mu_star});
  } catch (const core::Interrupted&) {
    s.metrics.reset();
    s.metrics_interrupted = true;
    s.status = BisectStatus::kInterrupted;
  }
}

}  // namespace

BisectSummary bisect(const Checker& checker, long Q, const BisectOptions& options,
                     const Checker* validation_checker, const std::atomic<bool>* stop,
                     const std::function<void(long, long, double)>& progress, const SharedBound* shared) {
  const auto t0 = std::chrono::steady_clock::now();
  BisectSummary out =
      bisect_scenarios(checker, Q, options, validation_checker, stop, progress, shared, nullptr);
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

BisectSummary bisect(const Problem& problem, const BisectOptions& options, const std::atomic<bool>* stop,
                     const std::function<void(long, long, double)>& progress) {
  const auto checker = problem.make_checker();
  std::unique_ptr<sim::ScenarioSource> vsrc;
  std::unique_ptr<Checker> vchecker;
  if (options.validation_scenarios > 0) {
    vsrc = make_validation_scenarios(problem, options.validation_scenarios);
    vchecker = std::make_unique<Checker>(problem.build.model, *problem.program, *vsrc, problem.check);
  }
  std::optional<Metrics> metrics;  // from the audit's run of the critical scenario at μ*
  const auto t0 = std::chrono::steady_clock::now();
  BisectSummary s = bisect_scenarios(*checker, problem.Q, options, vchecker.get(), stop, progress,
                                     nullptr, &metrics);
  s.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  describe(problem, s, std::move(metrics), stop);
  return s;
}

void describe_critical_scenario(const Problem& problem, BisectSummary& s, const std::atomic<bool>* stop) {
  describe(problem, s, std::nullopt, stop);
}

CriticalResponse critical_response(const Problem& problem, const BisectSummary& s, const BisectOptions& options,
                                   const std::atomic<bool>* stop) {
  CriticalResponse c;
  const bool critical = s.critical_scenario >= 0;
  c.scenario = critical ? s.critical_scenario : 0;
  c.mu = critical ? s.mu_star : (s.status == BisectStatus::kInfeasibleAtZero ? 0.0 : options.mu_max);
  CheckOptions co = problem.check;
  co.stop = stop;
  const Checker checker(problem.build.model, *problem.program, *problem.scenarios, co);
  c.response = simulate_trajectory(checker, sim::LaneJob{c.scenario, c.mu});
  if (c.response.verdict.interrupted()) throw core::Interrupted();
  return c;
}

}  // namespace nadir::engine
