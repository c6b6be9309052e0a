#pragma once
// Feasibility checks: simulate scenario i at disturbance scale μ, stream the outputs into the STL
// monitor and stop as soon as the verdict ρ(Ψ, 0) ≥ ε (feasible) or < ε (infeasible) is certain.
// Many checks run at once: lanes of a batched fixed-step simulator (forward or exponential Euler),
// or one CVODE instance per worker.
#include <atomic>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "nadir/sim/cvode.hpp"
#include "nadir/sim/euler.hpp"
#include "nadir/sim/exp_euler.hpp"
#include "nadir/sim/lure.hpp"
#include "nadir/sim/scenarios.hpp"
#include "nadir/stl/monitor.hpp"
#include "nadir/stl/program.hpp"
#include "nadir/stl/spec.hpp"

namespace nadir::engine {

/// Which integrator produces the trajectories: forward Euler (the paper's discrete model), CVODE
/// (the continuous-time reference) or exponential Euler (exact linear part, stable at any step:
/// for stiff physical cases; docs/model.md "Which integrator"). kAuto is a request, resolved by
/// make_problem with choose_integrator (integrator_choice.hpp); no checker runs with kAuto.
enum class Integrator { kEuler, kCvode, kExpEuler, kAuto };
const char* to_string(Integrator integrator);  ///< "euler" | "cvode" | "exp-euler" | "auto"
/// Inverse of to_string (exact); InputError naming the valid names otherwise.
Integrator integrator_from_string(std::string_view text);
/// The names accepted by integrator_from_string, in enum order.
std::vector<std::string> integrator_names();
/// True for the batched fixed-step integrators (Euler, exp-euler), false for CVODE and kAuto.
inline bool is_fixed_step(Integrator integrator) {
  return integrator == Integrator::kEuler || integrator == Integrator::kExpEuler;
}

/// The batched simulator of a fixed-step integrator (kEuler or kExpEuler; logic_error otherwise).
std::unique_ptr<sim::LaneSimulator> make_lane_simulator(const sim::LureModel& model, Integrator integrator,
                                                        const sim::EulerOptions& options);

struct CheckOptions {
  Integrator integrator = Integrator::kEuler;
  double eps = 0.0;          ///< robustness margin ε: feasible ⇔ ρ(Ψ, 0) ≥ ε
  bool early_stop = true;    ///< stop a simulation once its verdict is certain
  sim::EulerOptions euler;   ///< dt and steps are the problem's (every integrator); batch_size etc.
  sim::CvodeOptions cvode;   ///< tolerances of the reference
  long hold_steps = 1;       ///< hint for CVODE: w changes only at multiples of this
  /// Polled while simulating (Euler: every check_interval samples of every lane; CVODE: every
  /// sample): once it is set, every running simulation ends at once with status "interrupted",
  /// whose verdict means nothing. Null: never interrupted.
  const std::atomic<bool>* stop = nullptr;
  void validate() const;
};

/// Verdict of one simulation.
/// How one check ended. Diverged and failed runs count as infeasible; an interrupted one's verdict
/// means nothing.
enum class CheckStatus {
  kOk,            ///< the verdict holds
  kDiverged,      ///< a state became NaN or ±∞
  kSolverFailed,  ///< CVODE failed (CheckResult::message says why)
  kInterrupted    ///< the stop flag ended it
};
const char* to_string(CheckStatus status);  ///< "ok", "diverged", "cvode_failed", "interrupted"

struct CheckResult {
  bool feasible = false;
  double rho_lower = 0.0;    ///< ρ(Ψ, 0) ≥ rho_lower (equal to rho_upper when run to the end)
  double rho_upper = 0.0;    ///< ρ(Ψ, 0) ≤ rho_upper
  stl::Decision decision;    ///< binding named sub-formula, generator instance and sample
  long samples = 0;          ///< samples simulated before the verdict was certain
  CheckStatus status = CheckStatus::kOk;
  std::string message;       ///< kSolverFailed: CVODE's message
  /// Each named sub-formula's ρ (stl::Program::subformula_names(), min over instances) when a
  /// fixed-step check found the lane feasible after all its samples (exact values; the secant
  /// refinement's estimate uses them); empty otherwise.
  std::vector<double> subformula_rho;
  bool ok() const { return status == CheckStatus::kOk; }
  bool interrupted() const { return status == CheckStatus::kInterrupted; }
  bool solver_failed() const { return status == CheckStatus::kSolverFailed; }
  /// The status as reports print it: "ok", "diverged", "cvode_failed: <message>", "interrupted".
  std::string status_text() const;
};

/// Counters, summed over all checks so far.
struct CheckCounters {
  long long simulations = 0;
  long long scenario_steps = 0;
  double busy_seconds = 0.0;  ///< fixed-step: sim::EulerCounters::busy_seconds (0 for CVODE)
  long long diverged = 0;         ///< simulations whose state became NaN/Inf (counted infeasible)
  long long solver_failures = 0;  ///< CVODE runs that failed (counted infeasible)
  CheckCounters& operator+=(const CheckCounters& c) {
    simulations += c.simulations;
    scenario_steps += c.scenario_steps;
    busy_seconds += c.busy_seconds;
    diverged += c.diverged;
    solver_failures += c.solver_failures;
    return *this;
  }
};

class MonitorPool;  // check.cpp: the STL monitors a Checker keeps for its workers
class MetricsAccumulator;  // metrics.hpp

/// One job of a check whose samples also stream into a metrics accumulator, as
/// simulate_metrics would feed it (the same samples, bit for bit: lanes do not depend on their
/// block). The accumulator holds a whole run only when that job's check ran all N + 1 samples
/// (CheckResult::samples; a verdict certain earlier stops it, as any other job).
struct MetricsTap {
  std::size_t job = 0;                 ///< index into the check's jobs
  MetricsAccumulator* acc = nullptr;   ///< null: no tap
};

/// Runs checks for one problem (model, spec program, scenarios). Immutable; thread-safe calls.
/// The STL monitors of the Euler workers are kept between calls (a refinement makes hundreds of
/// small checks): one is built per concurrently running worker, on first use, and reused.
class Checker {
 public:
  /// The model, program and source must outlive the checker.
  Checker(const sim::LureModel& model, const stl::Program& program,
          const sim::ScenarioSource& source, const CheckOptions& options);
  ~Checker();

  /// results[j] = verdict of jobs[j]. Parallel (oneTBB); identical for any thread count.
  CheckCounters check(std::span<const sim::LaneJob> jobs, std::span<CheckResult> results) const;
  /// The same, also streaming jobs[tap.job]'s samples into tap.acc (the audit's run of the
  /// critical scenario at μ* gives its metrics this way, without a simulation of its own).
  CheckCounters check(std::span<const sim::LaneJob> jobs, std::span<CheckResult> results,
                      const MetricsTap& tap) const;

  const CheckOptions& options() const { return options_; }
  const sim::LureModel& model() const { return model_; }
  const stl::Program& program() const { return program_; }
  const sim::ScenarioSource& source() const { return source_; }
  /// The fixed-step simulator (Euler or exp-euler); null for CVODE.
  const sim::LaneSimulator* lane_simulator() const { return lanes_.get(); }

 private:
  const sim::LureModel& model_;
  const stl::Program& program_;
  const sim::ScenarioSource& source_;
  CheckOptions options_;
  std::unique_ptr<sim::LaneSimulator> lanes_;  // Euler or exp-euler; null for CVODE
  std::unique_ptr<MonitorPool> monitors_;      // with lanes_
};

/// Trajectory of one scenario at one μ (for `nadir simulate`, plots and binding details):
/// per sample k = 0 … N the signals f_g, rocof_g (g < m), zmax, and w_c (c < channels).
struct Trajectory {
  double dt = 0.0;
  std::vector<double> f, rocof;  ///< (N+1) × m, row-major
  std::vector<double> zmax;      ///< N+1
  std::vector<double> w;         ///< N × channels (normalised, unscaled by μ)
  long samples() const { return static_cast<long>(zmax.size()); }
};

/// Simulates one job to the end (no early stop), keeping the trajectory and the full monitor
/// verdict (every named sub-formula's value).
struct TrajectoryResult {
  Trajectory trajectory;
  CheckResult verdict;
  std::vector<double> subformula_rho;  ///< per named sub-formula, ρ at sample 0
};
/// With the checker's CheckOptions::stop set, a run ends within a few samples with verdict status
/// kInterrupted (the trajectory then stops there).
TrajectoryResult simulate_trajectory(const Checker& checker, const sim::LaneJob& job);
/// The same without keeping the trajectory (verdict and sub-formula values only; memory O(1) in
/// the horizon).
TrajectoryResult simulate_to_end(const Checker& checker, const sim::LaneJob& job);

}  // namespace nadir::engine
