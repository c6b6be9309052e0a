// The stop flag (SIGINT/SIGTERM in the CLI, KeyboardInterrupt in Python) reaches every long loop,
// not only the bisection's simulations: the integrator probes of --integrator auto (in
// make_problem, and through it in screen, compare and per-bus), the worst-case certificates and
// falsifier, a scenario file being written and a one-scenario simulation. A flag set before the
// call must end each at its first poll, which the loops reach within ~10⁴ elementary steps.
#include <atomic>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "nadir/core/error.hpp"
#include "nadir/engine/bisect.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/engine/screen.hpp"
#include "nadir/engine/worst.hpp"
#include "nadir/sim/scenarios.hpp"

namespace {

using namespace nadir;
using namespace nadir::engine;
namespace fs = std::filesystem;

// ieee39 with --integrator auto: forward Euler is unusable at 5 ms (stable below 0.1 µs), so the
// rule runs exp-euler's step probes against a CVODE reference (about a second of work).
ProblemOptions ieee39_auto() {
  ProblemOptions o;
  o.case_name = "ieee39";
  o.integrator = Integrator::kAuto;
  o.horizon = 5.0;
  o.scenarios = 1;
  return o;
}

TEST(StopFlag, EndsTheIntegratorProbesOfMakeProblem) {
  std::atomic<bool> stop{true};
  ProblemOptions o = ieee39_auto();
  o.stop = &stop;
  EXPECT_THROW(make_problem(o), core::Interrupted);
  // Without the flag the same options build (the probes complete); the problem keeps no flag.
  o.stop = nullptr;
  const Problem pb = make_problem(o);
  EXPECT_EQ(pb.options.stop, nullptr);
}

// A point whose probes were stopped is an unfinished point (not a failed or bad one).
TEST(StopFlag, EndsAScreenPointInItsIntegratorProbesAsInterrupted) {
  std::atomic<bool> stop{true};
  const PointSet ps = grid_points({parse_vary("inertia_scale=1:1:1")});
  BisectOptions bo;
  const PointResult r = screen_point(ieee39_auto(), ps, 0, bo, &stop);
  EXPECT_EQ(r.status, PointStatus::kInterrupted);
}

TEST(StopFlag, EndsTheWorstCasePipelineWithoutABound) {
  ProblemOptions o;
  o.case_name = "ieee9";
  o.scenarios = 1;
  const Problem pb = make_problem(o);
  std::atomic<bool> stop{true};
  WorstOptions wo;
  wo.stop = &stop;
  const WorstSummary w = run_worst(pb, wo);
  EXPECT_TRUE(w.interrupted);
  EXPECT_FALSE(w.falsifier_ran);
  CertificateOptions co;
  co.stop = &stop;
  EXPECT_THROW(certify(pb, co), core::Interrupted);
  FalsifierOptions fo;
  fo.stop = &stop;
  EXPECT_THROW(falsify(pb, fo), core::Interrupted);
}

TEST(StopFlag, EndsASimulationAndAScenarioFileLeavingNoFile) {
  ProblemOptions o;
  o.case_name = "ieee9";
  o.scenarios = 100;
  o.horizon = 60.0;
  const Problem pb = make_problem(o);
  std::atomic<bool> stop{true};
  EXPECT_THROW(simulate(pb, 0, 0.1, &stop), core::Interrupted);
  const fs::path dir = fs::temp_directory_path() / ("nadir_stop_flag_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const char* name : {"w.npy", "w.csv"}) {
    const fs::path f = dir / name;
    EXPECT_THROW(sim::write_scenarios(f.string(), *pb.scenarios, 0, pb.Q, &stop), core::Interrupted);
    EXPECT_FALSE(fs::exists(f)) << name;
  }
  EXPECT_TRUE(fs::is_empty(dir)) << "no temporary file is left";
  fs::remove_all(dir);
  stop = false;
  EXPECT_GT(simulate(pb, 0, 0.1, &stop).trajectory.samples(), 0);
}

// The critical scenario's metrics run after the search (one simulation to the end: ~20 s of CPU
// under CVODE on ieee39) polls the flag as every check does. A stop there keeps μ*_Q and the
// search's bounds, gives no metrics and makes the status interrupted (exit 130 in the CLI).
TEST(StopFlag, EndsTheCriticalScenariosMetricsRunKeepingTheSearch) {
  ProblemOptions o;
  o.case_name = "ieee9";
  o.scenarios = 20;
  o.horizon = 10.0;
  const Problem pb = make_problem(o);
  const BisectSummary done = bisect(pb, BisectOptions{});
  ASSERT_EQ(done.status, BisectStatus::kOk);
  ASSERT_TRUE(done.metrics);
  o.integrator = Integrator::kCvode;  // the same summary described under CVODE: its per-sample poll
  const Problem cvode = make_problem(o);
  for (const Problem* p : {&pb, &cvode}) {
    BisectSummary s = done;
    s.metrics.reset();
    std::atomic<bool> stop{true};
    describe_critical_scenario(*p, s, &stop);
    EXPECT_TRUE(s.metrics_interrupted);
    EXPECT_FALSE(s.metrics);
    EXPECT_EQ(s.status, BisectStatus::kInterrupted);
    EXPECT_EQ(s.mu_star, done.mu_star);
    EXPECT_EQ(s.eps_convex, done.eps_convex);
    stop = false;  // the same call without the flag: the run completes
    s = done;
    s.metrics.reset();
    describe_critical_scenario(*p, s, &stop);
    EXPECT_FALSE(s.metrics_interrupted);
    EXPECT_TRUE(s.metrics);
    EXPECT_EQ(s.status, BisectStatus::kOk);
  }
}

}  // namespace
