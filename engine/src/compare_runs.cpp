// The threshold runs of a discretisation study (compare.cpp): one problem of the study (build),
// every scenario's threshold μ_i* on the bisection grid, cold or warm-started from a guess, and the
// trajectory errors between Euler and CVODE on the critical scenarios.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <tbb/parallel_invoke.h>

#include "compare_runs.hpp"
#include "nadir/engine/bisect.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/core/format.hpp"

namespace nadir::engine::detail {

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}


// One problem of the study: the template with this run's Δt, hold, integrator and tolerances;
// in kFixed its scenarios are replaced by the held view of the study's one scenario set.
// stop is polled inside every simulation of the checker (CheckOptions::stop).
Built build(const ProblemOptions& base, double dt, double hold, Integrator integrator, double rtol,
            double atol, const std::shared_ptr<const sim::ScenarioSource>& held, bool make_checker,
            const std::atomic<bool>* stop) {
  ProblemOptions o = base;
  o.dt = dt;
  o.hold = hold;
  o.integrator = integrator;
  if (integrator == Integrator::kCvode) {
    o.rtol = rtol;
    o.atol = atol;
  }
  o.allow_unstable = false;
  if (held) {
    // make_problem's own source is a placeholder, replaced below by the study's scenarios.
    o.scenario_kind = ScenarioKind::kRandom;
    o.scenarios = 1;
    o.scenarios_file.clear();
  }
  o.stop = stop;  // the integrator probes (core::Interrupted)
  Built b;
  b.pb = std::make_unique<Problem>(make_problem(o));
  if (held) {
    b.pb->scenarios = expand_hold(held, b.pb->hold_steps, b.pb->steps);
    b.pb->Q = b.pb->scenarios->count();
  }
  b.pb->check.stop = stop;
  if (make_checker) b.checker = b.pb->make_checker();
  return b;
}

void set_binding(ThresholdRun& run, const Problem& pb, const stl::Decision& d) {
  const auto& names = pb.program->subformula_names();
  run.binding_subformula =
      d.subformula >= 0 && d.subformula < static_cast<int>(names.size()) ? names[d.subformula] : "spec";
  const auto& gb = pb.build.model.gen_buses;
  run.binding_generator_bus = d.instance >= 0 && d.instance < static_cast<int>(gb.size()) ? gb[d.instance] : -1;
  run.binding_time = d.sample >= 0 ? static_cast<double>(d.sample) * pb.dt : -1.0;
}

void finish_run(ThresholdRun& run, double mu_max) {
  run.median = median(run.mu_i);
  run.critical = -1;
  run.mu_star = mu_max;
  for (std::size_t i = 0; i < run.mu_i.size(); ++i) {
    if (run.mu_i[i] < run.mu_star) {  // strict: ties keep the smallest index, as bisect
      run.mu_star = run.mu_i[i];
      run.critical = static_cast<long>(i);
    }
  }
  if (run.status == RunStatus::kOk && run.critical < 0) run.status = RunStatus::kNotBinding;
}

// μ_i* of every scenario, cold: bisect()'s naive mode (octasection from [0, μ_max]).
ThresholdRun cold_run(const Built& b, const CompareOptions& opt, const std::atomic<bool>* stop) {
  const auto t0 = Clock::now();
  ThresholdRun run;
  run.dt = b.pb->dt;
  BisectOptions bo;
  bo.naive = true;
  bo.audit_points = 0;
  bo.tol = opt.tol;
  bo.mu_max = opt.mu_max;
  const BisectSummary s = bisect(*b.checker, b.pb->Q, bo, nullptr, stop);
  run.simulations = s.simulations;
  run.scenario_steps = s.scenario_steps;
  switch (s.status) {
    case BisectStatus::kInfeasibleAtZero:
      run.status = RunStatus::kInfeasibleAtZero;
      set_binding(run, *b.pb, s.at_zero.decision);
      run.wall_seconds = seconds_since(t0);
      return run;
    case BisectStatus::kInterrupted: run.status = RunStatus::kInterrupted; break;
    default: run.status = RunStatus::kOk; break;
  }
  run.mu_i = s.mu_i;
  finish_run(run, opt.mu_max);
  if (s.critical_scenario >= 0) set_binding(run, *b.pb, s.critical_at_mu_star.decision);
  run.wall_seconds = seconds_since(t0);
  return run;
}

// μ_i* of every scenario, warm: for scenario i, from the guess's grid point gallop (steps doubling
// from `spread` × the guess, the expected relative distance to the answer, at least one grid step)
// until the threshold is bracketed, then bisect to adjacent grid points. A good spread costs about
// 2 + 2·log2(distance/first step) probes; the answer never depends on it.
// Under interval feasibility this is the same grid point octasection finds: the largest feasible
// j with j + 1 infeasible (or the top, μ_max, when that is feasible). All scenarios advance one
// probe per round, so a round is one parallel batch of Q checks.
ThresholdRun warm_run(const Built& b, const CompareOptions& opt, std::span<const double> guess,
                      double spread, const std::atomic<bool>* stop) {
  const auto t0 = Clock::now();
  const Checker& ch = *b.checker;
  const Grid grid = make_grid(opt.mu_max, opt.tol);
  ThresholdRun run;
  run.dt = b.pb->dt;
  CheckCounters counters;
  auto check = [&](std::span<const sim::LaneJob> jobs, std::span<CheckResult> res) {
    const CheckCounters c = ch.check(jobs, res);
    counters.simulations += c.simulations;
    counters.scenario_steps += c.scenario_steps;
  };
  auto done = [&] {
    run.simulations = counters.simulations;
    run.scenario_steps = counters.scenario_steps;
    run.wall_seconds = seconds_since(t0);
  };
  {
    // μ = 0 keeps x at the equilibrium for every scenario: one check decides for all.
    const sim::LaneJob zero{0, 0.0};
    CheckResult r;
    check(std::span<const sim::LaneJob>(&zero, 1), std::span<CheckResult>(&r, 1));
    if (!r.feasible) {
      run.status = RunStatus::kInfeasibleAtZero;
      set_binding(run, *b.pb, r.decision);
      done();
      return run;
    }
  }
  const long Q = b.pb->Q;
  require_memory(58.0 * static_cast<double>(Q), "the warm-started thresholds of Q = " + std::to_string(Q) + " scenarios");
  const long long none = grid.top + 1;  // "no infeasible point known yet"
  std::vector<long long> lo(Q, 0), hi(Q, none), probe(Q), up(Q), down(Q);
  std::vector<char> lo_probed(Q, 0), finished(Q, 0);
  for (long i = 0; i < Q; ++i) {
    const double g = i < static_cast<long>(guess.size()) ? guess[i] : opt.mu_max;
    const long long j = std::isfinite(g) ? std::llround(g / grid.h) : grid.top;
    probe[i] = std::clamp<long long>(j, 1, grid.top);
    const double first = std::min(spread, 1.0) * static_cast<double>(probe[i]);
    up[i] = down[i] = std::max<long long>(1, std::llround(first));
  }
  std::vector<sim::LaneJob> jobs;
  std::vector<long> who;
  std::vector<CheckResult> res;
  bool interrupted = false;
  while (true) {
    jobs.clear();
    who.clear();
    for (long i = 0; i < Q; ++i) {
      if (finished[i]) continue;
      jobs.push_back({i, grid.mu(probe[i])});
      who.push_back(i);
    }
    if (jobs.empty()) break;
    if (stop && stop->load()) {
      interrupted = true;
      break;
    }
    res.assign(jobs.size(), CheckResult{});
    check(jobs, res);
    if (stop && stop->load()) {  // the verdicts of a level the stop flag cut short mean nothing
      interrupted = true;
      break;
    }
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      const long i = who[j];
      if (res[j].feasible) {
        lo[i] = probe[i];
        lo_probed[i] = 1;
      } else {
        hi[i] = probe[i];
      }
      if (hi[i] - lo[i] <= 1) {
        finished[i] = 1;
      } else if (hi[i] == none) {  // gallop up
        probe[i] = std::min(grid.top, lo[i] + up[i]);
        up[i] *= 2;
      } else if (!lo_probed[i] && hi[i] - down[i] > lo[i]) {  // gallop down
        probe[i] = hi[i] - down[i];
        down[i] *= 2;
      } else {  // bisect
        probe[i] = lo[i] + (hi[i] - lo[i]) / 2;
      }
    }
  }
  run.mu_i.resize(static_cast<std::size_t>(Q));
  for (long i = 0; i < Q; ++i) run.mu_i[i] = grid.mu(lo[i]);
  run.status = interrupted ? RunStatus::kInterrupted : RunStatus::kOk;
  finish_run(run, opt.mu_max);
  if (run.critical >= 0 && !interrupted) {
    // The binding requirement: the critical scenario at μ*, run to the end.
    CheckOptions full = ch.options();
    full.early_stop = false;
    const Checker full_checker(ch.model(), ch.program(), ch.source(), full);
    const sim::LaneJob job{run.critical, run.mu_star};
    CheckResult r;
    const CheckCounters c =
        full_checker.check(std::span<const sim::LaneJob>(&job, 1), std::span<CheckResult>(&r, 1));
    counters.simulations += c.simulations;
    counters.scenario_steps += c.scenario_steps;
    set_binding(run, *b.pb, r.decision);
  }
  done();
  return run;
}

ThresholdRun thresholds(const Built& b, const CompareOptions& opt, const std::vector<double>* guess,
                        double spread, const std::atomic<bool>* stop) {
  ThresholdRun r = guess && !guess->empty() ? warm_run(b, opt, *guess, spread, stop) : cold_run(b, opt, stop);
  if (b.pb->options.integrator == Integrator::kCvode) {
    r.rtol = b.pb->options.rtol;
    r.atol = b.pb->options.atol;
  }
  return r;
}

std::optional<double> rel(double a, double ref) {
  if (!(ref > 0.0)) return std::nullopt;
  return (a - ref) / ref;
}

// FNV-1a over the bytes of w at the sample times t_j = j·spacing (j·spacing < horizon) of the first
// few scenarios: identical across rows exactly when they see the same disturbance values there.
std::string scenario_digest(const Problem& pb, double spacing) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  auto mix = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      hash ^= b[i];
      hash *= 0x100000001b3ULL;
    }
  };
  const sim::ScenarioSource& src = *pb.scenarios;
  const int c = src.channels();
  std::vector<double> row(static_cast<std::size_t>(c));
  const long scen = std::min<long>(pb.Q, 8);
  for (long i = 0; i < scen; ++i) {
    for (long j = 0;; ++j) {
      const long k = static_cast<long>(std::floor(static_cast<double>(j) * spacing / pb.dt + 1e-9));
      if (k >= pb.steps) break;
      src.fill(i, k, 1, row);
      mix(row.data(), row.size() * sizeof(double));
    }
  }
  return core::hex16(hash);
}


double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return INFINITY;  // one of the runs diverged or failed early
  double e = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double d = std::fabs(a[k] - b[k]);
    e = std::isnan(d) ? INFINITY : std::max(e, d);
  }
  return e;
}

std::vector<TrajectoryErrors> trajectory_errors(std::span<const Checker* const> schemes, const Checker& cvode,
                                                std::span<const long> scenarios, double mu) {
  std::vector<TrajectoryErrors> errs(schemes.size());
  for (long s : scenarios) {
    std::vector<TrajectoryResult> te(schemes.size());
    TrajectoryResult tc;
    // CVODE beside the fixed-step schemes (two threads); scenarios one after the other, so at
    // most 1 + schemes full trajectories are held at once.
    tbb::parallel_invoke(
        [&] {
          for (std::size_t i = 0; i < schemes.size(); ++i) te[i] = simulate_trajectory(*schemes[i], {s, mu});
        },
        [&] { tc = simulate_trajectory(cvode, {s, mu}); });
    for (std::size_t i = 0; i < schemes.size(); ++i) {
      TrajectoryErrors& e = errs[i];
      e.f = std::max(e.f, max_abs_diff(te[i].trajectory.f, tc.trajectory.f));
      e.rocof = std::max(e.rocof, max_abs_diff(te[i].trajectory.rocof, tc.trajectory.rocof));
      e.zmax = std::max(e.zmax, max_abs_diff(te[i].trajectory.zmax, tc.trajectory.zmax));
    }
  }
  return errs;
}

}  // namespace nadir::engine::detail
