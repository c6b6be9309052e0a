#pragma once
// μ*_Q, the scenario solution (docs/method.md §6): the largest disturbance scale μ such that every one
// of Q sampled normalised disturbances keeps ρ(Ψ, 0) ≥ ε, found by a falsification-driven
// bisection, with its audit, its risk bounds (docs/method.md §7) and an optional validation.
//
// Thresholds. For scenario i, T(i) is a point of a fixed dyadic grid μ_j = j·h, h = μ_max / 2^K,
// K the smallest multiple of 3 with h ≤ tol (at most 48: μ_max/tol ≤ 2^48, checked by
// BisectOptions::validate): a grid point found feasible whose next grid point was found infeasible, so
// μ_i* ∈ [T(i), T(i) + h] when the feasible set is an interval [0, μ_i*] (docs/method.md §6). Under
// that assumption T(i) is the one boundary point of the grid, whatever search found it. When the
// set is not an interval, which boundary point T(i) is depends on the search (and, with the
// secant, on the round's bound μ̂); a refinement level that finds a grid point feasible above
// one infeasible reports that break (BisectSummary::breaks) and the convex bound is withheld.
//
// Refinement (Refinement::kSecant, the default). A scenario that falsified the bound μ̂ is refined
// from the bracket [0, μ̂] of the grid (0 is feasible: the undisturbed system was checked, μ̂ is
// not). Each level simulates a set of grid points inside the bracket at once (lanes of simulator
// blocks) and keeps the sub-bracket below the first infeasible point. The points are placed
// around a regula-falsi estimate of the root of ρ(μ) − ε from the robustness the checks at the
// bracket's ends already gave (Illinois: an end kept for a second level has its value halved),
// fanning out geometrically to the ends of the bracket, so that a good estimate closes the bracket
// in one more level and a bad one still shrinks it; a bracket of at most as many interior points
// as probes is checked point by point. A level gives each scenario at least 7 probes and, when
// few scenarios are being refined, up to refine_lanes / (scenarios) so that one level fills
// several lane vectors (one per thread). Refinement::kOctasection is the plain search: 7 probes
// per level dividing the bracket into eighths, from [0, μ_max]; T(i) then depends on scenario i
// alone. The points a level probes depend only on the scenario's own results and on the fixed
// round schedule, never on the thread count or batch size.
//
// Falsification. The bound μ̂ starts at μ_max. Scenarios are taken in rounds of fixed, growing
// sizes (1, 2, 4, … up to round_size); every scenario of a round is checked once at the bound μ̂
// of that moment, and only those that falsify it are refined (concurrently: every level checks the
// probes of all of them at once; with the secant refinement a scenario whose bracket lies above
// the (r+1)-th smallest threshold known stops there, its T cannot matter); μ̂ is the (r+1)-th
// smallest T found so far (r = discarded scenarios, 0 by default). A round of fewer than 64
// scenarios waits for the refinements before it until every open bracket is narrow; a larger
// round is checked beside their next level (taking fewer scenarios by the level's probes, at
// least half), so that both cores work while a level of a few lanes runs. A round beside a level
// is checked at the (r+1)-th smallest of the kept thresholds and the open brackets' hi − 1. A scenario feasible at a bound is feasible below it when its feasible set is an
// interval, which is what the whole pass relies on. The rounds, their sizes, the grid and the
// order of events depend only on results, never on thread count or simulator batch size, so
// every number of the result is independent of them.

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "nadir/engine/check.hpp"
#include "nadir/engine/disturbance.hpp"
#include "nadir/engine/metrics.hpp"
#include "nadir/engine/problem.hpp"

namespace nadir::engine {

/// How a falsifying scenario's threshold is searched on the grid (see above).
enum class Refinement { kSecant, kOctasection };
const char* to_string(Refinement refinement);           ///< "secant" | "octasection"
Refinement refinement_from_string(std::string_view text);  ///< InputError naming the choices

inline constexpr int kMaxCurve = 1000;                ///< largest R of --curve
inline constexpr int kMaxAuditPoints = 100000;        ///< largest K of --audit-points
inline constexpr long kMaxAuditSimulations = 1000000;  ///< largest (r + 1)·K of one audit

struct BisectOptions {
  double tol = 1e-6;         ///< absolute tolerance on μ (p.u.); grid step h ≤ tol
  double mu_max = 100.0;     ///< search cap (p.u.); a scenario feasible here has μ_i* ≥ μ_max
  double beta = 0.05;        ///< confidence parameter: statements hold with confidence 1 − β
  int discard = 0;           ///< r: μ* is the (r+1)-th smallest threshold
  int curve = -1;            ///< R ≥ 0: also report (μ*, ε) for every r = 0 … R
  int audit_points = 50;     ///< K grid points in (0, μ*] checked on the critical scenario(s)
  long validation_scenarios = 0;  ///< M fresh scenarios checked at μ* (0 = no validation; --validate M)
  int round_size = 256;      ///< largest round of the falsification pass
  bool naive = false;        ///< compute T(i) for every scenario (the oracle for tests, --all)
  Refinement refinement = Refinement::kSecant;  ///< threshold search (kOctasection: the plain one)
  int refine_lanes = 16;     ///< lanes a refinement level fills at least (8 … 256), see above
  /// Throws InputError (OptionError for a value out of its range) naming the field, the value,
  /// the rule and a hint. β's rule is validate_beta's (risk.hpp), the one for every bound.
  void validate(long Q) const;
};

/// Throws InputError when `bytes` (what `what` needs) exceed the machine's physical memory, before
/// anything is allocated: a huge Q is an error that names the sizes and `hint`, never
/// std::bad_alloc.
void require_memory(double bytes, const std::string& what, const std::string& hint = "use fewer scenarios");

/// One point of the resilience–risk trade-off.
struct CurvePoint {
  int discarded = 0;
  double mu_star = 0.0;
  long scenario = -1;        ///< the scenario whose threshold is μ* at this r
  double eps_nonconvex = 1.0;  ///< ε(r + 1; Q, β), paper's bound with support size r + 1
  double eps_discard = 1.0;  ///< convex discarding bound (assumes interval feasible sets, as eps_convex)
};

struct AuditResult {
  bool ran = false;
  bool passed = true;
  int points = 0;
  std::vector<double> infeasible_mu;  ///< grid points in (0, μ*] found infeasible (a break)
};

/// A break seen by the refinement: one level of scenario `scenario` found the grid point
/// `infeasible_mu` infeasible and the larger grid point `feasible_mu` feasible, so that scenario's
/// feasible set is not an interval (its threshold then depends on the search, docs/method.md §6).
struct RefinementBreak {
  long scenario = -1;
  double infeasible_mu = 0.0;
  double feasible_mu = 0.0;
};

struct ValidationResult {
  bool ran = false;
  bool interrupted = false;  ///< the stop flag ended it: `scenarios` counts the batches that completed
  long scenarios = 0;
  long violations = 0;
  double rate = 0.0;
  double clopper_pearson_upper = 0.0;  ///< one-sided upper bound at confidence 1 − β
};

enum class BisectStatus { kOk, kNotBinding, kInfeasibleAtZero, kInterrupted };
const char* to_string(BisectStatus status);

struct BisectSummary {
  BisectStatus status = BisectStatus::kOk;
  long Q = 0;
  double mu_star = 0.0;          ///< μ*_Q (p.u.), a grid point: μ*_Q ∈ [mu_star, mu_star + grid_step]
  double grid_step = 0.0;        ///< h
  long critical_scenario = -1;   ///< argmin T(i) (0-based; ties: smallest index)
  int support_size = 0;          ///< s*: 1 (or r + 1 with discarding), 0 when not binding
  double eps_nonconvex = 1.0;    ///< ε(s*; Q, β) of the paper's theorem
  /// 1 − β^(1/Q) (or the discarding bound); only when the audit ran and passed and the refinement
  /// saw no break
  std::optional<double> eps_convex;
  CheckResult critical_at_mu_star;   ///< verdict of the critical scenario at μ* (binding point)
  CheckResult at_zero;               ///< verdict of the undisturbed system (μ = 0)
  std::vector<double> mu_i;          ///< T(i) for every scenario (naive mode only; μ_max if ≥ μ_max)
  /// (scenario, T) of every refined scenario whose T was computed (the secant refinement stops a
  /// scenario's search as soon as it cannot be among the kept smallest thresholds).
  std::vector<std::pair<long, double>> refined;
  std::vector<CurvePoint> curve;
  AuditResult audit;
  /// Breaks the refinement saw (at most one per scenario, the first): any of them withholds
  /// eps_convex, which assumes every feasible set is an interval.
  std::vector<RefinementBreak> breaks;
  ValidationResult validation;
  long refinements = 0;            ///< scenarios refined
  long refinement_levels = 0;      ///< refinement levels run (checks of a round's probes)
  long shared_bound_rounds = 0;    ///< rounds checked at a shared bound below this run's own
  long long simulations = 0;
  long long scenario_steps = 0;
  long long full_pass_steps = 0;   ///< Q · N: what one pass of every scenario to the end costs
  double wall_seconds = 0.0;       ///< of the whole bisection (audit and validation included)
  /// The critical scenario at μ* in MW and its frequency metrics (nadir, zenith, RoCoF, f at the
  /// end, per generator); filled by describe_critical_scenario when status is kOk, empty otherwise.
  std::optional<DisturbanceSize> disturbance;
  std::optional<Metrics> metrics;
  /// The stop flag cut the metrics run short: metrics stays empty and status is kInterrupted
  /// (μ*_Q, the audit and the bounds of the completed search are kept).
  bool metrics_interrupted = false;
  /// Scenarios 0 … checked−1 are those whose rounds completed (Q unless interrupted). After an
  /// interruption mu_star is their scenario solution μ*_checked, and every risk bound is for
  /// risk_Q = checked scenarios (risk_Q = 0: no statement; eps_nonconvex = 1).
  long checked = 0;
  long risk_Q = 0;
  /// Simulations counted as violations because the state diverged (NaN/Inf) or CVODE failed,
  /// over the whole run (search, audit, validation). A solver failure below the true threshold
  /// lowers μ*: reports must say so when solver_failures > 0.
  long long diverged = 0;
  long long solver_failures = 0;
};

/// A bound the shards of one sharded bisection share (bisect_shard.hpp, docs/scale.md "Shared
/// bound"), in indices j of the bisection's grid μ_j = j·h: an upper bound on the `keep`-th
/// smallest threshold index over all Q scenarios. A shard checks each round at min(own bound,
/// j + 1) and offers its own `keep`-th smallest threshold whenever it drops. The answer does not
/// depend on it (every scenario with T ≤ j is still refined); only the cost does.
struct SharedBound {
  /// The lowest index offered so far by any shard, if any (called once per round).
  std::function<std::optional<long long>()> read;
  /// This shard's `keep`-th smallest threshold: grid index and μ (p.u.), called each time it drops.
  std::function<void(long long index, double mu)> offer;
};

/// Runs the falsification-driven bisection over scenarios 0 … Q−1 of checker.source().
/// validation_source (may be null) provides M fresh scenarios for options.validation_scenarios.
/// stop (may be null) is polled inside every simulation (a few samples of work): when set, the
/// round in progress is dropped, the run ends with status kInterrupted, and mu_star is the
/// scenario solution of the `checked` scenarios of the completed rounds (an upper bound on μ*_Q).
/// progress (may be empty) is called after each round of the falsification pass with the
/// scenarios done, Q and μ̂ then, and once at the end with (checked, Q, final μ̂): after an
/// interruption `checked` may be below the last round's count (refinements still open).
BisectSummary bisect(const Checker& checker, long Q, const BisectOptions& options,
                     const Checker* validation_checker = nullptr,
                     const std::atomic<bool>* stop = nullptr,
                     const std::function<void(long done, long total, double mu_hat)>& progress = {},
                     const SharedBound* shared = nullptr);

/// The same on a problem: scenarios 0 … Q−1 of its scenario set and, with options.validation_scenarios = M,
/// M fresh scenarios of another random stream (make_validation_scenarios); then the critical
/// scenario's disturbance size and metrics at μ* (streamed from the audit's run of it at μ*, or,
/// without an audit or when that run stopped early, one more simulation to the end).
BisectSummary bisect(const Problem& problem, const BisectOptions& options,
                     const std::atomic<bool>* stop = nullptr,
                     const std::function<void(long done, long total, double mu_hat)>& progress = {});

/// Fills s.disturbance (MW) and s.metrics (per-generator frequency metrics) from the critical
/// scenario of `problem` at s.mu_star, with one more simulation to the end; leaves them empty
/// unless s.status is kOk with a critical scenario. bisect(Problem, …) and the shard merge call it.
/// The simulation polls `stop` (as every check does); when it cuts the run short, s.metrics stays
/// empty, s.metrics_interrupted is set and s.status becomes kInterrupted.
void describe_critical_scenario(const Problem& problem, BisectSummary& s,
                                const std::atomic<bool>* stop = nullptr);

/// What a figure of a bisection shows: the critical scenario at μ*; without one (infeasible at
/// μ = 0, not binding) scenario 0 at μ = 0 or at μ_max. Simulated again, to the end.
struct CriticalResponse {
  long scenario = 0;
  double mu = 0.0;
  TrajectoryResult response;
};
/// `stop` (may be null) is polled every few samples: once set, core::Interrupted is thrown.
CriticalResponse critical_response(const Problem& problem, const BisectSummary& summary,
                                   const BisectOptions& options, const std::atomic<bool>* stop = nullptr);

}  // namespace nadir::engine
