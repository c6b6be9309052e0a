#pragma once
// One bisection across a cluster: the Q scenarios of `nadir bisect` split into N shards (scenario
// i in shard i mod N, as `nadir screen` splits its points), each shard's falsification-driven
// search run on its own, and an exact merge (docs/scale.md).
//
// Why the merge is exact. The answer of a bisection depends only on the `keep` = max(r, R) + 1
// smallest thresholds (T(i), i) in lexicographic order (T first, then the scenario index: ties go
// to the smallest index, as in the unsharded run): μ*_Q is the (r+1)-th of them, the curve reads
// the first R + 1. Every one of the global `keep` smallest is among the `keep` smallest of its own
// shard, so the union of the shards' lists holds them all. Under the assumption the whole
// bisection rests on (every scenario's feasible set in μ is an interval [0, μ_i*], docs/method.md
// §6) T(i) is the one boundary point of the fixed grid, whatever search found it, so the shards'
// thresholds are those the unsharded run finds. The merge then runs the same bisection on the
// scenarios of the union (padded with the lowest-numbered other scenarios up to `keep`, which
// cannot be among the `keep` smallest): it finds the same thresholds again, audits the critical
// scenario(s), checks the validation scenarios and computes the risk bounds for the whole Q —
// every number of the unsharded result except the cost counters (simulations, scenario-steps,
// refinements, which are sums over the shards and the merge) and the wall time.
// When a feasible set is not an interval, which boundary point a search finds may depend on the
// search, so sharded and unsharded thresholds may differ; the merge's audit of the critical
// scenario(s) checks the interval assumption where it matters and withholds the convex risk
// bound when it fails, as in an unsharded run.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "nadir/engine/bisect.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/engine/screen.hpp"
#include "nadir/sim/scenarios.hpp"

namespace nadir::engine {

/// The scenarios `ids` (ascending, distinct, each < base.count()) of another source, renumbered
/// 0 … ids.size() − 1. Thread-safe; fill_lanes maps the ids through a per-thread buffer that
/// grows once to the largest block and is then reused (no allocation in the step loop).
class SubsetSource final : public sim::ScenarioSource {
 public:
  /// `base` must outlive this source. InputError unless ids are ascending, distinct, in range.
  SubsetSource(const sim::ScenarioSource& base, std::vector<long> ids);
  long count() const override { return static_cast<long>(ids_.size()); }
  int channels() const override { return base_.channels(); }
  long steps() const override { return base_.steps(); }
  void fill(long i, long k0, long len, std::span<double> out) const override;
  bool fill_lanes(std::span<const long> scenarios, long k0, long len, double* out,
                  long stride) const override;
  /// The base source's index of scenario i of this source.
  long id(long i) const { return ids_.at(static_cast<std::size_t>(i)); }
  const std::vector<long>& ids() const { return ids_; }

 private:
  const sim::ScenarioSource& base_;
  std::vector<long> ids_;
};

/// What one shard of a sharded bisection found.
struct BisectShardResult {
  Shard shard;
  long Q = 0;                    ///< scenarios of the whole bisection
  long checked = 0;              ///< scenarios of this shard (i ≡ index mod count, i < Q)
  double mu_max = 0.0;           ///< p.u., as the options
  double grid_step = 0.0;        ///< h, p.u.
  int keep = 1;                  ///< max(discard, curve) + 1
  BisectStatus status = BisectStatus::kOk;  ///< kOk (some scenario binds), kNotBinding, kInfeasibleAtZero
  /// The shard's `keep` smallest (T, scenario) in lexicographic order, scenario numbers of the
  /// whole bisection; fewer when fewer of its scenarios bind below μ_max.
  std::vector<std::pair<double, long>> smallest;
  /// Breaks the shard's refinement saw (BisectSummary::breaks), scenario numbers of the whole
  /// bisection: the merge withholds the convex bound when any shard saw one.
  std::vector<RefinementBreak> breaks;
  long refinements = 0;
  long refinement_levels = 0;
  long shared_bound_rounds = 0;  ///< rounds checked at another shard's (lower) shared bound
  long long simulations = 0;
  long long scenario_steps = 0;
  /// Simulations of the shard counted as violations because the state diverged or CVODE failed
  /// (BisectSummary::diverged, solver_failures); the merge adds them to its own.
  long long diverged = 0;
  long long solver_failures = 0;
  double wall_seconds = 0.0;
  /// InputError unless the fields are consistent (shard valid, checked = the shard's count of Q,
  /// smallest sorted, distinct, in the shard, below μ_max, at most `keep`; breaks in the shard,
  /// each an infeasible grid point below a feasible one).
  void validate() const;
};

/// The scenarios of shard `shard` among 0 … Q−1: i with i mod count = index, ascending.
std::vector<long> shard_scenarios(long Q, const Shard& shard);

/// Runs the falsification-driven bisection on the scenarios of one shard (no audit, no
/// validation: they run once, in the merge). InputError for options the sharded run refuses
/// (--all, more shards than scenarios). With a stop, status kInterrupted (such a shard cannot be
/// merged). `shared` (may be null): a bound the shards exchange (bisect.hpp, SharedBound); with
/// it a shard may keep fewer than `keep` thresholds (those above another shard's bound cannot be
/// among the `keep` smallest of all Q), and the merge's answer is the same.
BisectShardResult bisect_shard(const Problem& problem, const BisectOptions& options,
                               const Shard& shard, const std::atomic<bool>* stop = nullptr,
                               const std::function<void(long, long, double)>& progress = {},
                               const SharedBound* shared = nullptr);

/// Checks that the shards are one bisection split into count shards: the same Q, grid and keep,
/// every shard 0 … count−1 exactly once, none interrupted. InputError naming the file (`names`,
/// one per shard) and what differs, is missing or is repeated. (The configuration itself is
/// compared by the caller through the configuration hash each shard file carries.)
void check_shards(const std::vector<BisectShardResult>& shards, const std::vector<std::string>& names,
                  const BisectOptions& options, long Q);

/// The whole answer from the shards: the result of `bisect(problem, options)` on all Q scenarios,
/// equal in every number except the cost counters (sums over the shards and the merge's own
/// checks) and the wall time (see above). Runs the audit and the validation of the options.
/// Its breaks are the union of the shards' and the merge's own (the first per scenario); any of
/// them withholds the convex bound, as in an unsharded run.
BisectSummary merge_bisect_shards(const Problem& problem, const BisectOptions& options,
                                  const std::vector<BisectShardResult>& shards,
                                  const std::atomic<bool>* stop = nullptr);

}  // namespace nadir::engine
