// Sharded bisection and its exact merge (see bisect_shard.hpp for why the merge is exact).
#include "nadir/engine/bisect_shard.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "nadir/engine/error.hpp"
#include "nadir/engine/risk.hpp"

namespace nadir::engine {

// ---- SubsetSource ---------------------------------------------------------------------------

SubsetSource::SubsetSource(const sim::ScenarioSource& base, std::vector<long> ids)
    : base_(base), ids_(std::move(ids)) {
  for (std::size_t k = 0; k < ids_.size(); ++k) {
    if (ids_[k] < 0 || ids_[k] >= base_.count())
      throw InputError("scenario subset: scenario " + std::to_string(ids_[k]) + " is not in 0 … " +
                       std::to_string(base_.count() - 1));
    if (k > 0 && ids_[k] <= ids_[k - 1])
      throw InputError("scenario subset: scenarios must be ascending and distinct (" +
                       std::to_string(ids_[k - 1]) + " before " + std::to_string(ids_[k]) + ")");
  }
}

void SubsetSource::fill(long i, long k0, long len, std::span<double> out) const {
  if (i < 0 || i >= count()) throw std::out_of_range("SubsetSource::fill: scenario out of range");
  base_.fill(ids_[static_cast<std::size_t>(i)], k0, len, out);
}

bool SubsetSource::fill_lanes(std::span<const long> scenarios, long k0, long len, double* out,
                              long stride) const {
  // One buffer per thread: a block's scenario numbers mapped to the base's. It grows to the
  // largest block once and is reused, so the step loop does not allocate.
  thread_local std::vector<long> mapped;
  mapped.resize(scenarios.size());
  for (std::size_t l = 0; l < scenarios.size(); ++l) {
    const long i = scenarios[l];
    if (i < 0 || i >= count()) throw std::out_of_range("SubsetSource::fill_lanes: scenario out of range");
    mapped[l] = ids_[static_cast<std::size_t>(i)];
  }
  return base_.fill_lanes(mapped, k0, len, out, stride);
}

// ---- Shards ---------------------------------------------------------------------------------

std::vector<long> shard_scenarios(long Q, const Shard& shard) {
  shard.validate();
  std::vector<long> ids;
  for (long i = shard.index; i < Q; i += shard.count) ids.push_back(i);
  return ids;
}

namespace {

long shard_size(long Q, const Shard& s) { return Q > s.index ? (Q - s.index + s.count - 1) / s.count : 0; }

std::string shard_name(const Shard& s) { return std::to_string(s.index) + "/" + std::to_string(s.count); }

}  // namespace

void BisectShardResult::validate() const {
  shard.validate();
  const std::string what = "bisect shard " + shard_name(shard) + ": ";
  if (Q < 1) throw InputError(what + "Q = " + std::to_string(Q) + " must be ≥ 1");
  if (checked != shard_size(Q, shard))
    throw InputError(what + "checked = " + std::to_string(checked) + " scenarios, but shard " +
                     shard_name(shard) + " of Q = " + std::to_string(Q) + " has " +
                     std::to_string(shard_size(Q, shard)));
  if (keep < 1) throw InputError(what + "keep = " + std::to_string(keep) + " must be ≥ 1");
  if (!(grid_step > 0.0) || !(mu_max > 0.0) || !std::isfinite(mu_max))
    throw InputError(what + "grid_step and mu_max must be positive and finite");
  if (static_cast<long>(smallest.size()) > keep)
    throw InputError(what + std::to_string(smallest.size()) + " thresholds, more than keep = " + std::to_string(keep));
  for (std::size_t k = 0; k < smallest.size(); ++k) {
    const auto& [t, i] = smallest[k];
    if (i < 0 || i >= Q || i % shard.count != shard.index)
      throw InputError(what + "scenario " + std::to_string(i) + " does not belong to this shard");
    if (!(t >= 0.0) || !(t < mu_max))
      throw InputError(what + "threshold of scenario " + std::to_string(i) + " is not in [0, mu_max)");
    if (k > 0 && !(smallest[k - 1] < smallest[k]))
      throw InputError(what + "thresholds are not sorted by (threshold, scenario)");
  }
  for (const RefinementBreak& b : breaks) {
    if (b.scenario < 0 || b.scenario >= Q || b.scenario % shard.count != shard.index)
      throw InputError(what + "break of scenario " + std::to_string(b.scenario) + ", which does not belong to this shard");
    if (!(b.infeasible_mu >= 0.0) || !(b.feasible_mu > b.infeasible_mu) || !(b.feasible_mu <= mu_max))
      throw InputError(what + "break of scenario " + std::to_string(b.scenario) +
                       " is not an infeasible grid point below a feasible one in [0, mu_max]");
  }
  if (refinements < 0 || refinement_levels < 0 || diverged < 0 || solver_failures < 0)
    throw InputError(what + "refinement and failure counts must be ≥ 0");
}

BisectShardResult bisect_shard(const Problem& problem, const BisectOptions& options, const Shard& shard,
                               const std::atomic<bool>* stop,
                               const std::function<void(long, long, double)>& progress,
                               const SharedBound* shared) {
  shard.validate();
  if (options.naive)
    throw InputError("--shard with --all: every threshold of a sharded run is not kept; run --all unsharded");
  if (shard.count > problem.Q)
    throw InputError("--shard " + shard_name(shard) + ": more shards than scenarios (Q = " +
                     std::to_string(problem.Q) + "); use at most " + std::to_string(problem.Q) + " shards");
  options.validate(problem.Q);
  const SubsetSource subset(*problem.scenarios, shard_scenarios(problem.Q, shard));
  const Checker checker(problem.build.model, *problem.program, subset, problem.check);
  BisectOptions o = options;
  o.audit_points = 0;  // the audit and the validation run once, in the merge
  o.validation_scenarios = 0;
  // A shard's own (r+1)-th smallest is not the answer's: keep every threshold the merge may need.
  const int keep = std::max(options.discard, options.curve) + 1;
  o.curve = keep - 1;
  o.discard = std::min<int>(options.discard, static_cast<int>(subset.count()) - 1);
  if (o.curve > subset.count() - 1) o.curve = static_cast<int>(subset.count()) - 1;
  // A shard with fewer than `keep` scenarios keeps all of them: its bound then is not one of the
  // whole bisection's `keep`-th smallest, so it reads the shared bound but offers none.
  SharedBound reader;
  if (shared != nullptr) reader.read = shared->read;
  const bool full_keep = std::max(o.discard, o.curve) + 1 == keep;
  const SharedBound* exchange = shared == nullptr ? nullptr : (full_keep ? shared : &reader);
  const BisectSummary s = bisect(checker, subset.count(), o, nullptr, stop, progress, exchange);

  BisectShardResult r;
  r.shard = shard;
  r.Q = problem.Q;
  r.checked = subset.count();
  r.mu_max = options.mu_max;
  r.grid_step = s.grid_step;
  r.keep = keep;
  r.status = s.status == BisectStatus::kOk || s.status == BisectStatus::kNotBinding
                 ? (s.refined.empty() ? BisectStatus::kNotBinding : BisectStatus::kOk)
                 : s.status;
  for (const auto& [i, t] : s.refined)
    if (t < options.mu_max) r.smallest.emplace_back(t, subset.id(i));
  std::sort(r.smallest.begin(), r.smallest.end());
  if (static_cast<int>(r.smallest.size()) > keep) r.smallest.resize(static_cast<std::size_t>(keep));
  r.breaks = s.breaks;
  for (RefinementBreak& b : r.breaks) b.scenario = subset.id(b.scenario);
  r.refinements = s.refinements;
  r.refinement_levels = s.refinement_levels;
  r.shared_bound_rounds = s.shared_bound_rounds;
  r.simulations = s.simulations;
  r.scenario_steps = s.scenario_steps;
  r.diverged = s.diverged;
  r.solver_failures = s.solver_failures;
  r.wall_seconds = s.wall_seconds;
  return r;
}

void check_shards(const std::vector<BisectShardResult>& shards, const std::vector<std::string>& names,
                  const BisectOptions& options, long Q) {
  if (shards.empty()) throw InputError("merge: no bisect shards given");
  const long count = shards.front().shard.count;
  std::vector<int> seen(static_cast<std::size_t>(std::max<long>(count, 1)), -1);
  const int keep = std::max(options.discard, options.curve) + 1;
  for (std::size_t k = 0; k < shards.size(); ++k) {
    const BisectShardResult& s = shards[k];
    const std::string& name = names.at(k);
    if (s.shard.count != count)
      throw InputError("'" + name + "' is shard " + shard_name(s.shard) + ", but '" + names.front() +
                       "' is of " + std::to_string(count) + " shards: shards of different runs");
    if (s.Q != Q || s.keep != keep || s.mu_max != options.mu_max)
      throw InputError("'" + name + "' was run with Q = " + std::to_string(s.Q) + ", keep = " +
                       std::to_string(s.keep) + ", but this merge has Q = " + std::to_string(Q) +
                       ", keep = " + std::to_string(keep) + ": shards of a different configuration");
    if (s.status == BisectStatus::kInterrupted)
      throw InputError("'" + name + "' is an interrupted shard (its scenarios were not all checked): run it again");
    int& first = seen[static_cast<std::size_t>(s.shard.index)];
    if (first >= 0)
      throw InputError("shard " + shard_name(s.shard) + " is given twice: '" + names[static_cast<std::size_t>(first)] +
                       "' and '" + name + "'");
    first = static_cast<int>(k);
  }
  std::string missing;
  int n_missing = 0;
  for (long i = 0; i < count; ++i)
    if (seen[static_cast<std::size_t>(i)] < 0 && ++n_missing <= 5)
      missing += (missing.empty() ? "" : ", ") + std::to_string(i) + "/" + std::to_string(count);
  if (n_missing > 0)
    throw InputError("merge: " + std::to_string(n_missing) + " of " + std::to_string(count) +
                     " shards missing (" + missing + (n_missing > 5 ? ", …" : "") + ")");
}

BisectSummary merge_bisect_shards(const Problem& problem, const BisectOptions& options,
                                  const std::vector<BisectShardResult>& shards, const std::atomic<bool>* stop) {
  const long Q = problem.Q;
  const int keep = std::max(options.discard, options.curve) + 1;
  // The union of the shards' kept thresholds holds the `keep` smallest of all Q.
  std::set<long> ids;
  long refinements = 0, levels = 0;
  long long simulations = 0, steps = 0, diverged = 0, solver_failures = 0;
  std::vector<RefinementBreak> breaks;
  for (const BisectShardResult& s : shards) {
    for (const auto& [t, i] : s.smallest) ids.insert(i);
    breaks.insert(breaks.end(), s.breaks.begin(), s.breaks.end());
    refinements += s.refinements;
    levels += s.refinement_levels;
    simulations += s.simulations;
    steps += s.scenario_steps;
    diverged += s.diverged;
    solver_failures += s.solver_failures;
  }
  // Padding up to `keep` with the lowest other scenarios (none of them can be among the `keep`
  // smallest: each is above the keep-th of its shard), so the options are valid as they are.
  for (long i = 0; static_cast<long>(ids.size()) < keep && i < Q; ++i) ids.insert(i);
  const SubsetSource subset(*problem.scenarios, std::vector<long>(ids.begin(), ids.end()));
  const Checker checker(problem.build.model, *problem.program, subset, problem.check);
  std::unique_ptr<sim::ScenarioSource> vsrc;
  std::unique_ptr<Checker> vchecker;
  if (options.validation_scenarios > 0) {
    vsrc = make_validation_scenarios(problem, options.validation_scenarios);
    vchecker = std::make_unique<Checker>(problem.build.model, *problem.program, *vsrc, problem.check);
  }
  BisectSummary s = bisect(checker, subset.count(), options, vchecker.get(), stop);

  // Back to the numbering and the size of the whole bisection.
  auto global = [&](long i) { return i >= 0 ? subset.id(i) : i; };
  s.Q = Q;
  s.critical_scenario = global(s.critical_scenario);
  for (CurvePoint& p : s.curve) p.scenario = global(p.scenario);
  for (auto& [i, t] : s.refined) i = global(i);
  // Breaks: the shards' (in shard order) then the merge's own re-search, the first per scenario.
  for (RefinementBreak b : s.breaks) {
    b.scenario = global(b.scenario);
    breaks.push_back(b);
  }
  {
    std::set<long> seen;
    s.breaks.clear();
    for (const RefinementBreak& b : breaks)
      if (seen.insert(b.scenario).second) s.breaks.push_back(b);
  }
  // Risk for the whole Q, with the same formulas as bisect (docs/method.md §7): every shard
  // completed (check_shards), so all Q scenarios are checked. An interrupted merge makes no
  // statement (its subset's counts mean nothing for the whole Q).
  s.eps_convex.reset();
  if (s.status == BisectStatus::kInterrupted) {
    s.checked = 0;
    s.risk_Q = 0;
    s.eps_nonconvex = 1.0;
    for (CurvePoint& p : s.curve) p.eps_nonconvex = p.eps_discard = 1.0;
  } else {
    s.checked = Q;
    s.risk_Q = Q;
    s.eps_nonconvex = eps_nonconvex(s.support_size, Q, options.beta);
    if (s.audit.ran && s.audit.passed && s.breaks.empty())
      s.eps_convex = options.discard == 0 ? eps_convex(Q, options.beta) : eps_discard(options.discard, Q, options.beta);
    for (CurvePoint& p : s.curve) {
      p.eps_nonconvex = eps_nonconvex(std::min<long>(p.discarded + 1, Q), Q, options.beta);
      p.eps_discard = p.discarded == 0 ? eps_convex(Q, options.beta) : eps_discard(p.discarded, Q, options.beta);
    }
  }
  s.full_pass_steps = static_cast<long long>(Q) * problem.check.euler.steps;
  s.refinements += refinements;
  s.refinement_levels += levels;
  s.simulations += simulations;
  s.scenario_steps += steps;
  s.diverged += diverged;
  s.solver_failures += solver_failures;
  describe_critical_scenario(problem, s, stop);  // in the whole problem's numbering, as bisect does
  return s;
}

}  // namespace nadir::engine
