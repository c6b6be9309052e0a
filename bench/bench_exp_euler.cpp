// Forward Euler against exponential Euler (docs/model.md "Which integrator"): scenario-steps per
// second and simulated seconds per second of the batched simulators driving the monitor of each
// case's default spec (uk at 50 Hz, ercot for the 60 Hz ieee39), on
// ieee9 (the paper's scaling, f_s = 10 Hz), the built-in physical ieee39 (60 Hz) and MATPOWER
// case118 (physical import scaling, f_s = 60 Hz), on 1 and 2 threads.
//
//   build/bin/bench_exp_euler --benchmark_out=expeuler.json --benchmark_out_format=json
//
// Each scheme runs at the step it can use: exp-euler at 5 ms; forward Euler at 5 ms when it is
// stable there, else at 0.9 × its largest stable step. μ is small enough that no scenario stops
// early, so every run is a full pass over the horizon (10 s, Q = 128: two blocks per thread), cut
// to 2000 steps where the step is shorter than 5 ms (the physical cases' Euler steps are below a
// microsecond: 10 s would be 10⁸ steps; the rate per step does not depend on the horizon).
// `sim_seconds_per_s` = scenario-steps/s × Δt: the speed of the same study at each scheme's step.
// Rates are per CPU second of the process (MeasureProcessCPUTime, no UseRealTime), i.e. per
// thread: on a machine shared with other jobs they stay meaningful where wall-clock rates do not.
// Arguments: case (0 ieee9, 1 ieee39, 2 case118), scheme (0 euler, 1 exp-euler), threads, batch
// (0: the default 64).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <span>
#include <string>

#include <tbb/global_control.h>

#include "nadir/engine/check.hpp"
#include "nadir/engine/problem.hpp"

namespace {

using namespace nadir;

struct BenchCase {
  const char* label;
  std::string file;  // built-in name or MATPOWER file
  double f_s;        // 0: the case's own
};

const BenchCase& bench_case(int i) {
  static const BenchCase cases[] = {
      {"ieee9", "ieee9", 0.0},
      {"ieee39", "ieee39", 0.0},
      {"case118", std::string(NADIR_DATA_DIR) + "/matpower/case118.m", 60.0},
  };
  return cases[i];
}

void BM_Scheme(benchmark::State& state) {
  const BenchCase& bc = bench_case(static_cast<int>(state.range(0)));
  const bool exp = state.range(1) == 1;
  const int threads = static_cast<int>(state.range(2));
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
  engine::ProblemOptions o;
  o.case_name = bc.file;
  if (bc.f_s > 0.0) o.settings.emplace_back("f_s", bc.f_s);
  o.integrator = exp ? engine::Integrator::kExpEuler : engine::Integrator::kEuler;
  o.scenarios = 128;
  double dt = 0.005;
  {
    engine::ProblemOptions p = o;
    p.dt = dt;
    p.horizon = 1.0;
    const engine::Problem probe = engine::make_problem(p);
    if (!exp && !probe.stability.stable) dt = 0.9 * probe.stability.max_stable_dt;
  }
  const long steps = std::min(2000L, std::lround(std::ceil(10.0 / dt)));
  o.dt = dt;
  o.horizon = dt * static_cast<double>(steps);
  std::unique_ptr<engine::Problem> pbp;
  std::unique_ptr<engine::Checker> checker;
  try {
    pbp = std::make_unique<engine::Problem>(engine::make_problem(o));
    if (state.range(3) > 0) pbp->check.euler.batch_size = static_cast<int>(state.range(3));
    checker = pbp->make_checker();
    // The monitors are sized on first use: one untimed check of a single scenario.
    const sim::LaneJob probe{0, 1e-3};
    engine::CheckResult r;
    (void)checker->check(std::span<const sim::LaneJob>(&probe, 1), std::span<engine::CheckResult>(&r, 1));
  } catch (const std::exception& e) {
    // e.g. forward Euler on ieee39 at its 0.05 µs step: the monitor of ercot's 90 s windows would
    // need terabytes at that sampling, so the study cannot run at all.
    state.SkipWithError(e.what());
    for (auto _ : state) {
    }
    return;
  }
  const engine::Problem& pb = *pbp;
  std::vector<sim::LaneJob> jobs;
  for (long i = 0; i < pb.Q; ++i) jobs.push_back({i, 1e-3});
  std::vector<engine::CheckResult> res(jobs.size());
  long long total = 0;
  for (auto _ : state) {
    total += checker->check(jobs, res).scenario_steps;
    benchmark::DoNotOptimize(res.data());
  }
  for (const auto& r : res)
    if (!r.feasible) state.SkipWithError("a scenario was infeasible: the bench would stop early");
  state.SetLabel(std::string(bc.label) + (exp ? " exp-euler" : " euler") + " dt " + std::to_string(dt));
  state.counters["scenario_steps_per_s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
  state.counters["sim_seconds_per_s"] =
      benchmark::Counter(static_cast<double>(total) * dt, benchmark::Counter::kIsRate);
  state.counters["dt_ms"] = 1e3 * dt;
  state.counters["states"] = pb.build.model.nx;
  state.counters["threads"] = threads;
}

}  // namespace

BENCHMARK(BM_Scheme)
    ->ArgsProduct({{0, 1, 2}, {0, 1}, {1, 2}, {0}})
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Scheme)
    ->ArgsProduct({{1}, {1}, {1}, {8, 16, 32, 128}})
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
