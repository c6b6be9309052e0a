#pragma once
// Discretisation study (`nadir compare`): how much of μ*_Q is physics and how much is the Euler
// step Δt, measured against the CVODE reference (docs/method.md §3) on one scenario set.
//
// Every Δt runs each fixed-step integrator of CompareOptions::integrators (forward Euler, the
// paper's model, and exponential Euler, stable at any step) on the same scenarios.
//
// Two modes:
//   kFixed (default): the disturbance *process* is held fixed. Every scenario is one value per
//     hold interval of length h (default: the largest Δt of the list, which must be a whole
//     multiple of every Δt); the same Q scenarios w^i(t) are expanded onto the sample grid of
//     each Δt, so differences between rows are the effect of the step alone. The CVODE
//     reference is sampled at the finest Δt of the list (the closest to continuous monitoring),
//     so a row's error of μ*_Q is the total effect of the step: Euler integration error plus the
//     spec being sampled at Δt. The trajectory errors (Euler against CVODE sampled at the same
//     t_k) are the integration error alone.
//   kFollowsDt (`--hold-follows-dt`, the paper's set-up): w is redrawn every step (h = Δt), so
//     the disturbance process itself changes with Δt. Every row then also has CVODE run on that
//     row's own scenarios and grid: Euler − CVODE at the same Δt is the discretisation effect,
//     and CVODE(Δt) against CVODE at the largest Δt is the effect of the changed process.
//
// Thresholds μ_i* lie on the fixed dyadic grid of `bisect` (μ_j = j·h_μ, h_μ = μ_max·2^−K): the
// first run of the study uses bisect()'s naive mode, the later runs a warm-started search (gallop
// from the previous run's threshold, then bisection) on the same grid, which finds the same grid
// point whenever the feasible set is an interval [0, μ_i*] (docs/method.md §6). Every number is
// independent of the thread count (fixed rounds, fixed grid).
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "nadir/engine/problem.hpp"
#include "nadir/sim/scenarios.hpp"
#include "nadir/sim/stability.hpp"

namespace nadir::engine {

/// How the disturbance process relates to Δt.
enum class HoldMode { kFixed, kFollowsDt };
const char* to_string(HoldMode mode);                 ///< "fixed" | "follows_dt"
HoldMode hold_mode_from_string(std::string_view text);  ///< InputError for anything else

struct CompareOptions {
  std::vector<double> dt_list;           ///< Δt values (s), > 0, distinct; studied largest first;
                                         ///< empty = the case's Δt and 1/2, 1/5, 1/10 of it
  double hold = 0.0;                     ///< h (s) in kFixed; 0 = the largest Δt. Ignored in kFollowsDt
  HoldMode hold_mode = HoldMode::kFixed;
  std::vector<double> rtol_list = {1e-6, 1e-8, 1e-10};  ///< CVODE tolerances; the smallest is the reference
  double atol_at_tightest = 1e-12;       ///< atol paired with the smallest rtol; others scale with rtol
  double mu = 0.0;                       ///< μ (p.u.) of the trajectory errors; 0 = the reference μ*_Q
  double within = 0.01;                  ///< relative error defining "within" (1 %)
  bool cvode_each_dt = false;            ///< kFixed: also CVODE sampled at every Δt (integration-only μ error)
  double tol = 1e-6;                     ///< threshold grid step bound (p.u.), as bisect
  double mu_max = 100.0;                 ///< search cap (p.u.), as bisect
  /// The fixed-step integrators studied at every Δt, each at most once: kEuler (the paper's
  /// model) and/or kExpEuler; CVODE is always the reference. exp-euler is dropped with a warning
  /// when the case has too many states for it (sim::ExpEulerOptions::max_states).
  std::vector<Integrator> integrators = {Integrator::kEuler, Integrator::kExpEuler};
  void validate() const;                 ///< InputError naming field, value, rule and hint
};

/// Status of one threshold run (a set of μ_i* for one integrator, Δt and tolerance).
enum class RunStatus { kOk, kNotBinding, kInfeasibleAtZero, kUnstable, kInterrupted, kSkipped };
const char* to_string(RunStatus status);

/// μ_i* of every scenario for one integrator at one Δt.
struct ThresholdRun {
  RunStatus status = RunStatus::kSkipped;
  double dt = 0.0;                    ///< sampling step of the spec (s)
  double rtol = 0.0, atol = 0.0;      ///< CVODE tolerances (0 for Euler)
  double mu_star = 0.0;               ///< min_i μ_i* (p.u.); μ_max when nothing binds
  long critical = -1;                 ///< argmin (smallest index on ties); −1 when none
  std::vector<double> mu_i;           ///< per scenario, grid points (μ_max when ≥ μ_max)
  double median = 0.0;                ///< median of mu_i
  std::string binding_subformula;     ///< binding named sub-formula of the critical scenario at μ*
  int binding_generator_bus = -1;     ///< its generator bus (external id), −1 unknown
  double binding_time = -1.0;         ///< s, −1 unknown
  long long simulations = 0, scenario_steps = 0;
  double wall_seconds = 0.0;
  /// The run finished with thresholds (ok or not binding): mu_star, median and mu_i mean something.
  bool has_mu_star() const {
    return (status == RunStatus::kOk || status == RunStatus::kNotBinding) && !mu_i.empty();
  }
};

/// One tolerance of the CVODE reference study.
struct ReferencePoint {
  ThresholdRun run;
  std::optional<double> rel_change_mu_star;  ///< (μ*_Q(rtol) − μ*_Q(previous rtol)) / μ*_Q(previous)
  std::optional<double> max_rel_change_mu_i; ///< max_i |μ_i*(rtol) − μ_i*(previous)| / μ_i*(previous)
};

/// A fixed-step integrator other than Euler (exp-euler) at one Δt, against the reference exactly
/// as CompareRow's Euler fields are.
struct SchemeRow {
  ThresholdRun run;
  std::optional<double> rel_err_mu_star, rel_err_median, rel_err_mu_star_same_dt;
  std::optional<double> err_f, err_rocof, err_zmax, local_order;
};

/// One Δt of the study.
struct CompareRow {
  double dt = 0.0;
  long steps = 0;                     ///< N = horizon / Δt
  long hold_steps = 1;                ///< h / Δt
  sim::EulerStability stability;
  ThresholdRun euler;                 ///< status kUnstable when Euler is unstable at Δt, kSkipped
                                      ///< when Euler is not among CompareOptions::integrators
  std::optional<ThresholdRun> cvode;  ///< CVODE on this row's scenarios and grid (kFollowsDt, or cvode_each_dt)
  // Relative errors of Euler (signed): in kFixed against the reference (total effect of Δt), in
  // kFollowsDt against this row's CVODE (discretisation at the same process).
  std::optional<double> rel_err_mu_star, rel_err_median;
  // kFixed with cvode_each_dt: Euler against CVODE at the same Δt (integration error alone).
  std::optional<double> rel_err_mu_star_same_dt;
  // kFollowsDt: this row's CVODE μ*_Q against the first row's (effect of the changed process).
  std::optional<double> process_effect;
  // Max |Euler − CVODE| over the samples of the trajectory scenarios at μ = trajectory_mu, both
  // sampled at this Δt (CVODE at the reference tolerance): the integration error alone.
  std::optional<double> err_f;        ///< Hz
  std::optional<double> err_rocof;    ///< Hz/s
  std::optional<double> err_zmax;     ///< rad
  std::optional<double> local_order;  ///< log(err_f/err_f(previous row)) / log(Δt/Δt(previous))
  std::string scenario_digest;        ///< FNV-1a of w(t) at the hold-interval starts: equal across rows in kFixed
  /// Exponential Euler on the same scenarios and grid (when studied); never unstable.
  std::optional<SchemeRow> exp_euler;
  double wall_seconds = 0.0;          ///< this row's fixed-step thresholds and trajectories
};

enum class CompareStatus { kOk, kInfeasibleAtZero, kInterrupted };
const char* to_string(CompareStatus status);

struct CompareSummary {
  CompareStatus status = CompareStatus::kOk;
  HoldMode mode = HoldMode::kFixed;
  double hold = 0.0;                  ///< h (s) in kFixed; 0 in kFollowsDt
  long Q = 0;
  double horizon = 0.0;               ///< s, the same for every row
  double grid_step = 0.0;             ///< h_μ of the threshold grid
  double reference_dt = 0.0;          ///< sampling step of the reference study
  std::vector<ReferencePoint> reference;  ///< rtol loosest → tightest; the last is the reference
  std::vector<CompareRow> rows;       ///< Δt largest → smallest
  std::vector<long> trajectory_scenarios;  ///< critical scenarios of every run (sorted, unique)
  double trajectory_mu = 0.0;
  std::optional<double> fitted_order; ///< least-squares slope of log err_f against log Δt
  std::optional<double> largest_dt_within;  ///< largest Δt such that it and every finer row are within
  std::optional<double> exp_euler_fitted_order;       ///< the same two for exp-euler
  std::optional<double> exp_euler_largest_dt_within;
  std::vector<std::string> warnings;
  std::vector<std::string> problem_warnings;  ///< from building the problems (clipped windows, case)
  double wall_seconds = 0.0;
};

/// Progress: (what is running, e.g. "euler dt 0.1", rounds done).
using CompareProgress = std::function<void(const std::string& stage)>;

/// Runs the study for the problem template `base` (case, settings, horizon, spec, scenarios; its
/// dt, hold, integrator and tolerances are replaced per run). stop (may be null) is polled between
/// rounds: the study then ends with status kInterrupted, unfinished runs kInterrupted/kSkipped.
/// InputError for bad options (a Δt that does not divide the hold, a scenario file in kFollowsDt…).
CompareSummary compare(const ProblemOptions& base, const CompareOptions& options,
                       const std::atomic<bool>* stop = nullptr, const CompareProgress& progress = {});

/// The problem of the study's first row at the case's defaults (one random scenario, the largest
/// Δt of the list, or the case's): what a report of the study names as case, spec and horizon.
Problem compare_probe(const ProblemOptions& base, const CompareOptions& options);

/// Least-squares slope of log(err) against log(dt) over the pairs with err > 0 and dt > 0;
/// nullopt with fewer than two such pairs (or all dt equal).
std::optional<double> fit_order(std::span<const double> dts, std::span<const double> errs);

/// Median (mean of the two middle values for an even count); 0 for an empty list.
double median(std::vector<double> values);

/// A view of `base` (one value per hold interval, base->steps() intervals) on a grid `ratio`
/// times finer with `steps` steps: w_k = base w_{⌊k/ratio⌋}. steps ≤ ratio·base->steps().
std::unique_ptr<sim::ScenarioSource> expand_hold(std::shared_ptr<const sim::ScenarioSource> base,
                                                 long ratio, long steps);

}  // namespace nadir::engine
